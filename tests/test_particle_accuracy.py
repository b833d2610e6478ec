# SPDX-License-Identifier: GPL-3.0-or-later
"""Accuracy by tolerance: the automatic grid of inert particles (`accuracy`, no `cells`).

* default settings (no `cells`, no solver block) reach 1e-3 of the span |T0 - T_inf| in
  centre, mean and surface temperature for slab, cylinder and sphere, 0.01 <= Bi <= 100,
  Fo >= 0.02, against the exact series of tests/analytic_conduction.py;
* the scheme behind it is second order on equal shells: explicit `cells` 8, 16, 32 at
  Bi = 10 give observed orders 2 +- 0.25, and the automatic grid follows the stated
  accuracy (accuracy / 4 -> about twice the cells, the error about a quarter);
* where the old default (10 shells, lumped below Bi = 0.1) met 1e-3 with room for the time
  error (resolved 0.1 <= Bi <= 0.15: 0.52 ... 0.75e-3 semi-discrete; lumped Bi < 0.003) the
  automatic grid costs no more: at most 10 cells, or lumped.  (At 0.15 < Bi <= 0.2 the old
  grid's semi-discrete error is 0.71 ... 0.98e-3; the new one takes 11-12 cells there.)
* lumped below Bi = 2.5 accuracy (the lumped error is Bi/3 at most, slab surface);
* keyword rules: `accuracy` and `biot_max` exclude `cells`; out-of-range values are
  refused naming the key.
"""
import unittest

import numpy as np

import analytic_conduction as A
import xdem_testutil as U

TARGET = 1e-3
FO_MIN = 0.02


def default_case(g, Bi, solver=None, cells=None, fo_end=2.0):
    p = A.Case(g, Bi)
    c = U.conduction_case(g, Bi, props=p, cells=cells, solver=False, end_time=fo_end * p.time_scale,
                          output_interval=p.time_scale / 200.0)
    if solver:
        c["solver"] = dict(solver)
    return p, c


def errors(p, r):
    """Largest |T - T_exact| / span over Fo >= 0.02: centre, mean, surface."""
    t = r["time"]
    sel = p.fourier(t) >= FO_MIN * (1 - 1e-9)
    span = abs(p.T0 - p.T_inf)
    return [float(np.max(np.abs(r[k][sel] - f(t[sel])))) / span
            for k, f in (("T_center", p.center), ("T_mean", p.mean), ("T_surface", p.surface))]


@U.requires("xdem-particle")
class DefaultAccuracyTest(unittest.TestCase):

    def test_default_reaches_1e_3_of_span(self):
        # The reference is the exact series (analytic_conduction, truncation < 1e-13); the
        # target is the task's 1e-3 of the span with no slack.
        biots = (0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 5.0, 10.0, 27.0, 100.0)
        keys, cases = [], []
        for g in A.GEOMETRIES:
            for Bi in biots:
                p, c = default_case(g, Bi)
                keys.append((g, Bi, p))
                cases.append(c)
        lines = ["", "DEFAULT grid vs exact series, max over Fo >= 0.02 of |T - T_exact| / span",
                 "%-9s %6s %5s %10s %10s %10s" % ("geometry", "Bi", "cells", "centre", "mean", "surface")]
        worst = 0.0
        for (g, Bi, p), r in zip(keys, U.run_many(cases)):
            e = errors(p, r)
            worst = max(worst, max(e))
            lines.append("%-9s %6g %5d %10.2e %10.2e %10.2e" % (g, Bi, r.summary["cells"], *e))
            with self.subTest(geometry=g, Bi=Bi):
                self.assertLessEqual(max(e), TARGET, "%s Bi=%g: errors %s" % (g, Bi, e))
        print("\n".join(lines + ["worst %.2e (target %.0e)" % (worst, TARGET)]))

    def test_no_more_cells_where_the_old_default_was_accurate(self):
        # Old default: 10 equal shells, lumped below Bi = 0.1.  Its semi-discrete error
        # (scripts/bench_work_precision.py --grid-study) is <= 0.75e-3 for Bi <= 0.15; there
        # the automatic grid takes <= 10 cells (and the same time steps: same tolerance).
        keys, cases = [], []
        for g in A.GEOMETRIES:
            for Bi in (0.1, 0.15):
                p, c = default_case(g, Bi, fo_end=0.5)
                keys.append((g, Bi, p))
                cases.append(c)
        for (g, Bi, p), r in zip(keys, U.run_many(cases)):
            with self.subTest(geometry=g, Bi=Bi):
                self.assertLessEqual(r.summary["cells"], 10)
                self.assertEqual(r["lumped"][-1], 0.0)

    def test_lumped_below_2_5_accuracy_and_within_it(self):
        # Bi = 0.002 < 2.5e-3: lumped; its error against the series stays below 1e-3
        # (analytic bound Bi/3 = 6.7e-4).  Bi = 0.004: resolved on a few cells, also within.
        for Bi, lumped in ((0.002, 1.0), (0.004, 0.0)):
            for g in A.GEOMETRIES:
                p, c = default_case(g, Bi, fo_end=1.0 / Bi)
                c["output_interval"] = p.time_scale * 0.01 / Bi
                r = U.run_particle(c)
                with self.subTest(geometry=g, Bi=Bi):
                    self.assertTrue(np.all(r["lumped"][1:] == lumped), r["lumped"][:5])
                    self.assertLessEqual(max(errors(p, r)), TARGET)


@U.requires("xdem-particle")
class ConvergenceTest(unittest.TestCase):

    def test_second_order_on_equal_shells(self):
        # Tight time tolerance (1e-5 K on a 100 K span) so the spatial error dominates; the
        # largest error over Fo in [0.02, 1] of the mean and surface temperature at N = 8, 16, 32.
        g, Bi = "sphere", 10.0
        res = {}
        cases = []
        for N in (8, 16, 32):
            p, c = default_case(g, Bi, cells=N, solver={"tolerance": 1e-5, "lumped": "never"}, fo_end=1.0)
            cases.append(c)
        runs = U.run_many(cases)
        for k in (1, 2):  # mean, surface
            e = [errors(p, r)[k] for r in runs]
            orders = U.orders(e)
            res[k] = (e, orders)
            for o in orders:
                self.assertAlmostEqual(o, 2.0, delta=0.25, msg="errors %s orders %s" % (e, orders))
        print("\nsphere Bi=10, N = 8, 16, 32: mean errors %s orders %s; surface errors %s orders %s"
              % (["%.2e" % x for x in res[1][0]], ["%.2f" % x for x in res[1][1]],
                 ["%.2e" % x for x in res[2][0]], ["%.2f" % x for x in res[2][1]]))

    def test_automatic_grid_follows_the_accuracy(self):
        # Error ~ C / N^2 and N ~ (C / accuracy)^(1/2): accuracy / 4 doubles the cells (within
        # one cell of rounding) and cuts the error by 2.5 ... 6 (4 up to the rounding of N and the
        # time error, here held small by tolerance 1e-5 K); each run stays within its accuracy.
        for g, Bi in (("sphere", 27.0), ("slab", 1.0)):
            out = []
            for acc in (2e-3, 5e-4):
                p, c = default_case(g, Bi, solver={"accuracy": acc, "tolerance": 1e-5}, fo_end=1.0)
                r = U.run_particle(c)
                out.append((r.summary["cells"], max(errors(p, r))))
                self.assertLessEqual(out[-1][1], acc, "%s Bi=%g accuracy %g" % (g, Bi, acc))
            (n1, e1), (n2, e2) = out
            with self.subTest(geometry=g, Bi=Bi):
                self.assertLessEqual(abs(n2 - 2 * n1), 1, out)
                self.assertTrue(2.5 <= e1 / e2 <= 6.0, out)


@U.requires("xdem-particle")
class KeywordTest(unittest.TestCase):

    def run_bad(self, solver=None, cells=None):
        p, c = default_case("sphere", 1.0, cells=cells, solver=solver, fo_end=0.1)
        r = U.run_particle(c, check=False)
        self.assertEqual(r.returncode, 2, r.stderr)
        return r.stderr

    def test_accuracy_excludes_cells(self):
        err = self.run_bad(solver={"accuracy": 1e-3}, cells=10)
        self.assertIn("solver.accuracy", err)
        self.assertIn("cells", err)

    def test_biot_max_excludes_cells(self):
        err = self.run_bad(solver={"biot_max": 10}, cells=10)
        self.assertIn("solver.biot_max", err)

    def test_accuracy_range(self):
        for bad in (0, -1e-3, 0.5):
            err = self.run_bad(solver={"accuracy": bad})
            self.assertIn("solver.accuracy", err)

    def test_biot_max_sets_the_grid(self):
        # biot_max 100 gives the worst-case grid even for a particle at Bi = 1; the sphere
        # needs more cells at Bi = 100 than at Bi = 1.
        p, c = default_case("sphere", 1.0, fo_end=0.1)
        n_own = U.run_particle(c).summary["cells"]
        c["solver"] = {"biot_max": 100}
        n_max = U.run_particle(c).summary["cells"]
        self.assertGreater(n_max, n_own)

    def test_explicit_cells_is_the_uniform_override(self):
        p, c = default_case("sphere", 27.0, cells=10, fo_end=0.1)
        self.assertEqual(U.run_particle(c).summary["cells"], 10)


if __name__ == "__main__":
    unittest.main()
