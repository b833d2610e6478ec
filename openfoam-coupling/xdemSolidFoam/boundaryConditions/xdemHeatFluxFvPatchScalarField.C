/*---------------------------------------------------------------------------*\
    xdemSolidFoam - XDEM structure solver for OpenFOAM v1912
    SPDX-License-Identifier: GPL-3.0-or-later
\*---------------------------------------------------------------------------*/
#include "xdemHeatFluxFvPatchScalarField.H"
#include "addToRunTimeSelectionTable.H"
#include "volFields.H"

namespace Foam
{

xdemHeatFluxFvPatchScalarField::xdemHeatFluxFvPatchScalarField
(
    const fvPatch& p,
    const DimensionedField<scalar, volMesh>& iF
)
:
    fixedGradientFvPatchScalarField(p, iF),
    heatFlux_(p.size(), Zero)
{
    fvPatchScalarField::operator=(patchInternalField());
    gradient() = Zero;
}

xdemHeatFluxFvPatchScalarField::xdemHeatFluxFvPatchScalarField
(
    const fvPatch& p,
    const DimensionedField<scalar, volMesh>& iF,
    const dictionary& dict
)
:
    fixedGradientFvPatchScalarField(p, iF),
    heatFlux_(p.size(), Zero)
{
    if (dict.found("heatFlux"))
    {
        heatFlux_ = scalarField("heatFlux", dict, p.size());
    }
    gradient() = Zero;
    if (dict.found("value"))
    {
        fvPatchScalarField::operator=(scalarField("value", dict, p.size()));
    }
    else
    {
        fvPatchScalarField::operator=(patchInternalField());
    }
}

xdemHeatFluxFvPatchScalarField::xdemHeatFluxFvPatchScalarField
(
    const xdemHeatFluxFvPatchScalarField& ptf,
    const fvPatch& p,
    const DimensionedField<scalar, volMesh>& iF,
    const fvPatchFieldMapper& mapper
)
:
    fixedGradientFvPatchScalarField(ptf, p, iF, mapper),
    heatFlux_(ptf.heatFlux_, mapper)
{}

xdemHeatFluxFvPatchScalarField::xdemHeatFluxFvPatchScalarField
(
    const xdemHeatFluxFvPatchScalarField& ptf
)
:
    fixedGradientFvPatchScalarField(ptf),
    heatFlux_(ptf.heatFlux_)
{}

xdemHeatFluxFvPatchScalarField::xdemHeatFluxFvPatchScalarField
(
    const xdemHeatFluxFvPatchScalarField& ptf,
    const DimensionedField<scalar, volMesh>& iF
)
:
    fixedGradientFvPatchScalarField(ptf, iF),
    heatFlux_(ptf.heatFlux_)
{}

void xdemHeatFluxFvPatchScalarField::autoMap(const fvPatchFieldMapper& m)
{
    fixedGradientFvPatchScalarField::autoMap(m);
    heatFlux_.autoMap(m);
}

void xdemHeatFluxFvPatchScalarField::rmap
(
    const fvPatchScalarField& ptf,
    const labelList& addr
)
{
    fixedGradientFvPatchScalarField::rmap(ptf, addr);
    heatFlux_.rmap(refCast<const xdemHeatFluxFvPatchScalarField>(ptf).heatFlux_, addr);
}

void xdemHeatFluxFvPatchScalarField::updateCoeffs()
{
    if (updated())
    {
        return;
    }
    const fvPatchScalarField& k =
        patch().lookupPatchField<volScalarField, scalar>("k");
    gradient() = heatFlux_/k;
    fixedGradientFvPatchScalarField::updateCoeffs();
}

void xdemHeatFluxFvPatchScalarField::write(Ostream& os) const
{
    fvPatchScalarField::write(os);
    heatFlux_.writeEntry("heatFlux", os);
    writeEntry("value", os);
}

makePatchTypeField(fvPatchScalarField, xdemHeatFluxFvPatchScalarField);

}
