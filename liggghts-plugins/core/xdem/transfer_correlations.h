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

// Gunn (1978, Int. J. Heat Mass Transfer 21, 467-476, eq. 22) for fixed and fluidised beds,
// 0.35 <= eps <= 1, Re <= 1e5, Re = rho eps |u - v| d / mu on the superficial slip:
// Nu = (7 - 10 eps + 5 eps^2)(1 + 0.7 Re^0.2 Pr^1/3) + (1.33 - 2.4 eps + 1.2 eps^2) Re^0.7 Pr^1/3.
double nusselt_gunn(double reynolds, double prandtl, double voidage);

// Wakao & Kaguei for packed beds (Wakao, Kaguei & Funazkri 1979, Chem. Eng. Sci. 34, 325-336;
// Wakao & Kaguei 1982, Heat and Mass Transfer in Packed Beds), fitted to axial-dispersion
// corrected data, 15 <= Re <= 8500: Nu = 2 + 1.1 Re^0.6 Pr^1/3, Re = rho eps |u - v| d / mu
// on the superficial slip.
double nusselt_wakao_kaguei(double reynolds, double prandtl);

// Gas-particle heat transfer of a coupled particle: the local voidage eps and the
// interstitial slip speed |u - v| from the CFD side.
enum class GasHeatTransfer {
  RanzMarshallBed,  // f(eps) Nu_RM(Re_i, Pr) (eq. 19-21), Re_i = rho |u - v| d / mu (interstitial)
  Gunn,             // nusselt_gunn(Re, Pr, eps), Re = rho eps |u - v| d / mu
  WakaoKaguei       // nusselt_wakao_kaguei(Re, Pr), Re = rho eps |u - v| d / mu
};
bool gas_heat_transfer_from_name(const char* name, GasHeatTransfer& out);
const char* gas_heat_transfer_name(GasHeatTransfer law);
// Nu (with Pr) or, by the heat and mass transfer analogy, Sh (with Sc in place of Pr) of the
// law for a sphere of diameter d: the one place of both coefficients below.
double gas_transfer_number(GasHeatTransfer law, double diameter, double voidage, double slip,
                           const GasProperties& gas, double prandtl_or_schmidt);
// alpha = Nu lambda / d (W/(m^2 K)); gas.prandtl is used as given.
double gas_heat_transfer_coefficient(GasHeatTransfer law, double diameter, double voidage, double slip,
                                     const GasProperties& gas);
// beta0 = Sh D / d (m/s), Sc = mu / (rho D); D the diffusivity of the gas species in the gas (m^2/s).
double gas_mass_transfer_coefficient(GasHeatTransfer law, double diameter, double voidage, double slip,
                                     const GasProperties& gas, double diffusivity);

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
