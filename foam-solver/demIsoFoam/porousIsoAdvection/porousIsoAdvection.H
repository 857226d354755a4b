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
    Foam::porousIsoAdvection

Description
    Geometric VoF advection (isoAdvector, Roenby, Bredmose and Jasak 2016) of
    the liquid fraction alpha of the *fluid* volume in cells that are only
    partly open to the fluid (void fraction eps, 0 < eps <= 1):

        d(eps alpha)/dt + div(alpha phi) = 0,

    with phi the superficial volumetric face flux, (eps U)_f . S_f. Over one
    step dt the liquid volume crossing face f is dVf (m3), so

        eps_new alpha_new V = eps_old alpha_old V - sum_f dVf.

    The interface is reconstructed in each surface cell from alpha as in
    OpenFOAM's isoAdvection (the fluid is taken as spread evenly over the
    cell), using the library's isoCutCell/isoCutFace for the cutting, and
    moved with the interstitial velocity U. What differs from
    Foam::isoAdvection (whose advect() divides by V, not eps V, and whose
    members are private) is that the update and the conservative bounding
    work on the fluid volume eps V of each cell. With eps == 1 the
    operations are those of isoAdvection, so demIsoFoam then reproduces
    interIsoFoam.

    Not included: gradAlphaNormal (cell normals from smoothed grad(alpha)),
    writeIsoFaces, moving meshes. Asking for the first two is an error.

Usage
    Entries of solvers { "alpha.water.*" { ... } } in system/fvSolution:
    \table
        Property      | Description                          | Default
        isoFaceTol    | tolerance of the isoface search      | 1e-8
        surfCellTol   | surface cell: tol < alpha < 1 - tol  | 1e-8
        nAlphaBounds  | conservative bounding sweeps         | 3
        snapTol       | snap alpha < tol to 0, > 1-tol to 1  | 0
        clip          | clip alpha to [0, 1] after bounding  | true
    \endtable

SourceFiles
    porousIsoAdvection.C

\*---------------------------------------------------------------------------*/

#ifndef porousIsoAdvection_H
#define porousIsoAdvection_H

#include "fvMesh.H"
#include "volFields.H"
#include "surfaceFields.H"
#include "isoCutCell.H"
#include "isoCutFace.H"
#include "bitSet.H"
#include "DynamicList.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                      Class porousIsoAdvection Declaration
\*---------------------------------------------------------------------------*/

class porousIsoAdvection
{
    // Private data

        const fvMesh& mesh_;

        //- The solver controls of alpha (solvers { "alpha.water.*" })
        const dictionary dict_;

        //- Liquid fraction of the fluid volume
        volScalarField& alpha1_;

        //- Superficial volumetric flux (m3/s)
        const surfaceScalarField& phi_;

        //- Interstitial velocity (m/s), moves the isoface
        const volVectorField& U_;

        //- Liquid volume through each face during the last step (m3)
        surfaceScalarField dVf_;

        //- alpha interpolated to the mesh points
        scalarField ap_;

        label nAlphaBounds_;
        scalar isoFaceTol_;
        scalar surfCellTol_;
        scalar snapTol_;
        bool clip_;

        isoCutCell isoCutCell_;
        isoCutFace isoCutFace_;

        //- Surface cells, their neighbours and next neighbours
        bitSet checkBounding_;

        //- Number of surface cells in the last step
        label nSurfaceCells_;

        //- Boundary faces of surface cells with their cell's isoface data
        DynamicList<label> bsFaces_;
        DynamicList<vector> bsx0_;
        DynamicList<vector> bsn0_;
        DynamicList<scalar> bsUn0_;
        DynamicList<scalar> bsf0_;

        //- Processor patches, and per patch the faces whose dVf was set here
        DynamicList<label> procPatchLabels_;
        List<DynamicList<label>> surfaceCellFacesOnProcPatches_;


    // Private Member Functions

        //- dVf of the downwind faces of surface cells from the isoface motion
        void timeIntegratedFlux();

        //- Conservative bounding: pass overshoots on to downwind cells
        void limitFluxes(const scalarField& eps0, const scalarField& eps);

        //- Redistribute dVf so that the fraction f (fluxed by dVf) of every
        //  checked cell stays <= 1; f is alpha (dVf the liquid) or 1 - alpha
        //  (dVf the gas). Returns the faces changed.
        void boundFromAbove
        (
            const scalarField& f,
            const scalarField& eps0,
            const scalarField& eps,
            surfaceScalarField& dVf,
            DynamicList<label>& correctedFaces
        );

        //- Net volume leaving celli through dVf (m3)
        scalar netFlux(const surfaceScalarField& dVf, const label celli) const;

        //- Downwind faces (phi out of the cell) of celli
        void downwindFaces(const label celli, DynamicList<label>& faces) const;

        //- Value at any face (internal, boundary; 0 on empty patches)
        scalar faceValue(const surfaceScalarField& f, const label facei) const;

        void setFaceValue
        (
            surfaceScalarField& f,
            const label facei,
            const scalar value
        ) const;

        void checkIfOnProcPatch(const label facei);

        //- Take the upwind side's dVf on processor faces
        void syncProcPatches(surfaceScalarField& dVf);

        //- No copy construct
        porousIsoAdvection(const porousIsoAdvection&) = delete;

        //- No copy assignment
        void operator=(const porousIsoAdvection&) = delete;


public:

    // Constructors

        //- Construct from alpha, the superficial flux and the interstitial
        //  velocity; reads the controls from the solver dictionary of alpha
        porousIsoAdvection
        (
            volScalarField& alpha1,
            const surfaceScalarField& phi,
            const volVectorField& U
        );


    // Member Functions

        //- Advect alpha over the current time step, the fluid fraction going
        //  from eps0 (start of the step) to eps (end); phi must satisfy
        //  (eps - eps0)/dt + div(phi) = 0 to solver tolerance
        void advect(const scalarField& eps0, const scalarField& eps);

        //- Liquid volume through each face in the last step (m3)
        const surfaceScalarField& dVf() const
        {
            return dVf_;
        }

        //- Superficial mass flux (kg/s) of the last step
        tmp<surfaceScalarField> getRhoPhi
        (
            const dimensionedScalar& rho1,
            const dimensionedScalar& rho2
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
