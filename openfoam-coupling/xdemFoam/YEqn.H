// Gas composition: d(eps rho Y_k)/dt + div(phi Y_k) - div(eps rho D grad Y_k) = S_k
// (S_k the particles' release of species k, kg/(m^3 s)); the inert specie closes
// sum Y = 1. Solved before the energy with the final mass flux of the step.
if (inertIndex >= 0)
{
    PtrList<volScalarField>& Y = thermo.composition().Y();
    // rho D = muEff / Sc (turbulent and laminar alike: gradient diffusion)
    epsRhoD = voidage*(turbulence.valid() ? turbulence->muEff() : tmp<volScalarField>(mu))/schmidt;
    volScalarField Yt(0.0*Y[inertIndex]);
    forAll(Y, k)
    {
        if (k == inertIndex) continue;
        volScalarField& Yk = Y[k];
        fvScalarMatrix YEqn
        (
            fvm::ddt(voidage, rho, Yk) + fvm::div(phi, Yk, "div(phi,Yi)")
          - fvm::laplacian(epsRhoD, Yk)
         ==
            coupling.speciesSource(k)
          + coupling.reactionSource(k)
        );
        YEqn.solve(mesh.solver("Yi"));
        Yt += Yk;
    }
    Y[inertIndex] = scalar(1) - Yt;
    Y[inertIndex].correctBoundaryConditions();
}
