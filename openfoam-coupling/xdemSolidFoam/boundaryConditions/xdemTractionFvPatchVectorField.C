/*---------------------------------------------------------------------------*\
    xdemSolidFoam - XDEM structure solver for OpenFOAM v1912
    SPDX-License-Identifier: GPL-3.0-or-later
\*---------------------------------------------------------------------------*/
#include "xdemTractionFvPatchVectorField.H"
#include "addToRunTimeSelectionTable.H"
#include "volFields.H"

namespace Foam
{

xdemTractionFvPatchVectorField::xdemTractionFvPatchVectorField
(
    const fvPatch& p,
    const DimensionedField<vector, volMesh>& iF
)
:
    fixedGradientFvPatchVectorField(p, iF),
    traction_(p.size(), Zero),
    pressure_(p.size(), Zero)
{
    fvPatchVectorField::operator=(patchInternalField());
    gradient() = Zero;
}

xdemTractionFvPatchVectorField::xdemTractionFvPatchVectorField
(
    const fvPatch& p,
    const DimensionedField<vector, volMesh>& iF,
    const dictionary& dict
)
:
    fixedGradientFvPatchVectorField(p, iF),
    traction_(p.size(), Zero),
    pressure_(p.size(), Zero)
{
    if (dict.found("traction"))
    {
        traction_ = vectorField("traction", dict, p.size());
    }
    if (dict.found("pressure"))
    {
        pressure_ = scalarField("pressure", dict, p.size());
    }
    if (dict.found("gradient"))
    {
        gradient() = vectorField("gradient", dict, p.size());
    }
    else
    {
        gradient() = Zero;
    }
    if (dict.found("value"))
    {
        fvPatchVectorField::operator=(vectorField("value", dict, p.size()));
    }
    else
    {
        fvPatchVectorField::operator=(patchInternalField());
    }
}

xdemTractionFvPatchVectorField::xdemTractionFvPatchVectorField
(
    const xdemTractionFvPatchVectorField& ptf,
    const fvPatch& p,
    const DimensionedField<vector, volMesh>& iF,
    const fvPatchFieldMapper& mapper
)
:
    fixedGradientFvPatchVectorField(ptf, p, iF, mapper),
    traction_(ptf.traction_, mapper),
    pressure_(ptf.pressure_, mapper)
{}

xdemTractionFvPatchVectorField::xdemTractionFvPatchVectorField
(
    const xdemTractionFvPatchVectorField& ptf
)
:
    fixedGradientFvPatchVectorField(ptf),
    traction_(ptf.traction_),
    pressure_(ptf.pressure_)
{}

xdemTractionFvPatchVectorField::xdemTractionFvPatchVectorField
(
    const xdemTractionFvPatchVectorField& ptf,
    const DimensionedField<vector, volMesh>& iF
)
:
    fixedGradientFvPatchVectorField(ptf, iF),
    traction_(ptf.traction_),
    pressure_(ptf.pressure_)
{}

void xdemTractionFvPatchVectorField::autoMap(const fvPatchFieldMapper& m)
{
    fixedGradientFvPatchVectorField::autoMap(m);
    traction_.autoMap(m);
    pressure_.autoMap(m);
}

void xdemTractionFvPatchVectorField::rmap
(
    const fvPatchVectorField& ptf,
    const labelList& addr
)
{
    fixedGradientFvPatchVectorField::rmap(ptf, addr);
    const xdemTractionFvPatchVectorField& other =
        refCast<const xdemTractionFvPatchVectorField>(ptf);
    traction_.rmap(other.traction_, addr);
    pressure_.rmap(other.pressure_, addr);
}

void xdemTractionFvPatchVectorField::updateCoeffs()
{
    if (updated())
    {
        return;
    }
    const fvPatchScalarField& mu =
        patch().lookupPatchField<volScalarField, scalar>("mu");
    const fvPatchScalarField& lambda =
        patch().lookupPatchField<volScalarField, scalar>("lambda");
    const fvPatchScalarField& thermalPressure =
        patch().lookupPatchField<volScalarField, scalar>("thermalPressure");
    const fvPatchSymmTensorField& sigmaD =
        patch().lookupPatchField<volSymmTensorField, symmTensor>("sigmaD");

    // sigma = sigmaD - thermalPressure I, so n.sigmaD = t - p n + thermalPressure n;
    // (2 mu + lambda) dD/dn is implicit, the rest of n.sigmaD is lagged.
    const vectorField n(patch().nf());
    const scalarField implicitModulus(2*mu + lambda);
    gradient() =
    (
        traction_ - (pressure_ - thermalPressure)*n
      - (n & sigmaD)
      + implicitModulus*fvPatchField<vector>::snGrad()
    )/implicitModulus;

    fixedGradientFvPatchVectorField::updateCoeffs();
}

void xdemTractionFvPatchVectorField::write(Ostream& os) const
{
    fvPatchVectorField::write(os);
    traction_.writeEntry("traction", os);
    pressure_.writeEntry("pressure", os);
    gradient().writeEntry("gradient", os);
    writeEntry("value", os);
}

makePatchTypeField(fvPatchVectorField, xdemTractionFvPatchVectorField);

}
