// Make the initial superficial flux divergence free, as interIsoFoam does on
// a static mesh. d(eps)/dt is zero at the start. correctUphiBCs sets phi on
// fixed-velocity patches to U.Sf, which is the superficial flux only where
// voidfraction is 1 on the patch.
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
