// SPDX-License-Identifier: GPL-3.0-or-later
#include "transfer_correlations.h"

#include <cmath>
#include <cstring>

namespace xdem {

double nusselt_ranz_marshall(double reynolds, double prandtl) {
  return 2.0 + 0.6 * std::sqrt(reynolds) * std::cbrt(prandtl);
}

double packed_bed_factor(double bed_voidage) { return 1.0 + 1.5 * (1.0 - bed_voidage); }

double heat_transfer_coefficient(double radius, double relative_speed, const GasProperties& gas,
                                 double bed_voidage) {
  const double d = 2.0 * radius;
  const double Re = gas.density * std::fabs(relative_speed) * d / gas.viscosity;
  const double f = bed_voidage < 0.0 ? 1.0 : packed_bed_factor(bed_voidage);
  return f * nusselt_ranz_marshall(Re, gas.prandtl) * gas.conductivity / d;
}

double nusselt_gunn(double reynolds, double prandtl, double eps) {
  const double pr3 = std::cbrt(prandtl);
  return (7.0 - 10.0 * eps + 5.0 * eps * eps) * (1.0 + 0.7 * std::pow(reynolds, 0.2) * pr3) +
         (1.33 - 2.4 * eps + 1.2 * eps * eps) * std::pow(reynolds, 0.7) * pr3;
}

double nusselt_wakao_kaguei(double reynolds, double prandtl) {
  return 2.0 + 1.1 * std::pow(reynolds, 0.6) * std::cbrt(prandtl);
}

namespace {
const struct {
  const char* name;
  GasHeatTransfer law;
} kGasHeatTransfer[] = {{"ranz_marshall", GasHeatTransfer::RanzMarshallBed},
                        {"gunn", GasHeatTransfer::Gunn},
                        {"wakao_kaguei", GasHeatTransfer::WakaoKaguei}};
}  // namespace

bool gas_heat_transfer_from_name(const char* name, GasHeatTransfer& out) {
  for (const auto& e : kGasHeatTransfer)
    if (!std::strcmp(name, e.name)) {
      out = e.law;
      return true;
    }
  return false;
}

const char* gas_heat_transfer_name(GasHeatTransfer law) {
  for (const auto& e : kGasHeatTransfer)
    if (e.law == law) return e.name;
  return "?";
}

double gas_transfer_number(GasHeatTransfer law, double d, double eps, double slip, const GasProperties& gas,
                           double pr) {
  if (law == GasHeatTransfer::RanzMarshallBed)  // interstitial slip
    return packed_bed_factor(eps) * nusselt_ranz_marshall(gas.density * std::fabs(slip) * d / gas.viscosity, pr);
  const double Re = gas.density * eps * std::fabs(slip) * d / gas.viscosity;  // superficial slip
  return law == GasHeatTransfer::Gunn ? nusselt_gunn(Re, pr, eps) : nusselt_wakao_kaguei(Re, pr);
}

double gas_heat_transfer_coefficient(GasHeatTransfer law, double d, double eps, double slip,
                                     const GasProperties& gas) {
  return gas_transfer_number(law, d, eps, slip, gas, gas.prandtl) * gas.conductivity / d;
}

double gas_mass_transfer_coefficient(GasHeatTransfer law, double d, double eps, double slip,
                                     const GasProperties& gas, double D) {
  return gas_transfer_number(law, d, eps, slip, gas, gas.viscosity / (gas.density * D)) * D / d;
}

double mass_transfer_coefficient(double radius, double relative_speed, const GasProperties& gas,
                                 double diffusivity, double bed_voidage) {
  const double d = 2.0 * radius;
  const double Re = gas.density * std::fabs(relative_speed) * d / gas.viscosity;
  const double Sc = gas.viscosity / (gas.density * diffusivity);
  const double f = bed_voidage < 0.0 ? 1.0 : packed_bed_factor(bed_voidage);
  return f * nusselt_ranz_marshall(Re, Sc) * diffusivity / d;  // same form: Sh(Re, Sc)
}

double stefan_correction(double a0, double blowing) {
  if (!(a0 > 0.0)) return blowing < 0.0 ? -blowing : 0.0;
  const double x = blowing / a0;
  if (std::fabs(x) < 1e-6) return a0 * (1.0 - 0.5 * x + x * x / 12.0);
  if (x > 700.0) return 0.0;
  return a0 * x / std::expm1(x);
}

}  // namespace xdem
