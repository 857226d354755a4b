// DESIGN.md section 6, steps 1-3: the Rust side moves the particles over
// the step (DEM sub-steps with the fluid frozen) and maps eps, Ksl, Us and
// forceDensity to the cells
if (demParticles)
{
    // The cell values the particles feel: U, grad p (the total pressure, so
    // -V_p grad p contains buoyancy), div tau, rho, mu
    const volVectorField gradP(fvc::grad(p));
    const volScalarField muField
    (
        "muDem",
        twoPhase ? mixturePtr->mu() : rho*singlePhasePtr->nu()
    );
    const volVectorField divTau
    (
        fvc::laplacian(muField, U)
      + fvc::div
        (
            muField*dev2(T(fvc::grad(U))),
            // the scheme of the same term in the momentum equation
            "div(((rho*nuEff)*dev2(T(grad(U)))))"
        )
    );

    // U at the mesh points for interpolation cellPoint, with OpenFOAM's own
    // boundary treatment (a no-slip wall's points are zero)
    vectorField UPoints;
    if (demSettings.interpolation() == "cellPoint")
    {
        UPoints = volPointInterpolation::New(mesh).interpolate(U)().primitiveField();
    }

    try
    {
        const demBridge::fpTrapGuard guard;
        demReport = coupling->step
        (
            runTime.deltaTValue(),
            demBridge::constSlice(U.primitiveField()),
            demBridge::constSlice(UPoints),
            demBridge::constSlice(gradP.primitiveField()),
            demBridge::constSlice(divTau.primitiveField()),
            demBridge::constSlice(rho.primitiveField()),
            demBridge::constSlice(muField.primitiveField()),
            demBridge::slice(voidfraction.primitiveFieldRef()),
            demBridge::slice(Ksl.primitiveFieldRef()),
            demBridge::slice(Us.primitiveFieldRef()),
            demBridge::slice(forceDensity.primitiveFieldRef())
        );
    }
    catch (const rust::Error& error)
    {
        FatalErrorInFunction
            << "dem-bridge: the particle step at time " << runTime.timeName()
            << " failed:" << nl << "    " << error.what() << nl
            << exit(FatalError);
    }

    voidfraction.correctBoundaryConditions();
    Ksl.correctBoundaryConditions();
    Us.correctBoundaryConditions();
    forceDensity.correctBoundaryConditions();

    Info<< "DEM: particles = " << label(demReport.particles)
        << ", sub-steps = " << label(demReport.sub_steps)
        << ", dt = " << demReport.dem_time_step
        << ", KE = " << demReport.kinetic_energy
        << ", max overlap/d = " << demReport.max_overlap_ratio
        << ", eps min/max = " << demReport.void_fraction_min
        << " " << demReport.void_fraction_max << nl;
    if (demReport.momentum_mismatch >= 0)
    {
        const auto& fp = demReport.drag_on_particles;
        const auto& fx = demReport.exchange_integral;
        Info<< "DEM: momentum balance: drag on particles = ("
            << fp[0] << " " << fp[1] << " " << fp[2]
            << ") N, integral (Ksl (U - Us) - forceDensity) dV = ("
            << fx[0] << " " << fx[1] << " " << fx[2]
            << ") N, relative mismatch = " << demReport.momentum_mismatch
            << nl;
        if (demReport.momentum_mismatch > 1e-10)
        {
            FatalErrorInFunction
                << "Newton's third law violated by the exchange: relative"
                << " mismatch " << demReport.momentum_mismatch
                << " > 1e-10" << nl << exit(FatalError);
        }
    }
}
else if (demSettings.coupled())
{
    demBridge::fillExchangeFields
    (
        *coupling,
        voidfraction,
        Ksl,
        Us,
        forceDensity
    );
}

if (demParticles || demSettings.coupled())
{
    const scalar epsMin = gMin(voidfraction.primitiveField());
    const scalar epsMax = gMax(voidfraction.primitiveField());

    if (!(epsMin > 0 && epsMax <= 1))
    {
        FatalErrorInFunction
            << "The coupling returned a voidfraction outside (0, 1]: min "
            << epsMin << ", max " << epsMax << nl
            << "    Likely cause: particles overlapping far more than"
            << " the contact stiffness allows, or voidFractionMin <= 0"
            << " in constant/demProperties" << nl
            << exit(FatalError);
    }

    voidfractionf = fvc::interpolate(voidfraction);

    // The alpha step below advects with phi; project it first onto this
    // step's continuity, d(eps)/dt + div(phi) = 0, so the interface sees the
    // eps the particles left (otherwise alpha leaves [0, 1] by about the
    // change of eps in one step). A single-phase run has no alpha step: its
    // first use of phi is the momentum predictor, whose flux the pressure
    // equation then brings to the same continuity, as in any PIMPLE solver;
    // it skips this solve (15 % of a Goldschmidt step, 47 % on 37,500 cells)
    if (demParticles && fluidSolve && twoPhase)
    {
        const auto projectionClock = std::chrono::steady_clock::now();
        const volScalarField divU("divU", -fvc::ddt(voidfraction));
        CorrectPhi
        (
            U,
            phi,
            p_rgh,
            dimensionedScalar("rAUf", dimTime/rho.dimensions(), 1),
            divU,
            pimple
        );
        projectionSeconds = std::chrono::duration<double>
        (
            std::chrono::steady_clock::now() - projectionClock
        ).count();
    }
}
