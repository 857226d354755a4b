Info<< "Reading field p_rgh\n" << endl;
volScalarField p_rgh
(
    IOobject
    (
        "p_rgh",
        runTime.timeName(),
        mesh,
        IOobject::MUST_READ,
        IOobject::AUTO_WRITE
    ),
    mesh
);

Info<< "Reading field U (interstitial velocity)\n" << endl;
volVectorField U
(
    IOobject
    (
        "U",
        runTime.timeName(),
        mesh,
        IOobject::MUST_READ,
        IOobject::AUTO_WRITE
    ),
    mesh
);

#include "createVoidfraction.H"

Info<< "Reading/calculating face flux field phi (superficial)\n" << endl;
surfaceScalarField phi
(
    IOobject
    (
        "phi",
        runTime.timeName(),
        mesh,
        IOobject::READ_IF_PRESENT,
        IOobject::AUTO_WRITE
    ),
    fvc::flux(voidfraction*U)
);


// Two-phase (VoF) when transportProperties lists `phases`, else single-phase
Info<< "Reading transportProperties\n" << endl;
const bool twoPhase =
    IOdictionary
    (
        IOobject
        (
            "transportProperties",
            runTime.constant(),
            mesh,
            IOobject::MUST_READ,
            IOobject::NO_WRITE,
            false
        )
    ).found("phases");

autoPtr<immiscibleIncompressibleTwoPhaseMixture> mixturePtr;
autoPtr<singlePhaseTransportModel> singlePhasePtr;

if (twoPhase)
{
    mixturePtr.reset(new immiscibleIncompressibleTwoPhaseMixture(U, phi));
    Info<< "Two-phase (VoF): " << mixturePtr->alpha1().name()
        << " is the liquid fraction of the fluid volume" << nl << endl;
}
else
{
    singlePhasePtr.reset(new singlePhaseTransportModel(U, phi));
    Info<< "Single-phase: no phases in constant/transportProperties,"
        << " no interface advection" << nl << endl;
}

const transportModel& transport =
(
    twoPhase
  ? static_cast<const transportModel&>(mixturePtr())
  : static_cast<const transportModel&>(singlePhasePtr())
);

// Phase densities; both are rho in a single-phase case
const dimensionedScalar rhoSinglePhase
(
    twoPhase
  ? dimensionedScalar("rho", dimDensity, Zero)
  : dimensionedScalar("rho", dimDensity, singlePhasePtr())
);

const dimensionedScalar& rho1 =
    twoPhase ? mixturePtr->rho1() : rhoSinglePhase;
const dimensionedScalar& rho2 =
    twoPhase ? mixturePtr->rho2() : rhoSinglePhase;


// Need to store rho for ddt(rho, U)
volScalarField rho
(
    IOobject
    (
        "rho",
        runTime.timeName(),
        mesh,
        IOobject::READ_IF_PRESENT
    ),
    twoPhase
  ? volScalarField
    (
        mixturePtr->alpha1()*rho1 + mixturePtr->alpha2()*rho2
    )
  : volScalarField
    (
        IOobject("rhoSinglePhase", runTime.timeName(), mesh),
        mesh,
        rhoSinglePhase
    )
);
rho.oldTime();

// Fluid mass per cell volume, eps rho, in ddt(eps rho, U) and the stress.
// Named rho (and not registered, so lookups of "rho" find the density) so
// that the fvSchemes entries are interIsoFoam's: ddt(rho,U),
// div(((rho*nuEff)*dev2(T(grad(U)))))
volScalarField epsRho
(
    IOobject
    (
        "rho",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE,
        false
    ),
    voidfraction*rho
);
epsRho.oldTime();


// Superficial mass flux
surfaceScalarField rhoPhi
(
    IOobject
    (
        "rhoPhi",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    fvc::interpolate(rho)*phi
);


// Construct incompressible turbulence model
autoPtr<incompressible::turbulenceModel> turbulence
(
    incompressible::turbulenceModel::New(U, phi, transport)
);


#include "readGravitationalAcceleration.H"
#include "readhRef.H"
#include "gh.H"


volScalarField p
(
    IOobject
    (
        "p",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::AUTO_WRITE
    ),
    p_rgh + rho*gh
);

label pRefCell = 0;
scalar pRefValue = 0.0;
setRefCell
(
    p,
    p_rgh,
    pimple.dict(),
    pRefCell,
    pRefValue
);

if (p_rgh.needReference())
{
    p += dimensionedScalar
    (
        "p",
        p.dimensions(),
        pRefValue - getRefCellValue(p, pRefCell)
    );
    p_rgh = p - rho*gh;
}

mesh.setFluxRequired(p_rgh.name());

#include "createMRF.H"
#include "createFvOptions.H"

#include "createExchangeFields.H"
#include "createInterface.H"
