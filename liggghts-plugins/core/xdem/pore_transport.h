// SPDX-License-Identifier: GPL-3.0-or-later
// Gas transport in the pores of a 1-D particle (paper eq. 1-4, 13, 15), finite volumes on
// the same N equal shells as the thermal solver (slab n = 0, cylinder 1, sphere 2).  All
// volumes, areas and flows are per geometry factor (sphere: divide by 4 pi, cylinder by
// 2 pi per unit length, slab per unit area): shell volume (b^(n+1) - a^(n+1))/(n+1), face r^n.
//
//  * solve_pore_flow: continuity (eq. 1, with the storage term d(eps rho_g)/dt when h > 0)
//    and momentum (eq. 2 without its acceleration term: Darcy + Forchheimer) for an ideal
//    gas rho_g = p M/(R_g T); p(R) = p_s.  Newton on the cell pressures (tridiagonal).
//    Permeability 0 = infinitely permeable: uniform p.  The face mass flows are then taken
//    from the continuity balance itself, so mass closes to round-off whatever the Newton
//    tolerance.
//  * transport_pore_species: conservation of every gas component (eq. 3) with those flows,
//    Fickian diffusion of mass fractions with the effective diffusivity (eq. 4),
//    first-order gas-phase reactions, and the mass-transfer BC (eq. 13) with the Stefan
//    correction (eq. 15).  Exponential fitting: the diffusive conductance of every face
//    (and of the film) is Stefan-corrected by the face's own mass flow, g* = G/(exp(G/g) - 1),
//    which is exact for 1-D steady convection-diffusion, positive for either flow direction
//    and turns into upwinding as the cell Peclet number grows.  Backward Euler: an M-matrix
//    per component, so mass fractions stay in [0, 1] for any step, sum to 1 to round-off,
//    and every component's mass (inside + through the surface + reacted) closes to round-off.
// Doc: liggghts-plugins/doc/mechanism.md ("Pore gas").
#pragma once
#include <vector>

namespace xdem {

// Volume of the shell [a, b] per geometry factor.
double shell_volume(int geometry, double a, double b);

// Momentum closure of the pore gas (eq. 2): -dp/dr = mu/K u + C rho_g u |u|.
struct PoreFlowModel {
  double permeability = 0.0;  // m^2; 0 = uniform pressure
  double viscosity = 3e-5;    // Pa s
  double forchheimer = 0.0;   // 1/m (C of eq. 2)
};

struct PoreFlow {
  std::vector<double> p;    // Pa, per cell
  std::vector<double> rho;  // kg/m^3 of pore gas, per cell (ideal gas at p, T, M)
  std::vector<double> G;    // kg/s per geometry factor through faces 0..N (outward > 0; G[0] = 0)
};

// S: gas production per cell (kg/(m^3 s) of particle volume); T (K), eps, M (kg/mol) per
// cell at the new time; storage_old: eps rho_g per cell at the old time (kg/m^3 of particle),
// nullptr or h <= 0 for the steady problem (no storage).  p_guess (optional) starts Newton.
// Throws std::runtime_error if Newton does not converge (never NaN).
PoreFlow solve_pore_flow(int geometry, double R, int N, const double* S, const double* T, const double* eps,
                         const double* M, const double* storage_old, double h, double p_s,
                         const PoreFlowModel& model, const double* p_guess = nullptr);

// A first-order gas-phase reaction in the pores: rate k eps rho_g Y_reactant kg/(m^3 s).
struct PoreGasReaction {
  int reactant = -1;
  std::vector<int> products;
  std::vector<double> yields;  // sum 1
  const double* k = nullptr;   // 1/s per cell
};

struct PoreSpeciesResult {
  std::vector<double> released;   // kg per geometry factor through the surface over h, per component (< 0: inflow)
  std::vector<double> converted;  // kg per geometry factor converted by reaction j in cell c: [j * N + c]
};

// One backward-Euler step h of nc gas components.  m (N x nc, cell-major) holds the partial
// densities eps rho_g Y (kg/m^3 of particle) at the old time and returns them at the new
// time; s (N x nc) the production (kg/(m^3 s)), summing per cell to the S given to
// solve_pore_flow; flow from solve_pore_flow with the same h.  D_eff per cell (m^2/s,
// eq. 4); beta0 (m/s) the film coefficient without blowing, Y_inf (nc) the ambient mass
// fractions (sum 1).  h <= 0: steady state.  Reactions must be ordered so that a reactant
// comes before its products (checked).
PoreSpeciesResult transport_pore_species(int geometry, double R, int N, int nc, double* m, const double* s,
                                         const double* eps, const PoreFlow& flow, const double* D_eff,
                                         double beta0, const double* Y_inf, double h,
                                         const std::vector<PoreGasReaction>& reactions);

}  // namespace xdem
