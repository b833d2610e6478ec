// SPDX-License-Identifier: GPL-3.0-or-later
// Python module `xdem`: the particle core (liggghts-plugins/core/xdem) for NumPy.  A thin
// adapter like the fix: keywords go through the core's key table (its messages become
// ValueError), the case through ParticleCase, the physics through ThermalSolver; nothing
// is computed here.  See liggghts-plugins/doc/python-module.md.
#include "xdem/contact_conduction.h"
#include "xdem/drag_laws.h"
#include "xdem/keywords.h"
#include "xdem/particle_case.h"
#include "xdem/transfer_correlations.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

namespace {

// Words of a keyword string, LIGGGHTS style: blanks separate, "..." or '...' hold one word.
std::vector<std::string> split_words(const std::string& text) {
  std::vector<std::string> w;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    if (i >= text.size()) break;
    if (text[i] == '"' || text[i] == '\'') {
      const std::size_t end = text.find(text[i], i + 1);
      if (end == std::string::npos) throw xdem::KeyError("unterminated quote in the keywords: " + text.substr(i));
      w.push_back(text.substr(i + 1, end - i - 1));
      i = end + 1;
    } else {
      const std::size_t start = i;
      while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i]))) ++i;
      w.push_back(text.substr(start, i - start));
    }
  }
  return w;
}

std::string word_of(const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "yes" : "no";
  if (py::isinstance<py::int_>(v)) return std::to_string(v.cast<long long>());
  if (py::isinstance<py::float_>(v)) return xdem::number_text(v.cast<double>());
  return py::str(v).cast<std::string>();
}

// The words of one value: a text keyword (file name, mechanism statement) takes a string as
// one word; other keywords split it ("poly 2 0.1 1e-4", "1 0 0").
std::vector<std::string> words_of(const py::handle& v, const xdem::KeySpec& k) {
  if (py::isinstance<py::str>(v) && k.kind != xdem::KeyKind::text) return split_words(v.cast<std::string>());
  return {word_of(v)};
}

// A dict {keyword: value} as key entries: numbers, strings, True/False; a list gives the
// words of one keyword (gas_velocity [ux, uy, uz]; a list of numbers for a property is its
// polynomial), or one entry each for repeatable keywords (mechanism_line); a dict gives
// NAME value entries (composition {"wood": 700}).
std::vector<xdem::KeyEntry> dict_entries(const py::dict& d, const xdem::KeyTable& t) {
  std::vector<xdem::KeyEntry> out;
  for (auto item : d) {
    const std::string key = py::str(item.first).cast<std::string>();
    const xdem::KeySpec* k = t.find(key);
    const py::handle v = item.second;
    if (!k) {  // the table's own message for an unknown keyword
      std::size_t pos = 0;
      t.split({key}, pos);
      throw xdem::KeyError("unknown keyword '" + key + "'");
    }
    if (py::isinstance<py::dict>(v)) {
      for (auto e : v.cast<py::dict>()) out.push_back({key, {word_of(e.first), word_of(e.second)}, key});
    } else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
      const py::sequence s = v.cast<py::sequence>();
      if (k->repeatable) {
        for (auto e : s) out.push_back({key, words_of(e, *k), key});
      } else {
        std::vector<std::string> w;
        if (k->kind == xdem::KeyKind::property && !s.empty() && !py::isinstance<py::str>(s[0]))
          w = {"poly", std::to_string(s.size())};
        for (auto e : s) w.push_back(word_of(e));
        out.push_back({key, w, key});
      }
    } else {
      out.push_back({key, words_of(v, *k), key});
    }
  }
  return out;
}

// The particle case from keywords (a string in the fix's syntax or a dict), with the
// core's checks and messages; the automatic grid as in the fix (Biot bound biot_max).
xdem::ParticleCase read_case(const py::object& keywords, xdem::KeyTable& table) {
  xdem::ParticleCase::add_keys(table);
  std::vector<xdem::KeyEntry> entries;
  if (py::isinstance<py::str>(keywords)) {
    std::size_t pos = 0;
    entries = table.split(split_words(keywords.cast<std::string>()), pos);
  } else if (py::isinstance<py::dict>(keywords)) {
    entries = dict_entries(keywords.cast<py::dict>(), table);
  } else {
    throw py::type_error("keywords: a string in the fix's syntax or a dict {keyword: value}");
  }
  const xdem::KeyValues v = table.read(entries);
  for (const char* k : {"gas_temperature", "heat_transfer_coefficient", "radiation_temperature", "incident_radiation",
                        "mass_transfer_coefficient", "gas_velocity"})
    for (int c = 0; c < (std::string(k) == "gas_velocity" ? 3 : 1); ++c)
      if (v.load(k, c).variable_valued())
        throw xdem::KeyError("keyword '" + std::string(k) + "' = 'v_" + v.load(k, c).variable +
                             "': the Python module has no variables; give a number and pass values to advance()");
  xdem::ParticleCase pc = xdem::ParticleCase::from_keys(v);
  pc.choose_grid();
  return pc;
}

// One value per particle: None gives the default, a scalar or an array of count values.
void per_particle(const py::object& v, double fallback, std::size_t n, const char* name, std::vector<double>& out) {
  if (v.is_none()) return out.assign(n, fallback);
  Array a = Array::ensure(v);
  if (!a) throw py::type_error(std::string(name) + ": a number or an array of numbers");
  if (a.ndim() == 0 || (a.ndim() == 1 && a.shape(0) == 1)) return out.assign(n, a.data()[0]);
  if (a.ndim() != 1 || std::size_t(a.shape(0)) != n)
    throw py::value_error(std::string(name) + ": a number or an array of " + std::to_string(n) + " values (one per particle)");
  out.assign(a.data(), a.data() + n);
}

// Vectors: (3,) for all particles or (count, 3).
void per_particle_vector(const py::object& v, std::size_t n, const char* name, std::vector<double>& out) {
  out.assign(3 * n, 0.0);
  if (v.is_none()) return;
  Array a = Array::ensure(v);
  if (a && a.ndim() == 1 && a.shape(0) == 3) {
    for (std::size_t k = 0; k < n; ++k)
      for (int d = 0; d < 3; ++d) out[3 * k + d] = a.data()[d];
  } else if (a && a.ndim() == 2 && std::size_t(a.shape(0)) == n && a.shape(1) == 3) {
    out.assign(a.data(), a.data() + 3 * n);
  } else {
    throw py::value_error(std::string(name) + ": 3 components or an array of shape (" + std::to_string(n) + ", 3)");
  }
}

template <class T>
py::array_t<T> copy_out(const std::vector<T>& v, std::vector<py::ssize_t> shape) {
  py::array_t<T> a(shape);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::exception<xdem::ParticleError>* particle_error = nullptr;

// A batch of particles of one case: their state in contiguous arrays (the layout the core
// advances in place), exposed to NumPy as views.
class Batch {
 public:
  Batch(const py::object& keywords, const py::object& radius, const py::object& density) {
    case_ = read_case(keywords, keys_);
    solver_.reset(new xdem::ThermalSolver(case_.assemble(composition_)));
    Array r = Array::ensure(radius);
    if (!r || r.ndim() > 1) throw py::value_error("radius: a number or a 1-D array of radii (m)");
    n_ = r.ndim() == 0 ? 1 : std::size_t(r.shape(0));
    R_.assign(r.data(), r.data() + n_);
    for (double x : R_)
      if (!(x > 0.0) || !std::isfinite(x)) throw py::value_error("radius: every radius must be > 0 (m), got " + xdem::number_text(x));
    if (case_.density_given && !density.is_none())
      throw py::value_error("density given twice: as the keyword 'density' and as the argument");
    if (!case_.density_given && density.is_none() && !case_.converting())
      throw py::value_error("density: give the keyword 'density' or the argument density= (kg/m3 per particle)");
    per_particle(density, case_.material.density, n_, "density", rho_);
    for (double x : rho_)
      if (!(x > 0.0) || !std::isfinite(x)) throw py::value_error("density: must be > 0 (kg/m3), got " + xdem::number_text(x));
    cells_ = case_.settings.cells;
    ncond_ = solver_->ncondensed();
    ngas_ = solver_->ngas();
    npore_ = solver_->pore_components();
    T_.assign(n_ * cells_, case_.initial_temperature);
    Ts_.assign(n_, case_.initial_temperature);
    hint_.assign(n_, 0.0);
    blowing_.assign(n_, 0.0);
    for (std::size_t k = 0; k < n_ * cells_; ++k) Y_.insert(Y_.end(), composition_.begin(), composition_.end());
    pore_.assign(n_ * cells_ * npore_, 0.0);
    for (std::size_t k = 0; k < n_ && npore_; ++k)
      solver_->initial_pore_gas(&T_[k * cells_], &Y_[k * cells_ * ncond_], &pore_[k * cells_ * npore_]);
    released_.assign(ngas_, 0.0);
  }

  // Advance every particle by dt under the given surroundings (None: the keyword's value).
  py::dict advance(double dt, const py::object& gas_temperature, const py::object& heat_transfer_coefficient,
                   const py::object& gas_velocity, const py::object& particle_velocity,
                   const py::object& radiation_temperature, const py::object& incident_radiation,
                   const py::object& mass_transfer_coefficient, const py::object& surface_power,
                   const py::object& volume_power, double quiescence) {
    if (!(dt >= 0.0) || !std::isfinite(dt)) throw py::value_error("advance: dt must be >= 0 (s), got " + xdem::number_text(dt));
    if (!(quiescence >= 0.0) || !std::isfinite(quiescence))
      throw py::value_error("advance: quiescence must be >= 0 (K; 0 = off), got " + xdem::number_text(quiescence));
    const xdem::Surroundings& sur = case_.surroundings;
    auto refuse = [](bool bad, const char* arg, const char* why) {
      if (bad) throw py::value_error(std::string("advance: ") + arg + " " + why);
    };
    refuse(sur.use_velocity && !heat_transfer_coefficient.is_none(), "heat_transfer_coefficient",
           "is not used with the keyword gas_velocity (Ranz-Marshall from the velocity)");
    refuse(!sur.use_velocity && !(gas_velocity.is_none() && particle_velocity.is_none()), "gas_velocity",
           "needs the keyword gas_velocity (and gas properties) in the case");
    refuse(!sur.radiation_temperature.given && !radiation_temperature.is_none(), "radiation_temperature",
           "needs the keyword radiation_temperature in the case");
    refuse(sur.radiation_temperature.given && !incident_radiation.is_none(), "incident_radiation",
           "is excluded by the keyword radiation_temperature of the case");
    refuse(!sur.mass_transfer.given && !mass_transfer_coefficient.is_none(), "mass_transfer_coefficient",
           "needs the keyword mass_transfer_coefficient in the case");
    const std::size_t n = n_;
    // Loads and outputs in work arrays of the batch (kept: no allocation per call).
    Work& w = work_;
    auto &Tg = w.Tg, &alpha = w.alpha, &G = w.G, &beta = w.beta, &Ps = w.Ps, &Pv = w.Pv, &u = w.u, &v = w.v;
    per_particle(gas_temperature, sur.gas_temperature.value, n, "gas_temperature", Tg);
    per_particle(heat_transfer_coefficient, sur.alpha.value, n, "heat_transfer_coefficient", alpha);
    const bool rad_T = sur.radiation_temperature.given;
    if (rad_T) per_particle(radiation_temperature, sur.radiation_temperature.value, n, "radiation_temperature", G);
    else per_particle(incident_radiation, sur.incident_radiation.value, n, "incident_radiation", G);
    per_particle(mass_transfer_coefficient, sur.mass_transfer.value, n, "mass_transfer_coefficient", beta);
    per_particle(surface_power, 0.0, n, "surface_power", Ps);
    per_particle(volume_power, 0.0, n, "volume_power", Pv);
    per_particle_vector(particle_velocity, n, "particle_velocity", v);
    u.assign(3 * n, 0.0);
    if (sur.use_velocity) {
      if (gas_velocity.is_none())
        for (std::size_t k = 0; k < n; ++k)
          for (int d = 0; d < 3; ++d) u[3 * k + d] = sur.velocity[d].value;
      else
        per_particle_vector(gas_velocity, n, "gas_velocity", u);
    }
    // The keyword ranges hold for values passed here too (the fix checks its variables so);
    // the message is the table's, built only for a bad value.
    auto check = [&](const char* key, const std::vector<double>& x) {
      const xdem::KeySpec* spec = keys_.find(key);
      for (std::size_t k = 0; k < n; ++k)
        if (!spec->admits(x[k])) keys_.check_load(key, x[k], "(passed to advance, particle " + std::to_string(k) + ")");
    };
    check("gas_temperature", Tg);
    if (!sur.use_velocity) check("heat_transfer_coefficient", alpha);
    check(rad_T ? "radiation_temperature" : "incident_radiation", G);
    if (sur.mass_transfer.given) check("mass_transfer_coefficient", beta);
    for (std::size_t k = 0; k < n; ++k)
      if (!std::isfinite(Ps[k]) || !std::isfinite(Pv[k]))
        throw py::value_error("advance: surface_power and volume_power must be finite (particle " + std::to_string(k) + ")");
    for (std::size_t k = 0; k < n; ++k) {  // the film of each particle: one place, ParticleCase::film
      const double du[3] = {u[3 * k] - v[3 * k], u[3 * k + 1] - v[3 * k + 1], u[3 * k + 2] - v[3 * k + 2]};
      const xdem::Film f = case_.film(*solver_, R_[k], Tg[k], alpha[k],
                                      std::sqrt(du[0] * du[0] + du[1] * du[1] + du[2] * du[2]), G[k], beta[k]);
      alpha[k] = f.alpha;
      G[k] = f.G;
      beta[k] = f.beta;
    }
    xdem::ParticleState st;
    st.T = T_.data();
    st.radius = R_.data();
    st.density = rho_.data();
    st.step_hint = hint_.data();
    xdem::ThermalLoads loads;
    loads.gas_temperature = Tg.data();
    loads.alpha = alpha.data();
    loads.incident_radiation = G.data();
    loads.surface_power = Ps.data();
    loads.volume_power = Pv.data();
    loads.quiescence = quiescence;
    auto &qc = w.qc, &qr = w.qr, &qs = w.qs, &qv = w.qv, &bi = w.bi, &gas = w.gas, &h = w.h, &q = w.q, &m = w.m,
         &dp = w.dp, &held = w.held;
    auto &lumped = w.lumped, &sub = w.sub, &psteps = w.psteps, &rest = w.rest;
    for (auto* x : {&qc, &qr, &qs, &qv, &bi, &h, &q, &m, &dp, &held}) x->assign(n, 0.0);
    gas.assign(n * ngas_, 0.0);
    for (auto* x : {&lumped, &sub, &psteps, &rest}) x->assign(n, 0);
    xdem::ThermalExchange ex;
    ex.q_convection = qc.data();
    ex.q_radiation = qr.data();
    ex.q_surface = qs.data();
    ex.q_volume = qv.data();
    ex.T_surface = Ts_.data();
    ex.biot = bi.data();
    ex.lumped = lumped.data();
    ex.substeps = sub.data();
    ex.quiescent = rest.data();
    xdem::ConversionExchange cx;
    if (case_.converting()) {
      st.species = Y_.data();
      st.blowing = blowing_.data();
      cx.gas_released = gas.data();
      cx.enthalpy_released = h.data();
      cx.q_reaction = q.data();
      cx.mass = m.data();
      cx.pore_gas_steps = psteps.data();
      cx.radius = R_.data();  // surface reactions shrink the particles in place
      cx.overpressure = dp.data();
      if (npore_) {
        st.pore = pore_.data();
        cx.pore_gas_mass = held.data();
        if (case_.film_mass_transfer()) loads.mass_transfer = beta.data();
      }
    }
    try {
      py::gil_scoped_release unlocked;
      solver_->advance(n, dt, st, loads, ex, cx);
    } catch (const xdem::ParticleError& e) {  // the core names the cause; the index and time are ours
      std::ostringstream os;
      os << e.what() << " [particle " << e.particle << ", time " << time_ + e.time << " s, in the advance over "
         << dt << " s]";
      if (e.step_budget) os << "; a shorter dt helps";
      PyErr_SetString(particle_error->ptr(), os.str().c_str());
      throw py::error_already_set();
    }
    time_ += dt;
    for (std::size_t k = 0; k < n; ++k) {
      totals_[0] += qc[k];
      totals_[1] += qr[k];
      totals_[2] += qs[k];
      totals_[3] += qv[k];
      totals_[4] += q[k];
      totals_[5] += h[k];
      for (int g = 0; g < ngas_; ++g) released_[g] += gas[k * ngas_ + g];
    }
    const py::ssize_t ns = py::ssize_t(n);
    py::dict out;
    out["q_convection"] = copy_out(qc, {ns});
    out["q_radiation"] = copy_out(qr, {ns});
    out["q_surface"] = copy_out(qs, {ns});
    out["q_volume"] = copy_out(qv, {ns});
    out["biot"] = copy_out(bi, {ns});
    out["lumped"] = copy_out(lumped, {ns});
    out["substeps"] = copy_out(sub, {ns});
    out["quiescent"] = copy_out(rest, {ns});
    out["heat_transfer_coefficient"] = copy_out(alpha, {ns});
    if (case_.converting()) {
      out["gas_released"] = copy_out(gas, {ns, py::ssize_t(ngas_)});
      out["enthalpy_released"] = copy_out(h, {ns});
      out["q_reaction"] = copy_out(q, {ns});
      out["pore_gas_steps"] = copy_out(psteps, {ns});
      out["overpressure"] = copy_out(dp, {ns});
      if (npore_) out["pore_gas_mass"] = copy_out(held, {ns});
    }
    return out;
  }

  // Per-particle diagnostics (fresh arrays).
  template <class F>
  py::array_t<double> each(F&& f) const {
    py::array_t<double> a(std::vector<py::ssize_t>{py::ssize_t(n_)});
    double* p = a.mutable_data();
    for (std::size_t k = 0; k < n_; ++k) p[k] = f(k);
    return a;
  }
  const double* T(std::size_t k) const { return &T_[k * cells_]; }
  const double* Y(std::size_t k) const { return &Y_[k * cells_ * ncond_]; }
  py::array_t<double> mass() const {
    if (case_.converting()) return each([&](std::size_t k) { return solver_->mass(Y(k), R_[k]); });
    return each([&](std::size_t k) { return rho_[k] * solver_->volume(R_[k]); });
  }
  py::array_t<double> energy() const {
    if (case_.converting()) return each([&](std::size_t k) { return solver_->energy(T(k), Y(k), R_[k]); });
    return each([&](std::size_t k) { return solver_->energy(T(k), R_[k], rho_[k]); });
  }
  py::array_t<double> species_mass() const {
    py::array_t<double> a({py::ssize_t(n_), py::ssize_t(ncond_)});
    for (std::size_t k = 0; k < n_; ++k)
      for (int c = 0; c < ncond_; ++c) a.mutable_at(k, c) = solver_->species_mass(Y(k), R_[k], c);
    return a;
  }
  py::array_t<double> porosity() const {
    py::array_t<double> a({py::ssize_t(n_), py::ssize_t(cells_)});
    for (std::size_t k = 0; k < n_; ++k)
      for (int i = 0; i < cells_; ++i) a.mutable_at(k, i) = solver_->porosity(Y(k) + i * ncond_);
    return a;
  }
  py::dict totals() const {
    py::dict d;
    d["time"] = time_;
    d["q_convection"] = totals_[0];
    d["q_radiation"] = totals_[1];
    d["q_surface"] = totals_[2];
    d["q_volume"] = totals_[3];
    const py::array_t<double> m = mass(), e = energy();
    double M = 0.0, E = 0.0;
    for (std::size_t k = 0; k < n_; ++k) M += m.at(k), E += e.at(k);
    d["mass"] = M;
    d["energy"] = E;
    if (case_.converting()) {
      d["q_reaction"] = totals_[4];
      d["enthalpy_released"] = totals_[5];
      py::dict rel;
      for (int g = 0; g < ngas_; ++g) rel[py::str(gas_name(g))] = released_[g];
      d["released"] = rel;
    }
    return d;
  }
  std::string gas_name(int g) const {
    const auto& mech = solver_->mechanism();
    return mech.species()[mech.gases()[g]].name;
  }
  std::vector<std::string> condensed_names() const {
    std::vector<std::string> v;
    const auto& mech = solver_->mechanism();
    for (int c : mech.condensed()) v.push_back(mech.species()[c].name);
    return v;
  }
  std::vector<std::string> gas_names() const {
    std::vector<std::string> v;
    for (int g = 0; g < ngas_; ++g) v.push_back(gas_name(g));
    return v;
  }

  xdem::KeyTable keys_{"keyword"};
  xdem::ParticleCase case_;
  std::unique_ptr<xdem::ThermalSolver> solver_;
  std::vector<double> composition_;
  std::size_t n_ = 0;
  int cells_ = 0, ncond_ = 0, ngas_ = 0, npore_ = 0;
  // The state (the core's layout; never reallocated: NumPy views point into it).
  std::vector<double> T_, Y_, pore_, R_, rho_, hint_, blowing_, Ts_;
  double time_ = 0.0;
  double totals_[6] = {0, 0, 0, 0, 0, 0};  // J: convection, radiation, surface, volume, reaction, released enthalpy
  std::vector<double> released_;           // kg of each gas
  struct Work {
    std::vector<double> Tg, alpha, G, beta, Ps, Pv, u, v, qc, qr, qs, qv, bi, gas, h, q, m, dp, held;
    std::vector<int> lumped, sub, psteps, rest;
  } work_;
};

// A NumPy view of a state vector of the batch (keeps the batch alive).
py::array view(py::object self, std::vector<double>& v, std::vector<py::ssize_t> shape) {
  std::vector<py::ssize_t> strides(shape.size(), py::ssize_t(sizeof(double)));
  for (int d = int(shape.size()) - 2; d >= 0; --d) strides[d] = strides[d + 1] * shape[d + 1];
  return py::array_t<double>(shape, strides, v.data(), self);
}

xdem::GasProperties gas_properties(double conductivity, double viscosity, double density, double prandtl) {
  xdem::GasProperties g;
  g.conductivity = conductivity;
  g.viscosity = viscosity;
  g.density = density;
  g.prandtl = prandtl;
  return g;
}

}  // namespace

PYBIND11_MODULE(xdem, m) {
  m.doc() = "XDEM particle core (liggghts-plugins/core/xdem): particle batches, transfer correlations, drag laws";
  static py::exception<xdem::ParticleError> exc(m, "ParticleError", PyExc_RuntimeError);
  particle_error = &exc;
  // Bad keywords: the core's KeyError (std::invalid_argument) becomes ValueError, message unchanged.

  py::class_<xdem::Mechanism>(m, "Mechanism", "A reaction mechanism: a preset (kung, balci, gronli, drying) or a file")
      .def(py::init([](const std::string& spec, std::optional<double> char_yield) {
             return xdem::Mechanism::from_spec(spec, char_yield);
           }),
           py::arg("spec"), py::arg("char_yield") = py::none())
      .def_static("parse", &xdem::Mechanism::parse, py::arg("text"), py::arg("origin") = "mechanism")
      .def("text", &xdem::Mechanism::text, "the mechanism in its text format (parse(text()) gives it back)")
      .def("summary", &xdem::Mechanism::summary)
      .def_property_readonly("species", [](const xdem::Mechanism& mc) {
        std::vector<std::string> v;
        for (const auto& s : mc.species()) v.push_back(s.name);
        return v;
      })
      .def_property_readonly("condensed", [](const xdem::Mechanism& mc) {
        std::vector<std::string> v;
        for (int c : mc.condensed()) v.push_back(mc.species()[c].name);
        return v;
      })
      .def_property_readonly("gases", [](const xdem::Mechanism& mc) {
        std::vector<std::string> v;
        for (int g : mc.gases()) v.push_back(mc.species()[g].name);
        return v;
      })
      .def_property_readonly("reactions", [](const xdem::Mechanism& mc) { return mc.reactions().size(); });
  m.def("mechanism_presets", []() { return std::vector<std::string>{"kung", "balci", "gronli", "drying", "none"}; });

  py::class_<Batch>(m, "Batch", "Particles of one case (fix xdem/conversion keywords), state as NumPy views")
      .def(py::init<const py::object&, const py::object&, const py::object&>(), py::arg("keywords"),
           py::arg("radius"), py::arg("density") = py::none())
      .def("advance", &Batch::advance, py::arg("dt"), py::kw_only(), py::arg("gas_temperature") = py::none(),
           py::arg("heat_transfer_coefficient") = py::none(), py::arg("gas_velocity") = py::none(),
           py::arg("particle_velocity") = py::none(), py::arg("radiation_temperature") = py::none(),
           py::arg("incident_radiation") = py::none(), py::arg("mass_transfer_coefficient") = py::none(),
           py::arg("surface_power") = py::none(), py::arg("volume_power") = py::none(), py::arg("quiescence") = 0.0)
      .def("__len__", [](const Batch& b) { return b.n_; })
      .def_property_readonly("count", [](const Batch& b) { return b.n_; })
      .def_property_readonly("cells", [](const Batch& b) { return b.cells_; })
      .def_property_readonly("time", [](const Batch& b) { return b.time_; })
      .def_property_readonly("converting", [](const Batch& b) { return b.case_.converting(); })
      .def_property_readonly("geometry", [](const Batch& b) { return std::string(xdem::to_string(b.case_.geometry)); })
      .def_property_readonly("mechanism", [](const Batch& b) { return b.solver_->mechanism(); })
      .def_property_readonly("species_names", &Batch::condensed_names)
      .def_property_readonly("gas_names", &Batch::gas_names)
      // Views (no copy): the arrays the core advances in place.
      .def_property_readonly("T", [](py::object s) { Batch& b = s.cast<Batch&>();
        return view(s, b.T_, {py::ssize_t(b.n_), b.cells_}); })
      .def_property_readonly("species", [](py::object s) { Batch& b = s.cast<Batch&>();
        return view(s, b.Y_, {py::ssize_t(b.n_), b.cells_, b.ncond_}); })
      .def_property_readonly("pore_gas", [](py::object s) { Batch& b = s.cast<Batch&>();
        return view(s, b.pore_, {py::ssize_t(b.n_), b.cells_, b.npore_}); })
      .def_property_readonly("radius", [](py::object s) { Batch& b = s.cast<Batch&>();
        return view(s, b.R_, {py::ssize_t(b.n_)}); })
      .def_property_readonly("density", [](py::object s) { Batch& b = s.cast<Batch&>();
        return view(s, b.rho_, {py::ssize_t(b.n_)}); })
      .def_property_readonly("surface_temperature", [](py::object s) { Batch& b = s.cast<Batch&>();
        return view(s, b.Ts_, {py::ssize_t(b.n_)}); })
      .def_property_readonly("step_hint", [](py::object s) { Batch& b = s.cast<Batch&>();
        return view(s, b.hint_, {py::ssize_t(b.n_)}); })
      // Computed (fresh arrays).
      .def("center_temperature", [](const Batch& b) { return b.each([&](std::size_t k) { return b.solver_->center_temperature(b.T(k)); }); })
      .def("mean_temperature", [](const Batch& b) { return b.each([&](std::size_t k) { return b.solver_->mean_temperature(b.T(k)); }); })
      .def("mass", &Batch::mass)
      .def("energy", &Batch::energy)
      .def("species_mass", &Batch::species_mass)
      .def("porosity", &Batch::porosity)
      .def("cell_radii", [](const Batch& b) {
        py::array_t<double> a({py::ssize_t(b.n_), py::ssize_t(b.cells_)});
        for (std::size_t k = 0; k < b.n_; ++k)
          for (int i = 0; i < b.cells_; ++i) a.mutable_at(k, i) = (i + 0.5) * b.R_[k] / b.cells_;
        return a;
      })
      .def("totals", &Batch::totals);

  // Transfer correlations (vectorised over NumPy arrays, broadcasting).
  m.def("nusselt_ranz_marshall", py::vectorize(xdem::nusselt_ranz_marshall), py::arg("reynolds"), py::arg("prandtl"));
  m.def("packed_bed_factor", py::vectorize(xdem::packed_bed_factor), py::arg("bed_voidage"));
  m.def("nusselt_gunn", py::vectorize(xdem::nusselt_gunn), py::arg("reynolds"), py::arg("prandtl"), py::arg("voidage"));
  m.def("heat_transfer_coefficient",
        py::vectorize([](double radius, double speed, double conductivity, double viscosity, double density,
                         double prandtl, double bed_voidage) {
          return xdem::heat_transfer_coefficient(radius, speed, gas_properties(conductivity, viscosity, density, prandtl),
                                                 bed_voidage);
        }),
        py::arg("radius"), py::arg("relative_speed"), py::arg("conductivity"), py::arg("viscosity"), py::arg("density"),
        py::arg("prandtl"), py::arg("bed_voidage") = -1.0);
  m.def("mass_transfer_coefficient",
        py::vectorize([](double radius, double speed, double viscosity, double density, double diffusivity,
                         double bed_voidage) {
          return xdem::mass_transfer_coefficient(radius, speed, gas_properties(0.0, viscosity, density, 0.0),
                                                 diffusivity, bed_voidage);
        }),
        py::arg("radius"), py::arg("relative_speed"), py::arg("viscosity"), py::arg("density"), py::arg("diffusivity"),
        py::arg("bed_voidage") = -1.0);
  auto gas_law = [](const std::string& law) {
    xdem::GasHeatTransfer h;
    if (!xdem::gas_heat_transfer_from_name(law.c_str(), h))
      throw xdem::KeyError("keyword 'heat_transfer' = '" + law + "' is unknown; known: ranz_marshall, gunn, wakao_kaguei");
    return h;
  };
  m.def("gas_heat_transfer_coefficient",
        [gas_law](const std::string& law, py::object d, py::object eps, py::object slip, py::object lam, py::object mu,
                  py::object rho, py::object pr) {
          const xdem::GasHeatTransfer h = gas_law(law);
          return py::vectorize([h](double d_, double e_, double s_, double l_, double m_, double r_, double p_) {
            return xdem::gas_heat_transfer_coefficient(h, d_, e_, s_, gas_properties(l_, m_, r_, p_));
          })(d, eps, slip, lam, mu, rho, pr);
        },
        py::arg("law"), py::arg("diameter"), py::arg("voidage"), py::arg("slip"), py::arg("conductivity"),
        py::arg("viscosity"), py::arg("density"), py::arg("prandtl"));
  m.def("gas_mass_transfer_coefficient",
        [gas_law](const std::string& law, py::object d, py::object eps, py::object slip, py::object mu, py::object rho,
                  py::object diffusivity) {
          const xdem::GasHeatTransfer h = gas_law(law);
          return py::vectorize([h](double d_, double e_, double s_, double m_, double r_, double D_) {
            return xdem::gas_mass_transfer_coefficient(h, d_, e_, s_, gas_properties(0.0, m_, r_, 0.0), D_);
          })(d, eps, slip, mu, rho, diffusivity);
        },
        py::arg("law"), py::arg("diameter"), py::arg("voidage"), py::arg("slip"), py::arg("viscosity"),
        py::arg("density"), py::arg("diffusivity"));
  m.def("stefan_correction", py::vectorize(xdem::stefan_correction), py::arg("coefficient0"), py::arg("blowing"));

  // Contact conduction (contact_conduction.h): conductance G (W/K) of sphere pairs at
  // centre distance d, P_1 = G (T_2 - T_1); the model of fix xdem/conduction's keywords
  // contact_area / distance / area_scale ('grid' needs the fix's profiles: refused here).
  m.def("contact_conductance",
        [](py::object R1, py::object R2, py::object d, py::object lambda1, py::object lambda2,
           const std::string& contact_area, const std::string& distance, double area_scale) {
          xdem::ContactConductionModel c;
          c.area = xdem::parse_contact_area(contact_area);
          c.distance = xdem::parse_contact_distance(distance);
          if (c.distance == xdem::ContactDistance::grid)
            throw xdem::KeyError("distance 'grid' needs the particles' profiles; allowed here: center, constriction");
          c.area_scale = area_scale;
          c.validate();
          return py::vectorize([c](double r1, double r2, double d_, double l1, double l2) {
            return c.pair(r1, r2, d_, l1, l2, 0.0, 0.0);
          })(R1, R2, d, lambda1, lambda2);
        },
        py::arg("R1"), py::arg("R2"), py::arg("d"), py::arg("lambda1"), py::arg("lambda2"),
        py::arg("contact_area") = "hertz", py::arg("distance") = "constriction", py::arg("area_scale") = 1.0);

  // Drag laws: K (kg/s) with F = K (u - v) (drag_laws.h).
  m.def("drag_laws", []() { return xdem::drag_law_names(); });
  m.def("schiller_naumann_cd", py::vectorize(xdem::schiller_naumann_cd), py::arg("reynolds"));
  m.def("drag_coefficient",
        [](const std::string& law, py::object d, py::object eps, py::object slip, py::object rho, py::object mu) {
          const xdem::DragLaw l = xdem::drag_law_of_keyword(law);
          return py::vectorize([l](double d_, double e_, double s_, double r_, double m_) {
            return xdem::drag_coefficient(l, d_, e_, s_, r_, m_);
          })(d, eps, slip, rho, mu);
        },
        py::arg("law"), py::arg("diameter"), py::arg("voidage"), py::arg("slip"), py::arg("density"),
        py::arg("viscosity"));
}
