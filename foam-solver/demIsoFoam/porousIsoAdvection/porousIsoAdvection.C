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

#include "porousIsoAdvection.H"
#include "fvcSurfaceIntegrate.H"
#include "interpolationCellPoint.H"
#include "volPointInterpolation.H"
#include "upwind.H"
#include "processorPolyPatch.H"
#include "emptyPolyPatch.H"
#include "Switch.H"

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::porousIsoAdvection::porousIsoAdvection
(
    volScalarField& alpha1,
    const surfaceScalarField& phi,
    const volVectorField& U
)
:
    mesh_(alpha1.mesh()),
    dict_(mesh_.solverDict(alpha1.name())),
    alpha1_(alpha1),
    phi_(phi),
    U_(U),
    dVf_
    (
        IOobject
        (
            "dVf_",
            mesh_.time().timeName(),
            mesh_,
            IOobject::NO_READ,
            IOobject::NO_WRITE
        ),
        mesh_,
        dimensionedScalar(dimVol, Zero)
    ),
    ap_(mesh_.nPoints()),
    nAlphaBounds_(dict_.lookupOrDefault<label>("nAlphaBounds", 3)),
    isoFaceTol_(dict_.lookupOrDefault<scalar>("isoFaceTol", 1e-8)),
    surfCellTol_(dict_.lookupOrDefault<scalar>("surfCellTol", 1e-8)),
    snapTol_(dict_.lookupOrDefault<scalar>("snapTol", 0)),
    clip_(dict_.lookupOrDefault("clip", true)),
    isoCutCell_(mesh_, ap_),
    isoCutFace_(mesh_, ap_),
    checkBounding_(mesh_.nCells(), false),
    nSurfaceCells_(0),
    bsFaces_(label(0.2*mesh_.nBoundaryFaces())),
    bsx0_(bsFaces_.size()),
    bsn0_(bsFaces_.size()),
    bsUn0_(bsFaces_.size()),
    bsf0_(bsFaces_.size()),
    procPatchLabels_(mesh_.boundary().size()),
    surfaceCellFacesOnProcPatches_(0)
{
    for (const word option : {"gradAlphaNormal", "writeIsoFaces"})
    {
        if (dict_.lookupOrDefault(option, false))
        {
            FatalIOErrorInFunction(dict_)
                << "The entry '" << option << " true' is not supported by"
                << " demIsoFoam's void-fraction aware isoAdvector." << nl
                << "    Valid: remove it or set it to false." << nl
                << exit(FatalIOError);
        }
    }

    Info<< "isoAdvector settings (solvers/" << alpha1.name() << "):"
        << " isoFaceTol " << isoFaceTol_
        << ", surfCellTol " << surfCellTol_
        << ", nAlphaBounds " << nAlphaBounds_
        << ", snapTol " << snapTol_
        << ", clip " << Switch(clip_) << nl << endl;

    if (Pstream::parRun())
    {
        // Demand-driven geometry must exist on every processor before the
        // first exchange, or the processors wait for each other
        mesh_.cellCentres();
        mesh_.cellVolumes();
        mesh_.faceCentres();
        mesh_.faceAreas();
        mesh_.magSf();
        mesh_.boundaryMesh().patchID();
        mesh_.cellPoints();
        mesh_.cellCells();
        mesh_.cells();

        const polyBoundaryMesh& patches = mesh_.boundaryMesh();
        surfaceCellFacesOnProcPatches_.resize(patches.size());

        forAll(patches, patchi)
        {
            if
            (
                isA<processorPolyPatch>(patches[patchi])
             && patches[patchi].size() > 0
            )
            {
                procPatchLabels_.append(patchi);
            }
        }
    }
}


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

Foam::scalar Foam::porousIsoAdvection::faceValue
(
    const surfaceScalarField& f,
    const label facei
) const
{
    if (mesh_.isInternalFace(facei))
    {
        return f.primitiveField()[facei];
    }

    const polyBoundaryMesh& pbm = mesh_.boundaryMesh();
    const label patchi = pbm.patchID()[facei - mesh_.nInternalFaces()];
    const polyPatch& pp = pbm[patchi];

    if (isA<emptyPolyPatch>(pp) || pp.empty())
    {
        return 0;
    }

    return f.boundaryField()[patchi][pp.whichFace(facei)];
}


void Foam::porousIsoAdvection::setFaceValue
(
    surfaceScalarField& f,
    const label facei,
    const scalar value
) const
{
    if (mesh_.isInternalFace(facei))
    {
        f.primitiveFieldRef()[facei] = value;
        return;
    }

    const polyBoundaryMesh& pbm = mesh_.boundaryMesh();
    const label patchi = pbm.patchID()[facei - mesh_.nInternalFaces()];
    const polyPatch& pp = pbm[patchi];

    if (isA<emptyPolyPatch>(pp) || pp.empty())
    {
        return;
    }

    f.boundaryFieldRef()[patchi][pp.whichFace(facei)] = value;
}


void Foam::porousIsoAdvection::checkIfOnProcPatch(const label facei)
{
    if (!mesh_.isInternalFace(facei))
    {
        const polyBoundaryMesh& pbm = mesh_.boundaryMesh();
        const label patchi = pbm.patchID()[facei - mesh_.nInternalFaces()];

        if (isA<processorPolyPatch>(pbm[patchi]) && pbm[patchi].size())
        {
            surfaceCellFacesOnProcPatches_[patchi].append
            (
                pbm[patchi].whichFace(facei)
            );
        }
    }
}


void Foam::porousIsoAdvection::syncProcPatches(surfaceScalarField& dVf)
{
    if (!Pstream::parRun())
    {
        return;
    }

    const polyBoundaryMesh& patches = mesh_.boundaryMesh();
    PstreamBuffers pBufs(Pstream::commsTypes::nonBlocking);

    for (const label patchi : procPatchLabels_)
    {
        const processorPolyPatch& procPatch =
            refCast<const processorPolyPatch>(patches[patchi]);

        UOPstream toNbr(procPatch.neighbProcNo(), pBufs);
        const labelList faces(surfaceCellFacesOnProcPatches_[patchi]);
        const scalarList values
        (
            UIndirectList<scalar>(dVf.boundaryField()[patchi], faces)
        );
        toNbr << faces << values;
    }

    pBufs.finishedSends();

    for (const label patchi : procPatchLabels_)
    {
        const processorPolyPatch& procPatch =
            refCast<const processorPolyPatch>(patches[patchi]);

        UIPstream fromNbr(procPatch.neighbProcNo(), pBufs);
        labelList faces;
        scalarList values;
        fromNbr >> faces >> values;

        // The neighbour's face normal points the other way
        scalarField& local = dVf.boundaryFieldRef()[patchi];
        forAll(faces, i)
        {
            local[faces[i]] = -values[i];
        }
    }

    for (DynamicList<label>& faces : surfaceCellFacesOnProcPatches_)
    {
        faces.clear();
    }
}


void Foam::porousIsoAdvection::downwindFaces
(
    const label celli,
    DynamicList<label>& faces
) const
{
    const labelList& own = mesh_.faceOwner();

    faces.clear();

    for (const label facei : mesh_.cells()[celli])
    {
        const scalar phif = faceValue(phi_, facei);

        if (own[facei] == celli ? phif > 10*SMALL : phif < -10*SMALL)
        {
            faces.append(facei);
        }
    }
}


Foam::scalar Foam::porousIsoAdvection::netFlux
(
    const surfaceScalarField& dVf,
    const label celli
) const
{
    const labelList& own = mesh_.faceOwner();
    scalar dV = 0;

    for (const label facei : mesh_.cells()[celli])
    {
        if (own[facei] == celli)
        {
            dV += faceValue(dVf, facei);
        }
        else
        {
            dV -= faceValue(dVf, facei);
        }
    }

    return dV;
}


void Foam::porousIsoAdvection::timeIntegratedFlux()
{
    const scalar dt = mesh_.time().deltaTValue();

    interpolationCellPoint<vector> UInterp(U_);

    nSurfaceCells_ = 0;
    checkBounding_ = false;
    bsFaces_.clear();
    bsx0_.clear();
    bsn0_.clear();
    bsUn0_.clear();
    bsf0_.clear();

    const scalarField& alpha1In = alpha1_.primitiveField();
    const scalarField& phiIn = phi_.primitiveField();
    const scalarField& magSfIn = mesh_.magSf().primitiveField();
    scalarField& dVfIn = dVf_.primitiveFieldRef();

    const labelList& own = mesh_.faceOwner();
    const labelList& nei = mesh_.faceNeighbour();
    const labelListList& cellCells = mesh_.cellCells();

    ap_ = volPointInterpolation::New(mesh_).interpolate(alpha1_);

    forAll(alpha1In, celli)
    {
        const scalar a = alpha1In[celli];

        if (!(surfCellTol_ < a && a < 1 - surfCellTol_))
        {
            continue;
        }

        ++nSurfaceCells_;
        checkBounding_.set(celli);

        // The isoface that cuts off the liquid part of the cell at time t
        const label maxIter = 100;
        if (isoCutCell_.vofCutCell(celli, a, isoFaceTol_, maxIter) != 0)
        {
            continue;
        }

        const scalar f0(isoCutCell_.isoValue());
        const point& x0(isoCutCell_.isoFaceCentre());
        vector n0(isoCutCell_.isoFaceArea());
        n0 /= mag(n0);

        // The isoface moves with the interstitial velocity of the fluid
        const scalar Un0 = UInterp.interpolate(x0, celli) & n0;

        for (const label facei : mesh_.cells()[celli])
        {
            if (mesh_.isInternalFace(facei))
            {
                const bool ownerSide = (celli == own[facei]);
                const label otherCell = ownerSide ? nei[facei] : own[facei];

                if
                (
                    ownerSide
                  ? phiIn[facei] > 10*SMALL
                  : phiIn[facei] < -10*SMALL
                )
                {
                    dVfIn[facei] = isoCutFace_.timeIntegratedFaceFlux
                    (
                        facei,
                        x0,
                        n0,
                        Un0,
                        f0,
                        dt,
                        phiIn[facei],
                        magSfIn[facei]
                    );
                }

                // The interface may enter the neighbours and theirs in dt
                checkBounding_.set(otherCell);
                for (const label nbr : cellCells[otherCell])
                {
                    checkBounding_.set(nbr);
                }
            }
            else
            {
                bsFaces_.append(facei);
                bsx0_.append(x0);
                bsn0_.append(n0);
                bsUn0_.append(Un0);
                bsf0_.append(f0);
            }
        }
    }

    const polyBoundaryMesh& pbm = mesh_.boundaryMesh();
    const surfaceScalarField::Boundary& phib = phi_.boundaryField();
    const surfaceScalarField::Boundary& magSfb = mesh_.magSf().boundaryField();
    surfaceScalarField::Boundary& dVfb = dVf_.boundaryFieldRef();

    forAll(bsFaces_, i)
    {
        const label facei = bsFaces_[i];
        const label patchi = pbm.patchID()[facei - mesh_.nInternalFaces()];

        if (phib[patchi].size())
        {
            const label patchFacei = facei - pbm[patchi].start();
            const scalar phiP = phib[patchi][patchFacei];

            if (phiP > 10*SMALL)
            {
                dVfb[patchi][patchFacei] = isoCutFace_.timeIntegratedFaceFlux
                (
                    facei,
                    bsx0_[i],
                    bsn0_[i],
                    bsUn0_[i],
                    bsf0_[i],
                    dt,
                    phiP,
                    magSfb[patchi][patchFacei]
                );

                checkIfOnProcPatch(facei);
            }
        }
    }

    syncProcPatches(dVf_);

    Info<< "Number of isoAdvector surface cells = "
        << returnReduce(nSurfaceCells_, sumOp<label>()) << endl;
}


void Foam::porousIsoAdvection::boundFromAbove
(
    const scalarField& f,
    const scalarField& eps0,
    const scalarField& eps,
    surfaceScalarField& dVf,
    DynamicList<label>& correctedFaces
)
{
    correctedFaces.clear();
    const scalar aTol = 10*SMALL;

    const scalarField& V = mesh_.cellVolumes();
    const scalar dt = mesh_.time().deltaTValue();

    DynamicList<label> downwind(10);
    DynamicList<label> passFaces(10);
    DynamicList<scalar> dVfMax(10);
    DynamicList<scalar> phiPass(10);

    forAll(f, celli)
    {
        if (!checkBounding_.test(celli))
        {
            continue;
        }

        const scalar Vi = V[celli];
        const scalar fluidVolume = eps[celli]*Vi;

        scalar fNew = (eps0[celli]*f[celli] - netFlux(dVf, celli)/Vi)/eps[celli];
        scalar overshoot = fNew - 1.0;
        scalar toPassOn = overshoot*fluidVolume;
        label nOpenFaces = 1;
        bool firstLoop = true;

        // Pass the surplus on, in proportion to the face fluxes, through
        // downwind faces that still carry less of this phase than phi*dt
        while (overshoot > aTol && nOpenFaces > 0)
        {
            passFaces.clear();
            dVfMax.clear();
            phiPass.clear();

            downwindFaces(celli, downwind);

            scalar dVfTotal = 0;
            nOpenFaces = 0;

            for (const label facei : downwind)
            {
                const scalar phif = faceValue(phi_, facei);
                const scalar room = mag(phif*dt - faceValue(dVf, facei));

                if (room/fluidVolume > aTol)
                {
                    passFaces.append(facei);
                    phiPass.append(phif);
                    dVfMax.append(room);
                    dVfTotal += mag(phif*dt);
                }
            }

            forAll(passFaces, fi)
            {
                const label facei = passFaces[fi];
                scalar share = toPassOn*mag(phiPass[fi]*dt)/dVfTotal;

                nOpenFaces += pos0(dVfMax[fi] - share);
                share = min(share, dVfMax[fi]);

                setFaceValue
                (
                    dVf,
                    facei,
                    faceValue(dVf, facei) + sign(phiPass[fi])*share
                );

                if (firstLoop)
                {
                    checkIfOnProcPatch(facei);
                    correctedFaces.append(facei);
                }
            }

            firstLoop = false;
            fNew = (eps0[celli]*f[celli] - netFlux(dVf, celli)/Vi)/eps[celli];
            overshoot = fNew - 1.0;
            toPassOn = overshoot*fluidVolume;
        }
    }
}


void Foam::porousIsoAdvection::limitFluxes
(
    const scalarField& eps0,
    const scalarField& eps
)
{
    const scalar dt = mesh_.time().deltaTValue();
    const scalarField& alpha1In = alpha1_.primitiveField();

    const scalarField alphaNew
    (
        (eps0*alpha1In - fvc::surfaceIntegrate(dVf_)().primitiveField())/eps
    );

    const scalar aTol = 1.0e-12;
    const scalar maxAlphaMinus1 = gMax(alphaNew) - 1;
    const scalar minAlpha = gMin(alphaNew);

    Info<< "isoAdvection: Before conservative bounding: min(alpha) = "
        << minAlpha << ", max(alpha) = 1 + " << maxAlphaMinus1 << endl;

    DynamicList<label> correctedFaces(60);

    for (label n = 0; n < nAlphaBounds_; ++n)
    {
        if (maxAlphaMinus1 > aTol)
        {
            // Liquid overshoots: move liquid volume downwind
            surfaceScalarField dVfCorrected("dVfcorrected", dVf_);
            boundFromAbove(alpha1In, eps0, eps, dVfCorrected, correctedFaces);

            for (const label facei : correctedFaces)
            {
                setFaceValue(dVf_, facei, faceValue(dVfCorrected, facei));
            }

            syncProcPatches(dVf_);
        }

        if (minAlpha < -aTol)
        {
            // Liquid undershoots = gas overshoots: move gas volume downwind
            const scalarField alpha2(1.0 - alpha1In);
            surfaceScalarField dVgas
            (
                "dVfcorrected",
                phi_*dimensionedScalar("dt", dimTime, dt) - dVf_
            );
            boundFromAbove(alpha2, eps0, eps, dVgas, correctedFaces);

            for (const label facei : correctedFaces)
            {
                setFaceValue
                (
                    dVf_,
                    facei,
                    faceValue(phi_, facei)*dt - faceValue(dVgas, facei)
                );
            }

            syncProcPatches(dVf_);
        }
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::porousIsoAdvection::advect
(
    const scalarField& eps0,
    const scalarField& eps
)
{
    if (mesh_.moving())
    {
        FatalErrorInFunction
            << "demIsoFoam's isoAdvector does not support moving meshes"
            << exit(FatalError);
    }

    // Upwind liquid volume through every face; surface cells overwrite
    // their downwind faces with the geometric flux
    dVf_ = upwind<scalar>(mesh_, phi_).flux(alpha1_)*mesh_.time().deltaT();

    timeIntegratedFlux();

    limitFluxes(eps0, eps);

    // Liquid volume balance of the fluid volume eps V of each cell
    scalarField& alpha1In = alpha1_.primitiveFieldRef();
    alpha1In =
        (eps0*alpha1In - fvc::surfaceIntegrate(dVf_)().primitiveField())/eps;
    alpha1_.correctBoundaryConditions();

    Info<< "isoAdvection: After conservative bounding: min(alpha) = "
        << gMin(alpha1In) << ", max(alpha) = 1 + "
        << gMax(alpha1In) - 1 << endl;

    // Non-conservative bounding, as isoAdvection: snapping, clipping
    bool changed = false;

    if (snapTol_ > 0)
    {
        alpha1_ =
            alpha1_
           *pos0(alpha1_ - snapTol_)
           *neg0(alpha1_ - (1.0 - snapTol_))
          + pos0(alpha1_ - (1.0 - snapTol_));

        changed = true;
    }

    if (clip_)
    {
        alpha1_ = min(scalar(1), max(scalar(0), alpha1_));
        changed = true;
    }

    if (changed)
    {
        alpha1_.correctBoundaryConditions();
    }
}


Foam::tmp<Foam::surfaceScalarField> Foam::porousIsoAdvection::getRhoPhi
(
    const dimensionedScalar& rho1,
    const dimensionedScalar& rho2
) const
{
    return tmp<surfaceScalarField>::New
    (
        "rhoPhi",
        (rho1 - rho2)*dVf_/mesh_.time().deltaT() + rho2*phi_
    );
}


// ************************************************************************* //
