// SPDX-License-Identifier: GPL-3.0-or-later
// xdem-pore: drive the pore-gas transport of the particle core for verification.
//   xdem-pore darcy   key=value ...  -> CSV r,p   steady pressure (eq. 1-2, Darcy-Forchheimer)
//   xdem-pore species key=value ...  -> CSV r,p,rho,Y_tar,Y_gas,Y_carrier at the end (eq. 1-4, 13, 15):
//       tar released at ftar*S and cracking to gas at k, gas at (1-ftar)*S, inert carrier;
//       steps = 0: steady state; history=PATH writes inventories and outflows per step.
// keys: geometry (0 slab, 1 cylinder, 2 sphere), R (m), N, K (m2, 0 = uniform p), mu (Pa s),
// C (1/m, Forchheimer), M (kg/mol), T (K; T1 at t_end), ps (Pa), S0 (kg/(m3 s)), profile
// (uniform S = S0 | linear S = S0 r/R, cell-averaged; default linear for darcy, uniform for
// species), eps, D (m2/s molecular), tau (tortuosity), beta (m/s, film coefficient without
// blowing), yinf (ambient gas mass fraction), k (1/s), t_end (s), steps.
#include "xdem/pore_transport.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: xdem-pore darcy|species key=value ...\n");
    return 2;
  }
  std::map<std::string, std::string> kv = {{"geometry", "2"}, {"R", "0.005"}, {"N", "16"}, {"K", "1e-14"},
                                           {"mu", "3e-5"}, {"M", "0.03"}, {"T", "800"}, {"ps", "101325"},
                                           {"S0", "1"}, {"profile", ""}, {"D", "1e-6"}, {"eps", "0.5"},
                                           {"beta", "1e6"}, {"t_end", "10"},
                                           {"steps", "100"}, {"C", "0"}, {"ftar", "0"}, {"k", "0"}, {"tau", "1"},
                                           {"yinf", "0"}, {"T1", "800"}, {"history", ""}};
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    const auto eq = a.find('=');
    if (eq == std::string::npos || !kv.count(a.substr(0, eq))) {
      std::fprintf(stderr, "xdem-pore: ERROR: unknown argument '%s'\n", argv[i]);
      return 2;
    }
    kv[a.substr(0, eq)] = a.substr(eq + 1);
  }
  auto num = [&](const char* k) { return std::strtod(kv[k].c_str(), nullptr); };
  try {
    const int g = int(num("geometry")), N = int(num("N"));
    const double R = num("R");
    const std::string mode = argv[1];
    if (N < 1) throw std::invalid_argument("N must be >= 1 (got " + kv["N"] + ")");
    const std::string profile = kv["profile"].empty() ? (mode == "darcy" ? "linear" : "uniform") : kv["profile"];
    if (profile != "uniform" && profile != "linear")
      throw std::invalid_argument("profile must be uniform or linear (got '" + profile + "')");
    // Source per cell: S0, or the cell average of S0 r/R (exact volume average over the shell).
    std::vector<double> S(N, num("S0"));
    if (profile == "linear")
      for (int i = 0; i < N; ++i) {
        const double a = i * R / N, b = (i + 1) * R / N, n = g;
        const double num_ = (std::pow(b, n + 2) - std::pow(a, n + 2)) / (n + 2);
        const double den = (std::pow(b, n + 1) - std::pow(a, n + 1)) / (n + 1);
        S[i] = num("S0") * num_ / den / R;
      }
    if (mode == "darcy") {
      std::vector<double> T(N, num("T"));
      std::vector<double> eps(N, num("eps")), M(N, num("M"));
      xdem::PoreFlowModel model;
      model.permeability = num("K");
      model.viscosity = num("mu");
      model.forchheimer = num("C");
      const auto p = xdem::solve_pore_flow(g, R, N, S.data(), T.data(), eps.data(), M.data(), nullptr, 0.0, num("ps"), model).p;
      std::printf("r,p\n");
      for (int i = 0; i < N; ++i) std::printf("%.17g,%.17g\n", (i + 0.5) * R / N, p[i]);
    } else if (mode == "species") {
      // Three components: tar (released at ftar S), gas (at (1 - ftar) S, also the product of
      // tar cracking at rate k), carrier (ambient, inert).  S per profile; T ramps linearly
      // from T to T1 over t_end (storage: the pores expel gas as they heat).
      const int nc = 3, steps = int(num("steps"));
      const double ft = num("ftar"), eps0 = num("eps"), Deff = num("D") * eps0 / num("tau");
      if (!(eps0 > 0.0 && eps0 <= 1.0)) throw std::invalid_argument("eps must be in (0, 1] (got " + kv["eps"] + ")");
      const double Yinf[3] = {0.0, num("yinf"), 1.0 - num("yinf")};
      std::vector<double> eps(N, eps0), M(N, num("M")), T(N, num("T")), s(N * nc), Dv(N, Deff), k(N, num("k"));
      for (int i = 0; i < N; ++i) {
        s[i * nc + 0] = ft * S[i];
        s[i * nc + 1] = (1.0 - ft) * S[i];
        s[i * nc + 2] = 0.0;
      }
      xdem::PoreFlowModel model;
      model.permeability = num("K");
      model.forchheimer = num("C");
      model.viscosity = num("mu");
      std::vector<xdem::PoreGasReaction> rx(1);
      rx[0].reactant = 0;
      rx[0].products = {1};
      rx[0].yields = {1.0};
      rx[0].k = k.data();
      // Initial pores: the ambient gas at the initial temperature and surface pressure.
      std::vector<double> m(N * nc), stor(N), V(N);
      for (int i = 0; i < N; ++i) {
        V[i] = xdem::shell_volume(g, i * R / N, (i + 1) * R / N);
        for (int c = 0; c < nc; ++c) m[i * nc + c] = eps0 * num("ps") * M[i] / (8.314462618 * T[i]) * Yinf[c];
      }
      FILE* hist = kv["history"].empty() ? nullptr : std::fopen(kv["history"].c_str(), "w");
      if (hist) std::fprintf(hist, "t,m_tar,m_gas,m_carrier,out_tar,out_gas,out_carrier,cracked,G_surface\n");
      double out[3] = {0, 0, 0}, cracked = 0.0, Gs = 0.0;
      auto record = [&](double t) {
        if (!hist) return;
        double inv[3] = {0, 0, 0};
        for (int i = 0; i < N; ++i)
          for (int c = 0; c < nc; ++c) inv[c] += V[i] * m[i * nc + c];
        std::fprintf(hist, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", t, inv[0], inv[1], inv[2], out[0],
                     out[1], out[2], cracked, Gs);
      };
      record(0.0);
      xdem::PoreFlow flow;
      const int nsteps = std::max(steps, 1);
      const double h = steps > 0 ? num("t_end") / steps : 0.0;
      for (int n = 1; n <= nsteps; ++n) {
        for (int i = 0; i < N; ++i) {
          stor[i] = 0.0;
          for (int c = 0; c < nc; ++c) stor[i] += m[i * nc + c];
          T[i] = steps > 0 ? num("T") + (num("T1") - num("T")) * double(n) / steps : num("T");
        }
        flow = xdem::solve_pore_flow(g, R, N, S.data(), T.data(), eps.data(), M.data(), steps > 0 ? stor.data() : nullptr,
                                     h, num("ps"), model, flow.p.empty() ? nullptr : flow.p.data());
        const auto res = xdem::transport_pore_species(g, R, N, nc, m.data(), s.data(), eps.data(), flow, Dv.data(),
                                                      num("beta"), Yinf, h, rx);
        for (int c = 0; c < nc; ++c) out[c] += res.released[c];
        for (double x : res.converted) cracked += x;
        Gs = flow.G[N];
        record(n * h);
      }
      if (hist) std::fclose(hist);
      std::printf("r,p,rho,Y_tar,Y_gas,Y_carrier\n");
      for (int i = 0; i < N; ++i) {
        const double tot = eps[i] * flow.rho[i];
        std::printf("%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", (i + 0.5) * R / N, flow.p[i], flow.rho[i], m[i * nc] / tot,
                    m[i * nc + 1] / tot, m[i * nc + 2] / tot);
      }
    } else {
      throw std::invalid_argument("mode must be darcy or species");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "xdem-pore: ERROR: %s\n", e.what());
    return 2;
  }
  return 0;
}
