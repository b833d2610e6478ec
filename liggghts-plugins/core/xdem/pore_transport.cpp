// SPDX-License-Identifier: GPL-3.0-or-later
// Pore gas: continuity and Darcy-Forchheimer momentum (eq. 1-2), species transport with
// effective diffusivity, gas-phase reactions and the Stefan-corrected film (eq. 3-4, 13, 15).
#include "pore_transport.h"

#include "transfer_correlations.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace xdem {

namespace {
constexpr double kRg = 8.314462618;
inline double face_area(int n, double r) { return n == 0 ? 1.0 : (n == 1 ? r : r * r); }
// Thomas algorithm: a sub, b diag, c super, d rhs (overwritten by the solution).  Used for
// column diagonally dominant M-matrices, where it needs no pivoting and keeps signs.
void tridiag(std::vector<double>& a, std::vector<double>& b, std::vector<double>& c, std::vector<double>& d) {
  const int n = int(d.size());
  for (int i = 1; i < n; ++i) {
    const double m = a[i] / b[i - 1];
    b[i] -= m * c[i - 1];
    d[i] -= m * d[i - 1];
  }
  d[n - 1] /= b[n - 1];
  for (int i = n - 2; i >= 0; --i) d[i] = (d[i] - c[i] * d[i + 1]) / b[i];
}
void check(int geometry, double R, int N) {
  if (geometry < 0 || geometry > 2) throw std::invalid_argument("pore transport: geometry must be 0, 1 or 2");
  if (!(R > 0.0) || N < 1) throw std::invalid_argument("pore transport: radius must be > 0 and cells >= 1");
}
std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
// Mass flux density g (kg/(m^2 s)) from the driving term D = -(M/(2 R T)) d(p^2)/dr
// (= -rho dp/dr): C g|g| + (mu/K) g = D, the root with the sign of D (stable form), and dg/dD.
inline double forchheimer_flux(double D, double a, double C, double* dg) {
  const double s = std::sqrt(a * a + 4.0 * C * std::fabs(D));
  if (dg) *dg = 1.0 / s;
  return 2.0 * D / (a + s);
}
}  // namespace

double shell_volume(int n, double a, double b) {
  return n == 0 ? b - a : (n == 1 ? 0.5 * (b * b - a * a) : (b * b * b - a * a * a) / 3.0);
}

PoreFlow solve_pore_flow(int n, double R, int N, const double* S, const double* T, const double* eps,
                         const double* M, const double* storage_old, double h, double p_s,
                         const PoreFlowModel& model, const double* p_guess) {
  check(n, R, N);
  if (!(p_s > 0.0)) throw std::invalid_argument("pore flow: surface pressure must be > 0 Pa (got " + fmt(p_s) + ")");
  if (!(model.permeability >= 0.0))
    throw std::invalid_argument("pore flow: permeability must be >= 0 m2 (got " + fmt(model.permeability) + ")");
  if (!(model.viscosity > 0.0))
    throw std::invalid_argument("pore flow: gas viscosity must be > 0 Pa s (got " + fmt(model.viscosity) + ")");
  if (!(model.forchheimer >= 0.0))
    throw std::invalid_argument("pore flow: Forchheimer coefficient must be >= 0 1/m (got " + fmt(model.forchheimer) + ")");
  const bool storage = storage_old && h > 0.0;
  const double dr = R / N;
  std::vector<double> V(N), q(N);  // shell volumes, M/(R_g T) per cell
  for (int i = 0; i < N; ++i) {
    V[i] = shell_volume(n, i * dr, (i + 1) * dr);
    if (!(T[i] > 0.0) || !(M[i] > 0.0)) throw std::invalid_argument("pore flow: T and M must be > 0 in every cell");
    q[i] = M[i] / (kRg * T[i]);
  }
  PoreFlow f;
  f.p.assign(N, p_s);
  if (model.permeability > 0.0) {
    if (p_guess)
      for (int i = 0; i < N; ++i) f.p[i] = p_guess[i] > 0.0 ? p_guess[i] : p_s;
    const double a = model.viscosity / model.permeability, C = model.forchheimer;
    std::vector<double> F(N), lo(N), di(N), up(N);
    auto residual = [&](const std::vector<double>& p, bool jac) {
      for (int i = 0; i < N; ++i) {
        F[i] = -S[i] * V[i];
        lo[i] = di[i] = up[i] = 0.0;
        if (storage) {
          F[i] += (eps[i] * q[i] * p[i] - storage_old[i]) * V[i] / h;
          di[i] += eps[i] * q[i] * V[i] / h;
        }
      }
      for (int j = 1; j <= N; ++j) {  // face j between cell j-1 and j (or the surface)
        const double rj = j * dr, A = face_area(n, rj);
        const bool surf = j == N;
        const double pin = p[j - 1], pout = surf ? p_s : p[j];
        const double coef = 0.5 * (surf ? q[j - 1] : 0.5 * (q[j - 1] + q[j])) / (surf ? 0.5 * dr : dr);
        double dg = 0.0;
        const double g = forchheimer_flux(coef * (pin * pin - pout * pout), a, C, &dg);
        F[j - 1] += A * g;
        if (!surf) F[j] -= A * g;
        if (!jac) continue;
        const double din = A * dg * coef * 2.0 * pin, dout = -A * dg * coef * 2.0 * pout;
        di[j - 1] += din;
        if (!surf) {
          up[j - 1] += dout;
          lo[j] -= din;
          di[j] -= dout;
        }
      }
    };
    double scale = 0.0;
    for (int i = 0; i < N; ++i) scale += std::fabs(S[i]) * V[i];
    bool converged = false;
    for (int it = 0; it < 100 && !converged; ++it) {
      residual(f.p, true);
      std::vector<double> d(F);
      tridiag(lo, di, up, d);
      // Damped update keeping p > 0.
      double lam = 1.0;
      for (int i = 0; i < N; ++i)
        if (f.p[i] - lam * d[i] < 0.1 * f.p[i]) lam = std::min(lam, 0.9 * f.p[i] / d[i]);
      double change = 0.0;
      for (int i = 0; i < N; ++i) {
        f.p[i] -= lam * d[i];
        change = std::max(change, std::fabs(lam * d[i]) / p_s);
        if (!std::isfinite(f.p[i])) throw std::runtime_error("pore flow: non-finite pressure in Newton");
      }
      converged = lam == 1.0 && change < 1e-12;
    }
    if (!converged) {
      residual(f.p, false);
      double res = 0.0;
      for (int i = 0; i < N; ++i) res = std::max(res, std::fabs(F[i]));
      if (!(res <= 1e-8 * std::max(scale, 1e-300)))
        throw std::runtime_error("pore flow: Newton for the pore pressure did not converge (residual " + fmt(res) +
                                 " kg/s, permeability " + fmt(model.permeability) + " m2)");
    }
  }
  // Density and the face flows from continuity itself (exact mass balance).
  f.rho.resize(N);
  f.G.assign(N + 1, 0.0);
  for (int i = 0; i < N; ++i) {
    f.rho[i] = q[i] * f.p[i];
    double net = S[i] * V[i];
    if (storage) net -= (eps[i] * f.rho[i] - storage_old[i]) * V[i] / h;
    f.G[i + 1] = f.G[i] + net;
  }
  return f;
}

PoreSpeciesResult transport_pore_species(int n, double R, int N, int nc, double* m, const double* s,
                                         const double* eps, const PoreFlow& flow, const double* D_eff,
                                         double beta0, const double* Y_inf, double h,
                                         const std::vector<PoreGasReaction>& reactions) {
  check(n, R, N);
  if (nc < 1 || int(flow.G.size()) != N + 1 || int(flow.rho.size()) != N)
    throw std::invalid_argument("transport_pore_species: flow does not match the cells");
  if (!(beta0 >= 0.0)) throw std::invalid_argument("transport_pore_species: beta0 must be >= 0 m/s (got " + fmt(beta0) + ")");
  for (int i = 0; i < N; ++i)
    if (!(D_eff[i] >= 0.0))
      throw std::invalid_argument("transport_pore_species: effective diffusivity must be >= 0 m2/s (got " +
                                  fmt(D_eff[i]) + " in cell " + std::to_string(i) + ")");
  const double dr = R / N;
  const bool steady = !(h > 0.0);
  std::vector<double> V(N), stor(N), a(N + 1, 0.0);
  for (int i = 0; i < N; ++i) {
    V[i] = shell_volume(n, i * dr, (i + 1) * dr);
    stor[i] = steady ? 0.0 : eps[i] * flow.rho[i] * V[i] / h;
  }
  // Diffusive conductances rho D_eff A/dr (harmonic means), Stefan-corrected by the flow.
  auto cond = [&](int i) { return flow.rho[i] * D_eff[i]; };
  for (int j = 1; j < N; ++j) {
    const double c0 = cond(j - 1), c1 = cond(j);
    const double g = (c0 + c1 > 0.0) ? face_area(n, j * dr) * 2.0 * c0 * c1 / (c0 + c1) / dr : 0.0;
    a[j] = stefan_correction(g, flow.G[j]);
  }
  // Surface: half cell and film in series, each fitted to the outflow G.
  const double G = flow.G[N], As = face_area(n, R);
  const double ai = stefan_correction(As * cond(N - 1) / (0.5 * dr), G);
  const double bf = stefan_correction(As * flow.rho[N - 1] * beta0, G);
  const double den = G + ai + bf;
  const double out_coef = den > 0.0 ? (G + ai) * (G + bf) / den : 0.0;  // times Y_{N-1}
  const double in_coef = den > 0.0 ? ai * bf / den : 0.0;                // times Y_inf

  // Order of solution: a reaction's reactant before its products.
  std::vector<int> order;
  {
    std::vector<int> indeg(nc, 0);
    for (const auto& r : reactions) {
      if (r.reactant < 0 || r.reactant >= nc || !r.k) throw std::invalid_argument("pore reaction: bad reactant or no rate");
      if (r.yields.size() != r.products.size())
        throw std::invalid_argument("pore reaction: one yield per product required");
      for (int p : r.products) {
        if (p < 0 || p >= nc) throw std::invalid_argument("pore reaction: bad product");
        ++indeg[p];
      }
    }
    std::vector<bool> done(nc, false);
    for (int pass = 0; pass < nc; ++pass)
      for (int i = 0; i < nc; ++i) {
        if (done[i] || indeg[i] > 0) continue;
        done[i] = true;
        order.push_back(i);
        for (const auto& r : reactions)
          if (r.reactant == i)
            for (int p : r.products) --indeg[p];
      }
    if (int(order.size()) != nc) throw std::invalid_argument("pore reactions form a cycle (a product reacts back)");
  }

  PoreSpeciesResult res;
  res.released.assign(nc, 0.0);
  res.converted.assign(reactions.size() * N, 0.0);
  std::vector<double> src(std::size_t(N) * nc, 0.0);  // kg/s per geometry factor into cell c of component i
  for (int c = 0; c < N; ++c)
    for (int i = 0; i < nc; ++i) src[c * nc + i] = s[c * nc + i] * V[c] + (steady ? 0.0 : m[c * nc + i] * V[c] / h);
  std::vector<double> lo(N), di(N), up(N), d(N);
  for (int i : order) {
    for (int c = 0; c < N; ++c) {
      di[c] = stor[c] + (c + 1 < N ? flow.G[c + 1] + a[c + 1] : out_coef) + (c > 0 ? a[c] : 0.0);
      lo[c] = c > 0 ? -(flow.G[c] + a[c]) : 0.0;
      up[c] = c + 1 < N ? -a[c + 1] : 0.0;
      d[c] = src[c * nc + i];
    }
    d[N - 1] += in_coef * Y_inf[i];
    for (const auto& r : reactions)
      if (r.reactant == i)
        for (int c = 0; c < N; ++c) di[c] += r.k[c] * eps[c] * flow.rho[c] * V[c];
    tridiag(lo, di, up, d);
    for (int c = 0; c < N; ++c) {
      d[c] = std::max(0.0, d[c]);  // an M-matrix keeps Y >= 0; remove round-off signs
      m[c * nc + i] = eps[c] * flow.rho[c] * d[c];
    }
    res.released[i] = (out_coef * d[N - 1] - in_coef * Y_inf[i]) * (steady ? 1.0 : h);
    for (std::size_t j = 0; j < reactions.size(); ++j) {
      const auto& r = reactions[j];
      if (r.reactant != i) continue;
      for (int c = 0; c < N; ++c) {
        const double rate = r.k[c] * eps[c] * flow.rho[c] * V[c] * d[c];  // kg/s per geometry factor
        res.converted[j * N + c] = rate * (steady ? 1.0 : h);
        for (std::size_t q = 0; q < r.products.size(); ++q) src[c * nc + r.products[q]] += r.yields[q] * rate;
      }
    }
  }
  return res;
}

}  // namespace xdem
