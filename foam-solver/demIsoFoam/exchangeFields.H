// DESIGN.md section 6, steps 1-3: the Rust side moves the particles over
// the step and maps eps, Ksl, Us and forceDensity to the cells
if (demSettings.coupled())
{
    demBridge::fillExchangeFields
    (
        *coupling,
        voidfraction,
        Ksl,
        Us,
        forceDensity
    );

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

    // Not done yet (issue 4, moving particles): the alpha step below
    // advects with the phi of the previous pressure solution, which
    // satisfied the previous d(eps)/dt, not this step's. sum(eps alpha V)
    // stays exact (isoAdvector before clipping, MULES), but alpha can leave
    // [0, 1] by about the change of eps in one step. The fix is a projection
    // of phi onto d(eps)/dt + div(phi) = 0 here (CorrectPhi with
    // divU = -ddt(voidfraction)) or more outer correctors.
}
