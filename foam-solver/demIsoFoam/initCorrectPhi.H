// Make the initial superficial flux divergence free, as interIsoFoam does on
// a static mesh. d(eps)/dt is zero at the start. correctUphiBCs sets phi on
// fixed-velocity patches to U.Sf, which is the superficial flux only where
// voidfraction is 1 on the patch.
//
// Not when phi was read from the start time (a restart): that phi is the
// flux the interrupted run's last pressure solve left, and projecting it
// again (pcorr to 1e-10 against p_rgh's 1e-7) changes it by about 4e-10 of
// 5e-5 m3/s on cases/particleDamBreak, which grows to max|dU| = 5e-6 m/s
// after ten steps. interIsoFoam v1912 does project it again, so its
// restarts differ by that much (tests/test_coupling_restart.py).
if (!phi.typeHeaderOk<surfaceScalarField>(true))
{
    CorrectPhi
    (
        U,
        phi,
        p_rgh,
        dimensionedScalar("rAUf", dimTime/rho.dimensions(), 1),
        geometricZeroField(),
        pimple
    );

    #include "continuityErrs.H"
}
else
{
    Info<< "phi read from " << runTime.timeName()
        << ": kept as the interrupted run left it (no initial projection)"
        << nl << endl;
}
// (the continuity error of a read phi was counted by the run that wrote it)
