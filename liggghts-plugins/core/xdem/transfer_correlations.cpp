// SPDX-License-Identifier: GPL-3.0-or-later
#include "transfer_correlations.h"

#include <cmath>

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
