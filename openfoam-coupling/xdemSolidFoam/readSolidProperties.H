// Material of the structure (uniform, SI), constant/mechanicalProperties and
// constant/thermalProperties; every entry checked before the first step.

IOdictionary mechanicalProperties
(
    IOobject
    (
        "mechanicalProperties",
        runTime.constant(),
        mesh,
        IOobject::MUST_READ,
        IOobject::NO_WRITE
    )
);

const scalar rhoValue = solidProperty(mechanicalProperties, "rho", "kg/m3", false);
const scalar EValue = solidProperty(mechanicalProperties, "E", "Pa", false);
const scalar nuValue = mechanicalProperties.get<scalar>("nu");
if (nuValue <= -1 || nuValue >= 0.5)
{
    FatalIOErrorInFunction(mechanicalProperties)
        << "nu " << nuValue << ": Poisson's ratio must be in (-1, 0.5)"
        << exit(FatalIOError);
}
const bool planeStress = mechanicalProperties.lookupOrDefault<bool>("planeStress", false);
// Rayleigh mass-proportional (viscous) damping: force -rho massDamping dD/dt per volume.
const scalar massDampingValue =
    solidProperty(mechanicalProperties, "massDamping", "1/s", true, 0.0);

IOdictionary thermalProperties
(
    IOobject
    (
        "thermalProperties",
        runTime.constant(),
        mesh,
        IOobject::READ_IF_PRESENT,
        IOobject::NO_WRITE
    )
);
// energy: solve the solid energy equation; thermalStress: add the thermal stress of
// T - Tref (T then read from 0/T even without the energy equation).
const bool energy = thermalProperties.lookupOrDefault<bool>("energy", false);
const bool thermalStress = thermalProperties.lookupOrDefault<bool>("thermalStress", false);
const bool needsT = energy || thermalStress;
const scalar CValue = energy ? solidProperty(thermalProperties, "C", "J/(kg K)", false) : 0.0;
const scalar kValue = energy ? solidProperty(thermalProperties, "k", "W/(m K)", false) : 0.0;
const scalar alphaValue = thermalStress ? solidProperty(thermalProperties, "alpha", "1/K", true) : 0.0;
const scalar TrefValue = thermalStress ? solidProperty(thermalProperties, "Tref", "K", false) : 0.0;

// Lame coefficients; plane stress replaces lambda and the thermal modulus of the 2-D section.
const scalar muValue = EValue/(2*(1 + nuValue));
const scalar lambdaValue = planeStress
    ? nuValue*EValue/((1 + nuValue)*(1 - nuValue))
    : nuValue*EValue/((1 + nuValue)*(1 - 2*nuValue));
// 3 lambda + 2 mu (3D and plane strain), E/(1 - nu) in plane stress
const scalar thermalModulus = planeStress ? EValue/(1 - nuValue) : EValue/(1 - 2*nuValue);

Info<< "Solid: rho " << rhoValue << " kg/m3, E " << EValue << " Pa, nu " << nuValue
    << (planeStress ? " (plane stress)" : "") << ", massDamping " << massDampingValue << " 1/s"
    << nl << "       energy " << energy << ", thermalStress " << thermalStress;
if (energy)
{
    Info<< ", C " << CValue << " J/(kg K), k " << kValue << " W/(m K)";
}
if (thermalStress)
{
    Info<< ", alpha " << alphaValue << " 1/K, Tref " << TrefValue << " K";
}
Info<< nl << endl;
