{
    // eps at the start (old time) and the end of this (sub-)step; MULES
    // reads the start value as the old time of the coefficient field
    const volScalarField& eps0 = voidfraction.oldTime();

    volScalarField epsStep
    (
        IOobject
        (
            "voidfractionStep",
            runTime.timeName(),
            mesh,
            IOobject::NO_READ,
            IOobject::NO_WRITE,
            false
        ),
        mesh,
        dimensionedScalar(dimless, Zero),
        zeroGradientFvPatchScalarField::typeName
    );

    auto epsAt = [&](const scalar w) -> tmp<scalarField>
    {
        if (w == 0)
        {
            return tmp<scalarField>::New(eps0.primitiveField());
        }
        if (w == 1)
        {
            return tmp<scalarField>::New(voidfraction.primitiveField());
        }
        return tmp<scalarField>::New
        (
            eps0.primitiveField()
          + w*(voidfraction.primitiveField() - eps0.primitiveField())
        );
    };

    epsStep.primitiveFieldRef() = epsAt(epsWeight0);
    epsStep.correctBoundaryConditions();
    epsStep.oldTime();
    epsStep.primitiveFieldRef() = epsAt(epsWeight1);
    epsStep.correctBoundaryConditions();

    if (advector.valid())
    {
        advector->advect
        (
            epsStep.oldTime().primitiveField(),
            epsStep.primitiveField()
        );

        rhoPhi = advector->getRhoPhi(rho1, rho2);

        alpha2 = 1.0 - alpha1;
        mixture.correct();
    }
    else
    {
        #include "alphaEqnMULES.H"
    }
}
