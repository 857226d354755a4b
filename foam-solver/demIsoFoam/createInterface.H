// Interface capturing, chosen per alpha field in system/fvSolution:
//     solvers { "alpha.water.*" { interfaceMethod isoAdvector; ... } }
// isoAdvector (default; entries as interIsoFoam) or MULES (as interFoam)
const wordList interfaceMethods({"isoAdvector", "MULES"});
word interfaceMethod("none");

autoPtr<porousIsoAdvection> advector;

// MULES flux of alpha from the previous time step, and the compression
// correction of the previous iteration (alphaApplyPrevCorr)
surfaceScalarField alphaPhi10
(
    IOobject
    (
        "alphaPhi10",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    mesh,
    dimensionedScalar(phi.dimensions(), Zero)
);
tmp<surfaceScalarField> talphaPhi1Corr0;

if (twoPhase)
{
    volScalarField& alpha1 = mixturePtr->alpha1();
    mesh.setFluxRequired(alpha1.name());

    const dictionary& alphaDict = mesh.solverDict(alpha1.name());

    interfaceMethod =
        alphaDict.lookupOrDefault<word>("interfaceMethod", "isoAdvector");

    if (!interfaceMethods.found(interfaceMethod))
    {
        FatalIOErrorInFunction(alphaDict)
            << "system/fvSolution: entry 'interfaceMethod' of solvers/"
            << alpha1.name() << " is '" << interfaceMethod
            << "', which is not a known interface-capturing method" << nl
            << "    Valid choices: isoAdvector, MULES" << nl
            << exit(FatalIOError);
    }

    Info<< "Interface capturing: " << interfaceMethod
        << " (void-fraction aware)" << nl << endl;

    if (interfaceMethod == "isoAdvector")
    {
        advector.reset(new porousIsoAdvection(alpha1, phi, U));
    }
    else
    {
        alphaPhi10 = phi*fvc::interpolate(alpha1);

        Info<< "MULES settings (solvers/" << alpha1.name() << "):"
            << " nAlphaCorr " << alphaDict.get<label>("nAlphaCorr")
            << ", nAlphaSubCycles " << alphaDict.get<label>("nAlphaSubCycles")
            << ", cAlpha " << mixturePtr->cAlpha()
            << ", MULESCorr "
            << Switch(alphaDict.lookupOrDefault("MULESCorr", false))
            << ", nLimiterIter "
            << alphaDict.lookupOrDefault<label>("nLimiterIter", 3)
            << ", alphaApplyPrevCorr "
            << Switch(alphaDict.lookupOrDefault("alphaApplyPrevCorr", false))
            << ", icAlpha " << alphaDict.lookupOrDefault<scalar>("icAlpha", 0)
            << ", scAlpha " << alphaDict.lookupOrDefault<scalar>("scAlpha", 0)
            << nl << endl;
    }
}

// Settings that cost without effect: interface capturing with no interface
// (the same phase everywhere and at every fixed-value patch), and alpha
// solver settings in a single-phase case
if (twoPhase)
{
    const volScalarField& alpha1 = mixturePtr->alpha1();
    const scalar alphaMin = gMin(alpha1.primitiveField());
    const scalar alphaMax = gMax(alpha1.primitiveField());
    bool sameEverywhere = alphaMax - alphaMin < 1e-12;
    forAll(alpha1.boundaryField(), patchi)
    {
        const fvPatchScalarField& patchAlpha = alpha1.boundaryField()[patchi];
        if (patchAlpha.fixesValue())
        {
            forAll(patchAlpha, facei)
            {
                if (mag(patchAlpha[facei] - alphaMin) > 1e-12)
                {
                    sameEverywhere = false;
                }
            }
        }
    }
    if (returnReduce(sameEverywhere, andOp<bool>()))
    {
        WarningInFunction
            << alpha1.name() << " is " << alphaMin << " in every cell and at"
            << " every fixed-value patch: there is no interface, and the"
            << " interface capturing (" << interfaceMethod << ") and the"
            << " surface tension compute nothing. Without `phases` in"
            << " constant/transportProperties the case runs single-phase and"
            << " skips them" << nl << endl;
    }
}
else
{
    const dictionary& solvers =
        mesh.solutionDict().subOrEmptyDict("solvers");
    for (const word& key : solvers.toc())
    {
        if (key.find("alpha") == 0)
        {
            WarningInFunction
                << "system/fvSolution: solvers/" << key << " (interface"
                << " capturing) is not used: constant/transportProperties has"
                << " no `phases`, so the case is single-phase" << nl << endl;
        }
    }
}
