# SPDX-License-Identifier: GPL-3.0-or-later
"""Pore gas transport of the particle core (xdem-pore, liggghts-plugins/core/xdem/pore_transport):

* steady pressure (eq. 1-2): Darcy with a linear source in a sphere / cylinder, and
  Darcy-Forchheimer with a uniform source in a sphere, against the exact p(r), with orders;
* steady species (eq. 3-4, 13, 15): convection-diffusion of the released gas against the
  exact solution (Stefan-corrected film), the limits beta0 -> inf, beta0 = 0, D = 0;
* plug flow with first-order tar cracking: exact escape fraction for a uniform source, and
  for a linear source against an independent ODE reference (upwind: first order);
* transient (backward Euler): every component's mass closes to round-off with heating,
  cooling (inflow), Darcy-Forchheimer, cracking and diffusion; mass fractions stay in [0, 1]
  and sum to 1 for huge steps and stiff cracking; a long transient reaches the steady solve;
  uniform plug flow with heating is the backward Euler of its exact ODE (first order in time);
* bad input: clear messages, non-zero exit;
* the Darcy pressure used in converting particles (xdem-particle, permeability).

All volumes, inventories and flows of xdem-pore are per geometry factor (sphere: / 4 pi):
volume of the particle R^(n+1)/(n+1)."""
import io
import os
import subprocess
import tempfile
import unittest

import numpy as np
from scipy.integrate import quad, solve_ivp

import xdem_testutil as xt
from reaction_util import balances, beech_case

RG = 8.314462618
# xdem-pore defaults used below (R, M, T, ps, eps, S0, mu).
R, M, T0, PS, EPS, MU = 0.005, 0.03, 800.0, 101325.0, 0.5, 3e-5
RHO0 = PS * M / (RG * T0)  # pore gas density at (ps, T0): uniform when K = 0


def run(*args):
    return subprocess.run([xt.binary("xdem-pore")] + [str(a) for a in args], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, timeout=60)


def pore(*args, history=False):
    """CSV of xdem-pore as a structured array; with history=True also the per-step history."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "history.csv")
        p = run(*(list(args) + (["history=" + path] if history else [])))
        if p.returncode != 0:
            raise RuntimeError(p.stderr)
        d = np.genfromtxt(io.StringIO(p.stdout), delimiter=",", names=True)
        if not history:
            return d
        return d, np.genfromtxt(path, delimiter=",", names=True)


def fmt(values, f="%.2e"):
    return " ".join(f % v for v in values)


def volume(g):
    return R ** (g + 1) / (g + 1)


def carrier_exact(r, g, D_eff, beta0, yinf, S=1.0, rho=RHO0):
    """Steady 1 - Y_gas (the ambient carrier) for a uniform source S of 'gas' only, uniform rho:
    the carrier does not move (g X = rho D_eff X'), g(r) = S r/(n+1), so
    X = X_R exp(S (r^2 - R^2)/(2 (n+1) rho D_eff)); the film with blowing (eq. 13, 15) gives
    X_R = beta* rho X_inf/(G + beta* rho), G = S R/(n+1), beta* = beta0 x/expm1(x), x = G/(rho beta0)."""
    G = S * R / (g + 1)
    x = G / (rho * beta0)
    bs = beta0 * x / np.expm1(x)
    return bs * rho * (1 - yinf) / (G + bs * rho) * np.exp(S * (r ** 2 - R ** 2) / (2 * (g + 1) * rho * D_eff))


class PoreTransport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        xt.require_binary(cls, "xdem-pore")

    # ---------------------------------------------------------------- pressure (eq. 1-2)
    def test_darcy_pressure_exact_and_order(self):
        K, S0 = 1e-14, 1.0
        Dp = K * M / (2 * MU * RG * T0)
        for g in (2, 1):
            errs = []
            for N in (8, 16, 32, 64):
                d = pore("darcy", "geometry=%d" % g, "N=%d" % N, "profile=linear", "K=%g" % K, "C=0")
                # div(D' grad p^2) = -S0 r/R:  p^2 = ps^2 + S0 (R^3 - r^3) / (3 (n+2) R D')
                ex = np.sqrt(PS ** 2 + S0 * (R ** 3 - d["r"] ** 3) / (3 * (g + 2) * R * Dp))
                errs.append(np.abs(d["p"] - ex).max() / (ex.max() - PS))
            order = xt.orders(errs)
            xt.report("Darcy pressure, geometry %d: rel. errors %s, orders %s (overpressure %.0f Pa)" % (
                g, fmt(errs), fmt(order, "%.2f"), ex.max() - PS))
            self.assertTrue(np.all(order > 1.9), order)
            self.assertLess(errs[-1], 3e-4)

    def test_darcy_forchheimer_exact_and_order(self):
        # Uniform source S in a sphere: mass flux g = S r/3; rho times eq. 2 gives
        # -(M/(2 R_g T)) d(p^2)/dr = (mu/K) g + C g^2, hence
        # p^2 = ps^2 + (2 R_g T/M) [mu S (R^2 - r^2)/(6 K) + C S^2 (R^3 - r^3)/27].
        # phi = C K g(R)/mu is the Forchheimer/Darcy ratio of the surface gradient.
        def exact_p2(r, K, C, S):
            return PS ** 2 + 2 * RG * T0 / M * (MU * S * (R ** 2 - r ** 2) / (6 * K) + C * S ** 2 * (R ** 3 - r ** 3) / 27)

        Ns = (8, 16, 32, 64, 128)

        def levels(K, C, S):
            ep, ep2 = [], []
            for N in Ns:
                d = pore("darcy", "geometry=2", "N=%d" % N, "profile=uniform", "K=%g" % K, "C=%.17g" % C,
                         "S0=%g" % S)
                P = exact_p2(d["r"], K, C, S)
                ep.append(np.abs(d["p"] - np.sqrt(P)).max() / (np.sqrt(P).max() - PS))
                ep2.append(np.abs(d["p"] ** 2 - P).max() / (P.max() - PS ** 2))
            return np.array(ep), np.array(ep2), np.sqrt(P).max() - PS

        def C_for(phi, K, S):
            return phi * 3 * MU / (K * S * R)

        # C = 0 is Darcy (uniform source), and C -> 0 is continuous (stable root of the quadratic).
        K, S = 1e-11, 10.0
        e, e2, dp = levels(K, 0.0, S)
        self.assertTrue(np.all(xt.orders(e) > 1.95), xt.orders(e))
        xt.report("Darcy (C = 0), uniform source, sphere, overpressure %.0f Pa: rel. errors %s, orders %s" % (
            dp, fmt(e), fmt(xt.orders(e), "%.3f")))
        a = pore("darcy", "N=32", "profile=uniform", "K=%g" % K, "C=0", "S0=%g" % S)
        b = pore("darcy", "N=32", "profile=uniform", "K=%g" % K, "C=%.17g" % C_for(1e-9, K, S), "S0=%g" % S)
        self.assertLess(np.abs(b["p"] - a["p"]).max() / (a["p"].max() - PS), 1e-8)

        # Forchheimer significant (phi = 1) and dominant (phi = 10: 91 % of the surface gradient),
        # overpressure << ps: p is second order.
        for phi in (1.0, 10.0):
            e, e2, dp = levels(K, C_for(phi, K, S), S)
            o = xt.orders(e)
            xt.report("Darcy-Forchheimer phi = %g (Forchheimer share at R %.0f %%), overpressure %.0f Pa: "
                      "rel. errors of p %s, orders %s" % (phi, 100 * phi / (1 + phi), dp, fmt(e), fmt(o, "%.3f")))
            self.assertTrue(np.all(o > 1.95), o)
            self.assertLess(e[-1], 1e-4)
        # Dominant Forchheimer with an overpressure larger than ps (K = 1e-12, S = 100): the scheme
        # is linear in p^2 (faces: central difference of p^2, exact mass flux), whose error is
        # second order at every level.  p = sqrt(p^2) is sampled at r = R - dr/2, where p changes
        # by O(dr) relative to ps when the overpressure is large: its observed order tends to 2
        # from below (measured, not a defect of the discretisation: the p^2 error is clean).
        K, S = 1e-12, 100.0
        e, e2, dp = levels(K, C_for(10.0, K, S), S)
        o, o2 = xt.orders(e), xt.orders(e2)
        xt.report("Darcy-Forchheimer phi = 10, overpressure %.0f Pa: rel. errors of p^2 %s, orders %s; "
                  "of p %s, orders %s" % (dp, fmt(e2), fmt(o2, "%.3f"), fmt(e), fmt(o, "%.3f")))
        self.assertGreater(dp, PS)
        self.assertTrue(np.all(o2 > 1.95), o2)
        self.assertTrue(np.all(np.diff(o) > 0) and o[-1] > 1.95, o)
        self.assertLess(e2[-1], 1e-4)

    # ------------------------------------------------------------ steady species (eq. 3-4, 13, 15)
    def test_species_steady_convection_diffusion_exact(self):
        # Only 'gas' released (ftar = 0), K = 0 (uniform rho), beta0 = 1e-2 m/s: blowing
        # x = G/(rho beta0) = 0.36 in the sphere (beta* = 0.83 beta0); yinf = 0.3 in one case.
        # Errors: max |Y_gas - exact| (absolute), and max |ln(X/X_exact)| of the carrier
        # X = 1 - Y_gas, which is the variable with the boundary layer at the surface (its
        # absolute value at r = R - dr/2 drops like exp(-Pe_cell/2) as the grid is refined).
        Ns = (8, 16, 32, 64, 128, 256, 512)
        beta0 = 1e-2
        checked = set()  # D values whose absolute error was checked for order >= 1.9
        for g, D, yinf in ((2, 1e-5, 0.0), (2, 1e-6, 0.0), (2, 2.5e-7, 0.0), (2, 1e-6, 0.3), (1, 1e-6, 0.0),
                           (0, 1e-6, 0.0)):
            D_eff = D * EPS  # tau = 1
            ea, el, pe, ysum, dev = [], [], [], 0.0, 0.0
            for N in Ns:
                d = pore("species", "geometry=%d" % g, "N=%d" % N, "K=0", "steps=0", "D=%g" % D,
                         "beta=%g" % beta0, "yinf=%g" % yinf)
                X = carrier_exact(d["r"], g, D_eff, beta0, yinf)
                ea.append(np.abs(d["Y_gas"] - (1 - X)).max())
                el.append(np.abs(np.log(d["Y_carrier"] / X)).max())
                pe.append(1.0 * R / (g + 1) * (R / N) / (RHO0 * D_eff))  # cell Peclet at the surface
                ysum = max(ysum, np.abs(d["Y_tar"] + d["Y_gas"] + d["Y_carrier"] - 1).max())
                dev = max(dev, abs(el[-1] / (1.0 * (R / N) ** 2 / (8 * (g + 1) * RHO0 * D_eff)) - 1))
                self.assertTrue(np.all(d["Y_tar"] == 0.0))
            oa, ol = xt.orders(ea), xt.orders(el)
            xt.report("species steady, geometry %d, D %g, yinf %g, cell Pe %.3g..%.3g: |Y - exact| %s, orders %s; "
                      "|ln X/X_exact| %s, orders %s (= S dr^2/(8 (n+1) rho D_eff) to %.0e); |sum Y - 1| %.1e" % (
                          g, D, yinf, pe[0], pe[-1], fmt(ea), fmt(oa, "%.2f"), fmt(el), fmt(ol, "%.3f"), dev, ysum))
            # Each component is its own tridiagonal solve: sum Y = 1 holds to the round-off of
            # those solves, which grows like the condition number ~ N^2 (2.8e-13 at N = 512).
            self.assertLess(ysum, 1e-12)
            # The carrier's log error (its relative error) is second order at every cell Peclet
            # number measured (0.007 to 18).  Why: g = S r/(n+1) is linear, so the fitted
            # interior faces are exact (g(r_j) dr/(rho D_eff) is the exact integral between the
            # cell centres); the only truncation error is the surface half cell, fitted with
            # g(R) instead of its mean over [R - dr/2, R], which scales X in every cell by
            # exp(-S dr^2/(8 (n+1) rho D_eff)).  The measured error is that, to round-off.
            self.assertTrue(np.all(ol > 1.99), ol)
            self.assertLess(dev, 1e-6)
            # The absolute error is second order once the cell Peclet number is small; at
            # Pe_cell ~ 1-10 it is dominated by the last cell, whose exact value itself
            # changes with the grid (observed order 2 - Pe_cell/(4 ln 2) for this problem).
            # Levels whose coarse cell Peclet number is <= 0.25 (D = 1e-5: five; D = 1e-6: one in
            # the sphere and the cylinder; none for D = 2.5e-7 and the slab up to N = 512).
            fine = np.array(pe[:-1]) <= 0.25
            self.assertTrue(np.all(oa[fine] > 1.9), (oa, pe))
            checked.add(D if fine.any() else None)
        self.assertTrue({1e-5, 1e-6} <= checked, checked)

    def test_species_steady_limits(self):
        N, D = 32, 1e-6
        G_R = 1.0 * R / 3  # uniform S0 = 1 in a sphere: flux density at R
        # beta0 -> inf: Dirichlet X(R) = X_inf; the same exact solution with Y_R -> yinf.
        el = []
        for n in (16, 32, 64):
            d = pore("species", "N=%d" % n, "K=0", "steps=0", "D=%g" % D, "beta=1e12", "yinf=0.3")
            X = carrier_exact(d["r"], 2, D * EPS, 1e12, 0.3)
            el.append(np.abs(np.log(d["Y_carrier"] / X)).max())
        self.assertLess(abs(1 - carrier_exact(R, 2, D * EPS, 1e12, 0.3) / 0.7), 1e-9)
        self.assertTrue(np.all(xt.orders(el) > 1.99), el)
        # beta0 = 0 (closed film): the gas leaves by convection alone, Y_gas = 1 everywhere,
        # exactly (continuous and discrete), for any D.
        d = pore("species", "N=%d" % N, "K=0", "steps=0", "D=%g" % D, "beta=0")
        self.assertLess(np.abs(d["Y_gas"] - 1).max(), 1e-14)
        self.assertLess(np.abs(d["Y_carrier"]).max(), 1e-14)
        # D = 0 (plug flow): no ambient gas can enter against the outflow; the exact solution
        # is Y_gas = 1 in r < R (boundary layer of zero thickness at R), all produced gas leaves.
        # The scheme turns into upwinding and reproduces it exactly at any finite beta0.
        for beta in (1e-2, 1e6):
            d, h = pore("species", "N=%d" % N, "K=0", "steps=0", "D=0", "beta=%g" % beta, history=True)
            self.assertLess(np.abs(d["Y_gas"] - 1).max(), 1e-14)
            self.assertEqual(np.abs(d["Y_carrier"]).max(), 0.0)
            self.assertLess(abs(h["out_gas"][-1] / (G_R * R ** 2) - 1), 1e-13)  # steady: kg/s per 4 pi
            self.assertEqual(h["out_carrier"][-1], 0.0)
        # D -> 0: the boundary layer rho D_eff/g(R) = 3e-8 R is far inside the last cell, the
        # exact Y_gas at the cell centres is 1 to round-off.
        d = pore("species", "N=%d" % N, "K=0", "steps=0", "D=1e-12", "beta=1e-2")
        self.assertLess(np.abs(d["Y_gas"] - (1 - carrier_exact(d["r"], 2, 1e-12 * EPS, 1e-2, 0.0))).max(), 1e-14)
        xt.report("species limits: beta0 1e12 |ln X/X_exact| %s (orders %s); beta0 = 0 and D = 0: Y_gas = 1 "
                  "to round-off" % (fmt(el), fmt(xt.orders(el), "%.3f")))

    # ------------------------------------------------------------ plug flow with cracking
    def test_plug_flow_cracking_uniform_source_exact(self):
        # D = 0, K = 0, uniform source: Y_tar = ftar S/(S + k eps rho) in every cell solves both
        # the ODE and the discrete balance, so the escaped fraction 1/(1 + k eps rho/S) is exact.
        ftar, worst = 0.6, 0.0
        for g in (2, 1, 0):
            for k in (0.3, 3.0, 30.0):
                for N in (4, 16, 64):
                    d, h = pore("species", "geometry=%d" % g, "N=%d" % N, "K=0", "D=0", "steps=0", "ftar=%g" % ftar,
                                "k=%g" % k, "beta=1e-2", history=True)
                    produced = ftar * 1.0 * volume(g)
                    frac = h["out_tar"][-1] / produced
                    ex = 1 / (1 + k * EPS * RHO0 / 1.0)
                    worst = max(worst, abs(frac / ex - 1), np.abs(d["Y_tar"] / (ftar * ex) - 1).max(),
                                abs((h["out_tar"][-1] + h["cracked"][-1]) / produced - 1))
        xt.report("plug flow, uniform source: escaped tar fraction and Y_tar vs exact, worst rel. error %.1e" % worst)
        self.assertLess(worst, 1e-13)

    def test_plug_flow_cracking_linear_source_order(self):
        # S = S0 r/R (cell averages), D = 0, K = 0.  Tar flow F (per geometry factor) obeys
        #   dF/dr = ftar S r^n - k eps rho r^n F/G(r),  G(r) = int_0^r S r'^n dr' = S0 r^(n+2)/((n+2) R).
        # In x = r/R and f = F (n+2)/(ftar S0 R^(n+1)): df/dx = (n+2) x^(n+1) - c f/x^2, with
        # c = (n+2) k eps rho/S0; escape fraction f(1).  Reference: DOP853 at rtol 1e-12 from
        # x0 = 0.01 (quasi-steady start f = (n+2) x0^(n+3)/c; the error of the start decays like
        # exp(-c/x0)), cross-checked with the closed form f(1) = (n+2) int_0^1 x^(n+1) e^(c (1-1/x)) dx.
        ftar, Ns = 0.6, (8, 16, 32, 64, 128, 256)
        for g, k in ((2, 0.3), (2, 3.0), (2, 30.0), (1, 3.0)):
            c = (g + 2) * k * EPS * RHO0 / 1.0
            x0 = 0.01
            sol = solve_ivp(lambda x, f: [(g + 2) * x ** (g + 1) - c * f[0] / x ** 2], (x0, 1.0),
                            [(g + 2) * x0 ** (g + 3) / c], method="DOP853", rtol=1e-12, atol=1e-30)
            ref = sol.y[0, -1]
            closed = (g + 2) * quad(lambda x: x ** (g + 1) * np.exp(c * (1 - 1 / x)), 0, 1, epsabs=0, epsrel=1e-13,
                                    limit=200)[0]
            self.assertLess(abs(ref - closed), 1e-11)
            errs = []
            for N in Ns:
                d, h = pore("species", "geometry=%d" % g, "N=%d" % N, "K=0", "D=0", "steps=0", "ftar=%g" % ftar,
                            "k=%g" % k, "profile=linear", "beta=1e-2", history=True)
                produced = ftar * 1.0 * R ** (g + 1) / (g + 2)
                self.assertLess(abs((h["out_tar"][-1] + h["cracked"][-1]) / produced - 1), 1e-13)
                errs.append(abs(h["out_tar"][-1] / produced - ref))
            o = xt.orders(errs)
            xt.report("plug flow, linear source, geometry %d, k %g (escaped %.6f, ODE - closed form %.0e): "
                      "errors %s, orders %s" % (g, k, ref, ref - closed, fmt(errs), fmt(o, "%.3f")))
            # Upwind in this limit: first order (measured, not a target to beat).
            self.assertTrue(np.all((o > 0.9) & (o < 1.15)), o)
            self.assertLess(errs[-1], 1e-3)

    # ------------------------------------------------------------ transient (backward Euler)
    def _balances(self, h, S0, ftar, produced_volume):
        """Per-component mass balance residuals over the history, relative to the mass scale
        (initial pore gas + total production); and the carrier's relative to its own initial mass."""
        P = S0 * produced_volume * h["t"]
        tar = h["m_tar"] + h["out_tar"] + h["cracked"] - h["m_tar"][0] - ftar * P
        gas = h["m_gas"] + h["out_gas"] - h["cracked"] - h["m_gas"][0] - (1 - ftar) * P
        car = h["m_carrier"] + h["out_carrier"] - h["m_carrier"][0]
        scale = h["m_tar"][0] + h["m_gas"][0] + h["m_carrier"][0] + P[-1]
        return (np.abs(tar).max() / scale, np.abs(gas).max() / scale, np.abs(car).max() / scale,
                np.abs(car).max() / h["m_carrier"][0])

    def _check_fractions(self, d):
        Y = np.vstack([d["Y_tar"], d["Y_gas"], d["Y_carrier"]])
        self.assertTrue(np.all(np.isfinite(Y)) and np.all(np.isfinite(d["p"])))
        self.assertGreaterEqual(Y.min(), 0.0)
        self.assertLessEqual(Y.max(), 1.0 + 1e-15)
        s = np.abs(Y.sum(axis=0) - 1).max()
        self.assertLess(s, 1e-12)
        return s, Y.min()

    def test_transient_conservation_heating_cracking(self):
        # Heating 800 -> 1200 K in 10 s (the pores expel gas), Darcy-Forchheimer, cracking,
        # diffusion, Stefan-corrected film, ambient with gas; slab, cylinder with a linear
        # source, sphere.
        common = ["N=32", "steps=200", "t_end=10", "T1=1200", "K=1e-14", "C=1e7", "ftar=0.5", "k=2", "D=1e-6",
                  "beta=1e-2", "yinf=0.2"]
        for g, profile in ((2, "uniform"), (1, "linear"), (0, "uniform")):
            d, h = pore("species", "geometry=%d" % g, "profile=" + profile, *common, history=True)
            vol = volume(g) if profile == "uniform" else R ** (g + 1) / (g + 2)
            b = self._balances(h, 1.0, 0.5, vol)
            s, ymin = self._check_fractions(d)
            xt.report("transient heating, geometry %d, %s source (overpressure %.0f Pa): balance residuals tar %.1e "
                      "gas %.1e carrier %.1e (of its own inventory %.1e), |sum Y - 1| %.1e" % (
                          g, profile, d["p"].max() - PS, b[0], b[1], b[2], b[3], s))
            self.assertLess(max(b), 1e-12)
            self.assertGreater(h["cracked"][-1], 0.0)

    def test_transient_cooling_inflow_conserves(self):
        # Cooling 1200 -> 800 K with a tiny source: the pore gas contracts and the ambient gas
        # flows in through the surface (G < 0, out_carrier < 0).
        for D in (1e-6, 0.0):
            d, h = pore("species", "N=32", "steps=200", "t_end=10", "T=1200", "T1=800", "K=1e-13", "C=1e7",
                        "S0=1e-3", "ftar=0.5", "k=2", "D=%g" % D, "beta=1e-2", history=True)
            b = self._balances(h, 1e-3, 0.5, volume(2))
            s, ymin = self._check_fractions(d)
            self.assertTrue(np.all(h["G_surface"][1:] < 0), h["G_surface"])
            self.assertLess(h["out_carrier"][-1], 0.0)
            self.assertGreater(h["m_carrier"][-1], h["m_carrier"][0])
            xt.report("transient cooling (inflow), D %g: carrier taken in %.3e, balance residuals %s, |sum Y - 1| %.1e" % (
                D, -h["out_carrier"][-1], fmt(b, "%.1e"), s))
            self.assertLess(max(b), 1e-12)

    def test_transient_positivity_huge_steps_stiff_cracking(self):
        cases = [["t_end=1e5", "steps=10", "k=1e6", "D=1e-6"],   # h = 1e4 s, k h = 1e10
                 ["t_end=1e5", "steps=10", "k=2", "D=0"],
                 ["t_end=1", "steps=20", "k=1e6", "D=1e-6"],     # stiff cracking, small steps
                 ["t_end=1e5", "steps=10", "k=1e6", "D=1e-6", "T=1200", "T1=800", "S0=1e-3"]]  # inflow
        for extra in cases:
            kv = dict(a.split("=") for a in extra)
            d, h = pore("species", "N=32", "T1=1200", "K=1e-14", "C=1e7", "ftar=0.5", "beta=1e-2", "yinf=0.2",
                        *extra, history=True)
            self.assertTrue(all(np.all(np.isfinite(h[c])) for c in h.dtype.names))
            s, ymin = self._check_fractions(d)
            b = self._balances(h, float(kv.get("S0", 1.0)), 0.5, volume(2))
            xt.report("positivity %s: min Y %.2e, |sum Y - 1| %.1e, balance residuals %s" % (
                " ".join(extra), ymin, s, fmt(b[:3], "%.1e")))
            # Relative to the mass scale only: with h = 1e4 s the carrier's surface terms in and
            # out (~G h each) cancel to ~1e-20 kg, which is 1e-11 of its small inventory.
            self.assertLess(max(b[:3]), 1e-12)

    def test_transient_reaches_steady_state(self):
        # Constant T, ambient with gas: backward Euler's fixed point is the steady discrete
        # solution, so a long transient (h = 0.01 s, residence time of the pore gas ~ 0.2 s)
        # must reach the steady solve (steps = 0) to round-off.
        base = ["N=32", "ftar=0.5", "beta=1e-2", "K=1e-14", "C=1e7", "k=2", "D=1e-6", "T=1000", "T1=1000",
                "yinf=0.2"]
        s, hs = pore("species", "steps=0", *base, history=True)
        diffs = []
        for t_end in (2, 4, 8, 16):
            d, h = pore("species", "steps=%d" % (100 * t_end), "t_end=%g" % t_end, *base, history=True)
            diffs.append(max(np.abs(d[c] - s[c]).max() for c in ("Y_tar", "Y_gas", "Y_carrier")))
        dp = np.abs(d["p"] - s["p"]).max() / (s["p"].max() - PS)
        hstep = h["t"][-1] - h["t"][-2]
        rates = max(abs((h[c][-1] - h[c][-2]) / hstep / hs[c][-1] - 1) for c in ("out_tar", "out_gas", "cracked"))
        xt.report("approach to steady state: max |Y(t) - Y_steady| at t = 2, 4, 8, 16 s: %s; p %.1e (rel. to "
                  "overpressure), surface and cracking rates %.1e" % (fmt(diffs), dp, rates))
        self.assertTrue(np.all(np.diff(diffs[:3]) < 0))
        self.assertLess(diffs[-1], 1e-12)
        self.assertLess(dp, 1e-12)
        self.assertLess(rates, 1e-11)  # differences of cumulative sums over 1600 steps: ~1600 eps

    def test_transient_plug_flow_exact(self):
        # D = 0, K = 0 (p = ps), uniform source, heating 800 -> 1200 K in 1 s: a uniform
        # composition stays uniform, and with rho(t) = ps M/(R_g T(t)) (div g = S - eps drho/dt)
        #   eps rho dY_tar/dt = ftar S - S Y_tar - k eps rho Y_tar,   eps rho dX/dt = -S X  (carrier),
        # X = exp(-(S/eps) (R_g/(ps M)) int_0^t T dt) in closed form.  Backward Euler of the
        # scheme in this case is (with eps rho at the old time o and new time n):
        #   Y_tar (o/h + S + k n) = o/h Y_tar_old + ftar S,   X = X_old o/(o + S h),
        # which the run must reproduce to round-off, converging to the ODE at first order.
        T1, t_end, S, ftar, k = 1200.0, 1.0, 1.0, 0.5, 2.0
        rho = lambda t: PS * M / (RG * (T0 + (T1 - T0) * t / t_end))
        ode = solve_ivp(lambda t, y: [(ftar * S - S * y[0] - k * EPS * rho(t) * y[0]) / (EPS * rho(t)),
                                      -S * y[1] / (EPS * rho(t))], (0, t_end), [0.0, 1.0], method="DOP853",
                        rtol=1e-13, atol=1e-16).y[:, -1]
        closed = np.exp(-(S / EPS) * RG / (PS * M) * (T0 + T1) / 2 * t_end)
        self.assertLess(abs(ode[1] / closed - 1), 1e-11)
        errs, worst = [], 0.0
        for steps in (10, 20, 40, 80, 160):
            d = pore("species", "N=16", "K=0", "D=0", "T1=%g" % T1, "t_end=%g" % t_end, "steps=%d" % steps,
                     "ftar=%g" % ftar, "k=%g" % k, "beta=1e-2", "yinf=0")
            h, yt, x = t_end / steps, 0.0, 1.0
            for n in range(1, steps + 1):
                o, nw = EPS * rho((n - 1) * h), EPS * rho(n * h)
                yt, x = (o / h * yt + ftar * S) / (o / h + S + k * nw), x * o / (o + S * h)
            worst = max(worst, np.abs(d["Y_tar"] / yt - 1).max(), np.abs(d["Y_carrier"] / x - 1).max())
            errs.append(max(abs(yt - ode[0]), abs(x - ode[1])))
        o = xt.orders(errs)
        xt.report("transient plug flow (heating, uniform): run vs backward-Euler recurrence %.1e; vs ODE errors %s, "
                  "orders %s" % (worst, fmt(errs), fmt(o, "%.2f")))
        self.assertLess(worst, 1e-12)
        self.assertTrue(np.all(o > 0.95) and abs(o[-1] - 1) < 0.1, o)

    def test_transient_first_order_in_time(self):
        # Backward Euler: successive differences of the final Y for h, h/2, ... shrink by 2.
        base = ["N=32", "ftar=0.5", "beta=1e-2", "K=1e-14", "C=1e7", "k=2", "D=1e-6", "T1=1200", "t_end=2"]
        Ys = []
        for steps in (25, 50, 100, 200, 400, 800):
            d = pore("species", "steps=%d" % steps, *base)
            Ys.append(np.concatenate([d["Y_tar"], d["Y_gas"], d["Y_carrier"]]))
        diffs = [np.abs(Ys[i] - Ys[i + 1]).max() for i in range(len(Ys) - 1)]
        o = xt.orders(diffs)
        xt.report("time order (heating, h = 0.08 .. 0.0025 s): differences %s, orders %s" % (fmt(diffs), fmt(o, "%.2f")))
        # h = 0.08 s is not small against the residence time of the pore gas (~0.2 s): the
        # order approaches 1 from above.
        self.assertTrue(np.all(o > 0.95) and np.all(np.diff(o) < 0) and abs(o[-1] - 1) < 0.1, o)

    # ------------------------------------------------------------ bad input
    def test_bad_input_messages(self):
        for mode, arg, words in (("darcy", "K=-1e-14", ("permeability", "-1e-14")),
                                 ("species", "K=-1e-14", ("permeability", "-1e-14")),
                                 ("darcy", "mu=0", ("viscosity", "got 0")),
                                 ("species", "mu=0", ("viscosity", "got 0")),
                                 ("darcy", "C=-1", ("Forchheimer", "-1")),
                                 ("species", "D=-1e-6", ("diffusivity", "-5e-07")),
                                 ("species", "beta=-1", ("beta0", "-1")),
                                 ("species", "eps=0", ("eps",)),
                                 ("species", "N=0", ("N must be",)),
                                 ("darcy", "profile=parabolic", ("profile", "parabolic")),
                                 ("darcy", "Kay=1", ("unknown argument", "Kay"))):
            p = run(mode, "steps=0", arg) if mode == "species" else run(mode, arg)
            self.assertNotEqual(p.returncode, 0, (mode, arg))
            self.assertEqual(p.stdout, "", (mode, arg))
            self.assertIn("ERROR", p.stderr)
            for w in words:
                self.assertIn(w, p.stderr, (mode, arg, p.stderr))

    # ------------------------------------------------------------ converting particles
    def test_darcy_in_converting_particle(self):
        out = {}
        for K in (None, 1e-8, 1e-13, 1e-15):
            c = beech_case("gronli", end_time=1200.0, output_interval=50.0)
            if K:
                c["conversion"]["permeability"] = K
            r = xt.run_particle(c)
            e, m = balances(r.data)
            self.assertLess(e, 1e-11)
            self.assertLess(m, 1e-12)
            out[K] = (r.data["released_tar"][-1], r.summary["pore_overpressure_max"])
        self.assertLess(abs(out[1e-8][0] / out[None][0] - 1), 1e-8)      # high permeability = uniform pressure
        self.assertLess(out[1e-15][0], out[1e-13][0])                     # higher pressure: more tar cracked
        self.assertLess(out[1e-13][0], out[None][0])
        self.assertGreater(out[1e-15][1], 10 * out[1e-13][1])             # overpressure ~ 1/K
        xt.report("Groenli beech 1200 s: tar released %.4e (uniform p), %.4e (K 1e-13, dp %.0f Pa), %.4e (K 1e-15, dp %.0f Pa)" % (
            out[None][0], out[1e-13][0], out[1e-13][1], out[1e-15][0], out[1e-15][1]))


if __name__ == "__main__":
    unittest.main()
