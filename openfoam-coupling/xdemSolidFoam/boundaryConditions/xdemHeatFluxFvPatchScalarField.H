/*---------------------------------------------------------------------------*\
    xdemSolidFoam - XDEM structure solver for OpenFOAM v1912
    SPDX-License-Identifier: GPL-3.0-or-later

Class
    Foam::xdemHeatFluxFvPatchScalarField

Description
    Temperature boundary condition of xdemSolidFoam: a heat flux q into the
    solid (W/m2, `heatFlux`, default 0), k dT/dn = q with n the outward
    normal and k the solver's conductivity field. On the coupled patch the
    DEM side's particle-wall conduction heat per face area replaces q every
    coupling step.

\*---------------------------------------------------------------------------*/
#ifndef xdemHeatFluxFvPatchScalarField_H
#define xdemHeatFluxFvPatchScalarField_H

#include "fixedGradientFvPatchFields.H"

namespace Foam
{

class xdemHeatFluxFvPatchScalarField
:
    public fixedGradientFvPatchScalarField
{
    scalarField heatFlux_;

public:

    TypeName("xdemHeatFlux");

    xdemHeatFluxFvPatchScalarField
    (
        const fvPatch&,
        const DimensionedField<scalar, volMesh>&
    );
    xdemHeatFluxFvPatchScalarField
    (
        const fvPatch&,
        const DimensionedField<scalar, volMesh>&,
        const dictionary&
    );
    xdemHeatFluxFvPatchScalarField
    (
        const xdemHeatFluxFvPatchScalarField&,
        const fvPatch&,
        const DimensionedField<scalar, volMesh>&,
        const fvPatchFieldMapper&
    );
    xdemHeatFluxFvPatchScalarField(const xdemHeatFluxFvPatchScalarField&);
    xdemHeatFluxFvPatchScalarField
    (
        const xdemHeatFluxFvPatchScalarField&,
        const DimensionedField<scalar, volMesh>&
    );

    virtual tmp<fvPatchScalarField> clone() const
    {
        return tmp<fvPatchScalarField>(new xdemHeatFluxFvPatchScalarField(*this));
    }
    virtual tmp<fvPatchScalarField> clone
    (
        const DimensionedField<scalar, volMesh>& iF
    ) const
    {
        return tmp<fvPatchScalarField>(new xdemHeatFluxFvPatchScalarField(*this, iF));
    }

    const scalarField& heatFlux() const { return heatFlux_; }
    scalarField& heatFlux() { return heatFlux_; }

    virtual void autoMap(const fvPatchFieldMapper&);
    virtual void rmap(const fvPatchScalarField&, const labelList&);
    virtual void updateCoeffs();
    virtual void write(Ostream&) const;
};

}

#endif
