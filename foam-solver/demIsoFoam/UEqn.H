    // Momentum of the fluid in the cell's fluid volume (model A): eps rho
    // in the time derivative and the stress, the superficial mass flux
    // rhoPhi in the convection, the implicit drag Ksl (U - Us) and the
    // explicit force density of the particles
    MRF.correctBoundaryVelocity(U);

    fvVectorMatrix UEqn
    (
        fvm::ddt(epsRho, U) + fvm::div(rhoPhi, U)
      + MRF.DDt(epsRho, U)
      + turbulence->divDevRhoReff(epsRho, U)
      + fvm::Sp(Ksl, U)
     ==
        fvOptions(rho, U)
      + Ksl*Us
      + forceDensity
    );

    UEqn.relax();

    fvOptions.constrain(UEqn);

    if (pimple.momentumPredictor())
    {
        solve
        (
            UEqn
         ==
            fvc::reconstruct
            (
                voidfractionf
               *(
                    interfaceForce()
                  - ghf*fvc::snGrad(rho)
                  - fvc::snGrad(p_rgh)
                ) * mesh.magSf()
            )
        );

        fvOptions.correct(U);
    }
