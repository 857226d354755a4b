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
#include "wallPolyPatch.H"

#include <cctype>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>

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


//- A word entry that must be one of the names of choice (from the Rust
//  side); the position of the name is the value of its enum
template<class Enum>
static Enum readChoice
(
    const dictionary& dict,
    const word& key,
    const dem::Choice choice,
    const Enum deflt,
    const bool required
)
{
    const wordList choices(demProperties::choiceNames(choice));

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
    const label index = choices.find(value);

    if (index < 0)
    {
        FatalIOErrorInFunction(dict)
            << demPropertiesFile << ": entry '" << key << "' is '" << value
            << "', which is not a known choice" << nl
            << "    Valid choices: ";
        listChoices(FatalIOError, choices)
            << exit(FatalIOError);
    }

    return static_cast<Enum>(index);
}


static std::array<double, 3> vec3(const vector& v)
{
    return std::array<double, 3>{{v.x(), v.y(), v.z()}};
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


namespace
{

// The top-level keywords of a dictionary file and their lines, by a plain
// scan (comments, strings, directives and everything inside braces or
// parentheses skipped). OpenFOAM's parser recovers from a missing ';' or
// brace with a warning and can drop every entry after it - a 'particles'
// section lost that way would run the case without particles - so each of
// these must be in the dictionary read.
Foam::List<std::pair<std::string, int>> topLevelKeywords(const std::string& text)
{
    Foam::List<std::pair<std::string, int>> keywords;
    int depth = 0;
    int line = 1;
    bool statementStart = true;
    const std::size_t n = text.size();
    for (std::size_t i = 0; i < n; ++i)
    {
        const char c = text[i];
        if (c == '\n')
        {
            ++line;
        }
        else if (c == '/' && i + 1 < n && text[i + 1] == '/')
        {
            while (i + 1 < n && text[i + 1] != '\n') ++i;
        }
        else if (c == '/' && i + 1 < n && text[i + 1] == '*')
        {
            for (i += 2; i + 1 < n && !(text[i] == '*' && text[i + 1] == '/'); ++i)
            {
                if (text[i] == '\n') ++line;
            }
            ++i;
        }
        else if (c == '"')
        {
            for (++i; i < n && text[i] != '"'; ++i)
            {
                if (text[i] == '\\') ++i;
                else if (text[i] == '\n') ++line;
            }
            statementStart = false;
        }
        else if (c == '#' && depth == 0 && statementStart)
        {
            while (i + 1 < n && text[i + 1] != '\n') ++i;
        }
        else if (c == '{' || c == '(')
        {
            ++depth;
        }
        else if (c == '}' || c == ')')
        {
            depth = depth > 0 ? depth - 1 : 0;
            statementStart = depth == 0 && c == '}';
        }
        else if (c == ';')
        {
            statementStart = depth == 0;
        }
        else if (depth == 0 && statementStart && (std::isalpha(c) || c == '_'))
        {
            std::size_t j = i;
            while
            (
                j < n
             && (std::isalnum(text[j]) || text[j] == '_' || text[j] == '.')
            )
            {
                ++j;
            }
            keywords.append(std::make_pair(text.substr(i, j - i), line));
            i = j - 1;
            statementStart = false;
        }
        else if (!std::isspace(c))
        {
            statementStart = false;
        }
    }
    return keywords;
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::demProperties::demProperties(const fvMesh& mesh, const vector& g)
:
    found_(false),
    file_(demPropertiesFile),
    settings_
    (
        demBridge::call
        (
            "reading the default settings",
            []() { return dem::default_settings(); }
        )
    ),
    particleWriteInterval_(0),
    hasParticles_(false),
    setup_()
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

    {
        std::ifstream file(io.objectPath());
        const std::string text
        (
            (std::istreambuf_iterator<char>(file)),
            std::istreambuf_iterator<char>()
        );
        for (const auto& keyword : topLevelKeywords(text))
        {
            if
            (
                keyword.first != "FoamFile"
             && !dict.found(keyword.first, keyType::LITERAL)
            )
            {
                FatalIOErrorInFunction(dict)
                    << demPropertiesFile << ": entry '" << keyword.first.c_str()
                    << "' (line " << keyword.second << ") was not read: a ';'"
                    << " or a brace before it is likely missing (the parser"
                    << " dropped it; see its warnings above)" << nl
                    << "    Valid: every entry ends with ';' and every"
                    << " '{' has its '}'" << nl
                    << exit(FatalIOError);
            }
        }
    }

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
            "coarseGraining",
            "dragAveragingRadius",
            // the particle side (readParticles)
            "materials",
            "particleWalls",
            "movingWalls",
            "wallMaterial",
            "normalModel",
            "tangentialModel",
            "rollingModel",
            "dragModel",
            "forces",
            "initialOverlapTolerance",
            "overlapLimit"
        }
    );

    settings_.coupling_mode = readChoice
    (
        dict,
        "coupling",
        dem::Choice::CouplingMode,
        settings_.coupling_mode,
        true
    );

    settings_.void_fraction_model = readChoice
    (
        dict,
        "voidFractionModel",
        dem::Choice::VoidFractionModel,
        settings_.void_fraction_model,
        false
    );

    settings_.interpolation = readChoice
    (
        dict,
        "interpolation",
        dem::Choice::Interpolation,
        settings_.interpolation,
        false
    );

    settings_.void_fraction_min = readBounded
    (
        dict,
        "voidFractionMin",
        settings_.void_fraction_min,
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

        settings_.smoothing_type = readChoice
        (
            smoothingDict,
            "type",
            dem::Choice::SmoothingType,
            settings_.smoothing_type,
            true
        );

        if (settings_.smoothing_type == dem::SmoothingType::Diffusion)
        {
            if (!smoothingDict.found("length", keyType::LITERAL))
            {
                FatalIOErrorInFunction(smoothingDict)
                    << demPropertiesFile << ": missing entry 'length' in"
                    << " smoothing (needed by type diffusion)" << nl
                    << "    Valid: the smoothing length lambda in m, > 0"
                    << nl << exit(FatalIOError);
            }

            settings_.smoothing_length = readBounded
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
            settings_.smoothing_length = readBounded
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

    settings_.dem_time_step_fraction = readBounded
    (
        dict,
        "demTimeStepFraction",
        settings_.dem_time_step_fraction,
        0,
        0.5,
        true,
        "0 < demTimeStepFraction <= 0.5 (chi of eq. 17; 0.1..0.5 usual)"
    );

    settings_.coarse_graining = readBounded
    (
        dict,
        "coarseGraining",
        settings_.coarse_graining,
        1 - SMALL,    // 1 itself is valid: no coarse graining
        GREAT,
        false,
        "coarseGraining >= 1 (each sphere a parcel of k real diameters standing"
        " for k^3 real particles; 1: none)"
    );

    const string averagingValid
    (
        "0 (the void fraction of the particle's own cells) or 0.5 to 20"
        " (the radius, in particle diameters, of the sphere the drag's void"
        " fraction is averaged over)"
    );
    settings_.drag_averaging_radius = readBounded
    (
        dict,
        "dragAveragingRadius",
        settings_.drag_averaging_radius,
        -SMALL,
        20,
        true,
        averagingValid
    );
    if (settings_.drag_averaging_radius != 0)
    {
        // Between 0 and 0.5 refused with the same message
        readBounded(dict, "dragAveragingRadius", 0, 0.5 - SMALL, 20, true, averagingValid);
    }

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

    if (hasParticles_)
    {
        readParticles(dict, mesh, g);
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::wordList Foam::demProperties::choiceNames(const dem::Choice choice)
{
    const rust::Vec<rust::String> names
    (
        demBridge::call
        (
            "listing the valid names",
            [&]() { return dem::choice_names(choice); }
        )
    );
    wordList result(names.size());
    forAll(result, i)
    {
        result[i] = word(std::string(names[i]));
    }
    return result;
}


void Foam::demProperties::readParticles
(
    const dictionary& dict,
    const fvMesh& mesh,
    const vector& g
)
{
    const dictionary& materialsDict = dict.subDict("materials");
    materialNames_ = materialsDict.toc();
    for (const word& name : materialNames_)
    {
        const dictionary& m = materialsDict.subDict(name);
        checkKeywords
        (
            m,
            {"density", "youngsModulus", "poissonRatio", "restitution",
             "friction", "rollingFriction"}
        );
        dem::MaterialEntry entry;
        entry.name = rust::String(std::string(name));
        entry.density = m.get<scalar>("density");
        entry.youngs_modulus = m.get<scalar>("youngsModulus");
        entry.poisson_ratio = m.get<scalar>("poissonRatio");
        entry.restitution = m.get<scalar>("restitution");
        entry.friction = m.get<scalar>("friction");
        entry.rolling_friction = m.lookupOrDefault<scalar>("rollingFriction", 0);
        setup_.materials.push_back(entry);
    }

    const dictionary& fillsDict = dict.subDict("particles");
    for (const word& name : fillsDict.toc())
    {
        const dictionary& f = fillsDict.subDict(name);
        checkKeywords
        (
            f,
            {"type", "box", "diameter", "distribution", "count", "seed",
             "file", "material", "velocity"}
        );
        dem::FillEntry entry;
        entry.name = rust::String(std::string(name));
        entry.method = readChoice
        (
            f,
            "type",
            dem::Choice::FillMethod,
            dem::FillMethod::Lattice,
            true
        );
        entry.box_min = {{0, 0, 0}};
        entry.box_max = {{0, 0, 0}};
        if (f.found("box"))
        {
            ITstream& is = f.lookup("box");
            const vector boxMin(is);
            const vector boxMax(is);
            entry.box_min = vec3(boxMin);
            entry.box_max = vec3(boxMax);
        }
        entry.diameter = f.lookupOrDefault<scalar>("diameter", 0);
        entry.min_diameter = 0;
        entry.max_diameter = 0;
        if (f.found("distribution"))
        {
            const dictionary& dist = f.subDict("distribution");
            checkKeywords(dist, {"type", "min", "max"});
            // one distribution so far: the type is checked, not stored
            readChoice
            (
                dist,
                "type",
                dem::Choice::DistributionType,
                label(0),
                true
            );
            entry.min_diameter = dist.get<scalar>("min");
            entry.max_diameter = dist.get<scalar>("max");
        }
        entry.count = f.lookupOrDefault<label>("count", 0);
        entry.seed = f.lookupOrDefault<label>("seed", 1);
        entry.file =
            rust::String(std::string(f.lookupOrDefault<fileName>("file", "")));
        entry.material =
            rust::String(std::string(f.lookupOrDefault<word>("material", "")));
        entry.velocity = vec3(f.lookupOrDefault<vector>("velocity", Zero));
        setup_.fills.push_back(entry);
    }

    const polyBoundaryMesh& boundary = mesh.boundaryMesh();
    if (dict.found("particleWalls"))
    {
        wallPatches_ = dict.get<wordList>("particleWalls");
    }
    else
    {
        forAll(boundary, patchi)
        {
            if (isA<wallPolyPatch>(boundary[patchi]))
            {
                wallPatches_.append(boundary[patchi].name());
            }
        }
    }
    const dictionary movingWalls(dict.subOrEmptyDict("movingWalls"));
    movingWallNames_ = movingWalls.toc();
    wallMaterial_ = dict.lookupOrDefault<word>("wallMaterial", "");
    for (const word& patchName : wallPatches_)
    {
        dem::WallEntry entry;
        entry.patch = rust::String(std::string(patchName));
        entry.material = rust::String(std::string(wallMaterial_));
        entry.velocity = {{0, 0, 0}};
        if (movingWalls.found(patchName))
        {
            entry.velocity =
                vec3(movingWalls.subDict(patchName).get<vector>("velocity"));
        }
        setup_.walls.push_back(entry);
    }
    for (const word& patchName : movingWallNames_)
    {
        if (!wallPatches_.found(patchName))
        {
            FatalIOErrorInFunction(movingWalls)
                << demPropertiesFile << ": movingWalls names '"
                << patchName << "', which is not a particle wall" << nl
                << "    Valid choices (particle walls): " << wallPatches_
                << exit(FatalIOError);
        }
    }

    setup_.gravity = vec3(g);
    // A model left out is the first of its list
    setup_.normal_model = readChoice
    (
        dict, "normalModel", dem::Choice::NormalModel, dem::NormalModel(0), false
    );
    setup_.tangential_model = readChoice
    (
        dict,
        "tangentialModel",
        dem::Choice::TangentialModel,
        dem::TangentialModel(0),
        false
    );
    setup_.rolling_model = readChoice
    (
        dict, "rollingModel", dem::Choice::RollingModel, dem::RollingModel(0), false
    );
    setup_.drag_model = readChoice
    (
        dict, "dragModel", dem::Choice::DragModel, dem::DragModel(0), false
    );

    const wordList forceNames(choiceNames(dem::Choice::FluidForce));
    const wordList forces(dict.lookupOrDefault<wordList>("forces", forceNames));
    for (const word& force : forces)
    {
        const label index = forceNames.find(force);
        if (index < 0)
        {
            FatalIOErrorInFunction(dict)
                << demPropertiesFile << ": entry 'forces' contains '"
                << force << "'" << nl << "    Valid choices: ";
            listChoices(FatalIOError, forceNames)
                << " (drag is always on)" << exit(FatalIOError);
        }
        setup_.forces.push_back(static_cast<dem::FluidForce>(index));
    }

    const dem::OverlapLimits overlapDefaults
    (
        demBridge::call
        (
            "reading the overlap defaults",
            []() { return dem::default_overlap_limits(); }
        )
    );
    setup_.overlap.initial_tolerance = readBounded
    (
        dict,
        "initialOverlapTolerance",
        overlapDefaults.initial_tolerance,
        -VSMALL,    // 0 itself is valid: no overlap at all
        1,
        false,
        "0 <= initialOverlapTolerance < 1 (the largest overlap among the"
        " initial particles, as a fraction of the smaller diameter)"
    );
    setup_.overlap.limit = readBounded
    (
        dict,
        "overlapLimit",
        overlapDefaults.limit,
        0,
        1,
        true,
        "0 < overlapLimit <= 1 (the overlap that stops the run as unstable, as"
        " a fraction of the smaller diameter)"
    );
}


void Foam::demProperties::print(Ostream& os) const
{
    os  << "DEM coupling settings (" << file_.c_str()
        << (found_ ? "" : " not found: all defaults") << "):" << nl
        << "    coupling             "
        << choiceName(dem::Choice::CouplingMode, settings_.coupling_mode) << nl
        << "    voidFractionModel    "
        << choiceName
           (
               dem::Choice::VoidFractionModel,
               settings_.void_fraction_model
           ) << nl
        << "    voidFractionMin      " << settings_.void_fraction_min << nl
        << "    interpolation        "
        << choiceName(dem::Choice::Interpolation, settings_.interpolation) << nl
        << "    smoothing            { type "
        << choiceName(dem::Choice::SmoothingType, settings_.smoothing_type)
        << "; length " << settings_.smoothing_length << "; }" << nl
        << "    demTimeStepFraction  " << settings_.dem_time_step_fraction << nl
        << "    coarseGraining       " << settings_.coarse_graining << nl
        << "    dragAveragingRadius  " << settings_.drag_averaging_radius << nl
        << "    particleWriteInterval ";
    if (particleWriteInterval_ > 0)
    {
        os  << particleWriteInterval_ << " s" << nl;
    }
    else
    {
        os  << "(the fluid's write times)" << nl;
    }
    os  << "    particles            "
        << (hasParticles_ ? "section present (settings below)" : "none")
        << nl;

    if (!hasParticles_)
    {
        return;
    }

    wordList forces;
    for (const dem::FluidForce force : setup_.forces)
    {
        forces.append(choiceName(dem::Choice::FluidForce, force));
    }
    os  << "DEM particle settings (defaults included):" << nl
        << "    materials            " << materialNames_ << nl
        << "    particleWalls        " << wallPatches_ << nl
        << "    movingWalls          " << movingWallNames_ << nl
        << "    wallMaterial         "
        << (wallMaterial_.empty() ? word("(first material)") : wallMaterial_)
        << nl
        << "    normalModel          "
        << choiceName(dem::Choice::NormalModel, setup_.normal_model) << nl
        << "    tangentialModel      "
        << choiceName(dem::Choice::TangentialModel, setup_.tangential_model)
        << nl
        << "    rollingModel         "
        << choiceName(dem::Choice::RollingModel, setup_.rolling_model) << nl
        << "    dragModel            "
        << choiceName(dem::Choice::DragModel, setup_.drag_model) << nl
        << "    forces               drag " << forces << nl
        << "    initialOverlapTolerance " << setup_.overlap.initial_tolerance << nl
        << "    overlapLimit         " << setup_.overlap.limit << nl;
}


// ************************************************************************* //
