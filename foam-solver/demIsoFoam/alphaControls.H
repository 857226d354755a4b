// The entries of interIsoFoam (isoAdvector) or interFoam (MULES)
const dictionary& alphaControls = mesh.solverDict(alpha1.name());

label nAlphaSubCycles(alphaControls.get<label>("nAlphaSubCycles"));

const bool useMULES = (interfaceMethod == "MULES");

label nAlphaCorr(useMULES ? alphaControls.get<label>("nAlphaCorr") : 0);

bool MULESCorr(useMULES && alphaControls.lookupOrDefault("MULESCorr", false));

// Apply the compression correction from the previous iteration
bool alphaApplyPrevCorr
(
    useMULES && alphaControls.lookupOrDefault("alphaApplyPrevCorr", false)
);

// Isotropic compression coefficient
scalar icAlpha(alphaControls.lookupOrDefault<scalar>("icAlpha", 0));

// Shear compression coefficient
scalar scAlpha(alphaControls.lookupOrDefault<scalar>("scAlpha", 0));
