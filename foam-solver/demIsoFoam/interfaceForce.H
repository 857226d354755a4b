// Surface tension force density on the faces, sigma kappa grad(alpha);
// zero in a single-phase case
auto interfaceForce = [&]() -> tmp<surfaceScalarField>
{
    if (twoPhase)
    {
        return mixturePtr->surfaceTensionForce();
    }

    return tmp<surfaceScalarField>::New
    (
        IOobject("surfaceTensionForce", runTime.timeName(), mesh),
        mesh,
        dimensionedScalar(dimForce/dimVolume, Zero)
    );
};
