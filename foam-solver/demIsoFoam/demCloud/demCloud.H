/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | demIsoFoam: CFD-DEM-VOF with OpenFOAM and rust-dem
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later; see LICENSE at the top of the repository.

Class
    Foam::demCloud

Description
    The particle side of demIsoFoam behind one object, as OpenFOAM's clouds
    are: it reads constant/demProperties once (demProperties), owns the Rust
    coupling (rust-dem's CfdDem behind the bridge's dem::Coupling) and the
    exchange fields it fills (Ksl, Us, forceDensity), and makes every bridge
    call, each through demBridge::call (floating-point traps off, a
    rust::Error turned into a FatalError naming the call).

    Per fluid step the solver calls
      - evolve(): the fluid forces on the particles, the DEM sub-steps, the
        mapping of eps, Ksl, Us and forceDensity (ARCHITECTURE.md section 6,
        steps 1-3), a log line and the check of Newton's third law;
      - stages(): the wall clock of the fluid stages for the statistics;
      - write(): a row of postProcessing/dem/<startTime>/demStats.dat
        (functionObjects::writeFile), the particle VTP series at the particle
        output times and the restart state at the fluid's write times.

    demStats.dat columns: time particles kineticEnergy maxOverlapByD subSteps
    demSeconds mappingSeconds smoothingSeconds interfaceSeconds fluidSeconds
    momentumMismatch epsMin epsMax wallForceX wallForceY wallForceZ
    projectionSeconds stepSeconds meanVelocityX meanVelocityY meanVelocityZ
    (SI units; the mean velocity is mass-weighted, the wall force is the
    walls' mean force on all particles over the step).

SourceFiles
    demCloud.C

\*---------------------------------------------------------------------------*/

#ifndef demCloud_H
#define demCloud_H

#include "demBridge.H"
#include "demProperties.H"
#include "volFields.H"
#include "writeFile.H"

#include <chrono>

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                       Class demStageTimes Declaration
\*---------------------------------------------------------------------------*/

//- Wall seconds of the solver's stages in one fluid step (demStats columns)
class demStageTimes
{
public:

    enum stage { projection, interface, fluid, nStages };

private:

    std::chrono::steady_clock::time_point clock_;
    double seconds_[nStages];

public:

    demStageTimes() { reset(); }

    //- Zero every stage and start the clock
    void reset()
    {
        for (double& s : seconds_) { s = 0; }
        start();
    }

    //- Start (or restart) the clock
    void start() { clock_ = std::chrono::steady_clock::now(); }

    //- Add the time since the clock started to s and restart the clock
    void lap(const stage s)
    {
        const auto now = std::chrono::steady_clock::now();
        seconds_[s] += std::chrono::duration<double>(now - clock_).count();
        clock_ = now;
    }

    double seconds(const stage s) const { return seconds_[s]; }
};


/*---------------------------------------------------------------------------*\
                          Class demCloud Declaration
\*---------------------------------------------------------------------------*/

class demCloud
{
    // Private data

        const fvMesh& mesh_;

        //- constant/demProperties
        const demProperties properties_;

        //- The Rust side
        rust::Box<dem::Coupling> coupling_;

        //- The fluid (void) fraction the coupling fills
        volScalarField& voidfraction_;

        //- Exchange fields: implicit drag coefficient, drag-weighted
        //  particle velocity, explicit force density
        volScalarField Ksl_;
        volVectorField Us_;
        volVectorField forceDensity_;

        //- What the last evolve() did
        dem::StepReport report_;

        //- The solver's stage times of this step
        demStageTimes stages_;

        //- Start of this step (for stepSeconds)
        std::chrono::steady_clock::time_point stepClock_;

        //- Index of the last particle output time (particleWriteInterval)
        scalar particleWriteIndex_;

        //- demStats.dat (with particles only)
        autoPtr<functionObjects::writeFile> stats_;

        //- Wall seconds of each stage summed over the run (costNames order)
        FixedList<scalar, 7> costs_;


    // Private Member Functions

        //- Hand the mesh to the Rust side
        void setMesh();

        //- Write the VTP series (to seriesDir unless empty) and the restart
        //  state (to restartFile unless empty)
        void writeParticles
        (
            const fileName& seriesDir,
            const fileName& restartFile
        );

        //- The header line of demStats.dat
        void writeStatsHeader();

        //- This time's row of demStats.dat
        void writeStatsRow();

        //- The restart state of the current time
        fileName restartFile() const;


public:

    // Constructors

        //- Read constant/demProperties and create the coupling; g is the
        //  gravity the particles feel
        demCloud
        (
            const fvMesh& mesh,
            const dimensionedVector& g,
            volScalarField& voidfraction
        );

        demCloud(const demCloud&) = delete;
        void operator=(const demCloud&) = delete;


    // Member Functions

        const demProperties& properties() const { return properties_; }

        //- True when demProperties has a particles section
        bool hasParticles() const { return properties_.hasParticles(); }

        //- True unless coupling is off
        bool coupled() const { return properties_.coupled(); }

        //- False for granular flow (particles, coupling off): no fluid solve
        bool solvesFluid() const { return !(hasParticles() && !coupled()); }

        volScalarField& Ksl() { return Ksl_; }
        volVectorField& Us() { return Us_; }
        volVectorField& forceDensity() { return forceDensity_; }

        //- The solver's stage times of this step
        demStageTimes& stages() { return stages_; }

        //- Create the particles (from the restart state at the start time
        //  if it exists, else from the fills), map their void fraction and
        //  write the initial output. Returns true when restarted.
        bool start();

        //- A fluid step without particles: with the coupling on, Ksl, Us
        //  and forceDensity are zero and voidfraction stays as read
        void evolve();

        //- One fluid step of the particle side: fluid forces from U, the
        //  total pressure p, rho and mu (cell values); the DEM sub-steps;
        //  voidfraction, Ksl, Us and forceDensity at the new positions
        void evolve
        (
            const volVectorField& U,
            const volScalarField& p,
            const volScalarField& rho,
            const volScalarField& mu
        );

        //- After runTime.write(): the demStats row, the particles at their
        //  output times and the restart state at the fluid's write times
        void write();

        //- Add the wall seconds spent writing this step (fields, particles)
        void addOutputSeconds(const scalar seconds) { costs_[6] += seconds; }

        //- The share of the time loop's wall time taken by each stage: DEM,
        //  mapping, smoothing, projection onto d(eps)/dt, interface, fluid,
        //  output, and the rest
        void printCosts(Ostream& os, const scalar loopSeconds) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
