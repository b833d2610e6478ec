/*---------------------------------------------------------------------------*\
    xdemSolidFoam - XDEM structure solver for OpenFOAM v1912
    SPDX-License-Identifier: GPL-3.0-or-later
\*---------------------------------------------------------------------------*/
#include "structureCoupling.H"
#include "xdemTractionFvPatchVectorField.H"
#include "xdemHeatFluxFvPatchScalarField.H"
#include "OSspecific.H"

namespace cpl = ::xdem::coupling;

namespace
{

// Reports a coupling failure to the DEM side (ERROR, so it stops with the same
// reason) and stops this side.
void fail(cpl::CfdEndpoint* endpoint, const std::string& why)
{
    if (endpoint)
    {
        endpoint->abort(why);
    }
    FatalErrorInFunction << "XDEM structure coupling: " << why.c_str() << Foam::exit(Foam::FatalError);
}

}


Foam::XDEM::structureCoupling::structureCoupling
(
    const fvMesh& mesh,
    const volVectorField& D,
    const volScalarField* T
)
:
    mesh_(mesh),
    dict_
    (
        IOobject
        (
            "couplingProperties", mesh.time().constant(), mesh,
            IOobject::MUST_READ, IOobject::NO_WRITE
        )
    ),
    patchi_(-1),
    tolerance_(0),
    step_(0),
    heatTotal_(0)
{
    forceTotal_[0] = forceTotal_[1] = forceTotal_[2] = 0;
    cfg_.bind_host = dict_.lookupOrDefault<string>("bindAddress", "127.0.0.1");
    cfg_.advertise_host = dict_.lookupOrDefault<string>("advertiseHost", "");
    cfg_.port = dict_.lookupOrDefault<label>("port", 0);
    fileName addr(dict_.lookupOrDefault<fileName>("addressFile", "xdem-coupling.addr"));
    if (!addr.isAbsolute())
    {
        addr = mesh.time().rootPath()/mesh.time().globalCaseName()/addr;
    }
    cfg_.address_file = addr;
    cfg_.timeout = dict_.lookupOrDefault<scalar>("timeout", 120.0);
    if (!(cfg_.timeout > 0))
    {
        FatalIOErrorInFunction(dict_)
            << "timeout " << cfg_.timeout << " must be > 0 (s)" << exit(FatalIOError);
    }
    cfg_.program = "xdemSolidFoam (OpenFOAM v1912)";
    cfg_.coupling = cpl::kStructureCoupling;
    cfg_.dt = mesh.time().deltaTValue();
    cfg_.time = 0;

    // A case that cannot couple still answers the DEM side with the reason, so it stops
    // at once instead of waiting for its timeout.
    auto refuse = [this](const std::string& why)
    {
        Info<< "xdemSolidFoam: telling the DEM side why this run stops" << endl;
        cpl::refuse_dem_side(cfg_, why, cfg_.timeout);
        FatalErrorInFunction << why.c_str() << exit(FatalError);
    };
    if (Pstream::parRun())
    {
        FatalErrorInFunction
            << "xdemSolidFoam couples on one rank (the DEM side may use several):"
            << " run it without -parallel" << exit(FatalError);
    }
    const word patchName = dict_.get<word>("patch");
    patchi_ = mesh.boundaryMesh().findPatchID(patchName);
    if (patchi_ < 0)
    {
        OStringStream os;
        os  << "patch " << patchName << " (constant/couplingProperties) is not a patch of the mesh; its patches: "
            << mesh.boundaryMesh().names();
        refuse(os.str());
    }
    if (!isA<xdemTractionFvPatchVectorField>(D.boundaryField()[patchi_]))
    {
        refuse
        (
            "the coupled patch " + patchName + " has the displacement boundary condition "
          + D.boundaryField()[patchi_].type() + "; the coupling sets the traction of type "
          + xdemTractionFvPatchVectorField::typeName + " (0/D, boundaryField " + patchName + ")"
        );
    }
    if (T && !isA<xdemHeatFluxFvPatchScalarField>(T->boundaryField()[patchi_]))
    {
        refuse
        (
            "the coupled patch " + patchName + " has the temperature boundary condition "
          + T->boundaryField()[patchi_].type() + "; with the solid energy equation the coupling sets"
            " the heat flux of type " + xdemHeatFluxFvPatchScalarField::typeName + " (0/T, boundaryField "
          + patchName + ")"
        );
    }
    if (mesh.time().controlDict().lookupOrDefault<Switch>("adjustTimeStep", false))
    {
        refuse
        (
            "adjustTimeStep must be off: the solid step is tied to the DEM step"
            " (deltaT = every x DEM timestep)"
        );
    }

    // Default tolerance: the size of the largest patch face.
    const fvPatch& patch = mesh.boundary()[patchi_];
    scalar largest = 0;
    forAll(patch, f)
    {
        largest = max(largest, Foam::sqrt(patch.magSf()[f]));
    }
    tolerance_ = dict_.lookupOrDefault<scalar>("distanceTolerance", largest);
    if (!(tolerance_ > 0))
    {
        FatalIOErrorInFunction(dict_)
            << "distanceTolerance " << tolerance_ << " must be > 0 (m)" << exit(FatalIOError);
    }
    const boundBox bb(patch.patch().localPoints(), false);
    for (int i = 0; i < 3; ++i)
    {
        cfg_.box.lo[i] = bb.min()[i] - tolerance_;
        cfg_.box.hi[i] = bb.max()[i] + tolerance_;
    }
    cfg_.sample_fields = cpl::parse_layout("dist:1");
    cfg_.update_fields = cpl::structure_node_fields();
    cfg_.needs_particle = cpl::structure_face_fields();
    cfg_.needs_source = cpl::parse_layout("F:3,Q:1");
}


bool Foam::XDEM::structureCoupling::coupled(const fvMesh& mesh)
{
    return IOobject
    (
        "couplingProperties", mesh.time().constant(), mesh, IOobject::MUST_READ, IOobject::NO_WRITE
    ).typeHeaderOk<IOdictionary>(true);
}


Foam::XDEM::structureCoupling::~structureCoupling()
{
    finish();
}


void Foam::XDEM::structureCoupling::connect()
{
    Info<< "xdemSolidFoam: waiting for the DEM side on patch " << mesh_.boundary()[patchi_].name()
        << "; address file " << cfg_.address_file.c_str() << " (timeout " << cfg_.timeout << " s)" << endl;
    try
    {
        endpoint_.reset(new cpl::CfdEndpoint(cfg_, collectives_));
    }
    catch (const cpl::CouplingError& e)
    {
        fail(nullptr, e.what());
    }
    Info<< "xdemSolidFoam: coupled to " << endpoint_->dem_ranks() << " DEM rank(s) ("
        << endpoint_->dem_program().c_str() << "), solid step " << cfg_.dt << " s = "
        << endpoint_->every() << " x " << endpoint_->dem_dt() << " s" << endl;
    const fileName dir(mesh_.time().rootPath()/mesh_.time().globalCaseName()/"postProcessing"/"xdemStructure");
    mkDir(dir);
    loadsFile_.reset(new OFstream(dir/"loads.dat"));
    loadsFile_().precision(17);
    loadsFile_() << "# step time(s) Fx Fy Fz (N, sum of the DEM faces' mean forces) Q (W) faces" << nl;
}


Foam::label Foam::XDEM::structureCoupling::nearestFace(const point& p, scalar& distance) const
{
    const vectorField& Cf = mesh_.boundary()[patchi_].Cf();
    label best = -1;
    scalar d2 = GREAT;
    forAll(Cf, f)
    {
        const scalar s = magSqr(Cf[f] - p);
        if (s < d2)
        {
            d2 = s;
            best = f;
        }
    }
    distance = Foam::sqrt(d2);
    return best;
}


const Foam::XDEM::structureCoupling::mappedFace&
Foam::XDEM::structureCoupling::mapFace(label id, const double* nodes)
{
    auto it = faceMap_.find(id);
    if (it.found())
    {
        return *it;
    }
    mappedFace m;
    const point c
    (
        (nodes[0] + nodes[3] + nodes[6])/3,
        (nodes[1] + nodes[4] + nodes[7])/3,
        (nodes[2] + nodes[5] + nodes[8])/3
    );
    // Distance of the centroid to the patch surface: to the nearest face centre,
    // less the offset within that face's plane.
    scalar d = 0;
    m.face[0] = nearestFace(c, d);
    const vector n = mesh_.boundary()[patchi_].nf()()[m.face[0]];
    m.distance = mag((c - mesh_.boundary()[patchi_].Cf()[m.face[0]]) & n);
    for (int k = 0; k < 3; ++k)
    {
        m.face[1 + k] = nearestFace(point(nodes[3*k], nodes[3*k + 1], nodes[3*k + 2]), d);
    }
    faceMap_.insert(id, m);
    return *faceMap_.find(id);
}


bool Foam::XDEM::structureCoupling::receiveLoads(volVectorField& D, volScalarField* T)
{
    const scalar t = step_*cfg_.dt;
    std::vector<cpl::Block> sources;
    try
    {
        if (!endpoint_->receive_particles(step_, t, faces_))
        {
            Info<< "xdemSolidFoam: the DEM side has finished (BYE) at coupling step " << step_ << endl;
            return false;
        }
        const cpl::Layout& pl = endpoint_->particle_layout();
        const int cols = cpl::layout_columns(pl);
        const int cId = cpl::layout_offset(pl, "id", 1);
        const int cNodes = cpl::layout_offset(pl, "nodes", 9);
        std::vector<cpl::Block> dist(faces_.size());
        for (std::size_t r = 0; r < faces_.size(); ++r)
        {
            dist[r].rows = faces_[r].rows;
            dist[r].data.resize(faces_[r].rows);
            for (std::uint32_t i = 0; i < faces_[r].rows; ++i)
            {
                const double* row = &faces_[r].data[i*cols];
                const mappedFace& m = mapFace(label(row[cId]), row + cNodes);
                const scalar gap = max(m.distance, 0.0);
                if (gap > tolerance_)
                {
                    const point c = mesh_.boundary()[patchi_].Cf()[m.face[0]];
                    OStringStream os;
                    os  << "DEM face id " << label(row[cId]) << " (DEM rank " << label(r) << ") lies "
                        << gap << " m off the coupled patch " << mesh_.boundary()[patchi_].name()
                        << " (nearest patch face at " << c << "), more than distanceTolerance "
                        << tolerance_ << " m: the DEM mesh of fix xdem/structure must lie on the patch";
                    fail(endpoint_.get(), os.str());
                }
                dist[r].data[i] = gap;
            }
        }
        endpoint_->send_sample(step_, t, dist);
        endpoint_->receive_sources(step_, sources);
    }
    catch (const cpl::CouplingError& e)
    {
        fail(nullptr, e.what());
    }

    // Each DEM face's mean force and heat, whole, into the patch face nearest its centroid.
    const fvPatch& patch = mesh_.boundary()[patchi_];
    auto& traction = refCast<xdemTractionFvPatchVectorField>(D.boundaryFieldRef()[patchi_]);
    traction.traction() = Zero;
    scalarField heat(patch.size(), 0.0);
    const cpl::Layout& pl = endpoint_->particle_layout();
    const int cols = cpl::layout_columns(pl);
    const int cId = cpl::layout_offset(pl, "id", 1);
    const cpl::Layout& sl = endpoint_->source_layout();
    const int scols = cpl::layout_columns(sl);
    const int cF = cpl::layout_offset(sl, "F", 3);
    const int cQ = cpl::layout_offset(sl, "Q", 1);
    forceTotal_[0] = forceTotal_[1] = forceTotal_[2] = 0;
    heatTotal_ = 0;
    label nFaces = 0;
    for (std::size_t r = 0; r < sources.size(); ++r)
    {
        for (std::uint32_t i = 0; i < sources[r].rows; ++i)
        {
            const double* s = &sources[r].data[i*scols];
            const label f = faceMap_[label(faces_[r].data[i*cols + cId])].face[0];
            const vector F(s[cF], s[cF + 1], s[cF + 2]);
            traction.traction()[f] += F/patch.magSf()[f];
            heat[f] += s[cQ];
            for (int k = 0; k < 3; ++k) forceTotal_[k] += s[cF + k];
            heatTotal_ += s[cQ];
            ++nFaces;
        }
    }
    if (T)
    {
        refCast<xdemHeatFluxFvPatchScalarField>(T->boundaryFieldRef()[patchi_]).heatFlux() = heat/patch.magSf();
    }
    loadsFile_() << step_ << " " << t << " " << forceTotal_[0] << " " << forceTotal_[1] << " "
        << forceTotal_[2] << " " << heatTotal_ << " " << nFaces << nl;
    loadsFile_().flush();
    return true;
}


void Foam::XDEM::structureCoupling::sendMotion
(
    const volVectorField& D,
    const volVectorField& U,
    const volScalarField* T
)
{
    const fvPatch& patch = mesh_.boundary()[patchi_];
    const labelUList& cells = patch.faceCells();
    const vectorField& Cf = patch.Cf();
    const volTensorField gradD(fvc::grad(D));
    const volTensorField gradU(fvc::grad(U));
    tmp<volVectorField> gradT;
    if (T)
    {
        gradT = fvc::grad(*T);
    }
    const cpl::Layout& pl = endpoint_->particle_layout();
    const int cols = cpl::layout_columns(pl);
    const int cId = cpl::layout_offset(pl, "id", 1);
    const int cNodes = cpl::layout_offset(pl, "nodes", 9);
    const cpl::Layout& ul = cpl::structure_node_fields();
    const int ucols = cpl::layout_columns(ul);
    const int cD = cpl::layout_offset(ul, "D", 9);
    const int cU = cpl::layout_offset(ul, "U", 9);
    const int cT = cpl::layout_offset(ul, "T", 1);
    std::vector<cpl::Block> motion(faces_.size());
    for (std::size_t r = 0; r < faces_.size(); ++r)
    {
        motion[r].rows = faces_[r].rows;
        motion[r].data.assign(std::size_t(faces_[r].rows)*ucols, 0.0);
        for (std::uint32_t i = 0; i < faces_[r].rows; ++i)
        {
            const double* row = &faces_[r].data[i*cols];
            double* out = &motion[r].data[i*ucols];
            const mappedFace& m = faceMap_[label(row[cId])];
            point c(Zero);
            for (int k = 0; k < 3; ++k)
            {
                const point x(row[cNodes + 3*k], row[cNodes + 3*k + 1], row[cNodes + 3*k + 2]);
                c += x/3;
                const label f = m.face[1 + k];
                // Linear reconstruction from the patch face: exact for linear fields.
                const vector d = D.boundaryField()[patchi_][f] + ((x - Cf[f]) & gradD[cells[f]]);
                const vector u = U.boundaryField()[patchi_][f] + ((x - Cf[f]) & gradU[cells[f]]);
                for (int j = 0; j < 3; ++j)
                {
                    out[cD + 3*k + j] = d[j];
                    out[cU + 3*k + j] = u[j];
                }
            }
            if (T)
            {
                const label f = m.face[0];
                out[cT] = T->boundaryField()[patchi_][f] + ((c - Cf[f]) & gradT()[cells[f]]);
            }
        }
    }
    try
    {
        endpoint_->send_update(step_, step_*cfg_.dt, motion);
    }
    catch (const cpl::CouplingError& e)
    {
        fail(nullptr, e.what());
    }
    ++step_;
}


void Foam::XDEM::structureCoupling::finish()
{
    if (endpoint_)
    {
        endpoint_->finish();
    }
}
