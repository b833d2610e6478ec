// Momentum predictor: model A with implicit particle drag.
volScalarField epsMu("epsMu", voidage*mu);
rhogSf = fvc::interpolate(rho)*(g & mesh.Sf());

tmp<fvVectorMatrix> tUEqn
(
    fvm::ddt(voidage, rho, U)
  + fvm::div(phi, U)
  + (
        turbulence.valid()
      ? turbulence->divDevRhoReff(U)    // -div(eps rho nuEff (grad U + grad U^T - 2/3 div U I))
      : tmp<fvVectorMatrix>(-fvm::laplacian(epsMu, U) - fvc::div(epsMu*dev2(T(fvc::grad(U)))))
    )
 ==
    coupling.momentumSource(U)
);
fvVectorMatrix& UEqn = tUEqn.ref();

UEqn.relax();

if (pimple.momentumPredictor())
{
    solve
    (
        UEqn
     ==
        voidage*(rho*g - fvc::grad(p))
    );
}
