// SPDX-License-Identifier: GPL-3.0-or-later
#include "xdem/drag_laws.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace xdem {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct NamedLaw {
  const char* name;
  DragLaw law;
};
const NamedLaw kLaws[] = {
    {"schiller_naumann", DragLaw::SchillerNaumann},
    {"wen_yu", DragLaw::WenYu},
    {"ergun", DragLaw::Ergun},
    {"gidaspow", DragLaw::Gidaspow},
    {"gidaspow_blended", DragLaw::GidaspowBlended},
    {"di_felice", DragLaw::DiFelice},
    {"beetstra", DragLaw::Beetstra},
    {"tenneti", DragLaw::Tenneti},
};

// Cd * slip for Schiller-Naumann at Reynolds number Re = a * slip, written so
// that slip -> 0 gives the finite Stokes limit 24 / a: Cd s = 24/a (1 + 0.15 Re^0.687).
inline double sn_cd_times_slip(double slip, double a) {
  const double re = a * slip;
  if (re >= 1000.0) return 0.44 * slip;
  return 24.0 / a * (1.0 + 0.15 * std::pow(re, 0.687));
}

// K for a law of the form F = Cd rho pi d^2 / 8 * eps^m |u-v| (u-v).
inline double k_from_cd_slip(double cd_slip, double d, double rho, double eps_factor) {
  return cd_slip * rho * kPi * d * d / 8.0 * eps_factor;
}

inline double k_schiller_naumann(double d, double slip, double rho, double mu) {
  return k_from_cd_slip(sn_cd_times_slip(slip, rho * d / mu), d, rho, 1.0);
}

// beta = 3/4 Cd eps (1-eps) rho |u-v| / d eps^-2.65 with Cd(Re = eps rho |u-v| d/mu);
// K = beta V_p / (1 - eps) = Cd rho pi d^2 / 8 |u-v| eps^-1.65.
inline double k_wen_yu(double d, double eps, double slip, double rho, double mu) {
  return k_from_cd_slip(sn_cd_times_slip(slip, eps * rho * d / mu), d, rho, std::pow(eps, -1.65));
}

// beta = 150 (1-eps)^2 mu / (eps d^2) + 1.75 (1-eps) rho |u-v| / d;
// K = beta V_p / (1 - eps). In a fixed bed this gives exactly Ergun's pressure drop.
inline double k_ergun(double d, double eps, double slip, double rho, double mu) {
  const double vp = kPi * d * d * d / 6.0;
  return (150.0 * (1.0 - eps) * mu / (eps * d * d) + 1.75 * rho * slip / d) * vp;
}

// Huilin & Gidaspow (2003): K = (1 - w) K_Ergun + w K_WenYu with the Wen-Yu weight
// w = 1/2 + arctan(150 * 1.75 (0.2 - (1 - eps))) / pi: no jump at eps = 0.8.
inline double k_gidaspow_blended(double d, double eps, double slip, double rho, double mu) {
  const double w = 0.5 + std::atan(262.5 * (eps - 0.8)) / kPi;
  return (1.0 - w) * k_ergun(d, eps, slip, rho, mu) + w * k_wen_yu(d, eps, slip, rho, mu);
}

// Di Felice: F = Cd rho pi d^2/8 eps^2 |u-v|(u-v) eps^-chi,
// Cd = (0.63 + 4.8 / sqrt(Re))^2, chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2).
// Cd s expanded so that s -> 0 stays finite: (0.63^2 s + 2*0.63*4.8 sqrt(s/a) + 4.8^2 / a).
inline double k_di_felice(double d, double eps, double slip, double rho, double mu) {
  const double a = eps * rho * d / mu;
  const double re = a * slip;
  const double cd_slip = 0.63 * 0.63 * slip + 2.0 * 0.63 * 4.8 * std::sqrt(slip / a) + 4.8 * 4.8 / a;
  double chi = 3.7;
  if (re > 0.0) {
    const double l = 1.5 - std::log10(re);
    chi -= 0.65 * std::exp(-0.5 * l * l);
  }
  return k_from_cd_slip(cd_slip, d, rho, std::pow(eps, 2.0 - chi));
}

// Beetstra et al. (2007), phi = 1 - eps, Re = eps rho |u-v| d / mu:
// F = 10 phi/eps^2 + eps^2 (1 + 1.5 sqrt(phi))
//   + 0.413 Re / (24 eps^2) (1/eps + 3 eps phi + 8.4 Re^-0.343) / (1 + 10^(3 phi) Re^-(1+4 phi)/2),
// F_d = 3 pi mu d eps (u - v) F (drag without the mean pressure-gradient part).
inline double k_beetstra(double d, double eps, double slip, double rho, double mu) {
  const double phi = 1.0 - eps;
  const double re = eps * rho * d * slip / mu;
  double f = 10.0 * phi / (eps * eps) + eps * eps * (1.0 + 1.5 * std::sqrt(phi));
  if (re > 1e-12) {
    const double num = 1.0 / eps + 3.0 * eps * phi + 8.4 * std::pow(re, -0.343);
    const double den = 1.0 + std::pow(10.0, 3.0 * phi) * std::pow(re, -0.5 * (1.0 + 4.0 * phi));
    f += 0.413 * re / (24.0 * eps * eps) * num / den;
  }
  return 3.0 * kPi * mu * d * eps * f;
}

// Tenneti et al. (2011), phi = 1 - eps, Re = eps rho |u-v| d / mu:
// F = F_isol / eps^3 + F_phi + F_phiRe with F_isol = 1 + 0.15 Re^0.687,
// F_phi = 5.81 phi / eps^3 + 0.48 phi^(1/3) / eps^4, F_phiRe = phi^3 Re (0.95 + 0.61 phi^3 / eps^2).
// Their F normalises the *total* mean fluid force (including the mean pressure
// gradient) by 3 pi mu d eps |u - v|; the model-A drag is eps times that.
inline double k_tenneti(double d, double eps, double slip, double rho, double mu) {
  const double phi = 1.0 - eps;
  const double re = eps * rho * d * slip / mu;
  const double e3 = eps * eps * eps;
  const double phi3 = phi * phi * phi;
  const double f = (1.0 + 0.15 * std::pow(re, 0.687)) / e3 + 5.81 * phi / e3 +
                   0.48 * std::cbrt(phi) / (e3 * eps) + phi3 * re * (0.95 + 0.61 * phi3 / (eps * eps));
  return 3.0 * kPi * mu * d * eps * eps * f;
}

template <DragLaw L>
inline double k_of(double d, double eps, double s, double rho, double mu) {
  switch (L) {
    case DragLaw::SchillerNaumann: return k_schiller_naumann(d, s, rho, mu);
    case DragLaw::WenYu: return k_wen_yu(d, eps, s, rho, mu);
    case DragLaw::Ergun: return k_ergun(d, eps, s, rho, mu);
    case DragLaw::Gidaspow: return eps < 0.8 ? k_ergun(d, eps, s, rho, mu) : k_wen_yu(d, eps, s, rho, mu);
    case DragLaw::GidaspowBlended: return k_gidaspow_blended(d, eps, s, rho, mu);
    case DragLaw::DiFelice: return k_di_felice(d, eps, s, rho, mu);
    case DragLaw::Beetstra: return k_beetstra(d, eps, s, rho, mu);
    case DragLaw::Tenneti: return k_tenneti(d, eps, s, rho, mu);
  }
  return 0.0;
}

// eps is clamped into (0, 1]: the CFD side bounds voidage from below, and
// round-off may leave it a hair above 1 in an empty cell.
inline double clamp_voidage(double eps) { return std::min(1.0, std::max(eps, 1e-6)); }

template <DragLaw L>
void batch(std::size_t n, const double* d, const double* eps, const double* s, const double* rho,
           const double* mu, double* K) {
  for (std::size_t i = 0; i < n; ++i)
    K[i] = k_of<L>(d[i], clamp_voidage(eps[i]), std::max(0.0, s[i]), rho[i], mu[i]);
}

}  // namespace

bool drag_law_from_name(const std::string& name, DragLaw& law) {
  for (const NamedLaw& l : kLaws)
    if (name == l.name) {
      law = l.law;
      return true;
    }
  return false;
}

const char* drag_law_name(DragLaw law) {
  for (const NamedLaw& l : kLaws)
    if (l.law == law) return l.name;
  return "unknown";
}

std::string drag_law_names() {
  std::string s;
  for (const NamedLaw& l : kLaws) {
    if (!s.empty()) s += ", ";
    s += l.name;
  }
  return s;
}

DragLaw drag_law_of_keyword(const std::string& name, const std::string& keyword) {
  DragLaw law;
  if (!drag_law_from_name(name, law))
    throw std::invalid_argument("keyword '" + keyword + "' = '" + name + "' is unknown; known drag laws: " +
                                drag_law_names());
  return law;
}

double schiller_naumann_cd(double re) {
  if (re >= 1000.0) return 0.44;
  return 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687));
}

double drag_coefficient(DragLaw law, double d, double eps, double s, double rho, double mu) {
  double K = 0.0;
  drag_coefficients(law, 1, &d, &eps, &s, &rho, &mu, &K);
  return K;
}

void drag_coefficients(DragLaw law, std::size_t n, const double* d, const double* eps,
                       const double* s, const double* rho, const double* mu, double* K) {
  switch (law) {
    case DragLaw::SchillerNaumann: return batch<DragLaw::SchillerNaumann>(n, d, eps, s, rho, mu, K);
    case DragLaw::WenYu: return batch<DragLaw::WenYu>(n, d, eps, s, rho, mu, K);
    case DragLaw::Ergun: return batch<DragLaw::Ergun>(n, d, eps, s, rho, mu, K);
    case DragLaw::Gidaspow: return batch<DragLaw::Gidaspow>(n, d, eps, s, rho, mu, K);
    case DragLaw::GidaspowBlended: return batch<DragLaw::GidaspowBlended>(n, d, eps, s, rho, mu, K);
    case DragLaw::DiFelice: return batch<DragLaw::DiFelice>(n, d, eps, s, rho, mu, K);
    case DragLaw::Beetstra: return batch<DragLaw::Beetstra>(n, d, eps, s, rho, mu, K);
    case DragLaw::Tenneti: return batch<DragLaw::Tenneti>(n, d, eps, s, rho, mu, K);
  }
}

}  // namespace xdem
