/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | demIsoFoam: CFD-DEM-VOF with OpenFOAM and rust-dem
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later; see LICENSE at the top of the repository.

\*---------------------------------------------------------------------------*/

#include "demCloud.H"
#include "fvc.H"
#include "volPointInterpolation.H"

#include <cmath>
#include <cstdio>
#include <vector>

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace Foam
{

//- The exchange fields are written (and restarted from nothing: the Rust
//  side fills them before their first use) when the coupling is on
static IOobject exchangeField
(
    const word& name,
    const fvMesh& mesh,
    const bool coupled
)
{
    return IOobject
    (
        name,
        mesh.time().timeName(),
        mesh,
        IOobject::NO_READ,
        coupled ? IOobject::AUTO_WRITE : IOobject::NO_WRITE
    );
}


//- The particle output index of the current time (particleWriteInterval)
static scalar particleOutputIndex(const Time& runTime, const scalar interval)
{
    return std::floor
    (
        (runTime.value() + 0.5*runTime.deltaTValue())/interval
    );
}

} // End namespace Foam


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::demCloud::demCloud
(
    const fvMesh& mesh,
    const dimensionedVector& g,
    volScalarField& voidfraction
)
:
    mesh_(mesh),
    properties_(mesh, g.value()),
    coupling_
    (
        demBridge::call
        (
            "creating the coupling",
            [&]()
            {
                return dem::new_coupling
                (
                    properties_.settings(),
                    static_cast<std::size_t>(mesh.nCells())
                );
            }
        )
    ),
    voidfraction_(voidfraction),
    Ksl_
    (
        exchangeField("Ksl", mesh, properties_.coupled()),
        mesh,
        dimensionedScalar(dimDensity/dimTime, Zero)
    ),
    Us_
    (
        exchangeField("Us", mesh, properties_.coupled()),
        mesh,
        dimensionedVector(dimVelocity, Zero)
    ),
    forceDensity_
    (
        exchangeField("forceDensity", mesh, properties_.coupled()),
        mesh,
        dimensionedVector(dimForce/dimVolume, Zero)
    ),
    report_(),
    stages_(),
    costs_(Zero),
    stepClock_(std::chrono::steady_clock::now()),
    particleWriteIndex_
    (
        properties_.particleWriteInterval() > 0
      ? particleOutputIndex(mesh.time(), properties_.particleWriteInterval())
      : 0
    ),
    stats_()
{
    properties_.print(Info);
    Info<< "Coupling library: " << demBridge::version().c_str() << nl << endl;

    // The particles are not decomposed: every processor would fill, move
    // and write every particle on its own part of the mesh, so a parallel
    // run with particles would be wrong without any sign of it.
    if (hasParticles() && Pstream::parRun())
    {
        FatalErrorInFunction
            << "constant/demProperties: entry 'particles' in a parallel run"
            << nl
            << "    demIsoFoam does not decompose particles yet (each processor"
            << " would hold every particle)." << nl
            << "    Run this case serially: the DEM and the coupling use"
            << " RAYON_NUM_THREADS threads." << nl
            << "    Parallel runs (-parallel) are supported without particles:"
            << " no 'particles' entry in constant/demProperties." << nl
            << exit(FatalError);
    }
}


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::demCloud::setMesh()
{
    // Flat point labels of all faces with offsets
    const faceList& faces = mesh_.faces();
    std::vector<std::int32_t> facePoints;
    std::vector<std::int32_t> faceOffsets(faces.size() + 1, 0);
    forAll(faces, facei)
    {
        for (const label pointi : faces[facei])
        {
            facePoints.push_back(pointi);
        }
        faceOffsets[facei + 1] = facePoints.size();
    }

    const labelList& own = mesh_.faceOwner();
    const labelList& nei = mesh_.faceNeighbour();

    rust::Vec<dem::PatchEntry> patchEntries;
    const polyBoundaryMesh& boundary = mesh_.boundaryMesh();
    forAll(boundary, patchi)
    {
        dem::PatchEntry entry;
        entry.name = rust::String(std::string(boundary[patchi].name()));
        entry.start = boundary[patchi].start();
        entry.size = boundary[patchi].size();
        entry.type_name = rust::String(std::string(boundary[patchi].type()));
        patchEntries.push_back(entry);
    }

    demBridge::call
    (
        "handing over the mesh",
        [&]()
        {
            coupling_->set_mesh
            (
                demBridge::constSlice(mesh_.points()),
                rust::Slice<const std::int32_t>(facePoints.data(), facePoints.size()),
                rust::Slice<const std::int32_t>(faceOffsets.data(), faceOffsets.size()),
                rust::Slice<const std::int32_t>(own.cdata(), own.size()),
                rust::Slice<const std::int32_t>(nei.cdata(), nei.size()),
                demBridge::constSlice(mesh_.C().primitiveField()),
                demBridge::constSlice(mesh_.V().field()),
                demBridge::constSlice(mesh_.faceAreas()),
                demBridge::constSlice(mesh_.faceCentres()),
                patchEntries
            );
        }
    );
}


Foam::fileName Foam::demCloud::restartFile() const
{
    return mesh_.time().timePath()/"dem"/"restart.bin";
}


void Foam::demCloud::writeParticles
(
    const fileName& seriesDir,
    const fileName& restartFile
)
{
    demBridge::call
    (
        "writing the particles",
        [&]()
        {
            coupling_->write_output
            (
                mesh_.time().value(),
                rust::Str(std::string(seriesDir).c_str()),
                rust::Str(std::string(restartFile).c_str())
            );
        }
    );
}


void Foam::demCloud::writeStatsHeader()
{
    OFstream& os = stats_->file();
    stats_->writeCommented(os, "time");
    for
    (
        const char* column :
        {
            "particles", "kineticEnergy", "maxOverlapByD", "subSteps",
            "demSeconds", "mappingSeconds", "smoothingSeconds",
            "interfaceSeconds", "fluidSeconds", "momentumMismatch", "epsMin",
            "epsMax", "wallForceX", "wallForceY", "wallForceZ",
            "projectionSeconds", "stepSeconds", "meanVelocityX",
            "meanVelocityY", "meanVelocityZ"
        }
    )
    {
        stats_->writeTabbed(os, column);
    }
    os  << endl;
}


void Foam::demCloud::writeStatsRow()
{
    OFstream& os = stats_->file();
    const dem::StepReport& r = report_;
    stats_->writeCurrentTime(os);
    os  << tab << label(r.particles)
        << tab << r.kinetic_energy
        << tab << r.max_overlap_ratio
        << tab << label(r.sub_steps)
        << tab << r.dem_seconds
        << tab << r.mapping_seconds
        << tab << r.smoothing_seconds
        << tab << stages_.seconds(demStageTimes::interface)
        << tab << stages_.seconds(demStageTimes::fluid)
        << tab << r.momentum_mismatch
        << tab << r.void_fraction_min
        << tab << r.void_fraction_max
        << tab << r.wall_force[0]
        << tab << r.wall_force[1]
        << tab << r.wall_force[2]
        << tab << stages_.seconds(demStageTimes::projection)
        << tab
        << std::chrono::duration<double>
           (
               std::chrono::steady_clock::now() - stepClock_
           ).count()
        << tab << r.mean_velocity[0]
        << tab << r.mean_velocity[1]
        << tab << r.mean_velocity[2]
        << endl;
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool Foam::demCloud::start()
{
    setMesh();

    if (!hasParticles())
    {
        Info<< "DEM particles: none (no 'particles' section in"
            << " constant/demProperties)" << nl << endl;
        return false;
    }

    const fileName restart(restartFile());
    const dem::ParticleStart started = demBridge::call
    (
        "creating the particles",
        [&]()
        {
            return coupling_->set_particles
            (
                properties_.particleSetup(),
                rust::Str(std::string(mesh_.time().path()).c_str()),
                rust::Str(std::string(restart).c_str())
            );
        }
    );

    Info<< "DEM particles:" << nl
        << std::string(coupling_->describe()).c_str()
        << "    start                "
        << (started.restarted ? "restart file " + restart : "initial fill").c_str()
        << nl;
    if (started.differences.size())
    {
        Info<< "    constant/demProperties differs from the restart state:" << nl;
        for (const dem::RestartDifference& d : started.differences)
        {
            Info<< "        " << std::string(d.entry).c_str() << ": "
                << std::string(d.in_properties).c_str() << " (restart state: "
                << std::string(d.in_restart).c_str() << "); "
                << (d.properties_used ? "demProperties" : "the restart state")
                << " is used" << nl;
        }
    }
    Info<< endl;

    const rust::Vec<rust::String> advice
    (
        demBridge::call
        (
            "checking the settings",
            [&]() { return coupling_->setting_advice(); }
        )
    );
    for (const rust::String& line : advice)
    {
        WarningInFunction
            << properties_.file().c_str() << ": " << std::string(line).c_str()
            << nl
            << endl;
    }

    const dem::VoidFractionRange mapped = demBridge::call
    (
        "mapping the initial particles",
        [&]()
        {
            return coupling_->initial_void_fraction
            (
                demBridge::slice(voidfraction_.primitiveFieldRef())
            );
        }
    );
    voidfraction_.correctBoundaryConditions();

    Info<< "voidfraction of the particles (what the drag sees): min "
        << mapped.min << ", max " << mapped.max << nl;
    if (properties_.settings().coupling_mode == dem::CouplingMode::OneWay)
    {
        Info<< "voidfraction of the fluid (oneWay: as read, not the"
            << " particles'): min " << gMin(voidfraction_.primitiveField())
            << ", max " << gMax(voidfraction_.primitiveField()) << nl;
    }
    Info<< endl;

    if (!started.restarted)
    {
        writeParticles(mesh_.time().path()/"particles", restart);
    }

    stats_.reset
    (
        new functionObjects::writeFile
        (
            mesh_, "dem", "demStats", dictionary::null
        )
    );
    writeStatsHeader();

    return started.restarted;
}


void Foam::demCloud::evolve()
{
    stepClock_ = std::chrono::steady_clock::now();
    stages_.reset();

    if (coupled())
    {
        // No particles: voidfraction stays as read, the rest is zero
        demBridge::call
        (
            "filling the exchange fields",
            [&]()
            {
                coupling_->fill_exchange_fields
                (
                    demBridge::slice(voidfraction_.primitiveFieldRef()),
                    demBridge::slice(Ksl_.primitiveFieldRef()),
                    demBridge::slice(Us_.primitiveFieldRef()),
                    demBridge::slice(forceDensity_.primitiveFieldRef())
                );
            }
        );
        voidfraction_.correctBoundaryConditions();
        Ksl_.correctBoundaryConditions();
        Us_.correctBoundaryConditions();
        forceDensity_.correctBoundaryConditions();
    }
}


void Foam::demCloud::evolve
(
    const volVectorField& U,
    const volScalarField& p,
    const volScalarField& rho,
    const volScalarField& mu
)
{
    stepClock_ = std::chrono::steady_clock::now();
    stages_.reset();

    // The cell values the particles feel: U, grad p (the total pressure, so
    // -V_p grad p contains buoyancy), div tau, rho, mu
    const volVectorField gradP(fvc::grad(p));
    const volVectorField divTau
    (
        fvc::laplacian(mu, U)
      + fvc::div
        (
            mu*dev2(T(fvc::grad(U))),
            // the scheme of the same term in the momentum equation
            "div(((rho*nuEff)*dev2(T(grad(U)))))"
        )
    );

    // U at the mesh points for interpolation cellPoint, with OpenFOAM's own
    // boundary treatment (a no-slip wall's points are zero)
    vectorField UPoints;
    if (properties_.cellPoint())
    {
        UPoints =
            volPointInterpolation::New(mesh_).interpolate(U)().primitiveField();
    }

    const Time& runTime = mesh_.time();
    const std::string what("the particle step at time " + runTime.timeName());
    report_ = demBridge::call
    (
        what.c_str(),
        [&]()
        {
            return coupling_->step
            (
                runTime.deltaTValue(),
                demBridge::constSlice(U.primitiveField()),
                demBridge::constSlice(UPoints),
                demBridge::constSlice(gradP.primitiveField()),
                demBridge::constSlice(divTau.primitiveField()),
                demBridge::constSlice(rho.primitiveField()),
                demBridge::constSlice(mu.primitiveField()),
                demBridge::slice(voidfraction_.primitiveFieldRef()),
                demBridge::slice(Ksl_.primitiveFieldRef()),
                demBridge::slice(Us_.primitiveFieldRef()),
                demBridge::slice(forceDensity_.primitiveFieldRef())
            );
        }
    );

    voidfraction_.correctBoundaryConditions();
    Ksl_.correctBoundaryConditions();
    Us_.correctBoundaryConditions();
    forceDensity_.correctBoundaryConditions();

    const dem::StepReport& r = report_;
    Info<< "DEM: particles = " << label(r.particles)
        << ", sub-steps = " << label(r.sub_steps)
        << ", dt = " << r.dem_time_step
        << ", KE = " << r.kinetic_energy
        << ", max overlap/d = " << r.max_overlap_ratio
        << ", eps min/max = " << r.void_fraction_min
        << " " << r.void_fraction_max << nl;
    if (r.momentum_mismatch >= 0)
    {
        const auto& fp = r.drag_on_particles;
        const auto& fx = r.exchange_integral;
        Info<< "DEM: momentum balance: drag on particles = ("
            << fp[0] << " " << fp[1] << " " << fp[2]
            << ") N, integral (Ksl (U - Us) - forceDensity) dV = ("
            << fx[0] << " " << fx[1] << " " << fx[2]
            << ") N, relative mismatch = " << r.momentum_mismatch
            << nl;
        if (r.momentum_mismatch > 1e-10)
        {
            FatalErrorInFunction
                << "Newton's third law violated by the exchange: relative"
                << " mismatch " << r.momentum_mismatch
                << " > 1e-10" << nl << exit(FatalError);
        }
    }
}


void Foam::demCloud::write()
{
    // This step's stages (the particle ones are zero without particles)
    const dem::StepReport& r = report_;
    costs_[0] += r.dem_seconds;
    costs_[1] += r.mapping_seconds;
    costs_[2] += r.smoothing_seconds;
    costs_[3] += stages_.seconds(demStageTimes::projection);
    costs_[4] += stages_.seconds(demStageTimes::interface);
    costs_[5] += stages_.seconds(demStageTimes::fluid);

    if (!hasParticles())
    {
        return;
    }

    writeStatsRow();

    // The VTP series at the particle output times (particleWriteInterval,
    // default the fluid's write times); the restart state always with the
    // fluid's fields, so `startFrom latestTime` finds it
    const Time& runTime = mesh_.time();
    bool writeSeries = runTime.writeTime();
    const scalar interval = properties_.particleWriteInterval();
    if (interval > 0)
    {
        const scalar index = particleOutputIndex(runTime, interval);
        writeSeries = index > particleWriteIndex_;
        if (writeSeries)
        {
            particleWriteIndex_ = index;
        }
    }

    if (writeSeries || runTime.writeTime())
    {
        writeParticles
        (
            writeSeries ? runTime.path()/"particles" : fileName(),
            runTime.writeTime() ? restartFile() : fileName()
        );
    }
}


void Foam::demCloud::printCosts(Ostream& os, const scalar loopSeconds) const
{
    static const char* const names[] =
    {
        "DEM", "mapping", "smoothing", "projection", "interface", "fluid",
        "output"
    };
    os  << "Wall time by stage (s, share of the time loop):" << nl;
    scalar counted = 0;
    char line[80];
    forAll(costs_, i)
    {
        std::snprintf
        (
            line, sizeof(line), "    %-12s %12.2f %6.1f %%", names[i],
            costs_[i], 100*costs_[i]/max(loopSeconds, VSMALL)
        );
        os  << line << nl;
        counted += costs_[i];
    }
    const scalar rest = max(loopSeconds - counted, scalar(0));
    std::snprintf
    (
        line, sizeof(line), "    %-12s %12.2f %6.1f %%", "other", rest,
        100*rest/max(loopSeconds, VSMALL)
    );
    os  << line << nl;
    std::snprintf(line, sizeof(line), "    %-12s %12.2f", "total", loopSeconds);
    os  << line << nl << endl;
}


// ************************************************************************* //
