Info<< "Reading field D\n" << endl;
volVectorField D
(
    IOobject("D", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

// Velocity dD/dt, written for the user and sent to the DEM side.
volVectorField U
(
    IOobject("U", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh,
    dimensionedVector("U", dimVelocity, Zero)
);

const dimensionedScalar rho("rho", dimDensity, rhoValue);
const dimensionedScalar rhoDamping("rhoDamping", dimDensity/dimTime, rhoValue*massDampingValue);

// Registered fields: the boundary conditions look them up by name.
volScalarField mu
(
    IOobject("mu", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    mesh,
    dimensionedScalar("mu", dimPressure, muValue)
);
volScalarField lambda
(
    IOobject("lambda", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    mesh,
    dimensionedScalar("lambda", dimPressure, lambdaValue)
);
const volScalarField implicitModulus("implicitModulus", 2*mu + lambda);
volScalarField k
(
    IOobject("k", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    mesh,
    dimensionedScalar("k", dimPower/dimLength/dimTemperature, kValue)
);
const dimensionedScalar rhoC("rhoC", dimEnergy/dimVolume/dimTemperature, rhoValue*CValue);

autoPtr<volScalarField> TPtr;
if (needsT)
{
    Info<< "Reading field T\n" << endl;
    TPtr.reset
    (
        new volScalarField
        (
            IOobject("T", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
            mesh
        )
    );
}

// (3 lambda + 2 mu) alpha (T - Tref): the isotropic thermal part of the stress,
// sigma = sigmaD - thermalPressure I.
volScalarField thermalPressure
(
    IOobject("thermalPressure", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    mesh,
    dimensionedScalar("thermalPressure", dimPressure, Zero)
);
const dimensionedScalar thermalStressCoeff("thermalStressCoeff", dimPressure/dimTemperature, thermalModulus*alphaValue);
const dimensionedScalar Tref("Tref", dimTemperature, TrefValue);

volTensorField gradD(fvc::grad(D));
volSymmTensorField sigmaD
(
    IOobject("sigmaD", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    mu*twoSymm(gradD) + lambda*tr(gradD)*I
);
volVectorField divSigmaExp
(
    IOobject("divSigmaExp", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    fvc::div(sigmaD - implicitModulus*gradD, "div(sigmaD)")
);

volSymmTensorField sigma
(
    IOobject("sigma", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
    sigmaD - thermalPressure*I
);
volScalarField sigmaEq
(
    IOobject("sigmaEq", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
    sqrt((3.0/2.0)*magSqr(dev(sigma)))
);
