# SPDX-License-Identifier: GPL-3.0-or-later
"""Verification of xdem-particle (resolved 1-D conduction) against exact series.

Run from the repository root:
    /usr/bin/python3 -m unittest discover -s tests -v

Problem: uniform T0 = 300 K, ambient T_inf = 400 K, convective surface, R = 0.01 m,
k = 1 W/(m K), rho c = 1e6 J/(m3 K), so Fo = t / 100 s; h = Bi k / R.  Errors are
max over output times with Fo >= 0.05 (earlier, the initial jump between T0
and the surface condition is still a sharp layer that coarse grids and steps
do not resolve: every discretisation is pre-asymptotic there) of
|T - T_exact| / |T0 - T_inf|.  Exact values: tests/analytic_conduction.py.

Measured (build of the first solver version): spatial orders 1.96-2.03 on
16 -> 32 cells for all of T_center, T_mean, T_surface; temporal orders
0.97-1.01 (euler) and 2.00-2.01 (trbdf2) on the finest pair; default settings
(cells from accuracy 1e-3) max error 5.4e-4 (cylinder, Bi = 10, mean; 5.6e-3 with the
former 10 cells); energy imbalance <= 4e-14.

Printed numbers (orders, errors) are the measured results to quote; set
XDEM_TEST_QUIET=1 to silence them.
"""
import math
import unittest

import numpy as np
from scipy import special

import analytic_conduction as A
import xdem_testutil as U

GEOMETRIES = A.GEOMETRIES
BIOTS = (0.1, 1.0, 10.0, 100.0)
FO_MIN = 0.05          # errors are taken over output times with Fo >= FO_MIN
QUANTITIES = ("T_center", "T_mean", "T_surface")


def props(geometry, Bi, **kw):
    return A.Case(geometry, Bi, **kw)


def end_time(p, Fo_end=1.0):
    # round the physical end time (R^2 rho c / k = 100.00000000000001 s in binary)
    # to a value the program can reach with exact multiples of the output step
    return float(round(p.time_scale * Fo_end, 9))


def exact(p, quantity, t):
    return {"T_center": p.center, "T_mean": p.mean, "T_surface": p.surface}[quantity](t)


def errors_vs_exact(p, res, Fo_min=FO_MIN):
    """{quantity: max normalised error over rows with Fo >= Fo_min}."""
    t = res["time"]
    sel = p.fourier(t) >= Fo_min * (1 - 1e-9)
    scale = abs(p.T0 - p.T_inf)
    return {q: float(np.max(np.abs(res[q][sel] - exact(p, q, t[sel])))) / scale for q in QUANTITIES}


def errors_vs_reference(p, res, ref, Fo_min=FO_MIN):
    """Self-consistency: max normalised difference to a reference run (same rows)."""
    t = res["time"]
    np.testing.assert_allclose(t, ref["time"], rtol=0, atol=1e-9)
    sel = p.fourier(t) >= Fo_min * (1 - 1e-9)
    scale = abs(p.T0 - p.T_inf)
    return {q: float(np.max(np.abs(res[q][sel] - ref[q][sel]))) / scale for q in QUANTITIES}


# ---------------------------------------------------------------------------
# 1. The analytic module itself (no binary needed)
# ---------------------------------------------------------------------------
class AnalyticSeriesTest(unittest.TestCase):
    """Self-tests of tests/analytic_conduction.py."""

    def test_first_eigenvalue_incropera_table_5_1(self):
        # The table prints 4 significant digits: agreement to half a unit of
        # the last digit (5e-5) is all it can confirm.
        for Bi, row in A.INCROPERA_TABLE_5_1.items():
            for g, (zeta1, C1) in row.items():
                z = A.eigenvalues(g, Bi, 1)[0]
                C = A.coefficients(g, z)
                with self.subTest(geometry=g, Bi=Bi):
                    self.assertAlmostEqual(z, zeta1, delta=5e-5)
                    self.assertAlmostEqual(float(C), C1, delta=5e-5)

    def test_eigenvalues_are_roots_in_their_brackets(self):
        # Each z_m must be a root of the pole-free form F(z) of its equation to
        # rounding: |F(z_m)| <= 1e-13 |F'| max(z, 1) (a few ulp of z times the
        # slope), lie inside its bracket and increase: no root skipped or doubled.
        for g in GEOMETRIES:
            for Bi in (1e-3, 0.1, 1.0, 10.0, 100.0, 1e4):
                z = A.eigenvalues(g, Bi, 400)
                br = A.eigenvalue_brackets(g, Bi, 400)
                with self.subTest(geometry=g, Bi=Bi):
                    self.assertTrue(np.all(np.diff(z) > 0))
                    self.assertTrue(np.all((z >= br[:, 0]) & (z <= br[:, 1])))
                    if g == "slab":
                        res = z * np.sin(z) - Bi * np.cos(z)
                        slope = Bi + z
                    elif g == "cylinder":
                        res = z * special.j1(z) - Bi * special.j0(z)
                        slope = (z + Bi) * np.sqrt(2 / (np.pi * z))
                    else:
                        res = (1 - Bi) * np.sin(z) - z * np.cos(z)
                        slope = 1 + Bi + z
                    self.assertLess(np.max(np.abs(res) / (slope * np.maximum(z, 1.0))), 1e-13)

    def test_truncation(self):
        # Doubling the term count must not change theta by more than the
        # documented accuracy (1e-13) anywhere in Fo in [1e-5, 10]; and the
        # coefficient bound |C_m X_m| <= 2 on which the term rule rests holds.
        Fo = np.logspace(-5, 1, 61)
        x = np.linspace(0, 1, 51)
        for g in GEOMETRIES:
            for Bi in (0.01, 0.1, 1.0, 10.0, 100.0):
                M = A.terms_needed(Fo.min())
                with self.subTest(geometry=g, Bi=Bi):
                    for f in (A.theta_center, A.theta_surface, A.theta_mean):
                        d = np.abs(f(g, Bi, Fo) - f(g, Bi, Fo, terms=2 * M))
                        self.assertLess(d.max(), 1e-13, f.__name__)
                    z = A.eigenvalues(g, Bi, 3000)
                    self.assertLessEqual(np.abs(A.coefficients(g, z) * A.profile(g, z, x)).max(), 2.0)
                    self.assertTrue(np.all(z >= np.pi * np.arange(z.size)))

    def test_initial_limit(self):
        # theta(Fo -> 0+) -> 1 with the known short-time laws:
        #  centre: unaffected until the diffusion front arrives (~erfc(1/(2 sqrt Fo))
        #          = erfc(11) ~ 1e-54 at Fo = 2e-3): |theta_c - 1| < 1e-13 (rounding);
        #  surface: semi-infinite solid, theta_s = erfcx(Bi sqrt Fo) (Carslaw &
        #          Jaeger 2.7) -- exact for the slab until the centre feels it
        #          (1e-13), plus the curvature term -(n/2) Bi Fo for cylinder and
        #          sphere (bound 0.6 n Bi Fo);
        #  mean:   (1 - theta_m)/((n+1) Bi Fo) = 1 - 4 beta/(3 sqrt pi) + O(beta^2),
        #          beta = Bi sqrt Fo (time average of erfcx), bound beta^2 + n Bi Fo.
        for g in GEOMETRIES:
            n = A.SHAPE_INDEX[g]
            for Bi in BIOTS:
                with self.subTest(geometry=g, Bi=Bi):
                    self.assertLess(abs(A.theta_center(g, Bi, [2e-3])[0] - 1.0), 1e-13)
                    for Fo in (1e-6, 1e-5, 1e-4):
                        ts = A.theta_surface(g, Bi, [Fo])[0]
                        semi = special.erfcx(Bi * math.sqrt(Fo))
                        self.assertLess(abs(ts - semi), 1e-13 + 0.6 * n * Bi * Fo)
                    for Fo in (1e-6, 1e-5, 1e-4):
                        beta = Bi * math.sqrt(Fo)
                        if beta > 0.01:
                            continue
                        tm = A.theta_mean(g, Bi, [Fo])[0]
                        rel = (1 - tm) / ((n + 1) * Bi * Fo) - 1
                        self.assertLess(abs(rel + 4 * beta / (3 * math.sqrt(math.pi))),
                                        beta ** 2 + n * Bi * Fo + 1e-9)
                    self.assertEqual(A.theta_mean(g, Bi, [0.0])[0], 1.0)

    def test_energy_balance_of_series(self):
        # rho c V dT_mean/dt = -h A (T_s - T_inf) with V/A = R/(n+1) gives
        # theta_m(a) - theta_m(b) = (n+1) Bi int_a^b theta_s dFo: the mean and the
        # surface series must agree to the quadrature accuracy (~1e-13).
        for g in GEOMETRIES:
            for Bi in BIOTS:
                for a, b in ((1e-4, 0.05), (1e-3, 1.0), (0.05, 3.0)):
                    with self.subTest(geometry=g, Bi=Bi, Fo=(a, b)):
                        lhs = A.theta_mean(g, Bi, [a])[0] - A.theta_mean(g, Bi, [b])[0]
                        rhs = A.surface_flux_integral(g, Bi, a, b)
                        self.assertLess(abs(lhs - rhs), 1e-12)

    def test_single_term_limit(self):
        # For large Fo the series is its first term; the neglected terms are
        # bounded by 2 sum_{m>=2} exp(-z_m^2 Fo) (|C_m X_m| <= 2).  Incropera
        # states the one-term centre value is within 2 % for Fo > 0.2.
        Fo = np.linspace(0.2, 3.0, 57)
        for g in GEOMETRIES:
            for Bi in BIOTS:
                z = A.eigenvalues(g, Bi, 60)
                C = A.coefficients(g, z)
                rest = 2 * np.exp(-np.multiply.outer(Fo, z[1:] ** 2)).sum(axis=1)
                with self.subTest(geometry=g, Bi=Bi):
                    one = C[0] * np.exp(-z[0] ** 2 * Fo)
                    ex = A.theta_center(g, Bi, Fo)
                    self.assertTrue(np.all(np.abs(ex - one) <= rest + 1e-15))
                    self.assertLess(np.max(np.abs(one / ex - 1)), 0.02)
                    one_m = one * A.mean_factor(g, z[0])
                    self.assertTrue(np.all(np.abs(A.theta_mean(g, Bi, Fo) - one_m) <= rest + 1e-15))


# ---------------------------------------------------------------------------
# 2. xdem-particle against the series
# ---------------------------------------------------------------------------
class ParticleConvergenceTest(unittest.TestCase):
    """Convergence orders and accuracy of the resolved model (lumped "never")."""

    @classmethod
    def setUpClass(cls):
        U.require_binary(cls)

    # (a) spatial order --------------------------------------------------------
    # TR-BDF2, fixed dt = 1/32 s (dFo = 3.1e-4; a binary fraction so that the
    # output interval 1 s is an exact multiple): the time error is measured below
    # (run with dt/2) and must be < 2 % of the spatial error at the finest
    # grid, so it shifts the finest observed order by < log2(1.04) = 0.06.
    SPATIAL_CELLS = (4, 8, 16, 32)
    SPATIAL_DT = 0.03125
    SPATIAL_MIN_ORDER = 1.8   # second-order scheme (spec): 2 minus pre-asymptotic slack

    def test_a_spatial_order(self):
        jobs, keys = [], []
        for g in GEOMETRIES:
            for Bi in BIOTS:
                p = props(g, Bi)
                for N in self.SPATIAL_CELLS:
                    jobs.append(U.conduction_case(g, Bi, cells=N, scheme="trbdf2", time_step=self.SPATIAL_DT,
                                                  end_time=end_time(p), output_interval=1.0, props=p))
                    keys.append((g, Bi, N, self.SPATIAL_DT))
                Nf = self.SPATIAL_CELLS[-1]
                jobs.append(U.conduction_case(g, Bi, cells=Nf, scheme="trbdf2", time_step=self.SPATIAL_DT / 2,
                                              end_time=end_time(p), output_interval=1.0, props=p))
                keys.append((g, Bi, Nf, self.SPATIAL_DT / 2))
        res = dict(zip(keys, U.run_many(jobs)))
        lines = ["", "SPATIAL convergence (TR-BDF2, dt = %g s = %g Fo); max normalised error, Fo in [%g, 1]"
                 % (self.SPATIAL_DT, self.SPATIAL_DT / 100, FO_MIN),
                 "%-9s %6s %-9s %s | %s | time err(N=%d)" % ("geometry", "Bi", "quantity",
                                                          " ".join("N=%-7d" % N for N in self.SPATIAL_CELLS),
                                                          "orders", self.SPATIAL_CELLS[-1])]
        for g in GEOMETRIES:
            for Bi in BIOTS:
                p = props(g, Bi)
                errs = {N: errors_vs_exact(p, res[(g, Bi, N, self.SPATIAL_DT)]) for N in self.SPATIAL_CELLS}
                Nf = self.SPATIAL_CELLS[-1]
                terr = errors_vs_reference(p, res[(g, Bi, Nf, self.SPATIAL_DT)], res[(g, Bi, Nf, self.SPATIAL_DT / 2)])
                for q in QUANTITIES:
                    e = [errs[N][q] for N in self.SPATIAL_CELLS]
                    o = U.orders(e)
                    # dt/2 run differs from the dt run by 3/4 of the dt run's time error (order 2)
                    te = terr[q] * 4 / 3
                    lines.append("%-9s %6g %-9s %s | %s | %.1e" % (g, Bi, q, " ".join("%.3e" % v for v in e),
                                                                " ".join("%5.2f" % v for v in o), te))
                    with self.subTest(geometry=g, Bi=Bi, quantity=q):
                        self.assertLess(te, 0.02 * e[-1], "time error not negligible; test set-up invalid")
                        # finest two pairs (8->16, 16->32) must show second order
                        self.assertTrue(np.all(o[-2:] >= self.SPATIAL_MIN_ORDER),
                                        "observed spatial orders %s < %g; errors %s" % (o, self.SPATIAL_MIN_ORDER, e))
        U.report("\n".join(lines))

    # (b) temporal order -------------------------------------------------------
    # Same N = 64 for all runs; the reference is a TR-BDF2 run with the same N
    # and dt = dt_min/16 (self-consistency: the spatial error is identical in
    # all runs and cancels exactly; the reference's own time error is
    # 1/256 of the finest TR-BDF2 error, shifting the order by < 0.01).
    TEMPORAL_CELLS = 64
    TEMPORAL_DT = (1.0, 0.5, 0.25, 0.125, 0.0625)   # s; dFo = 0.01 ... 6.25e-4
    ORDER_RANGE = {"euler": (0.9, 1.2), "trbdf2": (1.8, 2.3)}

    def test_b_temporal_order(self):
        jobs, keys = [], []
        for g in GEOMETRIES:
            for Bi in BIOTS:
                p = props(g, Bi)
                for scheme in ("euler", "trbdf2"):
                    for dt in self.TEMPORAL_DT:
                        jobs.append(U.conduction_case(g, Bi, cells=self.TEMPORAL_CELLS, scheme=scheme, time_step=dt,
                                                      end_time=end_time(p), output_interval=1.0, props=p))
                        keys.append((g, Bi, scheme, dt))
                dref = self.TEMPORAL_DT[-1] / 16
                jobs.append(U.conduction_case(g, Bi, cells=self.TEMPORAL_CELLS, scheme="trbdf2", time_step=dref,
                                              end_time=end_time(p), output_interval=1.0, props=p))
                keys.append((g, Bi, "ref", dref))
        res = dict(zip(keys, U.run_many(jobs)))
        lines = ["", "TEMPORAL convergence (N = %d, fixed steps dt = %s s; error vs same-N reference, "
                 "self-consistency)" % (self.TEMPORAL_CELLS, ", ".join("%g" % d for d in self.TEMPORAL_DT))]
        for g in GEOMETRIES:
            for Bi in BIOTS:
                p = props(g, Bi)
                ref = res[(g, Bi, "ref", self.TEMPORAL_DT[-1] / 16)]
                for scheme in ("euler", "trbdf2"):
                    lo, hi = self.ORDER_RANGE[scheme]
                    for dt in self.TEMPORAL_DT:
                        r = res[(g, Bi, scheme, dt)]
                        # spec: fixed steps of exactly time_step when output_interval is a multiple
                        with self.subTest(geometry=g, Bi=Bi, scheme=scheme, dt=dt, check="step count"):
                            self.assertEqual(int(r["substeps"][-1]), int(round(end_time(p) / dt)))
                    errs = [errors_vs_reference(p, res[(g, Bi, scheme, dt)], ref) for dt in self.TEMPORAL_DT]
                    for q in QUANTITIES:
                        e = [x[q] for x in errs]
                        o = U.orders(e)
                        lines.append("%-9s %6g %-7s %-9s %s | orders %s" % (
                            g, Bi, scheme, q, " ".join("%.3e" % v for v in e), " ".join("%5.2f" % v for v in o)))
                        with self.subTest(geometry=g, Bi=Bi, scheme=scheme, quantity=q):
                            # finest two pairs must lie in the order range of the scheme
                            self.assertTrue(np.all((o[-2:] >= lo) & (o[-2:] <= hi)),
                                            "observed temporal orders %s outside [%g, %g]; errors %s"
                                            % (o, lo, hi, e))
        U.report("\n".join(lines))

    # (c) default settings -----------------------------------------------------
    # The default grid (no `cells`) is chosen for accuracy 1e-3 of |T0 - T_inf| at the
    # particle's Biot number (core: cells_for_accuracy, from the semi-discrete error of the
    # scheme; tests/test_particle_accuracy.py covers Bi = 0.01-100 at Fo >= 0.02).  Here the
    # bound is that 1e-3 itself, at Fo in [0.05, 1]; no particle is lumped (all Bi here are
    # far above 2.5 x accuracy).
    DEFAULT_BOUND = 1e-3

    def test_c_default_settings(self):
        jobs, keys = [], []
        for g in GEOMETRIES:
            for Bi in BIOTS:
                p = props(g, Bi)
                jobs.append(U.conduction_case(g, Bi, props=p, solver=False, end_time=end_time(p), output_interval=1.0))
                keys.append((g, Bi))
        res = dict(zip(keys, U.run_many(jobs)))
        lines = ["", "DEFAULT settings (no solver block, cells from accuracy, adaptive TR-BDF2): max normalised error, "
                 "Fo in [%g, 1]" % FO_MIN,
                 "%-9s %6s %5s %10s %10s %10s %7s %6s %10s" % ("geometry", "Bi", "cells", "T_center", "T_mean",
                                                              "T_surface", "steps", "lumped", "cpu_s")]
        for (g, Bi), r in res.items():
            p = props(g, Bi)
            e = errors_vs_exact(p, r)
            lumped = int(r["lumped"].max())
            lines.append("%-9s %6g %5d %10.3e %10.3e %10.3e %7d %6d %10.2e" % (
                g, Bi, r.summary["cells"], e["T_center"], e["T_mean"], e["T_surface"], r.summary["steps"], lumped,
                r.summary["cpu_time_s"]))
            with self.subTest(geometry=g, Bi=Bi):
                self.assertEqual(lumped, 0)
                self.assertLess(max(e.values()), self.DEFAULT_BOUND, "default-settings error %s" % e)
        U.report("\n".join(lines))


class ParticleOutputTest(unittest.TestCase):
    """CSV rows/columns and summary keys as specified."""

    @classmethod
    def setUpClass(cls):
        U.require_binary(cls)

    def test_rows_columns_summary(self):
        # Spec: header line, rows at t = 0, dt_out, 2 dt_out, ..., end_time (the
        # last row at end_time even when it is not a multiple), the listed
        # columns; substeps cumulative; lumped 0/1; summary cpu_time_s and steps.
        p = props("sphere", 1.0)
        r = U.run_particle(U.conduction_case("sphere", 1.0, props=p, end_time=10.0, output_interval=3.0))
        for col in U.PARTICLE_COLUMNS:
            self.assertIn(col, r.header)
        np.testing.assert_allclose(r["time"], [0.0, 3.0, 6.0, 9.0, 10.0], rtol=0, atol=1e-12)
        self.assertEqual(r["substeps"][0], 0)
        self.assertTrue(np.all(np.diff(r["substeps"]) >= 1))
        self.assertTrue(set(np.unique(r["lumped"])) <= {0.0, 1.0})
        self.assertEqual(r["T_center"][0], p.T0)
        self.assertEqual(r["T_mean"][0], p.T0)
        for q in ("Q_convection", "Q_radiation", "Q_surface", "Q_volume"):
            self.assertEqual(r[q][0], 0.0)
        self.assertIn("cpu_time_s", r.summary)
        self.assertGreaterEqual(r.summary["cpu_time_s"], 0.0)
        self.assertEqual(int(r.summary["steps"]), int(r["substeps"][-1]))

    def test_fixed_step_not_dividing_interval(self):
        # "time_step > 0 = fixed internal steps" of at most that size: 10 s
        # intervals with dt = 0.3 s need ceil(10/0.3) = 34 steps each.
        p = props("sphere", 1.0)
        r = U.run_particle(U.conduction_case("sphere", 1.0, props=p, end_time=30.0, output_interval=10.0,
                                             time_step=0.3))
        np.testing.assert_array_equal(np.diff(r["substeps"]), [34, 34, 34])


# ---------------------------------------------------------------------------
# 3. Energy conservation and independent checks of the CSV columns
# ---------------------------------------------------------------------------
SIGMA = 5.670374419e-8
T_REF = 298.15


def volume(geometry, R):
    return {"slab": R, "cylinder": math.pi * R * R, "sphere": 4.0 / 3.0 * math.pi * R ** 3}[geometry]


def area(geometry, R):
    return {"slab": 1.0, "cylinder": 2 * math.pi * R, "sphere": 4 * math.pi * R * R}[geometry]


def poly_integral(c, T0, T1):
    c = [c] if np.isscalar(c) else list(c)
    F = lambda T: sum(ck * T ** (k + 1) / (k + 1) for k, ck in enumerate(c))
    return F(T1) - F(T0)


class ParticleEnergyTest(unittest.TestCase):
    """energy(t) - energy(0) == sum of cumulative Q_* (to 1e-10 of the exchange)."""

    @classmethod
    def setUpClass(cls):
        U.require_binary(cls)

    # Conservation bound 1e-10: the finite-volume update is conservative by
    # construction, so the only sources of imbalance are the nonlinear
    # (Newton) solve and rounding.  Rounding: ~1e-15 relative per step times
    # <= 1e4 steps and the 15 significant digits printed in the CSV give
    # ~1e-12; 1e-10 leaves room for a converged Newton iteration (residual
    # well below the temperature tolerance) but catches any missing flux term
    # (a wrong term is O(1e-3..1) of the exchange).
    CONSERVATION = 1e-10

    def cases(self):
        base = lambda g, Bi: U.conduction_case(g, Bi, props=props(g, Bi), end_time=100.0, output_interval=5.0)
        out = {}
        c = base("sphere", 10.0); c["solver"].update(scheme="trbdf2", time_step=0.5)
        out["sphere Bi=10 constant props"] = c
        c = base("sphere", 1.0)
        c["material"]["emissivity"] = 0.8
        c["ambient"]["radiation_temperature"] = 1000.0
        out["sphere radiation T_rad=1000 K, adaptive"] = c
        c = base("cylinder", 1.0)
        c["material"]["emissivity"] = 0.9
        c["ambient"]["incident_radiation"] = 5.0e4
        c["solver"].update(scheme="euler", time_step=0.25)
        out["cylinder incident G=5e4, euler"] = c
        c = base("slab", 10.0)
        c["material"]["specific_heat"] = [500.0, 1.5, 1e-4]   # J/(kg K), in T [K]
        c["material"]["conductivity"] = [0.4, 2e-3]            # W/(m K)
        c["material"]["emissivity"] = 0.7
        c["ambient"]["radiation_temperature"] = 900.0
        out["slab c(T), k(T), radiation, adaptive"] = c
        c = base("sphere", 10.0)
        c["material"]["specific_heat"] = [500.0, 1.5, 1e-4]
        c["material"]["conductivity"] = [0.4, 2e-3]
        c["material"]["emissivity"] = 0.5
        c["ambient"]["radiation_temperature"] = 1200.0
        c["solver"].update(scheme="trbdf2", time_step=0.5)
        out["sphere c(T), k(T), radiation, fixed"] = c
        c = base("sphere", 0.05)
        c["material"]["emissivity"] = 0.8
        c["ambient"]["radiation_temperature"] = 1000.0
        c["solver"]["lumped"] = "always"
        out["sphere lumped, radiation"] = c
        c = base("sphere", 1.0)
        c["initial_temperature"] = 1500.0
        c["ambient"]["temperature"] = 300.0
        c["material"]["emissivity"] = 0.9
        c["ambient"]["radiation_temperature"] = 300.0
        out["sphere cooling 1500 K, radiating"] = c
        c = base("cylinder", 1.0)
        del c["solver"]
        c["material"]["specific_heat"] = [800.0, 0.5]
        out["cylinder c(T), all defaults"] = c
        return out

    def check_energy(self, name, case, r):
        d = r.data
        dE = d["energy"] - d["energy"][0]
        Q = d["Q_convection"] + d["Q_radiation"] + d["Q_surface"] + d["Q_volume"]
        scale = max(np.max(np.abs(dE)), np.max(np.abs(d["Q_convection"])), np.max(np.abs(d["Q_radiation"])))
        imbalance = float(np.max(np.abs(dE - Q))) / scale
        g, R = case["geometry"], case["radius"]
        rho, cp = case["material"]["density"], case["material"]["specific_heat"]
        # independent: mass = rho V, energy(0) = rho V int_298.15^T0 c dT (spec units)
        E0 = rho * volume(g, R) * poly_integral(cp, T_REF, case["initial_temperature"])
        with self.subTest(case=name, check="conservation"):
            self.assertLess(imbalance, self.CONSERVATION,
                            "energy change vs sum of Q: max |dE - Q| / scale = %.3e" % imbalance)
        with self.subTest(case=name, check="mass, energy(0)"):
            np.testing.assert_allclose(d["mass"], rho * volume(g, R), rtol=1e-12)
            self.assertAlmostEqual(d["energy"][0], E0, delta=1e-12 * abs(E0) + 1e-9)
        return imbalance, scale

    def test_d_energy_conservation(self):
        cases = self.cases()
        res = U.run_many(list(cases.values()))
        lines = ["", "ENERGY conservation: max_t |E(t)-E(0) - sum Q(t)| / max exchange"]
        for (name, case), r in zip(cases.items(), res):
            imb, scale = self.check_energy(name, case, r)
            lines.append("  %-42s %.2e  (exchange %.4g J, Q_rad %.4g J, lumped %d)"
                         % (name, imb, scale, r["Q_radiation"][-1], int(r["lumped"].max())))
        U.report("\n".join(lines))

    def test_energy_consistent_with_mean_temperature(self):
        # Self-consistency: for constant c the energy column must be
        # rho c V (T_mean - 298.15) exactly (1e-12 relative: rounding of 15 digits).
        p = props("cylinder", 10.0)
        r = U.run_particle(U.conduction_case("cylinder", 10.0, props=p, end_time=50.0, output_interval=5.0))
        E = p.density * p.specific_heat * volume("cylinder", p.radius) * (r["T_mean"] - T_REF)
        np.testing.assert_allclose(r["energy"], E, rtol=1e-11, atol=1e-9 * np.max(np.abs(E)))

    def test_flux_laws(self):
        # Independent check of the surface laws from the printed surface
        # temperature: Q_convection(t) = int h A (T_inf - T_s) dt and
        # Q_radiation(t) = int A eps (sigma T_rad^4 - sigma T_s^4) dt, by the
        # trapezoidal rule on output rows every 0.1 s with internal steps of
        # 0.01 s.  The trapezoidal error over 100 s is ~ dt_out^2 / 12 * |f''|
        # integrated, i.e. < 1e-4 of the total here; the implicit scheme's own
        # flux is exact for its steps, so 2e-3 relative catches a wrong
        # coefficient (area, emissivity, sigma, h) but not quadrature error.
        p = props("sphere", 1.0)
        case = U.conduction_case("sphere", 1.0, props=p, scheme="trbdf2", time_step=0.01,
                                 end_time=100.0, output_interval=0.1)
        case["material"]["emissivity"] = 0.6
        case["ambient"]["radiation_temperature"] = 1100.0
        r = U.run_particle(case)
        t, Ts = r["time"], r["T_surface"]
        A_ = area("sphere", p.radius)
        qc = p.h * A_ * (p.T_inf - Ts)
        qr = A_ * 0.6 * SIGMA * (1100.0 ** 4 - Ts ** 4)
        trap = lambda f: np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(t))])
        for name, col, f in (("convection", "Q_convection", qc), ("radiation", "Q_radiation", qr)):
            with self.subTest(flux=name):
                ref = trap(f)
                rel = np.max(np.abs(r[col] - ref)) / np.max(np.abs(ref))
                U.report("  flux law %-10s: max |Q - trapezoid| / max|Q| = %.2e" % (name, rel))
                self.assertLess(rel, 2e-3)

    def test_heat_sources_energy(self):
        # "heat_sources": {surface_flux W/m2, volumetric W/m3}: Q_surface and
        # Q_volume must be P t and enter the energy balance.
        p = props("sphere", 1.0)
        case = U.conduction_case("sphere", 1.0, props=p, end_time=50.0, output_interval=5.0)
        case["heat_sources"] = {"surface_flux": 2.0e4, "volumetric": 1.0e6}
        r = U.run_particle(case, check=False)
        self.assertEqual(r.returncode, 0, r.stderr)
        t = r["time"]
        np.testing.assert_allclose(r["Q_surface"], 2.0e4 * area("sphere", p.radius) * t, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(r["Q_volume"], 1.0e6 * volume("sphere", p.radius) * t, rtol=1e-10, atol=1e-12)
        imb, _ = self.check_energy("heat_sources", case, r)
        U.report("  heat_sources: imbalance %.2e" % imb)


class ParticleCorrelationTest(unittest.TestCase):
    """ambient.velocity + gas: h from Ranz-Marshall (and packed-bed factor)."""

    @classmethod
    def setUpClass(cls):
        U.require_binary(cls)

    def test_velocity_gives_ranz_marshall_h(self):
        # Nu = 2 + 0.6 Re^1/2 Pr^1/3, Re = rho U d / mu, d = 2R, h = f Nu k_g / d,
        # f = 1 + 1.5 (1 - eps) (spec/header).  The run with "velocity" must equal
        # the run with that h given directly (same discretisation: 1e-12 K).
        gas = {"conductivity": 0.05, "viscosity": 3e-5, "density": 0.6, "prandtl": 0.7}
        U_, R = 2.0, 0.01
        for eps in (None, 0.4):
            Re = gas["density"] * U_ * 2 * R / gas["viscosity"]
            Nu = 2 + 0.6 * math.sqrt(Re) * gas["prandtl"] ** (1 / 3)
            f = 1.0 if eps is None else 1 + 1.5 * (1 - eps)
            h = f * Nu * gas["conductivity"] / (2 * R)
            p = props("sphere", h * R / 1.0)
            c1 = U.conduction_case("sphere", p.Bi, props=p, end_time=50.0, output_interval=5.0)
            c2 = U.deep(c1)
            c2["ambient"] = {"temperature": p.T_inf, "velocity": U_, "gas": gas}
            if eps is not None:
                c2["ambient"]["bed_voidage"] = eps
            r1, r2 = U.run_many([c1, c2])
            with self.subTest(bed_voidage=eps):
                np.testing.assert_allclose(r2["T_mean"], r1["T_mean"], rtol=0, atol=1e-9)
                if "alpha" in (r2.summary or {}):
                    self.assertAlmostEqual(r2.summary["alpha"], h, delta=1e-9 * h)


if __name__ == "__main__":
    unittest.main()
