// Interface Courant number: the change of alpha, the liquid fraction of the
// fluid volume eps V, that the flux |phi| can make in one step
// Required as in interIsoFoam when there is an interface, unused otherwise
scalar maxAlphaCo
(
    twoPhase
  ? runTime.controlDict().get<scalar>("maxAlphaCo")
  : runTime.controlDict().lookupOrDefault<scalar>("maxAlphaCo", GREAT)
);

scalar alphaCoNum = 0.0;
scalar meanAlphaCoNum = 0.0;

if (twoPhase && mesh.nInternalFaces())
{
    scalarField sumPhi
    (
        mixturePtr->nearInterface()().primitiveField()
       *fvc::surfaceSum(mag(phi))().primitiveField()
    );

    const scalarField fluidVolume
    (
        voidfraction.primitiveField()*mesh.V().field()
    );

    alphaCoNum = 0.5*gMax(sumPhi/fluidVolume)*runTime.deltaTValue();

    meanAlphaCoNum =
        0.5*(gSum(sumPhi)/gSum(fluidVolume))*runTime.deltaTValue();
}

Info<< "Interface Courant Number mean: " << meanAlphaCoNum
    << " max: " << alphaCoNum << endl;
