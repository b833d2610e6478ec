# SPDX-License-Identifier: GPL-3.0-or-later
"""The coupled gas as each particle's ambient (fix xdem/couple hands the gas at the
particle to fix xdem/conversion; tests/openfoam/ambient_bed.py).

* uniform, steady gas, the couple's alpha constant (the value of Gunn's correlation at
  rest, (7 - 10 eps + 5 eps^2) kappa / d: Gunn's own alpha moves with the round-off
  velocity of the resting gas through Re^0.2): the coupled run gives the same particle
  history (surface temperature, Biot number, lumped flag, pore gas) as the uncoupled fix
  with the same constant ambient and alpha.  Tolerance 1e-9: nothing is exchanged, so the
  two runs differ only by the gas side's round-off.  The Biot number is alpha R / lambda
  with lambda of eq. 10 (skeleton 0.1256 W/(m K) of the mechanism file, pores of air at
  T0 by the fix's documented fit, no pore radiation), 1.09 > biot_lumped 0.1: `lumped auto`
  resolves the particles (before the coupled alpha reached the Biot number it lumped
  them: Bi = 0).
* a gas with water vapour on one side of the column only: every particle's pores fill with
  its own cells' vapour (ideal gas of the pore components at the local pressure and
  temperature, mass fraction of the cells at the end; the carrier nitrogen), the other
  side's stay empty.  The gas is at 2 bar (the particles' own pore_pressure is 1 atm): the
  pores hold twice the vapour they would at the fix's pressure.  Gunn's alpha there is at
  least its value at rest (Nu grows with Re)."""
import os
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "openfoam"))
sys.path.insert(0, os.path.join(HERE, "..", "openfoam-coupling"))
import ambient_bed as ab  # noqa: E402
import xdem_cases as xc  # noqa: E402
import xdem_testutil as tu  # noqa: E402

R_GAS = 8.314462618
# ambient.txt columns: id x z Ts Bi lumped held [alpha Tg pg]
ID, X, Z, TS, BI, LUMPED, HELD, ALPHA, TG, PG = range(10)


def gunn_alpha_at_rest(p):
    e = p["eps"]
    return (7.0 - 10.0 * e + 5.0 * e * e) * p["kappa"] / p["d"]


class CoupledAmbient(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        tu.require_binaries(*xc.BINARIES)
        cls.work = tempfile.mkdtemp(prefix="xdem-ambient-")
        cls.alpha = gunn_alpha_at_rest(ab.DEFAULTS)
        cls.uniform = ab.run(cls.work, dict(composition="uniform", heat="heat_transfer constant "
                                            "heat_transfer_coefficient %.17g" % cls.alpha))
        cls.ref = ab.reference(cls.work, cls.alpha, dict(composition="uniform"))
        cls.split = ab.run(cls.work, dict(composition="split", p_ref=2e5))
        cls.split2 = ab.run(cls.work, dict(composition="split", p_ref=2e5, cfd_ranks=2, dem_ranks=2), "split-2x2")

    def test_uniform_gas_equals_uncoupled_fix(self):
        p = self.uniform["params"]
        steps = sorted(self.uniform["dump"])
        self.assertEqual(steps, sorted(self.ref))
        worst = 0.0
        for s in steps:
            a, b = self.uniform["dump"][s], self.ref[s]
            np.testing.assert_array_equal(a[:, ID], b[:, ID])
            for col, scale in ((TS, p["T0"]), (BI, 1.0), (LUMPED, 1.0), (HELD, np.abs(b[:, HELD]).max())):
                worst = max(worst, float(np.abs(a[:, col] - b[:, col]).max()) / scale)
        end = self.uniform["dump"][steps[-1]]
        T = p["T0"]
        lam_air = -4.9461e-3 + 1.28809e-4 * T - 9.2076e-8 * T ** 2 + 3.4851e-11 * T ** 3
        eps_p = 1.0 - p["wood"] / ab.WOOD_DENSITY
        bi = self.alpha * 0.5 * p["d"] / ((1.0 - eps_p) * p["lam"] + eps_p * lam_air)
        tu.report("coupled uniform gas vs uncoupled fix: largest relative difference %.2e over %d snapshots; "
                  "alpha %.10g W/(m2 K) (Gunn at rest %.10g), Bi %.6g (alpha R / lambda %.6g), lumped %d of %d"
                  % (worst, len(steps), end[:, ALPHA].mean(), self.alpha, end[:, BI].mean(), bi,
                     int(end[:, LUMPED].sum()), len(end)))
        self.assertLess(worst, 1e-9)
        np.testing.assert_allclose(end[:, ALPHA], self.alpha, rtol=1e-9)
        np.testing.assert_allclose(end[:, BI], bi, rtol=1e-9)
        self.assertGreater(bi, 0.1)                       # above biot_lumped: resolved
        self.assertTrue(np.all(end[:, LUMPED] == 0))
        self.assertGreater(float(end[:, HELD].min()), 0.0)  # the pores hold the ambient vapour

    def test_each_particle_sees_its_own_gas(self):
        r, p = self.split, self.split["params"]
        end = r["dump"][max(r["dump"])]
        Y = np.asarray(r["Y_H2O"])
        s = r["geometry"]["spacing"]
        eps_p = 1.0 - p["wood"] / ab.WOOD_DENSITY
        V = np.pi / 6.0 * p["d"] ** 3
        wet = end[:, X] < 0.5 * r["geometry"]["W"]
        worst = 0.0
        for row in end:
            cell = int(row[X] // s) + p["nx"] * int(row[Z] // s)
            y = Y[cell]
            M = 1.0 / (y / ab.M_H2O + (1.0 - y) / ab.M_N2)
            rho = (p["p_ref"] + row[PG]) * M / (R_GAS * row[TS])
            expected = eps_p * V * rho * y
            if y > 0:
                worst = max(worst, abs(row[HELD] / expected - 1.0))
        tu.report("vapour on one side: pores of the wet side hold %.4g-%.4g kg (their cells' Y %.4g-%.4g), "
                  "%.3g of the equilibrium with their own cells at most; dry side %.3g kg"
                  % (end[wet, HELD].min(), end[wet, HELD].max(), Y[::p["nx"]].min(), Y[::p["nx"]].max(), worst,
                     float(np.abs(end[~wet, HELD]).max())))
        self.assertTrue(np.all(Y[::p["nx"]] > 0.5 * p["y_wet"]))      # the wet cells kept most vapour
        self.assertLess(worst, 1e-3)
        self.assertLess(float(np.abs(end[~wet, HELD]).max()), 1e-3 * float(end[wet, HELD].min()))
        self.assertTrue(np.all(end[:, ALPHA] >= self.alpha * (1.0 - 1e-12)))

    def test_two_by_two_ranks(self):
        # the ambient travels with each particle's row: 2 CFD x 2 DEM ranks give the serial
        # history.  Measured 1.7e-7: Gunn's Re^0.2 makes beta (and alpha) follow the gas velocity,
        # which only the pores' uptake drives (~1e-9 m/s, near the U solver's tolerance), and the
        # decomposition changes its round-off; 1e-6 leaves a factor 6.
        a, b = self.split["dump"], self.split2["dump"]
        s = max(a)
        d = float(np.abs(a[s][:, HELD] - b[s][:, HELD]).max() / np.abs(a[s][:, HELD]).max())
        tu.report("vapour on one side, 2 x 2 ranks vs 1 x 1: pore vapour %.2e relative" % d)
        self.assertLess(d, 1e-6)


class AmbientBadInput(unittest.TestCase):
    """reference_pressure: range, needs species, and an absolute pressure <= 0 stops both sides."""

    @classmethod
    def setUpClass(cls):
        tu.require_binaries(*xc.BINARIES)
        cls.work = tempfile.mkdtemp(prefix="xdem-ambient-bad-")

    def run_bad(self, name, edit):
        case = os.path.join(self.work, name)
        ab.write_case(case, dict(ab.DEFAULTS, composition="uniform", t_end=0.2, timeout=5))
        path = os.path.join(case, "dem", "in.dem")
        text = open(path).read()
        new = edit(text)
        self.assertNotEqual(new, text)
        open(path, "w").write(new)
        p = xc.run_case(case, timeout=5, wall_timeout=120, check=False)
        self.assertNotEqual(p.returncode, 0)
        return (xc.tail(os.path.join(case, "cfd", "log.xdemFoam"), 20000),
                xc.tail(os.path.join(case, "dem", "log.liggghts"), 20000))

    def test_reference_pressure_range_and_needs(self):
        _, dem = self.run_bad("negative", lambda t: t.replace("reference_pressure 101325", "reference_pressure -5"))
        self.assertIn("reference_pressure", dem)
        self.assertIn("-5", dem)
        _, dem = self.run_bad("no-species", lambda t: t.replace(" species yes species_name vapour:H2O", ""))
        self.assertIn("reference_pressure", dem)
        self.assertIn("species", dem)

    def test_absolute_pressure_must_be_positive(self):
        # xdemFoam's p is a gauge pressure (0 here): reference_pressure 0 leaves no pressure
        cfd, dem = self.run_bad("zero", lambda t: t.replace("reference_pressure 101325", "reference_pressure 0"))
        self.assertIn("the absolute gas pressure at particle", dem)
        self.assertIn("set reference_pressure", dem)


if __name__ == "__main__":
    unittest.main()
