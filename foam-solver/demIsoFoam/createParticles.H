// The particle part of constant/demProperties (materials, particles, walls,
// models), read with OpenFOAM's parser and handed to Rust as typed structs
// together with the mesh (once). Every name is checked on the Rust side too;
// here an unknown keyword or choice is a FatalIOError listing the valid ones.
//
// Entries (defaults in brackets):
//   materials { <name> { density; youngsModulus; poissonRatio; restitution;
//               friction; rollingFriction [0]; } ... }     (first = default)
//   particles { <fill> { type lattice|random|file; box (min) (max);
//               diameter <m> | distribution { type uniform; min; max; };
//               count [0]; seed [1]; file <path>; material [first];
//               velocity [(0 0 0)]; } ... }
//   particleWalls (<patch> ...);          [every patch of type wall]
//   movingWalls { <patch> { velocity (u v w); } ... }     [none]
//   wallMaterial <name>;                  [first material]
//   normalModel hertz; tangentialModel mindlin|none [mindlin];
//   rollingModel none|constantTorque|epsd [none];
//   dragModel DiFelice|Gidaspow|Beetstra|SchillerNaumann [DiFelice];
//   forces (pressureGradient viscousStress);  [both]

autoPtr<OFstream> demStatsPtr;
bool demParticles = false;
{
    // The mesh, once: flat point labels of all faces with offsets
    const faceList& faces = mesh.faces();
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

    const labelList& own = mesh.faceOwner();
    const labelList& nei = mesh.faceNeighbour();

    rust::Vec<dem::PatchEntry> patchEntries;
    const polyBoundaryMesh& boundary = mesh.boundaryMesh();
    forAll(boundary, patchi)
    {
        dem::PatchEntry entry;
        entry.name = rust::String(std::string(boundary[patchi].name()));
        entry.start = boundary[patchi].start();
        entry.size = boundary[patchi].size();
        entry.type_name = rust::String(std::string(boundary[patchi].type()));
        patchEntries.push_back(entry);
    }

    try
    {
        const demBridge::fpTrapGuard guard;
        coupling->set_mesh
        (
            demBridge::constSlice(mesh.points()),
            rust::Slice<const std::int32_t>(facePoints.data(), facePoints.size()),
            rust::Slice<const std::int32_t>(faceOffsets.data(), faceOffsets.size()),
            rust::Slice<const std::int32_t>(own.cdata(), own.size()),
            rust::Slice<const std::int32_t>(nei.cdata(), nei.size()),
            demBridge::constSlice(mesh.C().primitiveField()),
            demBridge::constSlice(mesh.V().field()),
            demBridge::constSlice(mesh.faceAreas()),
            demBridge::constSlice(mesh.faceCentres()),
            patchEntries
        );
    }
    catch (const rust::Error& error)
    {
        FatalErrorInFunction
            << "dem-bridge: handing over the mesh failed:" << nl
            << "    " << error.what() << nl << exit(FatalError);
    }

    IOdictionary demDict
    (
        IOobject
        (
            "demProperties",
            runTime.constant(),
            mesh,
            IOobject::READ_IF_PRESENT,
            IOobject::NO_WRITE,
            false
        )
    );

    demParticles = demDict.found("particles");

    // The particles are not decomposed: every processor would fill, move
    // and write every particle on its own part of the mesh, so a parallel
    // run with particles would be wrong without any sign of it.
    if (demParticles && Pstream::parRun())
    {
        FatalIOErrorInFunction(demDict)
            << "constant/demProperties: entry 'particles' in a parallel run"
            << nl
            << "    demIsoFoam does not decompose particles yet (each processor"
            << " would hold every particle)." << nl
            << "    Run this case serially: the DEM and the coupling use"
            << " RAYON_NUM_THREADS threads." << nl
            << "    Parallel runs (-parallel) are supported without particles:"
            << " no 'particles' entry in constant/demProperties." << nl
            << exit(FatalIOError);
    }

    auto choice = [&](const word& key, const wordList& valid, const word& deflt)
    {
        const word value(demDict.lookupOrDefault<word>(key, deflt));
        if (!valid.found(value))
        {
            FatalIOErrorInFunction(demDict)
                << "constant/demProperties: entry '" << key << "' is '"
                << value << "'" << nl << "    Valid choices: "
                << valid << exit(FatalIOError);
        }
        return value;
    };

    auto vec3 = [](const vector& v)
    {
        return std::array<double, 3>{{v.x(), v.y(), v.z()}};
    };

    auto checkKeys = [](const dictionary& d, const wordList& valid)
    {
        for (const word& key : d.toc())
        {
            if (!valid.found(key))
            {
                FatalIOErrorInFunction(d)
                    << "constant/demProperties: unknown entry '" << key
                    << "' in " << d.dictName() << nl
                    << "    Valid entries: " << valid << exit(FatalIOError);
            }
        }
    };

    if (demParticles)
    {
        dem::ParticleSetup setup;

        const dictionary& materialsDict = demDict.subDict("materials");
        for (const word& name : materialsDict.toc())
        {
            const dictionary& m = materialsDict.subDict(name);
            checkKeys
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
            setup.materials.push_back(entry);
        }

        const dictionary& fillsDict = demDict.subDict("particles");
        for (const word& name : fillsDict.toc())
        {
            const dictionary& f = fillsDict.subDict(name);
            checkKeys
            (
                f,
                {"type", "box", "diameter", "distribution", "count", "seed",
                 "file", "material", "velocity"}
            );
            dem::FillEntry entry;
            entry.name = rust::String(std::string(name));
            const word type(f.get<word>("type"));
            if (!wordList({"lattice", "random", "file"}).found(type))
            {
                FatalIOErrorInFunction(f)
                    << "constant/demProperties: entry 'particles." << name
                    << ".type' is '" << type << "'" << nl
                    << "    Valid choices: lattice, random, file"
                    << exit(FatalIOError);
            }
            entry.method = rust::String(std::string(type));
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
                checkKeys(dist, {"type", "min", "max"});
                if (dist.get<word>("type") != "uniform")
                {
                    FatalIOErrorInFunction(dist)
                        << "constant/demProperties: distribution type '"
                        << dist.get<word>("type") << "'" << nl
                        << "    Valid choices: uniform" << exit(FatalIOError);
                }
                entry.min_diameter = dist.get<scalar>("min");
                entry.max_diameter = dist.get<scalar>("max");
            }
            entry.count = f.lookupOrDefault<label>("count", 0);
            entry.seed = f.lookupOrDefault<label>("seed", 1);
            entry.file = rust::String(std::string(f.lookupOrDefault<fileName>("file", "")));
            entry.material = rust::String(std::string(f.lookupOrDefault<word>("material", "")));
            entry.velocity = vec3(f.lookupOrDefault<vector>("velocity", Zero));
            setup.fills.push_back(entry);
        }

        wordList wallPatches;
        if (demDict.found("particleWalls"))
        {
            wallPatches = demDict.get<wordList>("particleWalls");
        }
        else
        {
            forAll(boundary, patchi)
            {
                if (isA<wallPolyPatch>(boundary[patchi]))
                {
                    wallPatches.append(boundary[patchi].name());
                }
            }
        }
        const dictionary movingWalls
        (
            demDict.subOrEmptyDict("movingWalls")
        );
        const word wallMaterial(demDict.lookupOrDefault<word>("wallMaterial", ""));
        for (const word& patchName : wallPatches)
        {
            dem::WallEntry entry;
            entry.patch = rust::String(std::string(patchName));
            entry.material = rust::String(std::string(wallMaterial));
            entry.velocity = {{0, 0, 0}};
            if (movingWalls.found(patchName))
            {
                entry.velocity =
                    vec3(movingWalls.subDict(patchName).get<vector>("velocity"));
            }
            setup.walls.push_back(entry);
        }
        for (const word& patchName : movingWalls.toc())
        {
            if (!wallPatches.found(patchName))
            {
                FatalIOErrorInFunction(movingWalls)
                    << "constant/demProperties: movingWalls names '"
                    << patchName << "', which is not a particle wall" << nl
                    << "    Valid choices (particle walls): " << wallPatches
                    << exit(FatalIOError);
            }
        }

        setup.gravity = vec3(g.value());
        setup.normal_model =
            rust::String(std::string(choice("normalModel", {"hertz"}, "hertz")));
        setup.tangential_model = rust::String
        (
            std::string(choice("tangentialModel", {"mindlin", "none"}, "mindlin"))
        );
        setup.rolling_model = rust::String
        (
            std::string
            (
                choice("rollingModel", {"none", "constantTorque", "epsd"}, "none")
            )
        );
        setup.drag_model = rust::String
        (
            std::string
            (
                choice
                (
                    "dragModel",
                    {"DiFelice", "Gidaspow", "Beetstra", "SchillerNaumann"},
                    "DiFelice"
                )
            )
        );
        const wordList forces
        (
            demDict.lookupOrDefault<wordList>
            (
                "forces",
                wordList({"pressureGradient", "viscousStress"})
            )
        );
        for (const word& force : forces)
        {
            if (!wordList({"pressureGradient", "viscousStress"}).found(force))
            {
                FatalIOErrorInFunction(demDict)
                    << "constant/demProperties: entry 'forces' contains '"
                    << force << "'" << nl
                    << "    Valid choices: pressureGradient, viscousStress"
                    << " (drag is always on)" << exit(FatalIOError);
            }
            setup.forces.push_back(rust::String(std::string(force)));
        }

        Info<< "DEM particle settings (defaults included):" << nl
            << "    materials            " << materialsDict.toc() << nl
            << "    particleWalls        " << wallPatches << nl
            << "    movingWalls          " << movingWalls.toc() << nl
            << "    wallMaterial         "
            << (wallMaterial.empty() ? word("(first material)") : wallMaterial) << nl
            << "    normalModel          " << std::string(setup.normal_model).c_str() << nl
            << "    tangentialModel      " << std::string(setup.tangential_model).c_str() << nl
            << "    rollingModel         " << std::string(setup.rolling_model).c_str() << nl
            << "    dragModel            " << std::string(setup.drag_model).c_str() << nl
            << "    forces               drag " << forces << nl;

        const fileName restartFile(runTime.timePath()/"dem"/"restart.bin");
        bool restarted = false;
        try
        {
            const demBridge::fpTrapGuard guard;
            restarted = coupling->set_particles
            (
                setup,
                rust::Str(std::string(runTime.path()).c_str()),
                rust::Str(std::string(restartFile).c_str())
            );
        }
        catch (const rust::Error& error)
        {
            FatalErrorInFunction
                << "dem-bridge: creating the particles failed:" << nl
                << "    " << error.what() << nl << exit(FatalError);
        }
        Info<< std::string(coupling->describe()).c_str()
            << "    start                "
            << (restarted ? "restart file " + restartFile : string("initial fill"))
            << nl << endl;

        try
        {
            const demBridge::fpTrapGuard guard;
            coupling->initial_void_fraction
            (
                demBridge::slice(voidfraction.primitiveFieldRef())
            );
        }
        catch (const rust::Error& error)
        {
            FatalErrorInFunction
                << "dem-bridge: mapping the initial particles failed:" << nl
                << "    " << error.what() << nl << exit(FatalError);
        }
        voidfraction.correctBoundaryConditions();
        voidfraction.oldTime() == voidfraction;
        voidfractionf = fvc::interpolate(voidfraction);
        voidfractionf.oldTime() == voidfractionf;
        epsRho == voidfraction*rho;
        epsRho.oldTime() == epsRho;
        if (!restarted)
        {
            phi = fvc::flux(voidfraction*U);
            phi.oldTime() == phi;
        }
        Info<< "voidfraction of the particles: min "
            << gMin(voidfraction.primitiveField()) << ", max "
            << gMax(voidfraction.primitiveField()) << nl;

        if (!restarted)
        {
            try
            {
                const demBridge::fpTrapGuard guard;
                coupling->write_output
                (
                    runTime.value(),
                    rust::Str(std::string(runTime.path()/"particles").c_str()),
                    rust::Str(std::string(restartFile).c_str())
                );
            }
            catch (const rust::Error& error)
            {
                FatalErrorInFunction
                    << "dem-bridge: writing the initial particles failed:" << nl
                    << "    " << error.what() << nl << exit(FatalError);
            }
        }

        mkDir(runTime.path()/"postProcessing"/"dem"/runTime.timeName());
        demStatsPtr.reset
        (
            new OFstream
            (
                runTime.path()/"postProcessing"/"dem"/runTime.timeName()
               /"demStats.dat"
            )
        );
        demStatsPtr()
            << "# time particles kineticEnergy maxOverlapByD subSteps"
            << " demSeconds mappingSeconds smoothingSeconds interfaceSeconds"
            << " fluidSeconds momentumMismatch epsMin epsMax"
            << " wallForceX wallForceY wallForceZ projectionSeconds"
            << " stepSeconds" << endl;
    }
}
