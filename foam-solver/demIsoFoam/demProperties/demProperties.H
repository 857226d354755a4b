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
    The settings of constant/demProperties, read with OpenFOAM's dictionary
    parser, checked, printed (defaults included) and handed to the Rust side
    as dem::CouplingSettings.

    The file is optional: without it the case is a plain (porous) VoF case
    and every setting takes its default. With it, `coupling` is required.
    Every keyword is checked against the known set, so a misspelt entry stops
    the run instead of being silently replaced by its default.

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
    particles { ... }               // issue 4; accepted, not read yet
    \endverbatim

    \table
        Property            | Description                      | Default
        coupling            | off, oneWay, twoWay              | required
        voidFractionModel   | centre, divided                  | centre
        voidFractionMin     | lower bound of mapped eps        | 0.3
        interpolation       | mappingWeights, cell, inverseDistance, cellPoint | mappingWeights
        smoothing/type      | none, diffusion                  | none
        smoothing/length    | smoothing length lambda (m)      | 0
        demTimeStepFraction | dt_DEM/dt_Rayleigh (eq. 17)      | 0.2
        particleWriteInterval | particle VTP output interval (s) | fluid write times
    \endtable

    particleWriteInterval: the particles are written to particles/ (VTK
    PolyData + .series) whenever the simulated time passes a multiple of it,
    at the end of that fluid step; without it, at the fluid's write times.
    The particle restart state (<time>/dem) is written at the fluid's write
    times whatever this is, so a restart always finds it.

    voidFractionMin 0.3 lies below random close packing (eps about 0.36), so
    it only acts on cells over-filled by the mapping.

SourceFiles
    demProperties.C

\*---------------------------------------------------------------------------*/

#ifndef demProperties_H
#define demProperties_H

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

        word coupling_;
        word voidFractionModel_;
        scalar voidFractionMin_;
        word smoothingType_;
        word interpolation_;
        scalar smoothingLength_;
        scalar demTimeStepFraction_;

        //- Particle VTP output interval (s); 0: at the fluid's write times
        scalar particleWriteInterval_;

        //- True when the file has a particles section (read from issue 4)
        bool hasParticles_;


    // Private Member Functions

        //- FatalIOError unless every keyword of dict is in valid
        static void checkKeywords
        (
            const dictionary& dict,
            const wordList& valid
        );

        //- A word entry that must be one of choices
        static word readChoice
        (
            const dictionary& dict,
            const word& key,
            const wordList& choices,
            const word& deflt,
            const bool required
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


public:

    // Constructors

        //- Read <case>/constant/demProperties if present
        explicit demProperties(const fvMesh& mesh);


    // Member Functions

        bool found() const { return found_; }

        //- off, oneWay or twoWay
        const word& coupling() const { return coupling_; }

        //- True unless coupling is off
        bool coupled() const { return coupling_ != "off"; }

        const word& voidFractionModel() const { return voidFractionModel_; }

        scalar voidFractionMin() const { return voidFractionMin_; }

        const word& smoothingType() const { return smoothingType_; }
        const word& interpolation() const { return interpolation_; }

        //- Smoothing length lambda (m)
        scalar smoothingLength() const { return smoothingLength_; }

        scalar demTimeStepFraction() const { return demTimeStepFraction_; }

        //- Particle VTP output interval (s); 0: at the fluid's write times
        scalar particleWriteInterval() const { return particleWriteInterval_; }

        //- Print every setting in effect, defaults included
        void print(Ostream& os) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
