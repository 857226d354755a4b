// constant/demProperties, the Rust side's settings, and the exchange fields
// it fills: Ksl, Us, forceDensity (zero without particles)
const demProperties demSettings(mesh);
demSettings.print(Info);
Info<< endl;

dem::CouplingSettings couplingSettings;
couplingSettings.coupling_mode = rust::String(std::string(demSettings.coupling()));
couplingSettings.void_fraction_model =
    rust::String(std::string(demSettings.voidFractionModel()));
couplingSettings.void_fraction_min = demSettings.voidFractionMin();
couplingSettings.smoothing_type =
    rust::String(std::string(demSettings.smoothingType()));
couplingSettings.smoothing_length = demSettings.smoothingLength();
couplingSettings.dem_time_step_fraction = demSettings.demTimeStepFraction();
couplingSettings.interpolation =
    rust::String(std::string(demSettings.interpolation()));

rust::Box<dem::Coupling> coupling =
    demBridge::newCoupling(couplingSettings, mesh.nCells());

Info<< "Coupling library: " << demBridge::version().c_str()
    << ", particles: " << label(coupling->n_particles()) << nl << endl;

const IOobject::writeOption exchangeWrite =
    demSettings.coupled() ? IOobject::AUTO_WRITE : IOobject::NO_WRITE;

volScalarField Ksl
(
    IOobject
    (
        "Ksl",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        exchangeWrite
    ),
    mesh,
    dimensionedScalar(dimDensity/dimTime, Zero)
);

volVectorField Us
(
    IOobject
    (
        "Us",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        exchangeWrite
    ),
    mesh,
    dimensionedVector(dimVelocity, Zero)
);

volVectorField forceDensity
(
    IOobject
    (
        "forceDensity",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        exchangeWrite
    ),
    mesh,
    dimensionedVector(dimForce/dimVolume, Zero)
);
