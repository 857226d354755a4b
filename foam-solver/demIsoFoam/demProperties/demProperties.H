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
    Foam::demProperties

Description
    The settings of constant/demProperties, read once with OpenFOAM's
    dictionary parser, checked, printed (defaults included) and handed to the
    Rust side as dem::CouplingSettings and dem::ParticleSetup.

    The file is optional: without it the case is a plain (porous) VoF case
    and every setting takes its default. With it, `coupling` is required.
    Every keyword is checked against the known set, so a misspelt entry stops
    the run instead of being silently replaced by its default. The valid
    names of every model choice come from the Rust side (dem::choice_names),
    the one place they are listed; the defaults of the coupling settings too
    (dem::default_settings), and a model left out is the first of its list.

Usage
    \verbatim
    coupling            twoWay;     // off | oneWay | twoWay
    voidFractionModel   divided;    // centre | divided
    voidFractionMin     0.3;        // eps_min, 0 < value < 1
    interpolation       mappingWeights; // | cell | inverseDistance | cellPoint
    smoothing
    {
        type            diffusion;  // none | diffusion
        length          7.5e-3;     // lambda (m), > 0 for diffusion
    }
    demTimeStepFraction 0.2;        // chi of eq. 17, 0 < value <= 0.5
    particleWriteInterval 0.01;     // s; VTP output (default: fluid write times)

    materials { <name> { density; youngsModulus; poissonRatio; restitution;
                friction; rollingFriction [0]; } ... }     (first = default)
    particles { <fill> { type lattice|random|file; box (min) (max);
                diameter <m> | distribution { type uniform; min; max; };
                count [0]; seed [1]; file <path>; material [first];
                velocity [(0 0 0)]; } ... }
    particleWalls (<patch> ...);          // [every patch of type wall]
    movingWalls { <patch> { velocity (u v w); } ... }     // [none]
    wallMaterial <name>;                  // [first material]
    normalModel hertz; tangentialModel mindlin|none [mindlin];
    rollingModel none|constantTorque|epsd [none];
    dragModel DiFelice|Gidaspow|Beetstra|SchillerNaumann [DiFelice];
    forces (pressureGradient viscousStress);  // [both]; drag is always on
    \endverbatim

    \table
        Property            | Description                      | Default
        coupling            | off, oneWay, twoWay              | required
        voidFractionModel   | centre, divided                  | divided
        voidFractionMin     | lower bound of mapped eps        | 0.3
        interpolation       | mappingWeights, cell, inverseDistance, cellPoint | mappingWeights
        smoothing/type      | none, diffusion                  | none
        smoothing/length    | smoothing length lambda (m)      | 0
        demTimeStepFraction | dt_DEM/dt_Rayleigh (eq. 17)      | 0.2
        particleWriteInterval | particle VTP output interval (s) | fluid write times
        particles           | the initial fills (no section: no particles) | none
    \endtable

    particleWriteInterval: the particles are written to particles/ (VTK
    PolyData + .series) whenever the simulated time passes a multiple of it,
    at the end of that fluid step; without it, at the fluid's write times.
    The particle restart state (<time>/dem) is written at the fluid's write
    times whatever this is, so a restart always finds it.

    voidFractionMin 0.3 lies below random close packing (eps about 0.36), so
    it only acts on cells over-filled by the mapping.

    voidFractionModel divided spreads each particle over the cells its 29
    points fall in (ARCHITECTURE.md section 5), which keeps eps smooth when
    cells are not much larger than the particles; centre is the cheaper
    choice for coarse meshes.

SourceFiles
    demProperties.C

\*---------------------------------------------------------------------------*/

#ifndef demProperties_H
#define demProperties_H

#include "demBridge.H"
#include "IOdictionary.H"
#include "fvMesh.H"
#include "wordList.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                        Class demProperties Declaration
\*---------------------------------------------------------------------------*/

class demProperties
{
    // Private data

        //- True when constant/demProperties exists
        bool found_;

        //- The file (for messages)
        fileName file_;

        //- The coupling settings as the Rust side takes them
        dem::CouplingSettings settings_;

        //- Particle VTP output interval (s); 0: at the fluid's write times
        scalar particleWriteInterval_;

        //- True when the file has a particles section
        bool hasParticles_;

        //- The particle section as the Rust side takes it
        dem::ParticleSetup setup_;

        //- For the start-up log: materials, particle walls, moving walls
        wordList materialNames_;
        wordList wallPatches_;
        wordList movingWallNames_;
        word wallMaterial_;


    // Private Member Functions

        //- FatalIOError unless every keyword of dict is in valid
        static void checkKeywords
        (
            const dictionary& dict,
            const wordList& valid
        );

        //- A scalar entry in (min, max] or (min, max)
        static scalar readBounded
        (
            const dictionary& dict,
            const word& key,
            const scalar deflt,
            const scalar min,
            const scalar max,
            const bool maxIncluded,
            const string& valid
        );

        //- Read the particle part: materials, fills, walls, models
        void readParticles
        (
            const dictionary& dict,
            const fvMesh& mesh,
            const vector& g
        );


public:

    // Static Member Functions

        //- The valid names of a choice, from the Rust side, in the order
        //  of the values of its enum
        static wordList choiceNames(const dem::Choice choice);

        //- The name of a choice's value
        template<class Enum>
        static word choiceName(const dem::Choice choice, const Enum value)
        {
            return choiceNames(choice)[static_cast<label>(value)];
        }


    // Constructors

        //- Read <case>/constant/demProperties if present; g is the
        //  gravity the particles feel
        demProperties(const fvMesh& mesh, const vector& g);


    // Member Functions

        bool found() const { return found_; }

        //- The coupling settings for the Rust side
        const dem::CouplingSettings& settings() const { return settings_; }

        //- True unless coupling is off
        bool coupled() const
        {
            return settings_.coupling_mode != dem::CouplingMode::Off;
        }

        scalar voidFractionMin() const { return settings_.void_fraction_min; }

        //- True with interpolation cellPoint (U at the points is needed)
        bool cellPoint() const
        {
            return settings_.interpolation == dem::Interpolation::CellPoint;
        }

        //- Particle VTP output interval (s); 0: at the fluid's write times
        scalar particleWriteInterval() const { return particleWriteInterval_; }

        //- True when the file has a particles section
        bool hasParticles() const { return hasParticles_; }

        //- The particle section for the Rust side (empty without particles)
        const dem::ParticleSetup& particleSetup() const { return setup_; }

        //- The file read, relative to the case (for messages)
        const fileName& file() const { return file_; }

        //- Print every setting in effect, defaults included
        void print(Ostream& os) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
