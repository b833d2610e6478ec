/*---------------------------------------------------------------------------*\
    xdemFoam - XDEM CFD-DEM coupling solver for OpenFOAM v1912
    SPDX-License-Identifier: GPL-3.0-or-later

Application
    xdemFoam

Description
    Gas flow through and around DEM particles, coupled to LIGGGHTS
    (fix xdem/couple) through the XDEM coupler in the staggered scheme of
    the XDEM paper (fig. 1): per fluid step the DEM side sends its particles,
    the fluid returns voidage and fluid state at the particles, the DEM side
    returns exchange coefficients, the fluid advances one step with the
    particle drag implicit, and returns the new state for the next
    `every` DEM steps.

    Locally averaged Navier-Stokes, "model A" (pressure shared by both
    phases; the particle feels -V_p grad p separately, the fluid the drag):

        d(eps rho U)/dt + div(eps rho U U) - div(eps tau)
            = -eps grad p + eps rho g - Ksp U - Fexp
        d(eps rho)/dt + div(eps rho U) = 0

    and, with energy on (constant cp and kappa), the gas temperature

        cp (d(eps rho T)/dt + div(eps rho U T)) - div(eps kappa grad T)
            = -Hsp T + Hexp

    with Hsp = sum_i w_ic alphaA_i / V_c implicit and Hexp = sum_i w_ic
    alphaA_i Tp_i / V_c explicit (alphaA from the DEM side's correlation).

    with U the interstitial velocity, eps the voidage from the particles,
    Ksp the implicit drag coefficient per volume and Fexp the explicit
    remainder. Low-Mach variable-density form: rho comes from a density
    model (constant or ideal gas at a fixed thermodynamic pressure), not
    from p; p is the pressure including the hydrostatic part.

    Doc: openfoam-coupling/doc/xdemFoam.md.

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "pimpleControl.H"
#include "fixedFluxPressureFvPatchScalarField.H"
#include "constrainHbyA.H"
#include "particleCoupling.H"
#include "densityModel.H"

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "XDEM CFD-DEM solver: voidage-weighted (model A) low-Mach flow with"
        " implicit particle drag, coupled to LIGGGHTS fix xdem/couple."
    );

    #include "addCheckCaseOptions.H"
    #include "setRootCaseLists.H"
    #include "createTime.H"

    // Until the coupling is up, a fatal error (a rejected dictionary, a missing
    // field, ...) is caught here and told to the DEM side, which would otherwise
    // wait for its whole coupling timeout; afterwards errors end as usual.
    FatalError.throwExceptions();
    FatalIOError.throwExceptions();
    try
    {
    #include "createMesh.H"

    pimpleControl pimple(mesh);

    #include "readGravitationalAcceleration.H"
    #include "createFields.H"

    XDEM::particleCoupling coupling(mesh, voidage);
    // Conduction coefficient eps kappa (registered: the energy balance reads it).
    volScalarField epsKappa
    (
        IOobject("epsKappa", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
        voidage*kappa
    );
    if (energy)
    {
        coupling.setEnergy(Tptr(), Cp.value(), kappa.value());
    }
    FatalError.dontThrowExceptions();
    FatalIOError.dontThrowExceptions();
    coupling.connect();

    Info<< "\nStarting time loop\n" << endl;

    label couplingSteps = 0;
    scalar cumulativeContErr = 0;
    double tSolve = 0;

    // Function objects (probes, ...) as in Time::run(), which this loop does
    // not use: the DEM side, not endTime, decides when the run ends.
    runTime.functionObjects().start();

    while (coupling.receiveParticles())
    {
        ++runTime;
        Info<< "Time = " << runTime.timeName() << nl << endl;

        coupling.mapParticles();
        density->correct(rho);
        epsRho = voidage*rho;
        epsRho.oldTime() == voidage.oldTime()*rho.oldTime();
        coupling.sendSample(U, p, rho, mu);
        coupling.receiveSources();

        const double t0 = xdemWallSeconds();
        while (pimple.loop())
        {
            #include "UEqn.H"
            while (pimple.correct())
            {
                #include "pEqn.H"
            }
        }
        if (energy)
        {
            #include "TEqn.H"
        }
        tSolve += xdemWallSeconds() - t0;

        coupling.sendUpdate(U, p);
        ++couplingSteps;

        runTime.write();
        if (runTime.writeTime()) coupling.writeState();
        runTime.functionObjects().execute();
        runTime.printExecutionTime(Info);
    }

    Info<< "xdemFoam: the DEM side finished after " << couplingSteps
        << " coupling steps at t = " << runTime.value() << " s" << endl;
    runTime.writeNow();
    coupling.writeState();
    runTime.functionObjects().end();
    coupling.finish();
    coupling.report();
    Info<< "    fluid solve (this rank): " << tSolve << " s" << nl << endl;
    Info<< "End\n" << endl;
    }
    catch (const Foam::error& err)
    {
        FatalError.dontThrowExceptions();
        FatalIOError.dontThrowExceptions();
        Perr<< nl << err << nl << endl;
        XDEM::particleCoupling::refuseDemSide(runTime, err.message());
        Perr<< "\nxdemFoam: stopped at start-up\n" << endl;
        if (Pstream::parRun())
        {
            // Wait for rank 0 to finish telling the DEM side: the first rank to
            // exit takes the whole CFD job down.
            label done = 1;
            reduce(done, sumOp<label>());
            Pstream::exit(1);
        }
        return 1;
    }
    return 0;
}
