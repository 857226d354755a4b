/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | demIsoFoam: CFD-DEM-VOF with OpenFOAM and rust-dem
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later; see LICENSE at the top of the repository.

Application
    demIsoFoam

Group
    grpMultiphaseSolvers

Description
    Solver for two incompressible, isothermal immiscible fluids (VoF) in a
    bed of particles or a static porous region, derived from interIsoFoam.
    The fluid occupies the fraction eps (field `voidfraction`) of each cell;
    U is the interstitial velocity, phi = (eps U)_f . S_f the superficial
    volumetric flux, alpha the liquid fraction of the fluid volume
    (docs/ARCHITECTURE.md section 3; Yu et al., eqs. 1-9):

        d(eps)/dt + div(phi) = 0
        d(eps alpha)/dt + div(alpha phi) = 0
        d(eps rho U)/dt + div(rho phi U) - div(eps mu grad U ...)
          = eps (-grad p_rgh - g.h grad rho + sigma kappa grad alpha)
          - Ksl U + Ksl Us + forceDensity

    The pressure-gradient, buoyancy and surface-tension forces are taken on
    the faces, weighted by eps_f, so the pressure equation is

        laplacian(eps_f^2 rAUf, p_rgh) = d(eps)/dt + div(eps_f phiHbyA).

    The Rhie-Chow time correction (ddtCorr) compares phi.oldTime() with the
    flux of (eps U).oldTime(), so a steady flow through a jump of eps gets
    none. The viscous stress is div(eps tau) (divDevRhoReff with eps rho). Ksl
    (kg/m3/s), Us (m/s) and forceDensity (N/m3) are the exchange fields the
    Rust side fills (zero without particles). With eps = 1 every equation is
    interIsoFoam's (interface: isoAdvector) or interFoam's (MULES), term by
    term.

    Interface capturing: `interfaceMethod isoAdvector|MULES;` in
    solvers { "alpha.water.*" { ... } } of system/fvSolution, with the
    entries of interIsoFoam or interFoam respectively (default isoAdvector).

    Void fraction: from the coupling when particles exist; otherwise read
    from 0/voidfraction if present (a static porous region), else 1.

    Particles (a `particles` section in constant/demProperties): the
    particle side is one object, demCloud (demCloud/demCloud.H), which reads
    demProperties, owns the Rust coupling and makes every call into it. The
    mesh is handed to rust-dem once; each fluid step cloud.evolve() runs the
    DEM sub-steps with the fluid frozen and maps eps, Ksl and Us
    (exchangeFields.H), phi is projected onto the new d(eps)/dt, then the
    interface and PIMPLE are solved. `coupling off` with particles is
    granular flow in the mesh's walls with no fluid solve. cloud.write()
    writes particles/ (VTK PolyData + .series) at each write time, or every
    particleWriteInterval seconds when demProperties sets it, the restart
    state <time>/dem/restart.bin at each write time, and a row of
    postProcessing/dem/<startTime>/demStats.dat per step.

    Phases: constant/transportProperties with `phases (water air);` gives
    the two-phase (VoF) solver; without `phases` the case is single-phase
    (gas-solid scenes): `transportModel Newtonian; nu ...; rho ...;` and no
    interface work.

    Time step: maxCo on the interstitial velocity, |phi|/eps_f, and
    maxAlphaCo on the liquid-fraction change, |phi| dt/(eps V).

    Not supported: moving meshes, LTS, ddt schemes other than Euler for
    alpha (MULES).

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "demCloud.H"
#include "porousIsoAdvection.H"
#include "CMULES.H"
#include "EulerDdtScheme.H"
#include "subCycle.H"
#include "immiscibleIncompressibleTwoPhaseMixture.H"
#include "singlePhaseTransportModel.H"
#include "turbulentTransportModel.H"
#include "pimpleControl.H"
#include "fvOptions.H"
#include "CorrectPhi.H"
#include "zeroGradientFvPatchFields.H"
#include "IFstream.H"

#include <chrono>
#include <cmath>
#include <cstdio>

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Solver for two incompressible, isothermal immiscible fluids in a"
        " bed of particles or a porous region (void fraction), using"
        " isoAdvector or MULES interface capturing, coupled to the rust-dem"
        " particle library.\n"
        "The solver is derived from interIsoFoam"
    );

    #include "postProcess.H"

    #include "addCheckCaseOptions.H"
    #include "setRootCaseLists.H"
    #include "skipIncompleteTime.H"
    #include "createTime.H"
    #include "restoreTimeValue.H"
    #include "createMesh.H"
    #include "initContinuityErrs.H"
    #include "createPimpleControl.H"
    #include "createTimeControls.H"
    #include "createFields.H"
    #include "initCorrectPhi.H"
    #include "interfaceForce.H"
    #include "createParticles.H"

    // The old-time flux exists from the start: the first step changes phi
    // (projected onto d(eps)/dt in exchangeFields.H) before ddtCorr asks for
    // phi.oldTime(), which would then be created from the changed phi. In a
    // run it is the previous step's phi; a restart must hold the same
    phi.oldTime() == phi;

    turbulence->validate();

    #include "CourantNo.H"
    #include "setInitialDeltaT.H"

    // For the message of an unstable step (stabilityCheck.H)
    word lastWrittenTime = runTime.timeName();

    // * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

    Info<< "\nStarting time loop\n" << endl;
    const auto loopStart = std::chrono::steady_clock::now();

    while (runTime.run())
    {
        #include "readTimeControls.H"
        #include "CourantNo.H"
        #include "alphaCourantNo.H"
        #include "setDeltaT.H"

        ++runTime;

        Info<< "Time = " << runTime.timeName() << nl << endl;

        #include "exchangeFields.H"

        // --- Pressure-velocity PIMPLE corrector loop
        // (none for granular flow: particles with coupling off)
        while (cloud.solvesFluid() && pimple.loop())
        {
            cloud.stages().start();

            if (twoPhase)
            {
                immiscibleIncompressibleTwoPhaseMixture& mixture = mixturePtr();
                volScalarField& alpha1 = mixture.alpha1();
                volScalarField& alpha2 = mixture.alpha2();

                #include "alphaControls.H"
                #include "alphaEqnSubCycle.H"

                mixture.correct();
            }
            else
            {
                singlePhasePtr->correct();
                rhoPhi = fvc::interpolate(rho)*phi;
            }

            epsRho == voidfraction*rho;
            cloud.stages().lap(demStageTimes::interface);

            if (pimple.frozenFlow())
            {
                continue;
            }

            #include "UEqn.H"

            // --- Pressure corrector loop
            while (pimple.correct())
            {
                #include "pEqn.H"
            }

            if (pimple.turbCorr())
            {
                turbulence->correct();
            }
            cloud.stages().lap(demStageTimes::fluid);
        }

        #include "stabilityCheck.H"

        const auto writeStart = std::chrono::steady_clock::now();
        runTime.write();
        if (runTime.writeTime())
        {
            lastWrittenTime = runTime.timeName();
        }
        cloud.write();
        cloud.addOutputSeconds
        (
            std::chrono::duration<double>
            (
                std::chrono::steady_clock::now() - writeStart
            ).count()
        );

        runTime.printExecutionTime(Info);
    }

    cloud.printCosts
    (
        Info,
        std::chrono::duration<double>
        (
            std::chrono::steady_clock::now() - loopStart
        ).count()
    );

    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
