// eps goes from voidfraction.oldTime() to voidfraction over the step;
// sub-cycle k of n advects alpha while eps goes linearly from fraction
// (k-1)/n to k/n of that change
if (advector.valid() && pimple.nCorrPIMPLE() > 1)
{
    // isoAdvector starts from the current alpha: for outer correctors after
    // the first, restart from the value before the first advection and
    // advect with the mean of the old and the newest flux (interIsoFoam)
    if (pimple.firstIter())
    {
        alpha1.storePrevIter();
        phi.storePrevIter();
        U.storePrevIter();
    }
    else
    {
        alpha1 = alpha1.prevIter();
        U = 0.5*U.prevIter() + 0.5*U;
        phi = 0.5*phi.prevIter() + 0.5*phi;
    }
}

if (nAlphaSubCycles > 1)
{
    dimensionedScalar totalDeltaT = runTime.deltaT();
    surfaceScalarField rhoPhiSum
    (
        IOobject
        (
            "rhoPhiSum",
            runTime.timeName(),
            mesh
        ),
        mesh,
        dimensionedScalar(rhoPhi.dimensions(), Zero)
    );

    for
    (
        subCycle<volScalarField> alphaSubCycle(alpha1, nAlphaSubCycles);
        !(++alphaSubCycle).end();
    )
    {
        const scalar epsWeight0 =
            scalar(alphaSubCycle.index() - 1)/nAlphaSubCycles;
        const scalar epsWeight1 =
            scalar(alphaSubCycle.index())/nAlphaSubCycles;

        #include "alphaEqn.H"

        rhoPhiSum += (runTime.deltaT()/totalDeltaT)*rhoPhi;
    }

    rhoPhi = rhoPhiSum;
}
else
{
    const scalar epsWeight0 = 0;
    const scalar epsWeight1 = 1;

    #include "alphaEqn.H"
}

if (advector.valid() && !pimple.firstIter())
{
    // Back to the newest U and phi
    U = 2.0*U - U.prevIter();
    phi = 2.0*phi - phi.prevIter();
}

rho == alpha1*rho1 + alpha2*rho2;

{
    // Parsed by tests/: the liquid volume and the bounds of alpha
    const scalar liquidVolume = gSum
    (
        voidfraction.primitiveField()*alpha1.primitiveField()*mesh.V().field()
    );

    char line[160];
    std::snprintf
    (
        line,
        sizeof(line),
        "Liquid volume sum(voidfraction*alpha*V) = %.17g"
        "  min(alpha) = %.17g  max(alpha) = %.17g",
        liquidVolume,
        gMin(alpha1.primitiveField()),
        gMax(alpha1.primitiveField())
    );
    Info<< line << endl;
}
