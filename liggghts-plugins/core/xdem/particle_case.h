// SPDX-License-Identifier: GPL-3.0-or-later
// One particle case for every front end (fix xdem/conversion, xdem-particle): the keys of
// material, solver, mechanism, composition, conversion settings and surroundings (one
// table, see add_keys), ONE assembly of the solver and the initial composition (with the
// volume-fraction check), and ONE computation of the film coefficients (alpha, beta0, G)
// of a particle from the surroundings.  Front ends translate their syntax into keys.
#pragma once
#include "keywords.h"
#include "thermal_solver.h"
#include "transfer_correlations.h"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace xdem {

// Gas and radiation around the particles.  Loads are constants or variables (v_NAME),
// evaluated by the front end; constants are range-checked when the case is read.
struct Surroundings {
  LoadValue gas_temperature;        // K, T_inf
  LoadValue alpha;                  // W/(m2 K), given convective coefficient
  bool use_velocity = false;        // alpha (and beta0 with the resolved pore gas) from Ranz-Marshall
  LoadValue velocity[3];            // m/s, gas velocity (the particle's own velocity is subtracted)
  GasProperties gas;                // with use_velocity
  double bed_voidage = -1.0;        // < 0: single particle (f = 1)
  LoadValue radiation_temperature;  // K, black surroundings: G = sigma T^4
  LoadValue incident_radiation;     // W/m2, G
  LoadValue mass_transfer;          // m/s, beta0 given (resolved pore gas)
};

// Film coefficients of one particle at one moment.
struct Film {
  double alpha = 0.0;  // W/(m2 K)
  double beta = 0.0;   // m/s, beta0 of eq. 13 (used when ParticleCase::film_mass_transfer())
  double G = 0.0;      // W/m2, incident radiation
};

struct ParticleCase {
  Geometry geometry = Geometry::sphere;
  double initial_temperature = 0.0;
  ThermalMaterial material;
  bool density_given = false;  // else material.density = 1 (the fix takes each particle's rmass / volume)
  SolverSettings settings;
  // Grid: `cells` given = that many equal shells (and biot_lumped 0.1 unless given); else,
  // for inert particles, choose_grid() sets cells (and biot_lumped) for `accuracy` at the
  // Biot bound biot_max (given), else the front end's estimate, else kDefaultBiotMax;
  // one cell with `lumped always`.
  bool cells_given = false, biot_lumped_given = false;
  double accuracy = kDefaultAccuracy;
  std::optional<double> biot_max;
  // Conversion (empty mechanism: inert).
  std::string mechanism;
  bool char_conductivity_given = false;
  Polynomial char_conductivity;      // apparent char conductivity (presets; else the preset's)
  std::optional<double> char_yield;  // not given: the preset's default
  std::vector<std::pair<std::string, std::string>> mechanism_lines;  // (statement, origin for messages)
  std::vector<std::pair<std::string, double>> composition;           // NAME, kg/m3
  double moisture = 0.0;
  ConversionSettings conversion;
  std::vector<std::pair<std::string, double>> ambient_fractions;     // gas NAME, mass fraction
  Surroundings surroundings;

  bool converting() const { return !mechanism.empty(); }
  bool automatic_grid() const { return !cells_given && !converting(); }
  // Set the automatic grid (after geometry is set, before assemble); no-op with cells given.
  void choose_grid(std::optional<double> case_biot = std::nullopt);

  // The keys of a particle case (LIGGGHTS keyword names; JSON front ends map paths to them).
  static void add_keys(KeyTable& table);
  // Read the keys (ranges, needs, excludes already checked by the table).
  static ParticleCase from_keys(const KeyValues& values);

  // The solver of this case and the initial partial densities of the condensed species
  // (uniform over the cells).  Throws KeyError naming the key on inconsistent input.
  ThermalSolver assemble(std::vector<double>& initial_composition) const;

  // Film coefficients of a particle of radius R from the loads evaluated now: gas
  // temperature, alpha (if given), relative gas speed (with gas velocity), the radiation
  // value (radiation temperature or incident radiation, whichever is given) and beta0 (if given).
  Film film(const ThermalSolver& solver, double R, double gas_T, double alpha, double speed, double radiation,
            double beta) const;
  // Whether beta0 is passed to the solver (given, or Sherwood with gas velocity; else the
  // core's default Sh = 2 at the current radius).
  bool film_mass_transfer() const;

 private:
  std::vector<std::pair<std::string, std::string>> labels_;  // key -> label as given (messages)
  std::string noun_ = "keyword";
  std::string name(const std::string& key) const;
};

}  // namespace xdem
