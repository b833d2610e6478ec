# SPDX-License-Identifier: GPL-3.0-or-later
"""Lumped (isothermal) particle model: theta = exp(-(n+1) Bi Fo).

* the error the lumped model makes against the exact series at small Bi
  (the error the threshold biot_lumped = 0.1 of explicit cells accepts; the automatic
  grid lumps only below 2.5 x accuracy);
* xdem-particle with lumped "always" reproduces the lumped ODE solution to
  its time-integration accuracy;
* the resolved model (lumped "never") tends to the lumped one as Bi -> 0;
* automatic mode switches at biot_lumped (default 2.5e-3 without cells, 0.1 with).
"""
import math
import unittest

import numpy as np

import analytic_conduction as A
import xdem_testutil as U

GEOMETRIES = A.GEOMETRIES


def lumped_rate(p):
    """lambda = h A / (rho c V) = (n+1) Bi / t_scale   [1/s]."""
    return (A.SHAPE_INDEX[p.geometry] + 1) * p.Bi / p.time_scale


def lumped_case(p, tau_end=3.0, rows=60, steps_per_row=10, scheme="trbdf2", lumped="always", solver=True,
                fixed=True):
    """Run to lambda t = tau_end (3 e-folds), output rows and fixed steps on binary-exact times."""
    lam = lumped_rate(p)
    # output interval: a power of two near tau_end / (lam rows), so that
    # time_step = interval / steps_per_row (steps_per_row a power of 2) is exact
    dt_out = 2.0 ** round(math.log2(tau_end / lam / rows))
    t_end = dt_out * rows
    case = U.conduction_case(p.geometry, p.Bi, props=p, end_time=t_end, output_interval=dt_out,
                             scheme=scheme if solver else None,
                             time_step=(dt_out / steps_per_row) if (solver and fixed) else None,
                             lumped=lumped if solver else None, solver=solver)
    return case, dt_out / steps_per_row


class LumpedModelErrorTest(unittest.TestCase):
    """Exact series vs lumped model (no binary needed)."""

    def test_lumped_model_error_at_small_biot(self):
        # Bound: analytic_conduction.lumped_error_bounds (derived there from the
        # small-Bi expansion of z1 and the quasi-steady parabolic profile).  The
        # maximum over Fo is attained at (n+1) Bi Fo ~ 1, so Fo runs to
        # 6 / ((n+1) Bi).  Also asserted: the mean error is at least 80 % of
        # the leading-order estimate Bi/((n+3) e) -- the bound is the real size
        # of the lumped error, not a loose cover.
        lines = ["", "LUMPED model vs exact series: max_Fo |theta_lumped - theta_exact|"
                     " (bound from lumped_error_bounds)",
                 "%-9s %6s %20s %20s %20s" % ("geometry", "Bi", "mean (bound)", "centre (bound)", "surface (bound)")]
        for g in GEOMETRIES:
            n = A.SHAPE_INDEX[g]
            for Bi in (0.01, 0.05, 0.1, 0.2):
                Fo = np.linspace(0.0, 6.0 / ((n + 1) * Bi), 3001)[1:]
                L = A.theta_lumped(g, Bi, Fo)
                err = {"mean": np.abs(L - A.theta_mean(g, Bi, Fo)).max(),
                       "center": np.abs(L - A.theta_center(g, Bi, Fo)).max(),
                       "surface": np.abs(L - A.theta_surface(g, Bi, Fo)).max()}
                bound = A.lumped_error_bounds(g, Bi)
                lines.append("%-9s %6g %s" % (g, Bi, " ".join(
                    "%9.2e (%8.2e)" % (err[k], bound[k]) for k in ("mean", "center", "surface"))))
                with self.subTest(geometry=g, Bi=Bi):
                    for k in err:
                        self.assertLess(err[k], bound[k], k)
                    self.assertGreater(err["mean"], 0.8 * Bi / ((n + 3) * math.e))
        U.report("\n".join(lines))

    def test_threshold_error_values(self):
        # The documented numbers at the default threshold Bi = 0.1: the lumped
        # model is within 1.3 % (mean) and 3 % (centre) of the exact solution.
        for g in GEOMETRIES:
            n = A.SHAPE_INDEX[g]
            Fo = np.linspace(0.0, 6.0 / ((n + 1) * 0.1), 3001)[1:]
            L = A.theta_lumped(g, 0.1, Fo)
            with self.subTest(geometry=g):
                self.assertLess(np.abs(L - A.theta_mean(g, 0.1, Fo)).max(), 0.013)
                self.assertLess(np.abs(L - A.theta_center(g, 0.1, Fo)).max(), 0.030)


class ParticleLumpedTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        U.require_binary(cls)

    def test_always_reproduces_lumped_ode(self):
        # Fixed steps with lambda dt = 0.005.  For y' = -lambda y the global
        # error after time t of backward Euler is (lambda dt / 2) tau e^-tau +
        # O(dt^2) <= lambda dt / (2 e) (tau = lambda t), TR-BDF2's is
        # |c| (lambda dt)^2 tau e^-tau with |c| = 0.0404 for gamma = 2 - sqrt 2,
        # i.e. <= 0.015 (lambda dt)^2.  Assert euler in [0.5, 1.1] x its leading
        # estimate (it is that scheme, no better or worse), trbdf2 below
        # 0.05 (lambda dt)^2 (3x margin for another gamma) -- both far below the
        # lumped-model error itself.
        jobs, keys = [], []
        for g in GEOMETRIES:
            for Bi in (0.01, 0.1):
                p = A.Case(g, Bi)
                for scheme in ("euler", "trbdf2"):
                    case, dt = lumped_case(p, scheme=scheme)
                    jobs.append(case)
                    keys.append((g, Bi, scheme, dt))
        res = U.run_many(jobs)
        lines = ["", "LUMPED 'always' vs exp(-(n+1) Bi Fo): max normalised error (T_mean, T_center, T_surface)"]
        for (g, Bi, scheme, dt), r in zip(keys, res):
            p = A.Case(g, Bi)
            lam = lumped_rate(p)
            exact = p.temperature(A.theta_lumped(g, Bi, p.fourier(r["time"])))
            scale = abs(p.T0 - p.T_inf)
            e = {q: np.abs(r[q] - exact).max() / scale for q in ("T_mean", "T_center", "T_surface")}
            z = lam * dt
            lines.append("  %-9s Bi=%-5g %-7s lambda*dt=%.4f: %.2e %.2e %.2e" % (
                g, Bi, scheme, z, e["T_mean"], e["T_center"], e["T_surface"]))
            with self.subTest(geometry=g, Bi=Bi, scheme=scheme):
                self.assertTrue(np.all(r["lumped"] == 1))
                # isothermal: the three temperatures coincide
                np.testing.assert_allclose(r["T_center"], r["T_mean"], rtol=0, atol=1e-9)
                np.testing.assert_allclose(r["T_surface"], r["T_mean"], rtol=0, atol=1e-9)
                if scheme == "euler":
                    lead = z / (2 * math.e)
                    self.assertLess(e["T_mean"], 1.1 * lead)
                    self.assertGreater(e["T_mean"], 0.5 * lead)
                else:
                    self.assertLess(e["T_mean"], 0.05 * z * z)
        U.report("\n".join(lines))

    def test_always_adaptive(self):
        # Default (adaptive) steps: each accepted step has a local error <= the
        # tolerance (0.01 K = 1e-4 of |T0 - T_inf|); for a decaying linear ODE
        # local errors are not amplified (|R(z)| <= 1), so the global error is
        # at most steps * 1e-4 (factor 2 for the estimate being an estimate).
        for g in GEOMETRIES:
            p = A.Case(g, 0.05)
            case, _ = lumped_case(p, fixed=False)
            r = U.run_particle(case)
            exact = p.temperature(A.theta_lumped(g, p.Bi, p.fourier(r["time"])))
            e = np.abs(r["T_mean"] - exact).max() / abs(p.T0 - p.T_inf)
            steps = int(r["substeps"][-1])
            U.report("  lumped adaptive %-9s Bi=0.05: error %.2e with %d steps" % (g, e, steps))
            with self.subTest(geometry=g):
                self.assertTrue(np.all(r["lumped"] == 1))
                self.assertLess(e, 2 * steps * 1e-4)

    def test_resolved_tends_to_lumped(self):
        # Resolved model (N = 16, TR-BDF2, lambda dt ~ 0.01: discretisation
        # errors < 1e-5) against the lumped solution: the difference is the
        # lumped-model error, which must stay below lumped_error_bounds()["mean"]
        # (+1e-5 for discretisation: time 0.015 (lambda dt)^2 = 1.5e-6, space
        # ~1e-5 Bi) and fall like Bi (observed power
        # log10(e(0.1)/e(0.01)) in [0.8, 1.2]; the bound is linear in Bi).
        lines = ["", "RESOLVED (N=16) vs lumped solution, max |theta_mean - theta_lumped|:"]
        for g in GEOMETRIES:
            biots = (0.1, 0.01, 0.001)
            jobs = []
            for Bi in biots:
                case, _ = lumped_case(A.Case(g, Bi), tau_end=6.0, lumped="never")
                case["cells"] = 16
                jobs.append(case)
            res = U.run_many(jobs)
            errs = []
            for Bi, r in zip(biots, res):
                p = A.Case(g, Bi)
                L = p.temperature(A.theta_lumped(g, Bi, p.fourier(r["time"])))
                errs.append(np.abs(r["T_mean"] - L).max() / abs(p.T0 - p.T_inf))
                with self.subTest(geometry=g, Bi=Bi):
                    self.assertTrue(np.all(r["lumped"] == 0))
                    self.assertLess(errs[-1], A.lumped_error_bounds(g, Bi)["mean"] + 1e-5)
            powers = np.log10(np.array(errs[:-1]) / np.array(errs[1:]))
            lines.append("  %-9s Bi = %s: %s; power in Bi: %s" % (
                g, biots, " ".join("%.3e" % x for x in errs), " ".join("%.2f" % x for x in powers)))
            with self.subTest(geometry=g, check="power"):
                self.assertTrue(np.all((powers >= 0.8) & (powers <= 1.2)), powers)
        U.report("\n".join(lines))

    def test_automatic_switch(self):
        # Spec: automatic when Bi = h R / k < biot_lumped; its default is 2.5 x accuracy
        # (= 2.5e-3) with the automatic grid and 0.1 with explicit cells.  Values well away
        # from the threshold (factor >= 2), so rounding of Bi cannot decide.
        cases = []
        for g in GEOMETRIES:
            for Bi, bl, cells, expect in ((0.001, None, None, 1), (0.05, None, None, 0), (0.05, None, 10, 1),
                                          (0.2, None, 10, 0), (0.5, 1.0, None, 1), (0.05, 0.01, 10, 0)):
                p = A.Case(g, Bi)
                c = U.conduction_case(g, Bi, props=p, cells=cells, end_time=100.0, output_interval=10.0,
                                      lumped="auto")
                if bl is not None:
                    c["solver"]["biot_lumped"] = bl
                cases.append(((g, Bi, bl, cells, expect), c))
        res = U.run_many([c for _, c in cases])
        for ((g, Bi, bl, cells, expect), c), r in zip(cases, res):
            with self.subTest(geometry=g, Bi=Bi, biot_lumped=bl, cells=cells):
                self.assertTrue(np.all(r["lumped"] == expect), r["lumped"])
                if "biot" in r.data:   # optional column: the Bi used for the decision
                    np.testing.assert_allclose(r["biot"], Bi, rtol=1e-5)
        # no solver block at all: default mode is automatic
        p = A.Case("sphere", 0.001)
        r = U.run_particle(U.conduction_case("sphere", 0.001, props=p, end_time=100.0, output_interval=10.0,
                                             solver=False))
        self.assertTrue(np.all(r["lumped"] == 1))

if __name__ == "__main__":
    unittest.main()
