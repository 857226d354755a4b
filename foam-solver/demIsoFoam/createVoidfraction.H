// The fluid (void) fraction eps of each cell: from the coupling once
// particles exist; before that from <time>/voidfraction if present (a static
// porous region), else 1 everywhere.
Info<< "Reading field voidfraction if present\n" << endl;
volScalarField voidfraction
(
    IOobject
    (
        "voidfraction",
        runTime.timeName(),
        mesh,
        IOobject::READ_IF_PRESENT,
        IOobject::AUTO_WRITE
    ),
    mesh,
    dimensionedScalar("one", dimless, 1.0),
    zeroGradientFvPatchScalarField::typeName
);

const bool voidfractionFromFile =
    voidfraction.typeHeaderOk<volScalarField>(true);

// eps must lie in (0, 1]: eps = 0 has no fluid to carry the equations,
// eps > 1 more fluid than cell
{
    auto badValue = [](const scalar value)
    {
        return !(value > 0 && value <= 1);
    };

    const fileName file
    (
        voidfraction.time().timeName()/voidfraction.name()
    );

    forAll(voidfraction, celli)
    {
        if (badValue(voidfraction[celli]))
        {
            FatalIOError
            (
                "demIsoFoam: createVoidfraction.H",
                __FILE__,
                __LINE__,
                voidfraction.objectPath(),
                -1,
                -1
            )
                << file << ": entry internalField: cell " << celli
                << " has voidfraction " << voidfraction[celli]
                << ", outside the valid range (0, 1]" << nl
                << "    (voidfraction is the fluid volume fraction of the"
                << " cell: 1 = no solid, values near 0.36-0.45 = packed bed)"
                << nl << exit(FatalIOError);
        }
    }

    forAll(voidfraction.boundaryField(), patchi)
    {
        const fvPatchScalarField& pf = voidfraction.boundaryField()[patchi];

        forAll(pf, facei)
        {
            if (badValue(pf[facei]) && !pf.patch().coupled())
            {
                FatalIOError
                (
                    "demIsoFoam: createVoidfraction.H",
                    __FILE__,
                    __LINE__,
                    voidfraction.objectPath(),
                    -1,
                    -1
                )
                    << file << ": entry boundaryField/"
                    << pf.patch().name() << ": face " << facei
                    << " has voidfraction " << pf[facei]
                    << ", outside the valid range (0, 1]" << nl
                    << exit(FatalIOError);
            }
        }
    }
}

Info<< "voidfraction: "
    << (voidfractionFromFile ? "read from file" : "not found, set to 1")
    << ", min " << gMin(voidfraction.primitiveField())
    << ", max " << gMax(voidfraction.primitiveField()) << nl << endl;

voidfraction.oldTime();

// eps on the faces; weights the face forces and the pressure equation
surfaceScalarField voidfractionf
(
    IOobject
    (
        "voidfractionf",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    fvc::interpolate(voidfraction)
);
voidfractionf.oldTime();
