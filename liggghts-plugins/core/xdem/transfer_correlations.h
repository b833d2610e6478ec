// SPDX-License-Identifier: GPL-3.0-or-later
// Gas-particle heat and mass transfer correlations (paper eq. 14-15, 19-21).
#pragma once

namespace xdem {

struct GasProperties {
  double conductivity = 0.0;  // W/(m K)
  double viscosity = 0.0;     // Pa s (dynamic)
  double density = 0.0;       // kg/m^3
  double prandtl = 0.0;       // -
};

// Ranz-Marshall single sphere: Nu = 2 + 0.6 Re^1/2 Pr^1/3.
double nusselt_ranz_marshall(double reynolds, double prandtl);
// Packed-bed enhancement f = 1 + 1.5 (1 - eps), eps the bed void fraction (eq. 21).
double packed_bed_factor(double bed_voidage);
// alpha = f Nu lambda_g / d, with Re = rho |u| d / mu and d = 2 R.
// bed_voidage < 0 means a single particle (f = 1).
double heat_transfer_coefficient(double radius, double relative_speed,
                                 const GasProperties& gas, double bed_voidage);

// Mass transfer coefficient beta0 = f Sh D / d, Sh = 2 + 0.6 Re^1/2 Sc^1/3 (Ranz-Marshall),
// Sc = mu / (rho D); D the binary diffusivity of the gas species in the ambient gas (m^2/s).
double mass_transfer_coefficient(double radius, double relative_speed, const GasProperties& gas,
                                 double diffusivity, double bed_voidage);

// Stefan correction (eq. 14-15): coefficient0 * x / (exp(x) - 1), x = blowing / coefficient0,
// blowing = m'' c_p (heat) or m''/rho_g (mass), the same units as the coefficient; the
// series 1 - x/2 + x^2/12 for small |x| (no 0/0).  A zero coefficient with inflow
// (blowing < 0) gives -blowing, the limit of pure convection.
double stefan_correction(double coefficient0, double blowing);

}  // namespace xdem
