/*---------------------------------------------------------------------------*\
    xdemFoam - SPDX-License-Identifier: GPL-3.0-or-later

Class
    Foam::XDEM::densityModel

Description
    Gas density (low-Mach: rho depends on temperature and the constant
    thermodynamic pressure, not on the dynamic pressure p).
    constant/transportProperties:
        densityModel  constant;   rho  1.2;        // kg/m^3
        densityModel  idealGas;   p0 101325; molarMass 0.02897; T 293.15;
        mu            1.8e-5;                      // Pa s
    With idealGas, rho = p0 M / (R T) with T read from 0/T if present, else
    the uniform T. Only with energy off: with energy on the gas thermo
    (thermophysicalProperties) gives rho.

\*---------------------------------------------------------------------------*/
#ifndef xdemDensityModel_H
#define xdemDensityModel_H

#include "fvMesh.H"
#include "volFields.H"
#include "runTimeSelectionTables.H"
#include "autoPtr.H"

namespace Foam
{
namespace XDEM
{

class densityModel
{
protected:
    const fvMesh& mesh_;
public:
    TypeName("densityModel");
    declareRunTimeSelectionTable
    (
        autoPtr, densityModel, dictionary,
        (const dictionary& dict, const fvMesh& mesh), (dict, mesh)
    );
    densityModel(const dictionary&, const fvMesh& mesh) : mesh_(mesh) {}
    static autoPtr<densityModel> New(const dictionary& dict, const fvMesh& mesh);
    virtual ~densityModel() {}
    virtual void correct(volScalarField& rho) const = 0;
};

class constantDensity : public densityModel
{
    scalar rho_;
public:
    TypeName("constant");
    constantDensity(const dictionary& d, const fvMesh& m);
    virtual void correct(volScalarField& rho) const;
};

class idealGasDensity : public densityModel
{
    scalar p0_, molarMass_;
    autoPtr<volScalarField> ownT_;   // 0/T or uniform T
    const volScalarField* T_;
public:
    TypeName("idealGas");
    idealGasDensity(const dictionary& d, const fvMesh& m);
    virtual void correct(volScalarField& rho) const;
};

} // namespace XDEM
} // namespace Foam

#endif
