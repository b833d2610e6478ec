// SPDX-License-Identifier: GPL-3.0-or-later
// Fluid-particle drag laws for CFD-DEM coupling (paper eq. 26), engine-agnostic.
//
// Convention ("model A", the one xdemFoam solves): the drag force on particle i
// is the fluid force *without* the pressure-gradient (buoyancy) part, which the
// DEM side adds separately as -V_p grad(p). It is written as
//
//     F_d = K (u - v),      K >= 0  [N s/m = kg/s],
//
// with u the interstitial fluid velocity and v the particle velocity at the
// particle, eps the local voidage, d the particle diameter, rho and mu the gas
// density and dynamic viscosity. Every law returns K; the fluid receives -F_d.
// Reynolds numbers use the superficial slip, Re = eps rho |u - v| d / mu,
// except schiller_naumann (isolated sphere: Re = rho |u - v| d / mu).
// All laws are finite and continuous as |u - v| -> 0 (no 0/0).
#pragma once

#include <cstddef>
#include <string>

namespace xdem {

enum class DragLaw {
  SchillerNaumann,  // isolated sphere, no voidage correction
  WenYu,            // Wen & Yu (1966): Schiller-Naumann Cd times eps^-2.65
  Ergun,            // Ergun (1952) as a drag law (beta form of Gidaspow)
  Gidaspow,         // Gidaspow (1994): Ergun for eps < 0.8, Wen-Yu above
  GidaspowBlended,  // Huilin & Gidaspow (2003): Ergun and Wen-Yu blended smoothly around eps = 0.8
  DiFelice,         // Di Felice (1994): Dallavalle Cd times eps^-chi(Re)
  Beetstra,         // Beetstra, van der Hoef & Kuipers (2007), lattice-Boltzmann fit
  Tenneti           // Tenneti, Garg & Subramaniam (2011), PR-DNS fit
};

// Name as used in input files ("schiller_naumann", "wen_yu", "ergun", "gidaspow",
// "gidaspow_blended", "di_felice", "beetstra", "tenneti"). Returns false for an unknown name.
bool drag_law_from_name(const std::string& name, DragLaw& law);
const char* drag_law_name(DragLaw law);
// "schiller_naumann, wen_yu, ..." for error messages.
std::string drag_law_names();
// The law of a name given as `keyword`; an unknown name throws std::invalid_argument
// naming the keyword and the known laws (fix xdem/couple, the Python module).
DragLaw drag_law_of_keyword(const std::string& name, const std::string& keyword = "drag");

// Isolated-sphere drag coefficient of Schiller & Naumann (1933):
// 24/Re (1 + 0.15 Re^0.687) for Re < 1000, 0.44 above. Re must be > 0.
double schiller_naumann_cd(double reynolds);

// K of one particle (see the convention above). slip = |u - v| >= 0.
double drag_coefficient(DragLaw law, double diameter, double voidage, double slip,
                        double density, double viscosity);

// Batch form (structure of arrays, one law for the whole batch): K[i] for
// i < n. The law is chosen once outside the loop.
void drag_coefficients(DragLaw law, std::size_t n, const double* diameter,
                       const double* voidage, const double* slip, const double* density,
                       const double* viscosity, double* K);

}  // namespace xdem
