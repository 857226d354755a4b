/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | demIsoFoam: CFD-DEM-VOF with OpenFOAM and rust-dem
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later; see LICENSE at the top of the repository.

Application
    demCouplingCheck

Group
    grpMeshAnalysisUtilities

Description
    Writes OpenFOAM's own answers to the two mesh operations rust-dem's
    coupling reimplements, so that they can be compared side by side
    (rust-dem/examples/foam_crosscheck.rs, tests/test_openfoam_crosscheck.py):

    - point location: meshSearch::findCell (tree search, CELL_TETS
      decomposition, OpenFOAM's default) for random points drawn uniformly
      in the mesh's bounding box; points outside the mesh give -1;
    - smoothing (Yu et al., eq. 14): the solution xi of

          xi - lambda^2 laplacian(xi) = xi0

      as fvm::Sp(1, xi) - fvm::laplacian(lambda^2, xi) == xi0 with
      zeroGradient at every patch, for a random field xi0 (0 in 70% of the
      cells, uniform in [0, 0.6) elsewhere: a sharp, particle-like field).
      The laplacian scheme is the case's laplacianSchemes entry
      laplacian(lambda2,xi) (or its default), the linear solver the case's
      solvers { xi { ... } } in system/fvSolution;
    - cellPoint interpolation (demProperties `interpolation cellPoint`):
      interpolationCellPoint<vector> of a smooth non-linear vector field
      (calculated patches holding the field's face-centre values) at the
      located points, with the field's cell values and its
      volPointInterpolation point values (what demIsoFoam hands to Rust).

    Alongside it writes the mesh as the demIsoFoam bridge passes it (points,
    faces, owner, neighbour, cell centres and volumes, face areas and
    centres, patches), mesh.tetBasePtIs() and the internal-face weights
    magSf*deltaCoeffs and magSf*nonOrthDeltaCoeffs.

    Output: <case>/demCouplingCheck.dat, plain text of sections

        <name> <number of rows>
        <row>
        ...

    with numbers at 17 significant digits; vectors as three numbers, faces
    as "<n> <point labels>", locate rows as "x y z cell", smoothing rows as
    "xi0 xi". Scalar and text sections have one row.

Usage
    \b demCouplingCheck [OPTION]

    Options:
      - \par -points \<N\>
        Number of random points to locate (default 100000).

      - \par -seed \<label\>
        Seed of OpenFOAM's Random for the points and the field (default
        12345).

      - \par -lambda \<length\>
        Smoothing length lambda in m (default 0.15).

      - \par -writeFields
        Also write xi0 and xi to the time directory (to look at in
        ParaView).

    Serial only (the tet base points of processor faces differ).

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "meshSearch.H"
#include "Random.H"
#include "OFstream.H"
#include "zeroGradientFvPatchFields.H"
#include "interpolationCellPoint.H"
#include "volPointInterpolation.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace
{

using namespace Foam;

void writeHeader(Ostream& os, const word& name, const label nRows)
{
    os  << name << ' ' << nRows << nl;
}


void writeVector(Ostream& os, const vector& v)
{
    os  << v.x() << ' ' << v.y() << ' ' << v.z();
}


void writeVectors(Ostream& os, const word& name, const UList<vector>& values)
{
    writeHeader(os, name, values.size());
    for (const vector& v : values)
    {
        writeVector(os, v);
        os  << nl;
    }
}


template<class Type>
void writeValues(Ostream& os, const word& name, const UList<Type>& values)
{
    writeHeader(os, name, values.size());
    for (const Type& value : values)
    {
        os  << value << nl;
    }
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Write meshSearch::findCell for random points and an fvm::laplacian"
        " smoothing solve to <case>/demCouplingCheck.dat, for the rust-dem"
        " cross-check (rust-dem/examples/foam_crosscheck.rs)"
    );
    argList::noParallel();
    argList::addOption
    (
        "points",
        "N",
        "Number of random points to locate (default 100000)"
    );
    argList::addOption
    (
        "seed",
        "label",
        "Seed of the random points and field (default 12345)"
    );
    argList::addOption
    (
        "lambda",
        "length",
        "Smoothing length lambda in m (default 0.15)"
    );
    argList::addBoolOption
    (
        "writeFields",
        "Also write the fields xi0 and xi to the time directory"
    );

    #include "setRootCase.H"

    const label nPoints = args.getOrDefault<label>("points", 100000);
    const label seed = args.getOrDefault<label>("seed", 12345);
    const scalar lambda = args.getOrDefault<scalar>("lambda", 0.15);

    if (nPoints < 1)
    {
        FatalErrorInFunction
            << "-points " << nPoints << ": the number of points must be >= 1"
            << exit(FatalError);
    }
    if (!(lambda >= 0 && lambda < GREAT))
    {
        FatalErrorInFunction
            << "-lambda " << lambda << ": the smoothing length must be a"
            << " finite length >= 0 (m)"
            << exit(FatalError);
    }

    #include "createTime.H"
    #include "createMesh.H"

    const fileName dumpName(runTime.path()/"demCouplingCheck.dat");
    OFstream dump(dumpName);
    dump.precision(17);

    // The mesh as the bridge passes it to rust-dem.
    writeVectors(dump, "points", mesh.points());

    writeHeader(dump, "faces", mesh.nFaces());
    for (const face& f : mesh.faces())
    {
        dump<< f.size();
        for (const label pointi : f)
        {
            dump<< ' ' << pointi;
        }
        dump<< nl;
    }
    writeValues(dump, "owner", mesh.faceOwner());
    writeValues(dump, "neighbour", mesh.faceNeighbour());
    writeVectors(dump, "cellCentres", mesh.cellCentres());
    writeValues(dump, "cellVolumes", mesh.cellVolumes());
    writeVectors(dump, "faceAreas", mesh.faceAreas());
    writeVectors(dump, "faceCentres", mesh.faceCentres());

    const polyBoundaryMesh& patches = mesh.boundaryMesh();
    writeHeader(dump, "patches", patches.size());
    for (const polyPatch& pp : patches)
    {
        dump<< pp.name() << ' ' << pp.start() << ' ' << pp.size() << ' '
            << pp.type() << nl;
    }

    writeValues(dump, "tetBasePtIs", mesh.tetBasePtIs());

    // The face coefficients of fvm::laplacian without gamma: orthogonal and
    // uncorrected snGrad (the two rust-dem's FaceWeightScheme offers).
    {
        const scalarField& magSf = mesh.magSf().primitiveField();
        const scalarField& deltaCoeffs = mesh.deltaCoeffs().primitiveField();
        const scalarField& nonOrthDeltaCoeffs =
            mesh.nonOrthDeltaCoeffs().primitiveField();
        writeValues<scalar>
        (
            dump,
            "orthogonalWeights",
            scalarField(magSf*deltaCoeffs)
        );
        writeValues<scalar>
        (
            dump,
            "uncorrectedWeights",
            scalarField(magSf*nonOrthDeltaCoeffs)
        );
    }

    Random rnd(seed);

    // The points inside the mesh and their cells, for cellPoint below
    DynamicList<point> located;
    DynamicList<label> locatedCells;

    // Point location
    {
        meshSearch search(mesh);
        Info<< "meshSearch::findCell for " << nPoints << " random points"
            << " (decomposition mode " << label(search.decompMode())
            << ", CELL_TETS = " << label(polyMesh::CELL_TETS) << ")" << endl;

        const boundBox& bb = mesh.bounds();
        label nOutside = 0;
        writeHeader(dump, "locate", nPoints);
        for (label i = 0; i < nPoints; ++i)
        {
            const point p =
                bb.min() + cmptMultiply(rnd.sample01<vector>(), bb.span());
            const label celli = search.findCell(p);
            if (celli < 0)
            {
                ++nOutside;
            }
            else
            {
                located.append(p);
                locatedCells.append(celli);
            }
            writeVector(dump, p);
            dump<< ' ' << celli << nl;
        }
        Info<< "    outside the mesh: " << nOutside << nl << endl;
    }

    // cellPoint interpolation of a smooth non-linear field, so that the
    // result depends on the decomposition and the point values
    {
        const boundBox& bb = mesh.bounds();
        const auto field = [&bb](const point& x)
        {
            const vector s(cmptDivide(x - bb.min(), bb.span()));
            return vector
            (
                Foam::sin(3*s.x()) + s.y()*s.z(),
                Foam::cos(2*s.y()) - sqr(s.z()),
                s.x()*s.y() + Foam::exp(s.z())
            );
        };
        volVectorField Uc
        (
            IOobject
            (
                "Uc",
                runTime.timeName(),
                mesh,
                IOobject::NO_READ,
                IOobject::NO_WRITE
            ),
            mesh,
            dimensionedVector(dimVelocity, Zero)
        );
        forAll(Uc, celli)
        {
            Uc[celli] = field(mesh.C()[celli]);
        }
        forAll(Uc.boundaryField(), patchi)
        {
            fvPatchVectorField& pf = Uc.boundaryFieldRef()[patchi];
            forAll(pf, facei)
            {
                pf[facei] = field(pf.patch().Cf()[facei]);
            }
        }
        const pointVectorField Up(volPointInterpolation::New(mesh).interpolate(Uc));
        const interpolationCellPoint<vector> interpolator(Uc);

        writeVectors(dump, "cellPointCellValues", Uc.primitiveField());
        writeVectors(dump, "cellPointPointValues", Up.primitiveField());
        writeHeader(dump, "cellPoint", located.size());
        forAll(located, i)
        {
            writeVector(dump, located[i]);
            dump<< ' ' << locatedCells[i] << ' ';
            writeVector(dump, interpolator.interpolate(located[i], locatedCells[i]));
            dump<< nl;
        }
        Info<< "interpolationCellPoint at " << located.size() << " points"
            << nl << endl;
    }

    // Smoothing: xi - lambda^2 laplacian(xi) = xi0, zero gradient at walls
    {
        volScalarField xi0
        (
            IOobject
            (
                "xi0",
                runTime.timeName(),
                mesh,
                IOobject::NO_READ,
                IOobject::NO_WRITE
            ),
            mesh,
            dimensionedScalar(dimless, Zero),
            zeroGradientFvPatchScalarField::typeName
        );
        for (scalar& value : xi0.primitiveFieldRef())
        {
            // Both draws happen for every cell, so the field depends on the
            // seed and the cell count only.
            const scalar occupied = rnd.sample01<scalar>();
            const scalar amount = rnd.sample01<scalar>();
            value = (occupied < 0.3 ? 0.6*amount : 0);
        }
        xi0.correctBoundaryConditions();

        volScalarField xi("xi", xi0);

        const dimensionedScalar lambda2("lambda2", dimArea, sqr(lambda));
        const word schemeName("laplacian(" + lambda2.name() + ',' + xi.name() + ')');

        fvScalarMatrix xiEqn
        (
            fvm::Sp(dimensionedScalar("one", dimless, 1), xi)
          - fvm::laplacian(lambda2, xi)
         ==
            xi0
        );
        const solverPerformance performance = xiEqn.solve();

        const scalar integral0 = gSum(mesh.V()*xi0.primitiveField());
        const scalar integral = gSum(mesh.V()*xi.primitiveField());
        Info<< "Smoothing, lambda = " << lambda << " m, scheme "
            << mesh.laplacianScheme(schemeName).toString().c_str() << nl
            << "    sum(V xi0) = " << integral0
            << "  sum(V xi) = " << integral << nl << endl;

        if (!performance.converged())
        {
            WarningInFunction
                << "the xi solve did not reach its tolerance (final residual "
                << performance.finalResidual() << "); the comparison will"
                << " show it" << nl << endl;
        }

        writeHeader(dump, "lambda", 1);
        dump<< lambda << nl;
        writeHeader(dump, "laplacianScheme", 1);
        dump<< mesh.laplacianScheme(schemeName).toString().c_str() << nl;
        writeHeader(dump, "finalResidual", 1);
        dump<< performance.finalResidual() << nl;
        writeHeader(dump, "smoothing", mesh.nCells());
        forAll(xi, celli)
        {
            dump<< xi0[celli] << ' ' << xi[celli] << nl;
        }

        if (args.found("writeFields"))
        {
            xi0.write();
            xi.write();
        }
    }

    if (!dump.good())
    {
        FatalErrorInFunction
            << "writing " << dumpName << " failed (disk full?)"
            << exit(FatalError);
    }
    Info<< "Wrote " << dumpName << nl << nl
        << "End" << nl << endl;

    return 0;
}


// ************************************************************************* //
