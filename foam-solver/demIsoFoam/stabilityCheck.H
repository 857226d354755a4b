// The fluid solution of this step, checked before anything of it is written
// (included after the PIMPLE loop, before runTime.write()): an unstable run
// stops here with a FatalError naming the time, the field, the cell, the
// Courant number and the likely cause, this step is not written, and every
// time directory written before stays as it was.
//
// It stops when U, p_rgh, alpha or voidfraction holds a value that is not
// finite, when voidfraction leaves (0, 1] or alpha leaves [-0.5, 1.5], when
// |U| exceeds 1e4 m/s (faster than sound in any liquid: an incompressible
// solution that fast has run away, even while adjustTimeStep keeps the
// Courant number low by cutting deltaT by orders of magnitude), or
// when the flow Courant number of the new velocity exceeds
// max(100, 10 maxCo): the fluid then crosses that many cells in one step,
// which neither the explicit interface advection nor the PIMPLE iteration
// survives (on cases/particleDamBreak with deltaT 40 times too large the
// Courant number goes 35, 1468, and the third step's pressure solve runs to
// its iteration limit before overflowing; tests/test_stability.py).
// OpenFOAM's own floating-point trap (FOAM_SIGFPE) still catches a NaN
// formed inside a solver first; this check names the cause before that.
// Cost: one pass over the cells per field (under 1% of a step).
if (cloud.solvesFluid())
{
    // The check itself may meet inf or NaN
    const demBridge::fpTrapGuard guard;

    const scalar coStop = max(scalar(100), 10*maxCo);
    const scalar runawaySpeed = 1e4;

    word badField;
    label badCell = -1;
    scalar badValue = 0;
    string badWhat;

    auto scanScalar = [&]
    (
        const word& name,
        const scalarField& values,
        const scalar lower,
        const scalar upper,
        const char* range
    )
    {
        if (badCell >= 0)
        {
            return;
        }
        forAll(values, celli)
        {
            const scalar value = values[celli];
            if (!std::isfinite(value) || value < lower || value > upper)
            {
                badField = name;
                badCell = celli;
                badValue = value;
                badWhat =
                    std::isfinite(value)
                  ? string("outside ") + range
                  : string("not finite");
                return;
            }
        }
    };

    forAll(U, celli)
    {
        const vector& u = U[celli];
        if
        (
            !std::isfinite(u.x())
         || !std::isfinite(u.y())
         || !std::isfinite(u.z())
        )
        {
            badField = U.name();
            badCell = celli;
            badValue = mag(u);
            badWhat = "not finite";
            break;
        }
        if (magSqr(u) > sqr(runawaySpeed))
        {
            badField = "|" + U.name() + "|";
            badCell = celli;
            badValue = mag(u);
            badWhat =
                "above 1e4 m/s, faster than sound in any liquid: the solution"
                " has run away";
            break;
        }
    }
    scanScalar
    (
        p_rgh.name(),
        p_rgh,
        -GREAT,
        GREAT,
        "[-1e15, 1e15] Pa (the solution has run away)"
    );
    if (twoPhase)
    {
        scanScalar
        (
            mixturePtr->alpha1().name(),
            mixturePtr->alpha1(),
            -0.5,
            1.5,
            "[-0.5, 1.5] (the liquid fraction is in [0, 1])"
        );
    }
    scanScalar
    (
        voidfraction.name(),
        voidfraction,
        SMALL,
        1,
        "(0, 1]"
    );

    // Flow Courant number of the new velocity, as CourantNo.H
    const scalarField courant
    (
        0.5*runTime.deltaTValue()
       *fvc::surfaceSum(mag(phi)/voidfractionf)().primitiveField()
       /mesh.V().field()
    );
    label coCell = -1;
    scalar coLocal = -1;
    forAll(courant, celli)
    {
        const scalar co = std::isfinite(courant[celli]) ? courant[celli] : GREAT;
        if (co > coLocal)
        {
            coLocal = co;
            coCell = celli;
        }
    }
    const scalar coNew = returnReduce(coLocal, maxOp<scalar>());

    if (badCell < 0 && coNew > coStop && coLocal == coNew)
    {
        badField = "Courant number";
        badCell = coCell;
        badValue = coNew;
        badWhat = string("above the limit of this check, max(100, 10 maxCo)");
    }

    if (returnReduce(badCell >= 0 || coNew > coStop, orOp<bool>()))
    {
        // (a Courant number that is not finite counts as GREAT above)
        const bool startedBad = !std::isfinite(CoNum);
        const bool timeStep = !startedBad && (coNew > 1 || CoNum > 1);
        const bool particlesAtBound =
            cloud.hasParticles()
         && gMin(voidfraction.primitiveField())
         <= cloud.properties().voidFractionMin()*(1 + 1e-6);

        OStringStream where;
        if (badCell >= 0)
        {
            const scalar cellSize = Foam::cbrt(mesh.V()[badCell]);
            where
                << badField << " = " << badValue << " (" << badWhat.c_str()
                << ") in cell " << badCell << " at " << mesh.C()[badCell]
                << " (cell size V^(1/3) = " << cellSize << " m, |U| = "
                << mag(U[badCell]) << " m/s, Courant number "
                << courant[badCell] << ")";
        }
        else
        {
            where
                << "the Courant number " << coNew << " exceeds the limit of"
                << " this check, max(100, 10 maxCo) = " << coStop
                << ", on another processor";
        }

        OStringStream cause;
        if (startedBad)
        {
            cause
                << "the fields this step started from were not finite"
                << " already: check the initial (or restart) fields";
        }
        else if (timeStep)
        {
            cause
                << "the time step is too large for the velocity and the cell"
                << " size (Courant number = |U| deltaT / dx far above 1). ";
            if (adjustTimeStep)
            {
                cause
                    << "adjustTimeStep is on: lower maxCo (now " << maxCo
                    << "), maxAlphaCo (now " << maxAlphaCo << ") or maxDeltaT"
                    << " (now " << maxDeltaT << " s) in system/controlDict";
            }
            else
            {
                cause
                    << "adjustTimeStep is off: set deltaT in"
                    << " system/controlDict well below dx/|U| (here "
                    << runTime.deltaTValue()/max(coNew, SMALL)
                    << " s gives Courant number 1), or set adjustTimeStep"
                    << " yes with maxCo 0.5 and maxAlphaCo 0.5";
            }
        }
        else if (particlesAtBound)
        {
            cause
                << "not the time step (Courant number " << coNew << "): the"
                << " void fraction reaches voidFractionMin "
                << cloud.properties().voidFractionMin()
                << " (constant/demProperties),"
                << " so cells are small against the particles; use"
                << " smoothing { type diffusion; length <3 d_p>; } or a"
                << " coarser mesh (dragAveragingRadius 3 corrects the drag"
                << " on such cells but not the fluid's void fraction)";
        }
        else
        {
            cause
                << "not the time step (Courant number " << coNew << "): check"
                << " the boundary conditions, the bounds of the initial"
                << " fields and the mesh (checkMesh)";
        }

        FatalErrorInFunction
            << "The fluid solution became unstable at time "
            << runTime.timeName() << " (step " << runTime.timeIndex()
            << ", deltaT " << runTime.deltaTValue() << " s):" << nl
            << "    " << where.str().c_str() << nl
            << "    Courant number max " << coNew << " after the step, "
            << CoNum << " before it (maxCo " << maxCo << ")" << nl
            << "    Likely cause: " << cause.str().c_str() << nl
            << "    This time step was not written; the last time written is "
            << lastWrittenTime << nl
            << exit(FatalError);
    }
}
