/*---------------------------------------------------------------------------*\
    xdemSolidFoam - XDEM structure solver for OpenFOAM v1912
    SPDX-License-Identifier: GPL-3.0-or-later

Class
    Foam::XDEM::structureCoupling

Description
    The structure side of the XDEM structure coupling (protocol
    openfoam-coupling/README.md, "Structure coupling"): per solid step the DEM
    side (fix xdem/structure) sends its mesh faces (reference nodes), gets the
    distance of each face to the coupled patch, sends the mean contact force
    and heat of each face, and, after the solid step, gets the displacement and
    velocity of the face's nodes and the wall temperature.

    Conservative mapping: each DEM face's force and heat go whole to the
    patch face nearest its centroid (traction = sum F / area), so the total is
    kept exactly; displacement, velocity and temperature are interpolated
    linearly at each DEM node from the patch face nearest that node
    (face value + cell gradient . offset, exact for linear fields).

    constant/couplingProperties: patch, addressFile, port, bindAddress,
    advertiseHost, timeout, distanceTolerance (doc/xdemSolidFoam.md).

\*---------------------------------------------------------------------------*/
#ifndef xdemStructureCoupling_H
#define xdemStructureCoupling_H

#include "fvCFD.H"
#include "HashTable.H"
#include "OFstream.H"
#include "xdem_coupler/endpoint.h"

#include <memory>

namespace Foam
{
namespace XDEM
{

class structureCoupling
{
    const fvMesh& mesh_;
    IOdictionary dict_;
    label patchi_;
    scalar tolerance_;
    ::xdem::coupling::CfdConfig cfg_;
    ::xdem::coupling::SerialCollectives collectives_;
    std::unique_ptr<::xdem::coupling::CfdEndpoint> endpoint_;
    std::uint32_t step_;
    // Cached for each DEM face id (its reference nodes do not change): the patch face
    // nearest its centroid (0) and nearest each of its three nodes (1-3), and the
    // centroid's distance to the patch.
    struct mappedFace
    {
        label face[4];
        scalar distance;
    };
    HashTable<mappedFace, label, Hash<label>> faceMap_;
    autoPtr<OFstream> loadsFile_;
    std::vector<::xdem::coupling::Block> faces_;   // this step's PARTICLES, per DEM rank
    scalar forceTotal_[3];
    scalar heatTotal_;

    const mappedFace& mapFace(label id, const double* nodes);
    label nearestFace(const point& p, scalar& distance) const;

public:

    // Reads couplingProperties and checks the patch and its boundary conditions
    // (T: the solved temperature, or null without the solid energy equation).
    structureCoupling(const fvMesh& mesh, const volVectorField& D, const volScalarField* T);

    // Whether the case is coupled: constant/couplingProperties exists.
    static bool coupled(const fvMesh& mesh);
    ~structureCoupling();

    // Handshake with the DEM side (before the first step); FatalError on failure.
    void connect();

    // Phases 1-3: the faces, their distance to the patch, their force and heat into the
    // boundary conditions. False when the DEM side has ended (BYE).
    bool receiveLoads(volVectorField& D, volScalarField* T);

    // Phase 4, after the solid step: node displacement and velocity, wall temperature.
    void sendMotion(const volVectorField& D, const volVectorField& U, const volScalarField* T);

    void finish();

    // Sum of the forces (N) and heat (W) the DEM side put on the patch this step.
    vector lastForce() const { return vector(forceTotal_[0], forceTotal_[1], forceTotal_[2]); }
    scalar lastHeat() const { return heatTotal_; }
};

}
}

#endif
