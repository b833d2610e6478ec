// SPDX-License-Identifier: GPL-3.0-or-later
// xdem-particle: one particle in a prescribed gas, on the same core as the LIGGGHTS fix
// (like a TGA / single-particle experiment).  See liggghts-plugins/doc/xdem-particle.md.
#include "xdem/constants.h"
#include "xdem/output_file.h"
#include "xdem/particle_case.h"

#include <nlohmann/json.hpp>

#ifdef XDEM_HAVE_HDF5
#include <hdf5.h>
#endif

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <sstream>
#include <string>
#include <vector>

using nlohmann::json;

namespace {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The JSON layout (doc/xdem-particle.md) mapped onto the keys of the particle case
// (xdem::ParticleCase::add_keys) and of this program; all checks are the key table's.
const char* const kObjects[] = {"material", "ambient", "ambient.gas", "heat_sources", "solver", "conversion"};
const std::pair<const char*, const char*> kPaths[] = {
    {"geometry", "geometry"}, {"radius", "radius"}, {"cells", "cells"},
    {"initial_temperature", "initial_temperature"}, {"end_time", "end_time"}, {"output_interval", "output_interval"},
    {"material.density", "density"}, {"material.specific_heat", "specific_heat"},
    {"material.conductivity", "conductivity"}, {"material.skeleton_conductivity", "skeleton_conductivity"},
    {"material.porosity", "porosity"},
    {"material.gas_conductivity", "pore_gas_conductivity"}, {"material.pore_diameter", "pore_diameter"},
    {"material.emissivity", "emissivity"},
    {"ambient.temperature", "gas_temperature"}, {"ambient.heat_transfer_coefficient", "heat_transfer_coefficient"},
    {"ambient.velocity", "gas_velocity"}, {"ambient.gas.conductivity", "gas_conductivity"},
    {"ambient.gas.viscosity", "gas_viscosity"}, {"ambient.gas.density", "gas_density"},
    {"ambient.gas.prandtl", "gas_prandtl"}, {"ambient.bed_voidage", "bed_voidage"},
    {"ambient.radiation_temperature", "radiation_temperature"}, {"ambient.incident_radiation", "incident_radiation"},
    {"heat_sources.surface_flux", "surface_flux"}, {"heat_sources.volumetric", "volumetric"},
    {"solver.accuracy", "accuracy"}, {"solver.biot_max", "biot_max"}, {"solver.scheme", "scheme"}, {"solver.time_step", "time_step"}, {"solver.tolerance", "tolerance"},
    {"solver.lumped", "lumped"}, {"solver.biot_lumped", "biot_lumped"}, {"solver.max_substeps", "max_substeps"},
    {"conversion.mechanism", "mechanism"}, {"conversion.char_yield", "char_yield"},
    {"conversion.char_conductivity", "char_conductivity"},
    {"conversion.statements", "mechanism_line"}, {"conversion.composition", "composition"},
    {"conversion.moisture", "moisture"}, {"conversion.species_tolerance", "species_tolerance"},
    {"conversion.stefan_correction", "stefan_correction"}, {"conversion.pore_gas", "pore_gas"},
    {"conversion.pressure", "pore_pressure"}, {"conversion.min_radius", "min_radius"},
    {"conversion.permeability", "pore_permeability"}, {"conversion.gas_viscosity", "pore_viscosity"},
    {"conversion.forchheimer", "pore_forchheimer"}, {"conversion.diffusivity", "pore_diffusivity"},
    {"conversion.tortuosity", "pore_tortuosity"}, {"conversion.ambient_molar_mass", "ambient_molar_mass"},
    {"conversion.ambient_mass_fractions", "ambient_mass_fraction"},
    {"conversion.mass_transfer_coefficient", "mass_transfer_coefficient"}, {"conversion.pore_skip", "pore_skip"},
    {"conversion.pore_storage", "pore_storage"}};

void case_keys(xdem::KeyTable& t) {
  using K = xdem::KeyKind;
  xdem::ParticleCase::add_keys(t);
  t["density"].must();
  t["gas_velocity"].at_least(0);  // ambient.velocity: the relative speed (y, z = 0)
  t.add("geometry", K::choice).preset("sphere").choices = {"slab", "cylinder", "sphere"};
  t.add("radius", K::number, "m").above(0).must();
  t.add("end_time", K::number, "s").above(0).must();
  t.add("output_interval", K::number, "s").above(0).described("default end_time/100");
  t.add("surface_flux", K::number, "W/m2");
  t.add("volumetric", K::number, "W/m3");
  for (const auto& p : kPaths) t.label(p.second, p.first);
  t.yes_no_text = "true or false";
}

// The words of one JSON value for a key of the given kind.
std::vector<std::string> json_words(const json& v, const xdem::KeySpec& k) {
  std::vector<std::string> w;
  if (v.is_boolean()) w = {v.get<bool>() ? "yes" : "no"};
  else if (v.is_number_integer()) w = {std::to_string(v.get<long long>())};
  else if (v.is_number()) w = {xdem::number_text(v.get<double>())};
  else if (v.is_string()) w = {v.get<std::string>()};
  else if (k.kind == xdem::KeyKind::property && v.is_array() && !v.empty()) {
    w = {"poly", std::to_string(v.size())};
    for (const auto& e : v) w.push_back(e.is_number() ? xdem::number_text(e.get<double>()) : e.dump());
  } else {
    w = {v.dump()};
  }
  if (k.kind == xdem::KeyKind::loads) w.resize(std::size_t(k.count), "0");  // ambient.velocity: speed along x
  return w;
}

// Walk the JSON object at prefix into key entries (unknown keys refused).
void json_entries(const json& obj, const std::string& prefix, const xdem::KeyTable& t,
                  std::vector<xdem::KeyEntry>& out) {
  if (!obj.is_object()) throw InputError("'" + (prefix.empty() ? "the case" : prefix) + "' must be a JSON object");
  auto full = [&](const std::string& k) { return prefix.empty() ? k : prefix + "." + k; };
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (!it.key().empty() && it.key()[0] == '_') continue;  // "_comment" and the like
    const std::string path = full(it.key());
    bool object = false;
    for (const char* o : kObjects) object = object || path == o;
    if (object) {
      json_entries(it.value(), path, t, out);
      continue;
    }
    const char* key = nullptr;
    for (const auto& p : kPaths)
      if (path == p.first) key = p.second;
    if (!key) {
      std::string allowed;
      for (const auto& p : kPaths) {
        const std::string s = p.first;
        if (s.compare(0, prefix.size() + (prefix.empty() ? 0 : 1), prefix.empty() ? "" : prefix + ".") == 0 &&
            s.find('.', prefix.size() + (prefix.empty() ? 0 : 1)) == std::string::npos)
          allowed += (allowed.empty() ? "" : ", ") + s.substr(prefix.size() + (prefix.empty() ? 0 : 1));
      }
      for (const char* o : kObjects) {
        const std::string s = o;
        if (s.find('.') == (prefix.empty() ? std::string::npos : prefix.size()) && s.compare(0, prefix.size(), prefix) == 0)
          allowed += ", " + s.substr(prefix.empty() ? 0 : prefix.size() + 1);
      }
      throw InputError("unknown key '" + path + "'; allowed: " + allowed);
    }
    const xdem::KeySpec& k = *t.find(key);
    const json& v = it.value();
    if (k.kind == xdem::KeyKind::named) {  // {name: value}
      if (!v.is_object()) throw InputError("'" + path + "' must be an object {species: value}");
      for (auto e = v.begin(); e != v.end(); ++e) {
        std::vector<std::string> w = json_words(e.value(), k);
        w.insert(w.begin(), e.key());
        out.push_back({key, w, path + "." + e.key()});
      }
    } else if (k.repeatable) {  // [word, ...]
      if (!v.is_array()) throw InputError("'" + path + "' must be a list of strings");
      for (std::size_t n = 0; n < v.size(); ++n)
        out.push_back({key, json_words(v[n], k), path + "[" + std::to_string(n + 1) + "]"});
    } else {
      out.push_back({key, json_words(v, k), path});
    }
  }
  if (prefix == "conversion" && !obj.contains("mechanism"))
    throw InputError("missing required key 'conversion.mechanism'");
}

// Parse the case file; a value the parser cannot take (e.g. 1e999) is reported with its key.
json parse_case_file(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError("cannot open case file '" + file + "'");
  std::vector<std::string> where;
  auto track = [&](int depth, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::key && depth >= 1) {
      where.resize(std::size_t(depth));
      where[std::size_t(depth) - 1] = parsed.get<std::string>();
    }
    return true;
  };
  try {
    return json::parse(in, track);
  } catch (const json::exception& e) {
    std::string at;
    for (const auto& w : where) at += (at.empty() ? "" : ".") + w;
    throw InputError("case file '" + file + "' is not valid JSON" + (at.empty() ? "" : " (at key '" + at + "')") +
                     ": " + e.what());
  }
}

struct Case {
  xdem::ParticleCase particle;
  double radius = 0.0;
  double surface_flux = 0.0, volumetric = 0.0;
  double end_time = 0.0, output_interval = 0.0;
};

Case read_case(const json& j, const xdem::KeyTable& t) {
  std::vector<xdem::KeyEntry> entries;
  json_entries(j, "", t, entries);
  const xdem::KeyValues v = t.read(entries);
  Case c;
  c.particle = xdem::ParticleCase::from_keys(v);
  c.particle.geometry = xdem::parse_geometry(v.word("geometry"));
  const xdem::Surroundings& a = c.particle.surroundings;
  for (const char* k : {"gas_temperature", "heat_transfer_coefficient", "radiation_temperature", "incident_radiation",
                        "mass_transfer_coefficient", "gas_velocity"})
    if (v.load(k).variable_valued())
      throw InputError("'" + v.label(k) + "' = 'v_" + v.load(k).variable + "': xdem-particle has no variables; give a number");
  (void)a;
  c.radius = v.number("radius");
  c.surface_flux = v.number("surface_flux");
  c.volumetric = v.number("volumetric");
  c.end_time = v.number("end_time");
  c.output_interval = v.has("output_interval") ? v.number("output_interval") : c.end_time / 100.0;
  if (c.end_time / c.output_interval > 1e7) throw InputError("'output_interval' gives more than 1e7 output rows");
  return c;
}

void usage() {
  std::cerr << "usage: xdem-particle --case CASE.json --output OUT.csv [--h5 OUT.h5] [--summary SUMMARY.json] [--quiet]\n"
               "       xdem-particle --mechanism PRESET|FILE   (print the mechanism in its text format)\n";
}

#ifdef XDEM_HAVE_HDF5
void write_h5(const std::string& file, const std::vector<double>& times, const std::vector<double>& profiles,
              const std::vector<double>& r, const std::vector<double>& Ts,
              const std::vector<std::string>& species_names = {}, const std::vector<double>& species = {},
              const std::vector<double>& outer_radius = {}, const std::vector<std::string>& pore_names = {},
              const std::vector<double>& pore = {}) {
  hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) throw std::runtime_error("cannot create HDF5 file '" + file + "'");
  auto put = [&](const char* name, const std::vector<double>& v, int rank, const hsize_t* dims) {
    hid_t sp = H5Screate_simple(rank, dims, nullptr);
    hid_t ds = H5Dcreate2(f, name, H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(ds);
    H5Sclose(sp);
  };
  hsize_t nt = times.size(), nr = r.size();
  hsize_t d2[2] = {nt, nr};
  put("time", times, 1, &nt);
  put("radius", r, 1, &nr);
  put("temperature", profiles, 2, d2);
  put("surface_temperature", Ts, 1, &nt);
  // Converting particles: the particle radius at each time (it shrinks with surface
  // reactions; the cell centres at time t are radius/R0 * 'radius').
  if (!outer_radius.empty()) put("outer_radius", outer_radius, 1, &nt);
  // group/<name>: nt x N per component, from values stored cell-major per time.
  auto group = [&](const std::string& gname, const std::vector<std::string>& names, const std::vector<double>& v) {
    if (names.empty()) return;
    hid_t g = H5Gcreate2(f, gname.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
    const std::size_t ns = names.size();
    std::vector<double> one(nt * nr);
    for (std::size_t s = 0; s < ns; ++s) {
      for (std::size_t t = 0; t < nt; ++t)
        for (std::size_t i = 0; i < nr; ++i) one[t * nr + i] = v[(t * nr + i) * ns + s];
      put((gname + "/" + names[s]).c_str(), one, 2, d2);
    }
  };
  group("species", species_names, species);  // partial densities, kg/m3
  group("pore_gas", pore_names, pore);       // resolved pore gas: mass fractions
  if (H5Fclose(f) < 0) throw std::runtime_error("error writing HDF5 file '" + file + "'");
}
#endif

}  // namespace

int main(int argc, char** argv) {
  std::string case_file, out_file, h5_file, summary_file, mechanism_spec;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string& dst) {
      if (i + 1 >= argc) {
        std::cerr << "xdem-particle: ERROR: option " << a << " needs a value\n";
        usage();
        std::exit(2);
      }
      dst = argv[++i];
    };
    if (a == "--case") value(case_file);
    else if (a == "--output") value(out_file);
    else if (a == "--h5") value(h5_file);
    else if (a == "--summary") value(summary_file);
    else if (a == "--quiet") quiet = true;
    else if (a == "--mechanism") value(mechanism_spec);
    else if (a == "-h" || a == "--help") { usage(); return 0; }
    else {
      std::cerr << "xdem-particle: ERROR: unknown option '" << a << "'\n";
      usage();
      return 2;
    }
  }
  if (!mechanism_spec.empty()) {
    try {
      std::cout << xdem::Mechanism::from_spec(mechanism_spec).text();
      return 0;
    } catch (const std::exception& e) {
      std::cerr << "xdem-particle: ERROR: " << e.what() << "\n";
      return 2;
    }
  }
  if (case_file.empty() || out_file.empty()) {
    std::cerr << "xdem-particle: ERROR: --case and --output are required\n";
    usage();
    return 2;
  }
#ifndef XDEM_HAVE_HDF5
  if (!h5_file.empty()) {
    std::cerr << "xdem-particle: ERROR: --h5 given but this build has no HDF5\n";
    return 2;
  }
#endif
  // Outputs are written as NAME.part and renamed when complete; a failed or
  // interrupted run leaves neither a partial nor a stale-looking file behind.
  xdem::remove_partial_outputs_on_signals();
  std::unique_ptr<xdem::OutputFile> out, h5, sum;
  try {
    if (!h5_file.empty() && xdem::same_output_path(h5_file, out_file))
      throw InputError("--h5 '" + h5_file + "' is the same file as --output");
    if (!summary_file.empty() && xdem::same_output_path(summary_file, out_file))
      throw InputError("--summary '" + summary_file + "' is the same file as --output");
    if (!summary_file.empty() && !h5_file.empty() && xdem::same_output_path(summary_file, h5_file))
      throw InputError("--summary '" + summary_file + "' is the same file as --h5");
    out.reset(new xdem::OutputFile(out_file, "--output"));
    if (!h5_file.empty()) h5.reset(new xdem::OutputFile(h5_file, "--h5"));
    if (!summary_file.empty()) sum.reset(new xdem::OutputFile(summary_file, "--summary"));
    xdem::KeyTable table("key");
    case_keys(table);
    Case c = read_case(parse_case_file(case_file), table);
    std::optional<double> case_biot;
    if (c.particle.automatic_grid() && !c.particle.biot_max) {
      // The grid for this particle's own Biot number: the largest over the temperatures it
      // will see (conductivity and linearised radiation depend on T), from the initial film.
      std::vector<double> unused;
      const xdem::ThermalSolver probe = c.particle.assemble(unused);
      const xdem::Surroundings& a = c.particle.surroundings;
      const double rad = a.radiation_temperature.given ? a.radiation_temperature.value : a.incident_radiation.value;
      const xdem::Film f = c.particle.film(probe, c.radius, a.gas_temperature.value, a.alpha.value,
                                           std::fabs(a.velocity[0].value), rad, a.mass_transfer.value);
      double Bi = 0.0;
      for (double T : {c.particle.initial_temperature, a.gas_temperature.value,
                       a.radiation_temperature.given ? a.radiation_temperature.value : 0.0})
        if (T > 0.0) Bi = std::max(Bi, probe.biot(T, c.radius, f.alpha));
      case_biot = Bi;
    }
    c.particle.choose_grid(case_biot);
    const xdem::ParticleCase& pc = c.particle;
    std::vector<double> composition;
    const xdem::ThermalSolver solver = pc.assemble(composition);
    const bool converting = pc.converting();
    const int N = pc.settings.cells;
    std::vector<double> T(N, pc.initial_temperature);
    const int ns = solver.ncondensed(), ng = solver.ngas();
    std::vector<double> Y;
    for (int i = 0; i < N; ++i) Y.insert(Y.end(), composition.begin(), composition.end());
    double blowing = 0.0;
    double R = c.radius, rho = pc.material.density, hint = 0.0;
    const double A = solver.area(R), V = solver.volume(R);
    const double Psurf = c.surface_flux * A, Pvol = c.volumetric * V;
    // Constant surroundings; the film coefficients follow the radius (one place: ParticleCase::film).
    const xdem::Surroundings& sur = pc.surroundings;
    const double gas_T = sur.gas_temperature.value;
    const double radiation = sur.radiation_temperature.given ? sur.radiation_temperature.value : sur.incident_radiation.value;
    xdem::Film film;
    auto update_film = [&]() {
      film = pc.film(solver, R, gas_T, sur.alpha.value, std::fabs(sur.velocity[0].value), radiation, sur.mass_transfer.value);
    };
    update_film();
    const double alpha0 = film.alpha;
    xdem::ThermalLoads loads;
    loads.gas_temperature = &gas_T;
    loads.alpha = &film.alpha;
    loads.incident_radiation = &film.G;
    loads.surface_power = &Psurf;
    loads.volume_power = &Pvol;
    xdem::ParticleState st;
    st.T = T.data();
    st.radius = &R;
    st.density = &rho;
    st.step_hint = &hint;
    std::vector<double> pore(std::size_t(N) * solver.pore_components(), 0.0);
    if (converting) {
      st.species = Y.data();
      st.blowing = &blowing;
      if (solver.pore_components()) {
        solver.initial_pore_gas(T.data(), Y.data(), pore.data());
        st.pore = pore.data();
        if (pc.film_mass_transfer()) loads.mass_transfer = &film.beta;
      }
    }
    std::vector<double> gas(ng, 0.0), gas_total(ng, 0.0);
    double hrel = 0.0, qreac = 0.0, m_now = 0.0, Hrel = 0.0, Qreac = 0.0;
    int pore_steps = 0;
    long pore_total = 0;
    xdem::ConversionExchange cx;
    cx.gas_released = gas.data();
    cx.enthalpy_released = &hrel;
    cx.q_reaction = &qreac;
    cx.mass = &m_now;
    cx.pore_gas_steps = &pore_steps;
    cx.radius = &R;  // shrinking particles: the radius follows (surface reactions)
    double dp_now = 0.0, dp_max = 0.0;
    cx.overpressure = &dp_now;
    double pore_mass = 0.0;
    cx.pore_gas_mass = &pore_mass;
    double qc, qr, qs, qv, Ts, bi;
    int lumped, sub;
    xdem::ThermalExchange ex;
    ex.q_convection = &qc;
    ex.q_radiation = &qr;
    ex.q_surface = &qs;
    ex.q_volume = &qv;
    ex.T_surface = &Ts;
    ex.biot = &bi;
    ex.lumped = &lumped;
    ex.substeps = &sub;

    std::FILE* f = std::fopen(out->partial().c_str(), "w");
    if (!f) throw InputError("cannot write output file '" + out->partial() + "': " + std::strerror(errno));
    std::fprintf(f, "time,T_surface,T_center,T_mean,mass,energy,Q_convection,Q_radiation,Q_surface,Q_volume,substeps,lumped,biot");
    const auto& mech = solver.mechanism();
    for (int s = 0; s < ns; ++s) std::fprintf(f, ",m_%s", mech.species()[mech.condensed()[s]].name.c_str());
    for (int g = 0; g < ng; ++g) std::fprintf(f, ",released_%s", mech.species()[mech.gases()[g]].name.c_str());
    if (converting) std::fprintf(f, ",Q_reaction,H_released,release_rate,pore_gas_steps,radius,pore_gas_mass");
    for (int g = 0; g < ng && solver.pore_components(); ++g)
      std::fprintf(f, ",held_%s", mech.species()[mech.gases()[g]].name.c_str());
    std::fprintf(f, "\n");
    double last_t = 0.0, last_released = 0.0;
    double Qc = 0, Qr = 0, Qs = 0, Qv = 0;
    long steps = 0;
    std::vector<double> h5_t, h5_T, h5_Ts, h5_Y, h5_R, h5_P;
    auto row = [&](double t) {
      if (!converting) {
        std::fprintf(f, "%.10g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g,%ld,%d,%.6g\n", t, Ts,
                     solver.center_temperature(T.data()), solver.mean_temperature(T.data()), rho * V,
                     solver.energy(T.data(), R, rho), Qc, Qr, Qs, Qv, steps, lumped, bi);
      } else {
        std::fprintf(f, "%.10g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g,%ld,%d,%.6g", t, Ts,
                     solver.center_temperature(T.data()), solver.mean_temperature(T.data()), solver.mass(Y.data(), R),
                     solver.energy(T.data(), Y.data(), R), Qc, Qr, Qs, Qv, steps, lumped, bi);
        for (int s = 0; s < ns; ++s) std::fprintf(f, ",%.15g", solver.species_mass(Y.data(), R, s));
        double released = 0.0;
        for (int g = 0; g < ng; ++g) {
          std::fprintf(f, ",%.15g", gas_total[g]);
          released += gas_total[g];
        }
        const double rate = t > last_t ? (released - last_released) / (t - last_t) : 0.0;
        std::fprintf(f, ",%.15g,%.15g,%.10g,%ld,%.15g,%.15g", Qreac, Hrel, rate, pore_total, R,
                     solver.pore_components() ? solver.pore_gas_mass(pore.data(), R) : 0.0);
        for (int g = 0; g < ng && solver.pore_components(); ++g) std::fprintf(f, ",%.15g", solver.pore_gas_mass(pore.data(), R, g));
        std::fprintf(f, "\n");
        last_t = t;
        last_released = released;
      }
      if (!h5_file.empty()) {
        h5_t.push_back(t);
        h5_T.insert(h5_T.end(), T.begin(), T.end());
        h5_Y.insert(h5_Y.end(), Y.begin(), Y.end());
        const int npc = solver.pore_components();
        for (int i = 0; i < N * (npc ? 1 : 0); ++i) {  // pore gas mass fractions per cell
          double tot = 0.0;
          for (int q = 0; q < npc; ++q) tot += pore[i * npc + q];
          for (int q = 0; q < npc; ++q) h5_P.push_back(tot > 0.0 ? pore[i * npc + q] / tot : 0.0);
        }
        h5_Ts.push_back(Ts);
        h5_R.push_back(R);
      }
    };
    solver.advance(1, 0.0, st, loads, ex, cx);  // Bi and the lumped decision at t = 0
    Ts = pc.initial_temperature;            // uniform initial state, surface included
    row(0.0);
    const long nout = long(std::ceil(c.end_time / c.output_interval * (1.0 - 1e-12)));
    double cpu = 0.0;
    double t = 0.0;
    for (long k = 1; k <= nout; ++k) {
      const double t_next = (k == nout) ? c.end_time : k * c.output_interval;
      update_film();
      const auto t0 = std::chrono::steady_clock::now();
      try {
        solver.advance(1, t_next - t, st, loads, ex, cx);
      } catch (const xdem::ParticleError& e) {  // the core names the cause; the time is ours
        std::ostringstream os;
        os << e.what() << " [time " << t + e.time << " s, in the output interval " << t << " ... "
           << t_next << " s]";
        if (e.step_budget) os << "; max_substeps counts per output_interval: a shorter output_interval helps";
        throw std::runtime_error(os.str());
      }
      cpu += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      Qc += qc; Qr += qr; Qs += qs; Qv += qv;
      if (converting) {
        for (int g = 0; g < ng; ++g) gas_total[g] += gas[g];
        Hrel += hrel;
        Qreac += qreac;
        pore_total += pore_steps;
        dp_max = std::max(dp_max, dp_now);
      }
      steps += sub;
      t = t_next;
      row(t);
    }
    if (std::fclose(f) != 0) throw std::runtime_error("error writing '" + out_file + "'");
#ifdef XDEM_HAVE_HDF5
    if (!h5_file.empty()) {
      std::vector<double> r(N);
      for (int i = 0; i < N; ++i) r[i] = (i + 0.5) * R / N;
      std::vector<std::string> names;
      for (int s = 0; s < ns; ++s) names.push_back(solver.mechanism().species()[solver.mechanism().condensed()[s]].name);
      std::vector<std::string> pore_names;
      for (int g = 0; g < ng && solver.pore_components(); ++g)
        pore_names.push_back(solver.mechanism().species()[solver.mechanism().gases()[g]].name);
      if (solver.pore_components()) pore_names.push_back("carrier");
      write_h5(h5->partial(), h5_t, h5_T, r, h5_Ts, names, h5_Y, converting ? h5_R : std::vector<double>(),
               pore_names, h5_P);
    }
#endif
    json summary = {{"cpu_time_s", cpu},
                    {"steps", steps},
                    {"cells", N},
                    {"geometry", xdem::to_string(pc.geometry)},
                    {"scheme", xdem::to_string(pc.settings.scheme)},
                    {"alpha", alpha0},
                    {"biot_final", bi},
                    {"lumped_final", lumped},
                    {"T_surface_final", Ts},
                    {"T_mean_final", solver.mean_temperature(T.data())}};
    if (converting) {
      summary["mechanism"] = solver.mechanism().summary();
      summary["pore_gas_steps"] = pore_total;
      summary["pore_overpressure_max"] = dp_max;
      summary["pore_gas"] = xdem::to_string(pc.conversion.pore_gas);
      summary["mass_final"] = solver.mass(Y.data(), R);
      json rel = json::object();
      for (int g = 0; g < ng; ++g) rel[solver.mechanism().species()[solver.mechanism().gases()[g]].name] = gas_total[g];
      summary["released"] = rel;
    }
    if (sum) {
      std::ofstream s(sum->partial());
      s << summary.dump(2) << "\n";
      s.close();
      if (!s) throw std::runtime_error("cannot write summary file '" + sum->partial() + "'");
    }
    // All outputs complete: publish them.
    out->commit();
    if (h5) h5->commit();
    if (sum) sum->commit();
    if (!quiet)
      std::cout << "xdem-particle: " << xdem::to_string(pc.geometry) << ", " << N << " cells, "
                << xdem::to_string(pc.settings.scheme) << ", alpha = " << alpha0 << " W/(m2 K), " << steps
                << " internal steps, " << cpu << " s CPU; wrote " << out_file << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "xdem-particle: ERROR: " << e.what() << "\n";
    return 2;
  }
}
