// Fields of xdemFoam.

Info<< "Reading field p (Pa, including the hydrostatic part)\n" << endl;
volScalarField p
(
    IOobject("p", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

Info<< "Reading field U (interstitial gas velocity, m/s)\n" << endl;
volVectorField U
(
    IOobject("U", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

Info<< "Reading field voidage (its boundary conditions; the values come from"
    << " the particles)\n" << endl;
volScalarField voidage
(
    IOobject("voidage", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);
voidage.oldTime();

Info<< "Reading transportProperties\n" << endl;
IOdictionary transportProperties
(
    IOobject
    (
        "transportProperties", runTime.constant(), mesh,
        IOobject::MUST_READ_IF_MODIFIED, IOobject::NO_WRITE
    )
);
// Gas energy (optional): temperature form with constant cp and conductivity.
const Switch energy(transportProperties.lookupOrDefault<Switch>("energy", false));
autoPtr<volScalarField> Tptr;
dimensionedScalar Cp("Cp", dimSpecificHeatCapacity, 0.0);
dimensionedScalar kappa("kappa", dimPower/dimLength/dimTemperature, 0.0);
if (energy)
{
    Cp.value() = transportProperties.get<scalar>("Cp");
    kappa.value() = transportProperties.get<scalar>("kappa");
    if (!(Cp.value() > 0) || !(kappa.value() >= 0))
    {
        FatalIOErrorInFunction(transportProperties)
            << "energy on needs Cp > 0 (J/(kg K)) and kappa >= 0 (W/(m K)); got Cp = "
            << Cp.value() << ", kappa = " << kappa.value() << exit(FatalIOError);
    }
    Info<< "Reading field T (gas temperature, K): energy on, Cp " << Cp.value()
        << " J/(kg K), kappa " << kappa.value() << " W/(m K)\n" << endl;
    Tptr.reset
    (
        new volScalarField
        (
            IOobject("T", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
            mesh
        )
    );
    Tptr().oldTime();
}
autoPtr<XDEM::densityModel> density(XDEM::densityModel::New(transportProperties, mesh));

// rho lags T by one fluid step (corrected at the start of a step): a continued coupled
// run reads the rho its previous run wrote, so its first d(eps rho)/dt is the same.
volScalarField rho
(
    IOobject("rho", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh, dimensionedScalar("rho", dimDensity, 1.0)
);
if (XDEM::particleCoupling::continues(runTime))
{
    rho == volScalarField
    (
        IOobject("rho", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::NO_WRITE, false),
        mesh
    );
}
else
{
    density->correct(rho);
}
rho.oldTime();

const scalar muValue(transportProperties.get<scalar>("mu"));
if (!(muValue > 0))
{
    FatalIOErrorInFunction(transportProperties)
        << "mu = " << muValue << " must be > 0 (Pa s)" << exit(FatalIOError);
}
volScalarField mu
(
    IOobject("mu", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    mesh, dimensionedScalar("mu", dimDynamicViscosity, muValue)
);

// eps*rho with its own old-time level (consistent with voidage.oldTime() and
// rho.oldTime()), for the time-derivative correction of the face flux.
volScalarField epsRho
(
    IOobject("epsRho", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    voidage*rho
);
epsRho.oldTime();

Info<< "Reading/calculating face mass flux phi\n" << endl;
surfaceScalarField phi
(
    IOobject("phi", runTime.timeName(), mesh, IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
    fvc::interpolate(voidage*rho)*fvc::flux(U)
);

label pRefCell = 0;
scalar pRefValue = 0.0;
setRefCell(p, pimple.dict(), pRefCell, pRefValue);
mesh.setFluxRequired(p.name());

// Gravity on faces: rho_f (g . Sf).
surfaceScalarField rhogSf("rhogSf", fvc::interpolate(rho)*(g & mesh.Sf()));
