// SPDX-License-Identifier: GPL-3.0-or-later
// Stage P(h) of a converting particle: the pore gas (eq. 1-4, 13, 15).  Quasi-steady plug
// flow of the released gas with gas-phase reactions over each cell's residence time, or the
// resolved pore gas (pore_transport.h): continuity with storage, Darcy-Forchheimer,
// convection-diffusion, gas-phase and gas-solid reactions (inner surface, eq. 8), the
// Stefan-corrected film to the ambient composition.
#include "constants.h"
#include "pore_transport.h"
#include "thermal_solver.h"
#include "thermal_solver_impl.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace xdem {

void ThermalSolver::pore_gas(Particle& p, double* T, double* Y, double h, Work& w, Tally& tally) const {
  // Quasi-steady outward flow of the released gas through the pores (eq. 1 without the
  // storage term, convection-dominated eq. 3): the gas produced inside radius r passes
  // every shell outside r; in shell c its residence time is eps rho_g V / mdot
  // (ideal gas at the pore pressure), during which the gas-phase reactions act.
  const auto& sp = mechanism_.species();
  const auto& rx = mechanism_.reactions();
  const auto& gases = mechanism_.gases();
  const int ng = ngas(), ns = p.ns;
  double* F = w.flow.data();
  std::fill(F, F + ng, 0.0);
  // Pore pressure: uniform, or (permeability > 0) the steady Darcy profile of this step's
  // gas release (eq. 1 without storage, eq. 2 without Forchheimer, ideal gas of the mean
  // molar mass of the released gas, p = pressure at the surface).
  std::vector<double> pc;
  if (conversion_.permeability > 0.0) {
    std::vector<double> S(p.nc, 0.0);
    double m = 0.0, mol = 0.0;
    for (int c = 0; c < p.nc; ++c)
      for (int g = 0; g < ng; ++g) {
        const double q = w.gas_prod[c * ng + g];
        S[c] += q / (w.vol[c] * h);
        m += q;
        mol += q / sp[gases[g]].molar_mass;
      }
    if (m > 0.0) {
      std::vector<double> eps(p.nc), M(p.nc, m / mol);
      for (int c = 0; c < p.nc; ++c) eps[c] = porosity(Y + c * ns);
      PoreFlowModel model;
      model.permeability = conversion_.permeability;
      model.viscosity = conversion_.gas_viscosity;
      model.forchheimer = conversion_.forchheimer;
      pc = solve_pore_flow(int(geometry_), p.R, p.nc, S.data(), T, eps.data(), M.data(), nullptr, 0.0,
                           p.pressure, model).p;
      w.overpressure = std::max(w.overpressure, pc[0] - p.pressure);
    }
  }
  for (int c = 0; c < p.nc; ++c) {
    double Mtot = 0.0, moles = 0.0;
    for (int g = 0; g < ng; ++g) {
      F[g] += w.gas_prod[c * ng + g];
      Mtot += F[g];
      moles += F[g] / sp[gases[g]].molar_mass;
    }
    if (!(Mtot > 0.0)) continue;
    const double* y = Y + c * ns;
    const double eps = porosity(y);
    if (!(eps > 0.0)) continue;
    const double rho_g = (pc.empty() ? p.pressure : pc[c]) * (Mtot / moles) / (kGasConstant * T[c]);
    const double tau = eps * rho_g * w.vol[c] * h / Mtot;
    double de = 0.0, dg = 0.0;
    for (const auto& r : rx) {
      const int gi = mechanism_.gas_index(r.reactant);
      if (gi < 0 || !(F[gi] > 0.0)) continue;
      const double dm = -F[gi] * std::expm1(-r.rate_constant(T[c]) * tau);
      F[gi] -= dm;
      for (std::size_t m = 0; m < r.products.size(); ++m) F[mechanism_.gas_index(r.products[m])] += r.yields[m] * dm;
      de += dm * r.dh;
      dg += dm * mechanism_.gas_gain(r, T[c]);  // the gas changes species at T[c]
    }
    if (de != 0.0) {
      double* yc = Y + c * ns;
      const double e = cell_energy_density(yc, T[c]) - de / w.vol[c];
      T[c] = cell_temperature(yc, e, T[c]);
    }
    tally.q_reaction += de - dg;
    tally.h_out += dg;
  }
  for (int g = 0; g < ng; ++g) (*tally.gas)[g] += std::max(0.0, F[g]);
}

// ---- resolved pore gas (eq. 1-4, 13, 15) ------------------------------------------------------

double ThermalSolver::pore_diffusivity(double T) const {
  return conversion_.diffusivity * std::pow(T / 293.15, 1.75);
}

double ThermalSolver::default_mass_transfer(double R, double gas_T) const {
  return pore_diffusivity(std::max(gas_T, 1.0)) / R;
}

double ThermalSolver::ambient_components(const double* fractions, int n, double* Y) const {
  const int ng = ngas();
  double sum = 0.0, inv = 0.0;
  for (int g = 0; g < ng; ++g) sum += (Y[g] = fractions && g < n ? fractions[g] : 0.0);
  Y[ng] = std::max(0.0, 1.0 - sum);
  for (int i = 0; i <= ng; ++i)
    inv += Y[i] / (i < ng ? mechanism_.species()[mechanism_.gases()[i]].molar_mass : conversion_.ambient_molar_mass);
  return 1.0 / inv;
}

void ThermalSolver::setup_pore_ambient() {
  // The settings' ambient (fixed for the solver's life): new particles' pores, and every
  // particle without its own ambient (ThermalLoads::ambient_fractions).
  pore_ambient_.assign(ngas() + 1, 0.0);
  pore_ambient_molar_ = ambient_components(conversion_.ambient_fractions.data(),
                                           int(conversion_.ambient_fractions.size()), pore_ambient_.data());
}

void ThermalSolver::ambient_pore_gas(const double* T, const double* Y, int cells, double* P, const double* Yinf,
                                     double Minf, double pressure) const {
  const int npc = pore_components(), ns = ncondensed();
  for (int c = 0; c < cells; ++c) {
    const double eps = std::max(porosity(Y + c * ns), kMinPorosity);
    const double rho = pressure * Minf / (kGasConstant * T[c]);
    for (int i = 0; i < npc; ++i) P[c * npc + i] = eps * rho * Yinf[i];
  }
}

void ThermalSolver::initial_pore_gas(const double* T, const double* Y, double* P) const {
  if (pore_components())
    ambient_pore_gas(T, Y, settings_.cells, P, pore_ambient_.data(), pore_ambient_molar_, conversion_.pressure);
}

double ThermalSolver::pore_gas_mass(const double* P, double R, int gas) const {
  const int ng = ngas(), npc = pore_components();
  const double scale = ipow(R, int(geometry_)) * R;
  double m = 0.0;
  for (int c = 0; c < settings_.cells && npc; ++c)
    for (int g = 0; g < ng; ++g)
      if (gas < 0 || g == gas) m += unit_volume_[c] * P[c * npc + g];
  return scale * m;
}

double ThermalSolver::pore_damkohler(const double* T, const double* Y, double R, double T_hot) const {
  // Da = k_v R^2 / D_eff per cell, k_v the consumption rate per unit pore-gas concentration
  // and particle volume: k eps for a gas-phase reaction, nu A e^{-Ea/RT} s rho_s for a
  // gas-solid one; rates at max(T_cell, T_hot) (the particle heats towards it).  Da << 1:
  // the pore gas is uniform to O(Da) (effectiveness factor 1 - Da/15 for a sphere).
  const auto& rx = mechanism_.reactions();
  const int ns = ncondensed();
  double da = 0.0;
  for (int c = 0; c < settings_.cells; ++c) {
    const double eps = std::max(porosity(Y + c * ns), kMinPorosity);
    const double Tc = std::max(T[c], T_hot);
    const double Deff = pore_diffusivity(Tc) * eps / conversion_.tortuosity;
    for (const auto& r : rx) {
      double kv = 0.0;
      if (r.heterogeneous())
        kv = r.gas_ratio * r.rate_constant(Tc) * mechanism_.species()[r.reactant].surface_area *
             Y[c * ns + mechanism_.condensed_index(r.reactant)];
      else if (mechanism_.gas_index(r.reactant) >= 0)
        kv = r.rate_constant(Tc) * eps;
      da = std::max(da, kv * R * R / Deff);
    }
  }
  return da;
}

bool ThermalSolver::skip_pore_transport(const Particle& p, const double* T, const double* Y, double* P, Work& w,
                                       Tally& tally) const {
  const int ng = ngas(), npc = ng + 1, nc = p.nc;
  const double* Yinf = p.ambient;
  double produced = 0.0, held = 0.0;
  for (int i = 0; i < nc * ng; ++i) produced += w.step_gas[i];
  for (int c = 0; c < nc; ++c)
    for (int i = 0; i < npc; ++i) held += P[c * npc + i] * w.vol[c];
  if (!mechanism_.has_heterogeneous_reactions() && produced <= conversion_.pore_skip * held) {
    // Negligible release (less than pore_skip of the gas the pores hold): if the pores
    // already hold the ambient gas (mass fractions within pore_skip), skip the solve, let
    // the release leave directly and set the ambient equilibrium at the new T and
    // porosity; the (tiny) change of the mechanism gases held is booked as exchanged with
    // the surroundings, so the balances stay exact.
    double dev = 0.0;
    for (int c = 0; c < nc; ++c) {
      double tot = 0.0;
      for (int i = 0; i < npc; ++i) tot += P[c * npc + i];
      for (int i = 0; i < npc; ++i) dev = std::max(dev, tot > 0.0 ? std::fabs(P[c * npc + i] / tot - Yinf[i]) : 1.0);
    }
    if (dev <= conversion_.pore_skip) {
      for (int c = 0; c < nc; ++c)
        for (int g = 0; g < ng; ++g) (*tally.gas)[g] += P[c * npc + g] * w.vol[c] + w.step_gas[c * ng + g];
      ambient_pore_gas(T, Y, nc, P, p.ambient, p.ambient_molar, p.pressure);
      for (int c = 0; c < nc; ++c)
        for (int g = 0; g < ng; ++g) (*tally.gas)[g] -= P[c * npc + g] * w.vol[c];
      return true;
    }
  }
  return false;
}

void ThermalSolver::pore_transport(Particle& p, double* T, double* Y, double* P, double h, Work& w,
                                   Tally& tally) const {
  // One backward-Euler step of the pore gas after the condensed-phase step: the gas each
  // cell released during the step is the source; mechanism gases leave (or enter) through
  // the Stefan-corrected film towards the ambient composition.
  const auto& sp = mechanism_.species();
  const auto& gases = mechanism_.gases();
  const int ng = ngas(), npc = ng + 1, nc = p.nc, ns = p.ns, n = int(geometry_);
  const double factor = volume(1.0) / shell_volume(n, 0.0, 1.0);  // 4 pi, 2 pi or 1
  const double* Yinf = p.ambient;
  auto molar = [&](int i) { return i < ng ? sp[gases[i]].molar_mass : conversion_.ambient_molar_mass; };
  if (skip_pore_transport(p, T, Y, P, w, tally)) return;
  tally.pore = true;
  std::vector<double> eps(nc), M(nc), stor(nc), S(nc, 0.0), src(std::size_t(nc) * npc, 0.0), D(nc), pg(nc);
  for (int c = 0; c < nc; ++c) {
    eps[c] = std::max(porosity(Y + c * ns), kMinPorosity);
    double tot = 0.0, mol = 0.0;
    for (int i = 0; i < npc; ++i) {
      tot += P[c * npc + i];
      mol += P[c * npc + i] / molar(i);
    }
    M[c] = tot > 0.0 ? tot / mol : p.ambient_molar;  // lagged mixture molar mass
    stor[c] = tot;
    pg[c] = tot > 0.0 ? tot / eps[c] * kGasConstant * T[c] / M[c] : p.pressure;  // Newton start
    for (int g = 0; g < ng; ++g) {
      src[c * npc + g] = w.step_gas[c * ng + g] / (w.vol[c] * h);
      S[c] += src[c * npc + g];
    }
    D[c] = pore_diffusivity(T[c]) * eps[c] / conversion_.tortuosity;
  }
  PoreFlowModel model;
  model.permeability = conversion_.permeability;
  model.viscosity = conversion_.gas_viscosity;
  model.forchheimer = conversion_.forchheimer;
  // Without the storage term (pore_storage no) the pore gas is the steady state of the
  // step's release; the change of what the pores hold is booked as exchanged at the surface.
  const bool transient = conversion_.pore_storage;
  const double hs = transient ? h : 0.0, per = transient ? 1.0 : h;  // released: kg (transient) or kg/s (steady)
  std::vector<double> held_old(ng, 0.0);
  if (!transient)
    for (int c = 0; c < nc; ++c)
      for (int g = 0; g < ng; ++g) held_old[g] += P[c * npc + g] * w.vol[c];
  // Reactions in the pores, rates per cell at the step's midpoint (the gas they act on was
  // released during the step): k eps rho_g at the midpoint, divided by the end-state
  // eps rho_g the species solver multiplies with.
  const auto& rx = mechanism_.reactions();
  std::vector<std::vector<double>> kc;
  std::vector<PoreGasReaction> prx;
  std::vector<int> rx_index;
  for (std::size_t j = 0; j < rx.size(); ++j) {
    const bool het = rx[j].heterogeneous();
    const int gi = mechanism_.gas_index(het ? rx[j].gas_reactant : rx[j].reactant);
    if (gi < 0) continue;
    kc.emplace_back(nc, 0.0);
    if (!het)
      for (int c = 0; c < nc; ++c) {
        const double Tm = 0.5 * (T[c] + w.T_step0[c]), em = 0.5 * (eps[c] + w.eps_step0[c]);
        kc.back()[c] = rx[j].rate_constant(Tm) * (em / eps[c]) * (T[c] / Tm);
      }
    PoreGasReaction r;
    r.reactant = gi;
    for (std::size_t q = 0; q < rx[j].products.size(); ++q) {
      r.products.push_back(mechanism_.gas_index(rx[j].products[q]));
      r.yields.push_back(rx[j].yields[q]);
    }
    prx.push_back(r);
    rx_index.push_back(int(j));
  }
  for (std::size_t j = 0; j < prx.size(); ++j) prx[j].k = kc[j].data();
  // Gas-solid reactions (eq. 8: inner surface S = surface_area rho_s): over the step the solid
  // loses dm_s = rho_s (1 - exp(-a c h)) per volume (exact for a pore concentration c held
  // fixed; a = k(T) surface_area), always less than it has.  That mass enters the pore gas
  // as an explicit source of the products (and of continuity); the gas reactant is consumed
  // implicitly (positive for any step) at the rate that matches nu dm_s at c.  c is iterated
  // to the end-of-step concentration, which makes the stoichiometry exact.
  std::vector<double> P0(P, P + std::size_t(nc) * npc), S0(S), src0(src), dms(std::size_t(rx.size()) * nc, 0.0);
  std::vector<double> cstar(std::size_t(rx.size()) * nc, 0.0);
  const bool het = mechanism_.has_heterogeneous_reactions();
  for (std::size_t q = 0; q < prx.size(); ++q)
    if (rx[rx_index[q]].heterogeneous())
      for (int c = 0; c < nc; ++c) cstar[q * nc + c] = P0[c * npc + prx[q].reactant] / eps[c];
  PoreFlow flow;
  PoreSpeciesResult res;
  for (int pass = 0; pass < (het ? 20 : 1); ++pass) {
    if (het) {
      S = S0;
      src = src0;
      for (std::size_t q = 0; q < prx.size(); ++q) {
        const Reaction& r = rx[rx_index[q]];
        if (!r.heterogeneous()) continue;
        const int cs = mechanism_.condensed_index(r.reactant);
        for (int c = 0; c < nc; ++c) {
          const double Tm = 0.5 * (T[c] + w.T_step0[c]);
          const double rho_s = Y[c * ns + cs], cg = cstar[q * nc + c];
          const double a = r.rate_constant(Tm) * sp[r.reactant].surface_area;  // m^3/(kg s)
          const double z = a * cg * h;
          const double frac = z > 1e-9 ? -std::expm1(-z) : z;       // share of the solid consumed
          const double per_c = z > 1e-9 ? frac / cg : a * h;          // frac / c (finite as c -> 0)
          const double m = rho_s * frac / h;                          // kg/(m^3 s) of solid
          dms[q * nc + c] = m;
          kc[q][c] = r.gas_ratio * rho_s * per_c / (h * eps[c]);      // gas sink k eps c = nu m at c
          S[c] += m;
          for (std::size_t k = 0; k < prx[q].products.size(); ++k) src[c * npc + prx[q].products[k]] += prx[q].yields[k] * m;
        }
      }
      std::copy(P0.begin(), P0.end(), P);
    }
    flow = solve_pore_flow(n, p.R, nc, S.data(), T, eps.data(), M.data(), transient ? stor.data() : nullptr, hs,
                           p.pressure, model, pg.data());
    res = transport_pore_species(n, p.R, nc, npc, P, src.data(), eps.data(), flow, D.data(), p.beta0, Yinf, hs,
                                 prx);
    if (!het) break;
    double change = 0.0;
    for (std::size_t q = 0; q < prx.size(); ++q)
      if (rx[rx_index[q]].heterogeneous())
        for (int c = 0; c < nc; ++c) {
          const double cn = P[c * npc + prx[q].reactant] / eps[c], co = cstar[q * nc + c];
          change = std::max(change, std::fabs(cn - co) / std::max(std::max(cn, co), 1e-300));
          cstar[q * nc + c] = cn;
        }
    if (change < 1e-10) break;
  }
  for (int c = 0; c < nc; ++c) w.overpressure = std::max(w.overpressure, flow.p[c] - p.pressure);
  for (int g = 0; g < ng; ++g) (*tally.gas)[g] += res.released[g] * factor * per;
  if (!transient)
    for (int c = 0; c < nc; ++c)
      for (int g = 0; g < ng; ++g) held_old[g] -= P[c * npc + g] * w.vol[c];
  for (int g = 0; g < ng && !transient; ++g) (*tally.gas)[g] += held_old[g];
  book_pore_heats(p, T, Y, h, w, tally, rx_index, dms, res.converted, factor, per);
}

void ThermalSolver::book_pore_heats(const Particle& p, double* T, double* Y, double h, const Work& w, Tally& tally,
                                    const std::vector<int>& rx_index, const std::vector<double>& dms,
                                    const std::vector<double>& converted, double factor, double per) const {
  const auto& rx = mechanism_.reactions();
  const int nc = p.nc, ns = p.ns;
  // Heats go to the cell's condensed phase (gas c_p neglected in the cell, eq. 9); a gas-solid
  // reaction also takes its solid's sensible energy (as volume reactions); the gas's enthalpy
  // change at the cell temperature is booked as carried by the gas (as everywhere).
  for (std::size_t q = 0; q < rx_index.size(); ++q) {
    const Reaction& r = rx[rx_index[q]];
    for (int c = 0; c < nc; ++c) {
      double* yc = Y + c * ns;
      const double e0 = cell_energy_density(yc, T[c]);
      if (r.heterogeneous()) {
        const int cs = mechanism_.condensed_index(r.reactant);
        const double m = dms[q * nc + c] * h;  // kg/m^3 of solid consumed
        if (!(m > 0.0)) continue;
        const double sens = mechanism_.condensed_release(r, T[c]), gain = mechanism_.gas_gain(r, T[c]);
        yc[cs] = std::max(0.0, yc[cs] - m);
        tally.q_reaction += m * w.vol[c] * (r.dh + sens - gain);
        tally.h_out += m * w.vol[c] * gain;
        T[c] = cell_temperature(yc, e0 - m * (r.dh + sens), T[c]);
      } else {
        const double dm = converted[q * nc + c] * factor * per;
        if (dm == 0.0) continue;
        const double gain = mechanism_.gas_gain(r, T[c]);  // the gas changes species at T[c]
        T[c] = cell_temperature(yc, e0 - dm * r.dh / w.vol[c], T[c]);
        tally.q_reaction += dm * (r.dh - gain);
        tally.h_out += dm * gain;
      }
    }
  }
}

}  // namespace xdem
