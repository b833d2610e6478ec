/*---------------------------------------------------------------------------*\
    xdemSolidFoam - XDEM structure solver for OpenFOAM v1912
    SPDX-License-Identifier: GPL-3.0-or-later

Class
    Foam::xdemTractionFvPatchVectorField

Description
    Displacement boundary condition of xdemSolidFoam that imposes a surface
    traction: n . sigma = traction - pressure n on the patch, sigma the full
    stress including the thermal part. The traction is read from the field
    dictionary (`traction`, Pa, vector; `pressure`, Pa, scalar; both default 0)
    and, on the coupled patch, replaced every coupling step by the DEM side's
    contact forces per face area (constant/couplingProperties).

    Implemented as a fixed normal gradient of D: the implicit part
    (2 mu + lambda) dD/dn is solved for, the rest of n . sigma is lagged
    from the last iteration (fields mu, lambda, sigmaD, thermalPressure of
    the solver).

\*---------------------------------------------------------------------------*/
#ifndef xdemTractionFvPatchVectorField_H
#define xdemTractionFvPatchVectorField_H

#include "fixedGradientFvPatchFields.H"

namespace Foam
{

class xdemTractionFvPatchVectorField
:
    public fixedGradientFvPatchVectorField
{
    vectorField traction_;
    scalarField pressure_;

public:

    TypeName("xdemTraction");

    xdemTractionFvPatchVectorField
    (
        const fvPatch&,
        const DimensionedField<vector, volMesh>&
    );
    xdemTractionFvPatchVectorField
    (
        const fvPatch&,
        const DimensionedField<vector, volMesh>&,
        const dictionary&
    );
    xdemTractionFvPatchVectorField
    (
        const xdemTractionFvPatchVectorField&,
        const fvPatch&,
        const DimensionedField<vector, volMesh>&,
        const fvPatchFieldMapper&
    );
    xdemTractionFvPatchVectorField(const xdemTractionFvPatchVectorField&);
    xdemTractionFvPatchVectorField
    (
        const xdemTractionFvPatchVectorField&,
        const DimensionedField<vector, volMesh>&
    );

    virtual tmp<fvPatchVectorField> clone() const
    {
        return tmp<fvPatchVectorField>(new xdemTractionFvPatchVectorField(*this));
    }
    virtual tmp<fvPatchVectorField> clone
    (
        const DimensionedField<vector, volMesh>& iF
    ) const
    {
        return tmp<fvPatchVectorField>(new xdemTractionFvPatchVectorField(*this, iF));
    }

    const vectorField& traction() const { return traction_; }
    vectorField& traction() { return traction_; }
    const scalarField& pressure() const { return pressure_; }
    scalarField& pressure() { return pressure_; }

    virtual void autoMap(const fvPatchFieldMapper&);
    virtual void rmap(const fvPatchVectorField&, const labelList&);
    virtual void updateCoeffs();
    virtual void write(Ostream&) const;
};

}

#endif
