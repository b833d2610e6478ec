// SPDX-License-Identifier: GPL-3.0-or-later
// Private to the particle core: per-particle view and scratch of ThermalSolver::advance,
// shared by thermal_solver.cpp (conduction) and conversion.cpp (reactions, drying, pore gas).
#pragma once
#include "thermal_solver.h"

#include <vector>

namespace xdem {

// Per-particle view used inside advance().
struct ThermalSolver::Particle {
  double R, Rn, rho;  // radius, R^n (face-area scale)
  double Tg, alpha, G, Psurf, Pvol;
  bool lumped;
  int nc;             // 1 when lumped, cells otherwise
  double area, vtot;  // outer surface and volume
  double Ts_guess;    // linearisation point of surface radiation
  bool linear = false;          // one linear solve per stage
  const double* mix = nullptr;  // converting particles: condensed partial densities, ns per cell
  int ns = 0;
  const double* cell_sink = nullptr;   // converting particles: extra power into each cell, W (drying sink)
  const double* err_weight = nullptr;  // converting particles: per-cell error weights (nullptr = 1)
  double rho_scale = 1.0, cap_scale = 1.0;  // converting particles: error scales of the advance
  double* pore = nullptr;  // resolved pore gas: partial densities, pore_components() per cell
  double beta0 = 0.0;      // resolved pore gas: film mass-transfer coefficient (m/s)
};

// Scratch arrays, sized once per advance() call.
struct ThermalSolver::Work {
  explicit Work(int n)
      : vol(n), lam(n), K(n + 1), m(n), b(n), c(n), d(n), E0(n), rhs1(n), rhs2(n), F0(n), Fg(n),
        Ta(n), Tg(n) {}
  std::vector<double> vol, lam, K, m, b, c, d, E0, rhs1, rhs2, F0, Fg, Ta, Tg;
  // Converting particles (sized in advance_converting).
  std::vector<double> y_save, T_save, gas_prod, flow, tally_gas, mat, ya, yb, ra, rb, rc, weight, sink, cell_y0, cell_gas;
  // Resolved pore gas: production per cell and gas of the step, scratch.
  std::vector<double> step_gas, pore_save, pore_new, T_step0, eps_step0;
  double KN = 0.0;
  double overpressure = 0.0;  // converting particles: largest Darcy overpressure of the advance (Pa)
  bool conductances_valid = false;  // constant properties: computed once per particle
};

}  // namespace xdem
