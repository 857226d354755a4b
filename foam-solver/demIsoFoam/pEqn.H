{
    // U is interstitial, phi superficial: phi = eps_f*(phiHbyA - eps_f rAUf
    // snGrad(p_rgh) |S_f|), and d(eps)/dt + div(phi) = 0 gives
    // laplacian(eps_f^2 rAUf, p_rgh) == d(eps)/dt + div(eps_f phiHbyA)
    volScalarField rAU("rAU", 1.0/UEqn.A());

    surfaceScalarField rAUf("rAUf", fvc::interpolate(rAU));
    volVectorField HbyA(constrainHbyA(rAU*UEqn.H(), U, p_rgh));

    // ddtCorr in superficial form, phi.oldTime() against the flux of
    // (eps U).oldTime(), so that a steady flow through a jump of eps gets no
    // correction; /eps_f makes it interstitial. epsU carries U's patch types.
    volVectorField epsU
    (
        IOobject
        (
            "U",
            runTime.timeName(),
            mesh,
            IOobject::NO_READ,
            IOobject::NO_WRITE,
            false
        ),
        U
    );
    {
        const volScalarField& eps0 = voidfraction.oldTime();
        volVectorField& epsU0 = epsU.oldTime();

        epsU0.primitiveFieldRef() *= eps0.primitiveField();

        forAll(epsU0.boundaryField(), patchi)
        {
            epsU0.boundaryFieldRef()[patchi] ==
                eps0.boundaryField()[patchi]*epsU0.boundaryField()[patchi];
        }
    }

    surfaceScalarField phiHbyA
    (
        "phiHbyA",
        fvc::flux(HbyA)
      + MRF.zeroFilter
        (
            fvc::interpolate(epsRho*rAU)*fvc::ddtCorr(epsU, phi)
           /voidfractionf
        )
    );
    MRF.makeRelative(phiHbyA);

    if (p_rgh.needReference())
    {
        adjustPhi(phiHbyA, U, p_rgh);
    }

    surfaceScalarField phig
    (
        voidfractionf
       *(
            interfaceForce()
          - ghf*fvc::snGrad(rho)
        )*rAUf*mesh.magSf()
    );

    phiHbyA += phig;

    // Interstitial face diffusivity of p_rgh; the boundary gradient makes
    // the boundary flux U_b.S_f
    surfaceScalarField epsRAUf("rAUf", voidfractionf*rAUf);

    constrainPressure(p_rgh, U, phiHbyA, epsRAUf, MRF);

    // Named rAUf so the fvSchemes entry is interIsoFoam's
    // laplacian(rAUf,p_rgh)
    surfaceScalarField Dp("rAUf", voidfractionf*epsRAUf);

    while (pimple.correctNonOrthogonal())
    {
        fvScalarMatrix p_rghEqn
        (
            fvm::laplacian(Dp, p_rgh)
         == fvc::ddt(voidfraction) + fvc::div(voidfractionf*phiHbyA)
        );

        p_rghEqn.setReference(pRefCell, getRefCellValue(p_rgh, pRefCell));

        p_rghEqn.solve(mesh.solver(p_rgh.select(pimple.finalInnerIter())));

        if (pimple.finalNonOrthogonalIter())
        {
            phi = voidfractionf*phiHbyA - p_rghEqn.flux();

            p_rgh.relax();

            U = HbyA
              + rAU*fvc::reconstruct
                (
                    (phig - p_rghEqn.flux()/voidfractionf)/rAUf
                );
            U.correctBoundaryConditions();
            fvOptions.correct(U);
        }
    }

    #include "continuityErrs.H"

    p == p_rgh + rho*gh;

    if (p_rgh.needReference())
    {
        p += dimensionedScalar
        (
            "p",
            p.dimensions(),
            pRefValue - getRefCellValue(p, pRefCell)
        );
        p_rgh = p - rho*gh;
    }
}
