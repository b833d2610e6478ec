// SPDX-License-Identifier: GPL-3.0-or-later
#include "particle_case.h"

#include "constants.h"

#include <cmath>
#include <cstdio>

namespace xdem {

namespace {
std::string rounded(double v) {  // 4 significant digits for messages
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}
}  // namespace

void ParticleCase::add_keys(KeyTable& t) {
  using K = KeyKind;
  // Particle and solver.
  t.add("initial_temperature", K::number, "K").above(0).must().described("uniform initial temperature");
  t.add("specific_heat", K::property, "J/(kg K)").must().described("specific heat of the condensed phases");
  t.add("conductivity", K::property, "W/(m K)").described("apparent conductivity of the whole particle");
  t.add("skeleton_conductivity", K::property, "W/(m K)").described("conductivity of the solid skeleton (eq. 10-11)");
  t.exactly_one("conductivity", "skeleton_conductivity");
  t.add("char_conductivity", K::property, "W/(m K)").described("apparent char conductivity (presets)");
  t.add("density", K::number, "kg/m3").above(0).described("apparent (dry) particle density");
  t.add("porosity", K::number).at_least(0).below(1);
  t.add("pore_gas_conductivity", K::property, "W/(m K)").choices = {"air"};  // default: air lambda_g(T)
  t.add("pore_diameter", K::number, "m").at_least(0);
  t.add("emissivity", K::number).fraction();
  t.add("cells", K::integer).at_least(1).at_most(100000).described("equal radial shells; default: from accuracy");
  t.add("accuracy", K::number).above(0).at_most(0.1).preset(kDefaultAccuracy).exclude("cells")
      .described("error of centre, mean and surface temperature / span aimed at by the automatic grid");
  t.add("biot_max", K::number).at_least(0).exclude("cells").described("largest Biot number the automatic grid serves");
  t.add("scheme", K::choice).preset("trbdf2").choices = {"trbdf2", "euler"};
  t.add("time_step", K::number, "s").at_least(0);
  t.add("tolerance", K::number, "K").above(0).preset(0.01);
  t.add("lumped", K::choice).preset("auto").choices = {"auto", "never", "always", "no=never", "yes=always"};
  t.add("biot_lumped", K::number).at_least(0).described("lumped below; default 0.1 with cells, else from accuracy");
  t.add("max_substeps", K::integer).at_least(1).at_most(1e9).preset(100000);
  // Surroundings.
  t.add("gas_temperature", K::load, "K").above(0).must().described("ambient gas temperature");
  t.add("heat_transfer_coefficient", K::load, "W/(m2 K)").at_least(0);
  auto& u = t.add("gas_velocity", K::loads, "m/s");
  u.count = 3;
  for (const char* g : {"gas_conductivity", "gas_viscosity", "gas_density", "gas_prandtl"}) {
    u.need(g);
    t.add(g, K::number, std::string(g) == "gas_conductivity" ? "W/(m K)" : std::string(g) == "gas_viscosity" ? "Pa s"
                        : std::string(g) == "gas_density" ? "kg/m3" : "")
        .above(0)
        .need("gas_velocity");
  }
  t.exactly_one("heat_transfer_coefficient", "gas_velocity");
  t.add("bed_voidage", K::number).above(0).at_most(1).need("gas_velocity");
  t.add("radiation_temperature", K::load, "K").at_least(0).exclude("incident_radiation");
  t.add("incident_radiation", K::load, "W/m2").at_least(0);
  // Conversion.
  t.add("mechanism", K::text).described("a preset (kung, balci, gronli, drying, none) or a mechanism file");
  t.add("char_yield", K::number).at_least(0).below(1).need("mechanism");
  t.add("mechanism_line", K::text).repeat().need("mechanism");
  t.add("composition", K::named, "kg/m3").at_least(0).repeat().need("mechanism");
  t.add("moisture", K::number).at_least(0).below(1).need("mechanism");
  t.add("species_tolerance", K::number).above(0).preset(1e-3).need("mechanism");
  t.add("stefan_correction", K::yes_no).preset(1).need("mechanism");
  t.add("pore_gas", K::choice).preset("quasi_steady").need("mechanism").choices = {"quasi_steady", "resolved", "off",
                                                                                  "yes=quasi_steady", "no=off"};
  t.add("pore_pressure", K::number, "Pa").above(0).preset(kAtmosphere).need("mechanism");
  t.add("pore_permeability", K::number, "m2").at_least(0).need("mechanism");
  t.add("pore_viscosity", K::number, "Pa s").above(0).preset(3e-5).need("mechanism");
  t.add("pore_forchheimer", K::number, "1/m").at_least(0).need("mechanism");
  t.add("min_radius", K::number, "m").at_least(0).preset(1e-6).need("mechanism");
  // Resolved pore gas only.
  for (auto* k : {&t.add("pore_diffusivity", K::number, "m2/s").above(0).preset(2e-5),
                  &t.add("pore_tortuosity", K::number).at_least(1).preset(1),
                  &t.add("pore_skip", K::number).at_least(0).preset(1e-6),
                  &t.add("ambient_molar_mass", K::number, "kg/mol").above(0).preset(0.02897),
                  &t.add("ambient_mass_fraction", K::named).fraction().repeat(),
                  &t.add("mass_transfer_coefficient", K::load, "m/s").at_least(0),
                  &t.add("pore_storage", K::yes_no).preset(1)})
    k->need("mechanism").need("pore_gas=resolved");
}

ParticleCase ParticleCase::from_keys(const KeyValues& v) {
  ParticleCase c;
  c.noun_ = v.table().noun();
  for (const auto& k : v.table().keys()) c.labels_.emplace_back(k.name, v.label(k.name));
  c.initial_temperature = v.number("initial_temperature");
  ThermalMaterial& m = c.material;
  m.specific_heat = v.property("specific_heat");
  if (v.has("skeleton_conductivity")) {
    m.conductivity = v.property("skeleton_conductivity");
    m.conductivity_basis = ConductivityBasis::skeleton;
  } else {
    m.conductivity = v.property("conductivity");
  }
  if (v.has("pore_gas_conductivity") && !v.is_word("pore_gas_conductivity", "air"))
    m.gas_conductivity = v.property("pore_gas_conductivity");
  c.char_conductivity_given = v.has("char_conductivity");
  if (c.char_conductivity_given) c.char_conductivity = v.property("char_conductivity");
  c.density_given = v.has("density");
  m.density = c.density_given ? v.number("density") : 1.0;
  m.porosity = v.number("porosity");
  m.pore_diameter = v.number("pore_diameter");
  m.emissivity = v.number("emissivity");
  SolverSettings& s = c.settings;
  c.cells_given = v.has("cells");
  s.cells = c.cells_given ? int(v.integer("cells")) : 10;
  c.accuracy = v.number("accuracy");
  if (v.has("biot_max")) c.biot_max = v.number("biot_max");
  s.scheme = parse_time_scheme(v.word("scheme"));
  s.time_step = v.number("time_step");
  s.tolerance = v.number("tolerance");
  s.lumped = parse_lumped_mode(v.word("lumped"));
  c.biot_lumped_given = v.has("biot_lumped");
  s.biot_lumped = c.biot_lumped_given ? v.number("biot_lumped") : 0.1;
  s.max_substeps = int(v.integer("max_substeps"));

  Surroundings& a = c.surroundings;
  a.gas_temperature = v.load("gas_temperature");
  a.alpha = v.load("heat_transfer_coefficient");
  a.use_velocity = v.has("gas_velocity");
  for (int d = 0; d < 3; ++d) a.velocity[d] = v.load("gas_velocity", d);
  a.gas.conductivity = v.number("gas_conductivity");
  a.gas.viscosity = v.number("gas_viscosity");
  a.gas.density = v.number("gas_density");
  a.gas.prandtl = v.number("gas_prandtl");
  a.bed_voidage = v.has("bed_voidage") ? v.number("bed_voidage") : -1.0;
  a.radiation_temperature = v.load("radiation_temperature");
  a.incident_radiation = v.load("incident_radiation");
  a.mass_transfer = v.load("mass_transfer_coefficient");

  c.mechanism = v.word("mechanism");
  if (v.has("char_yield")) c.char_yield = v.number("char_yield");
  const auto lines = v.words("mechanism_line");
  for (std::size_t k = 0; k < lines.size(); ++k)
    c.mechanism_lines.emplace_back(lines[k], v.label("mechanism_line") + " " + std::to_string(k + 1));
  c.composition = v.named("composition");
  c.moisture = v.number("moisture");
  ConversionSettings& cv = c.conversion;
  cv.species_tolerance = v.number("species_tolerance");
  cv.stefan_correction = v.flag("stefan_correction");
  cv.pore_gas = parse_pore_gas(v.word("pore_gas"));
  cv.pressure = v.number("pore_pressure");
  cv.permeability = v.number("pore_permeability");
  cv.gas_viscosity = v.number("pore_viscosity");
  cv.forchheimer = v.number("pore_forchheimer");
  cv.min_radius = v.number("min_radius");
  cv.diffusivity = v.number("pore_diffusivity");
  cv.tortuosity = v.number("pore_tortuosity");
  cv.pore_skip = v.number("pore_skip");
  cv.ambient_molar_mass = v.number("ambient_molar_mass");
  cv.pore_storage = v.flag("pore_storage");
  c.ambient_fractions = v.named("ambient_mass_fraction");
  return c;
}

void ParticleCase::choose_grid(std::optional<double> case_biot) {
  // Converting particles keep 10 equal shells: their resolution is set by the reaction
  // front crossing the whole radius, not by the conduction boundary layer (mechanism.md).
  if (!automatic_grid()) return;
  const double Bi = biot_max ? *biot_max : case_biot ? *case_biot : kDefaultBiotMax;
  // Always lumped: nothing is resolved, one cell holds the particle.
  settings.cells = settings.lumped == LumpedMode::always ? 1 : cells_for_accuracy(geometry, accuracy, Bi);
  if (!biot_lumped_given) settings.biot_lumped = biot_lumped_for_accuracy(accuracy);
}

std::string ParticleCase::name(const std::string& key) const {
  for (const auto& l : labels_)
    if (l.first == key) return "'" + l.second + "'";
  return "'" + key + "'";
}

ThermalSolver ParticleCase::assemble(std::vector<double>& initial) const {
  initial.clear();
  try {
    material.validate("");
  } catch (const std::invalid_argument& e) {  // "FIELD must be ...": name the key as given
    const std::string msg = e.what(), field = msg.substr(0, msg.find(' '));
    throw KeyError(noun_ + " " + name(field == "gas_conductivity" ? "pore_gas_conductivity" : field) +
                   msg.substr(field.size()));
  }
  if (char_conductivity_given && !(converting() && Mechanism::is_preset(mechanism)))
    throw KeyError(noun_ + " " + name("char_conductivity") + " needs a preset " + name("mechanism") +
                   " (kung, balci, gronli, drying, none); a mechanism file gives the char's skeleton conductivity itself");
  if (!converting()) return ThermalSolver(geometry, material, settings);

  const bool preset = Mechanism::is_preset(mechanism);
  if (!density_given && (preset || composition.empty()))
    throw KeyError(preset ? "a preset mechanism needs " + name("density") +
                                " (kg/m3, dry apparent density of the wood)"
                          : name("mechanism") + " needs " + name("density") + " (kg/m3, of 'wood' in new particles) or " +
                                name("composition") + " NAME RHO (initial partial densities)");
  Mechanism mech;
  try {
    mech = Mechanism::from_spec(mechanism, char_yield);
    if (preset) mech.adopt_material(material, initial_temperature, char_conductivity_given ? &char_conductivity : nullptr);
    for (const auto& l : mechanism_lines) mech.amend(l.first, l.second);
  } catch (const std::invalid_argument& e) {
    throw KeyError(name("mechanism") + ": " + e.what());
  }
  const auto& sp = mech.species();
  // Initial partial densities: 'wood' at the density, or the given composition; water on top.
  initial.assign(mech.condensed().size(), 0.0);
  if (composition.empty()) {
    const int wood = mech.find("wood");
    if (wood < 0 || mech.condensed_index(wood) < 0)
      throw KeyError("the mechanism has no condensed species 'wood' to put at " + name("density") + ": give " +
                     name("composition") + " NAME RHO");
    initial[mech.condensed_index(wood)] = material.density;
  }
  for (const auto& cp : composition) {
    const int s = mech.find(cp.first);
    if (s < 0 || mech.condensed_index(s) < 0)
      throw KeyError(name("composition") + ": '" + cp.first + "' is not a condensed species of the mechanism");
    initial[mech.condensed_index(s)] = cp.second;
  }
  double dry = 0.0;
  for (double y : initial) dry += y;
  if (!(dry > 0.0)) throw KeyError(name("composition") + ": the particle density must be > 0 (kg/m3)");
  if (moisture > 0.0) {
    if (!mech.drying().enabled()) throw KeyError(name("moisture") + " needs a mechanism with drying");
    initial[mech.condensed_index(mech.drying().liquid)] += moisture / (1.0 - moisture) * dry;
  }
  // Liquid above its boiling point cannot be held: drying would book its latent heat at the
  // boiling point and leave the liquid's superheat in the solid (found by the stability sweep:
  // +339 K above the initial temperature with 87 % moisture at 940 K).
  if (mech.drying().enabled()) {
    const Drying& d = mech.drying();
    if (initial[mech.condensed_index(d.liquid)] > 0.0 && initial_temperature > d.boiling_temperature)
      throw KeyError(name("initial_temperature") + " = " + rounded(initial_temperature) + " K is above the boiling " +
                     "temperature " + rounded(d.boiling_temperature) + " K of the liquid '" + sp[d.liquid].name +
                     "' the particle starts with (" + name("moisture") + " or " + name("composition") +
                     "): start at or below it, or without the liquid");
  }
  // Volume fractions rho_i / intrinsic density_i of the condensed species must leave pores (>= 0).
  double eta = 0.0, total = 0.0;
  std::string parts;
  for (std::size_t c = 0; c < initial.size(); ++c) {
    const Species& s = sp[mech.condensed()[c]];
    const double f = initial[c] / s.density;
    eta += f;
    total += initial[c];
    if (initial[c] > 0.0) parts += (parts.empty() ? "" : ", ") + s.name + " " + rounded(initial[c]) + "/" +
                                   rounded(s.density) + " = " + rounded(f);
  }
  if (eta > 1.0 + 1e-12)
    throw KeyError("the initial composition (" + name("density") + ", " + name("composition") + ", " +
                   name("moisture") + ") gives condensed volume fractions (partial / intrinsic density: " + parts +
                   ") summing to " + rounded(eta) + " > 1 (a " + rounded(total) +
                   " kg/m3 particle); lower them or raise the intrinsic densities (species NAME density ...)");
  ConversionSettings cv = conversion;
  if (!ambient_fractions.empty()) {
    cv.ambient_fractions.assign(mech.gases().size(), 0.0);
    for (const auto& a : ambient_fractions) {
      const int s = mech.find(a.first);
      if (s < 0 || mech.gas_index(s) < 0)
        throw KeyError(name("ambient_mass_fraction") + ": '" + a.first + "' is not a gas species of the mechanism");
      cv.ambient_fractions[mech.gas_index(s)] = a.second;
    }
  }
  try {
    return ThermalSolver(geometry, material, settings, mech, cv);
  } catch (const std::invalid_argument& e) {
    throw KeyError(e.what());
  }
}

bool ParticleCase::film_mass_transfer() const {
  return converting() && conversion.pore_gas == PoreGas::resolved &&
         (surroundings.mass_transfer.given || surroundings.use_velocity);
}

Film ParticleCase::film(const ThermalSolver& solver, double R, double gas_T, double alpha, double speed,
                        double radiation, double beta) const {
  const Surroundings& a = surroundings;
  Film f;
  f.alpha = a.use_velocity ? heat_transfer_coefficient(R, speed, a.gas, a.bed_voidage) : alpha;
  f.G = a.radiation_temperature.given ? kStefanBoltzmann * radiation * radiation * radiation * radiation : radiation;
  if (a.mass_transfer.given) f.beta = beta;
  else if (film_mass_transfer())  // Ranz-Marshall Sherwood with the pore gas diffusivity at T_inf
    f.beta = mass_transfer_coefficient(R, speed, a.gas, solver.pore_diffusivity(gas_T), a.bed_voidage);
  return f;
}

}  // namespace xdem
