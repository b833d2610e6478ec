/*---------------------------------------------------------------------------*\
    xdemFoam - SPDX-License-Identifier: GPL-3.0-or-later
\*---------------------------------------------------------------------------*/
#include "densityModel.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
namespace XDEM
{
    defineTypeNameAndDebug(densityModel, 0);
    defineRunTimeSelectionTable(densityModel, dictionary);
    defineTypeNameAndDebug(constantDensity, 0);
    addToRunTimeSelectionTable(densityModel, constantDensity, dictionary);
    defineTypeNameAndDebug(idealGasDensity, 0);
    addToRunTimeSelectionTable(densityModel, idealGasDensity, dictionary);
}
}


Foam::autoPtr<Foam::XDEM::densityModel> Foam::XDEM::densityModel::New
(
    const dictionary& dict, const fvMesh& mesh
)
{
    const word name(dict.lookupOrDefault<word>("densityModel", "constant"));
    auto cstrIter = dictionaryConstructorTablePtr_->cfind(name);
    if (!cstrIter.found())
    {
        FatalIOErrorInFunction(dict)
            << "Unknown densityModel " << name << nl
            << "Valid density models: "
            << dictionaryConstructorTablePtr_->sortedToc()
            << exit(FatalIOError);
    }
    Info<< "xdemFoam: density model " << name << endl;
    return autoPtr<densityModel>(cstrIter()(dict, mesh));
}


Foam::XDEM::constantDensity::constantDensity(const dictionary& d, const fvMesh& m)
:
    densityModel(d, m),
    rho_(d.get<scalar>("rho"))
{
    if (!(rho_ > 0))
    {
        FatalIOErrorInFunction(d)
            << "rho = " << rho_ << " must be > 0 (kg/m^3)" << exit(FatalIOError);
    }
}


void Foam::XDEM::constantDensity::correct(volScalarField& rho) const
{
    rho == dimensionedScalar("rho", dimDensity, rho_);
}


Foam::XDEM::idealGasDensity::idealGasDensity(const dictionary& d, const fvMesh& m)
:
    densityModel(d, m),
    p0_(d.get<scalar>("p0")),
    molarMass_(d.get<scalar>("molarMass")),
    T_(nullptr)
{
    if (!(p0_ > 0) || !(molarMass_ > 0))
    {
        FatalIOErrorInFunction(d)
            << "p0 (Pa) and molarMass (kg/mol) must be > 0" << exit(FatalIOError);
    }
    IOobject io
    (
        "T", m.time().timeName(), m,
        IOobject::READ_IF_PRESENT, IOobject::NO_WRITE
    );
    if (io.typeHeaderOk<volScalarField>(true))
    {
        ownT_.reset(new volScalarField(io, m));
    }
    else
    {
        ownT_.reset
        (
            new volScalarField
            (
                io, m, dimensionedScalar("T", dimTemperature, d.get<scalar>("T"))
            )
        );
    }
    T_ = ownT_.get();
}


void Foam::XDEM::idealGasDensity::correct(volScalarField& rho) const
{
    // Universal gas constant in J/(mol K) (CODATA 2018); molarMass in kg/mol.
    const scalar Rspecific = 8.314462618/molarMass_;
    rho == dimensionedScalar("p0", dimPressure, p0_)
        /(dimensionedScalar("R", dimGasConstant, Rspecific)*(*T_));
}
