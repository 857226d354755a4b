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

#include "demProperties.H"
#include "Time.H"

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace Foam
{

static const char* const demPropertiesFile = "constant/demProperties";

static Ostream& listChoices(Ostream& os, const wordList& choices)
{
    forAll(choices, i)
    {
        os  << (i ? ", " : "") << choices[i];
    }
    return os;
}

} // End namespace Foam


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::demProperties::checkKeywords
(
    const dictionary& dict,
    const wordList& valid
)
{
    for (const word& key : dict.toc())
    {
        if (!valid.found(key))
        {
            FatalIOErrorInFunction(dict)
                << demPropertiesFile << ": unknown entry '" << key << "'"
                << " in " << dict.dictName() << nl
                << "    Valid entries: ";
            listChoices(FatalIOError, valid)
                << exit(FatalIOError);
        }
    }
}


Foam::word Foam::demProperties::readChoice
(
    const dictionary& dict,
    const word& key,
    const wordList& choices,
    const word& deflt,
    const bool required
)
{
    if (!dict.found(key, keyType::LITERAL))
    {
        if (required)
        {
            FatalIOErrorInFunction(dict)
                << demPropertiesFile << ": missing entry '" << key << "'"
                << " in " << dict.dictName() << nl
                << "    Valid choices: ";
            listChoices(FatalIOError, choices)
                << exit(FatalIOError);
        }
        return deflt;
    }

    const word value(dict.get<word>(key, keyType::LITERAL));

    if (!choices.found(value))
    {
        FatalIOErrorInFunction(dict)
            << demPropertiesFile << ": entry '" << key << "' is '" << value
            << "', which is not a known choice" << nl
            << "    Valid choices: ";
        listChoices(FatalIOError, choices)
            << exit(FatalIOError);
    }

    return value;
}


Foam::scalar Foam::demProperties::readBounded
(
    const dictionary& dict,
    const word& key,
    const scalar deflt,
    const scalar min,
    const scalar max,
    const bool maxIncluded,
    const string& valid
)
{
    const scalar value =
        dict.lookupOrDefault<scalar>(key, deflt, keyType::LITERAL);

    if (!(value > min && (maxIncluded ? value <= max : value < max)))
    {
        FatalIOErrorInFunction(dict)
            << demPropertiesFile << ": entry '" << key << "' is " << value
            << ", out of range" << nl
            << "    Valid: " << valid.c_str() << nl
            << exit(FatalIOError);
    }

    return value;
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::demProperties::demProperties(const fvMesh& mesh)
:
    found_(false),
    file_(demPropertiesFile),
    coupling_("off"),
    voidFractionModel_("centre"),
    voidFractionMin_(0.3),
    smoothingType_("none"),
    interpolation_("mappingWeights"),
    smoothingLength_(0),
    demTimeStepFraction_(0.2),
    particleWriteInterval_(0),
    hasParticles_(false)
{
    IOobject io
    (
        "demProperties",
        mesh.time().constant(),
        mesh,
        IOobject::MUST_READ,
        IOobject::NO_WRITE,
        false
    );

    if (!io.typeHeaderOk<IOdictionary>(true))
    {
        return;
    }

    found_ = true;
    const IOdictionary dict(io);

    checkKeywords
    (
        dict,
        {
            "coupling",
            "voidFractionModel",
            "voidFractionMin",
            "smoothing",
            "demTimeStepFraction",
            "interpolation",
            "particles",
            "particleWriteInterval",
            // the particle side, read in createParticles.H
            "materials",
            "particleWalls",
            "movingWalls",
            "wallMaterial",
            "normalModel",
            "tangentialModel",
            "rollingModel",
            "dragModel",
            "forces"
        }
    );

    coupling_ = readChoice
    (
        dict,
        "coupling",
        {"off", "oneWay", "twoWay"},
        coupling_,
        true
    );

    voidFractionModel_ = readChoice
    (
        dict,
        "voidFractionModel",
        {"centre", "divided"},
        voidFractionModel_,
        false
    );

    interpolation_ = readChoice
    (
        dict,
        "interpolation",
        {"mappingWeights", "cell", "inverseDistance", "cellPoint"},
        interpolation_,
        false
    );

    voidFractionMin_ = readBounded
    (
        dict,
        "voidFractionMin",
        voidFractionMin_,
        0,
        1,
        false,
        "0 < voidFractionMin < 1"
    );

    if (dict.found("smoothing", keyType::LITERAL))
    {
        if (!dict.isDict("smoothing"))
        {
            FatalIOErrorInFunction(dict)
                << demPropertiesFile << ": entry 'smoothing' must be a"
                << " dictionary" << nl
                << "    Valid: smoothing { type none|diffusion; length <m>; }"
                << nl << exit(FatalIOError);
        }

        const dictionary& smoothingDict = dict.subDict("smoothing");

        checkKeywords(smoothingDict, {"type", "length"});

        smoothingType_ = readChoice
        (
            smoothingDict,
            "type",
            {"none", "diffusion"},
            smoothingType_,
            true
        );

        if (smoothingType_ == "diffusion")
        {
            if (!smoothingDict.found("length", keyType::LITERAL))
            {
                FatalIOErrorInFunction(smoothingDict)
                    << demPropertiesFile << ": missing entry 'length' in"
                    << " smoothing (needed by type diffusion)" << nl
                    << "    Valid: the smoothing length lambda in m, > 0"
                    << nl << exit(FatalIOError);
            }

            smoothingLength_ = readBounded
            (
                smoothingDict,
                "length",
                0,
                0,
                GREAT,
                false,
                "smoothing length lambda in m, > 0"
            );
        }
        else
        {
            smoothingLength_ = readBounded
            (
                smoothingDict,
                "length",
                0,
                -SMALL,
                GREAT,
                false,
                "smoothing length lambda in m, >= 0"
            );
        }
    }

    hasParticles_ = dict.found("particles", keyType::LITERAL);

    demTimeStepFraction_ = readBounded
    (
        dict,
        "demTimeStepFraction",
        demTimeStepFraction_,
        0,
        0.5,
        true,
        "0 < demTimeStepFraction <= 0.5 (chi of eq. 17; 0.1..0.5 usual)"
    );

    if (dict.found("particleWriteInterval", keyType::LITERAL))
    {
        particleWriteInterval_ = readBounded
        (
            dict,
            "particleWriteInterval",
            0,
            0,
            GREAT,
            false,
            "the particle output interval in s of simulated time, > 0"
            " (leave the entry out to write the particles at the fluid's"
            " write times)"
        );
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::demProperties::print(Ostream& os) const
{
    os  << "DEM coupling settings (" << file_.c_str()
        << (found_ ? "" : " not found: all defaults") << "):" << nl
        << "    coupling             " << coupling_ << nl
        << "    voidFractionModel    " << voidFractionModel_ << nl
        << "    voidFractionMin      " << voidFractionMin_ << nl
        << "    interpolation        " << interpolation_ << nl
        << "    smoothing            { type " << smoothingType_
        << "; length " << smoothingLength_ << "; }" << nl
        << "    demTimeStepFraction  " << demTimeStepFraction_ << nl
        << "    particleWriteInterval ";
    if (particleWriteInterval_ > 0)
    {
        os  << particleWriteInterval_ << " s" << nl;
    }
    else
    {
        os  << "(the fluid's write times)" << nl;
    }
    os
        << "    particles            "
        << (hasParticles_ ? "section present (settings below)" : "none")
        << nl;
}


// ************************************************************************* //
