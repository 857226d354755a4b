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

    // constrainPressure sets snGrad(p_rgh) on a fixedFluxPressure patch from
    // phiHbyA and U_b alone, where the particles' force is absent: the half
    // cell between the patch and the first cell centre then carried no
    // pressure drop, and a bed on an inlet got about half its drag in the
    // first cell row (tests/test_fluidized_bed.py). Next to cells that hold
    // particles (Ksl > 0) the boundary gradient is instead the adjacent
    // cell's own n.grad(p_rgh), lagged by one corrector: its fixed point is
    // the gradient the cell's momentum balance holds, drag included. The
    // difference enters through phiHbyA, so the boundary flux stays
    // eps_b U_b.S_f. Without particles nothing changes.
    // The whole-mesh gradient only when some such face exists anywhere (a
    // pure VoF run, or particles away from these patches, pays nothing);
    // reduced, because fvc::grad exchanges processor patches.
    bool particlesAtPressurePatch = false;
    forAll(p_rgh.boundaryField(), patchi)
    {
        if (isA<fixedFluxPressureFvPatchScalarField>(p_rgh.boundaryField()[patchi]))
        {
            for (const label celli : mesh.boundary()[patchi].faceCells())
            {
                if (Ksl[celli] > 0)
                {
                    particlesAtPressurePatch = true;
                    break;
                }
            }
        }
    }

    if (returnReduce(particlesAtPressurePatch, orOp<bool>()))
    {
        const volVectorField gradPrgh(fvc::grad(p_rgh));

        forAll(p_rgh.boundaryField(), patchi)
        {
            if
            (
                !isA<fixedFluxPressureFvPatchScalarField>
                (
                    p_rgh.boundaryField()[patchi]
                )
            )
            {
                continue;
            }

            const labelUList& faceCells =
                mesh.boundary()[patchi].faceCells();
            const vectorField& Sfp = mesh.Sf().boundaryField()[patchi];
            const scalarField& epsp = voidfractionf.boundaryField()[patchi];
            const scalarField& rAUfp = rAUf.boundaryField()[patchi];
            const scalarField& phigp = phig.boundaryField()[patchi];
            scalarField& phiHbyAp = phiHbyA.boundaryFieldRef()[patchi];

            forAll(phiHbyAp, facei)
            {
                const label celli = faceCells[facei];
                if (Ksl[celli] > 0)
                {
                    phiHbyAp[facei] +=
                        epsp[facei]*rAUfp[facei]
                       *(gradPrgh[celli] & Sfp[facei])
                      - phigp[facei];
                }
            }
        }
    }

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
