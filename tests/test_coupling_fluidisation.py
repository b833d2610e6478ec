# SPDX-License-Identifier: GPL-3.0-or-later
"""Fluidisation curve: the 2400-sphere column bed (2 mm glass, 58 layers) under air whose
superficial velocity is raised in steps.  Below minimum fluidisation the pressure drop
follows the packed bed; above it the bed is lifted and the pressure drop stays at the
bed's buoyant weight per area.  Checked: the plateau equals the weight per area within
5 %, and the minimum fluidisation velocity (where the packed-bed branch, fitted as
a U + b U^2, reaches the plateau) is within 15 % of Wen & Yu (1966).

Known model limit, visible in the numbers: the monolayer resting on the distributor wall
sits in a cell of higher voidage than the bed and is not lifted (1/58 of the weight here),
and the narrow column slugs; both lower the plateau by a few per cent.
XDEM_LONG_TESTS=1 runs more velocity levels for longer."""
import math
import os
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "openfoam"))
import xdem_cases as xc  # noqa: E402
import xdem_testutil as tu  # noqa: E402

RHO, MU = 1.2, 1.8e-5
LONG = os.environ.get("XDEM_LONG_TESTS", "") not in ("", "0")


class Fluidisation(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        tu.require_binaries(*xc.BINARIES)
        c = xc.COLUMN
        W, d, rho_p = c["width"], c["d"], c["rho_p"]
        P = xc.column_bed()
        if LONG:
            levels = [(u, 0.1) for u in (0.3, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1)] + \
                     [(u, 0.6) for u in (1.2, 1.3, 1.4)]
        else:
            levels = [(u, 0.06) for u in (0.3, 0.6, 0.8, 0.9, 1.0, 1.1)] + [(1.2, 0.3), (1.3, 0.3)]
        table, t0, windows = [], 0.0, []
        for u, T in levels:
            table += [(t0 + (1e-4 if t0 else 0.0), u), (t0 + T, u)]
            # packed levels: second half; fluidised levels: all but the first 0.1 s
            windows.append((t0 + (0.5 * T if T < 0.2 else 0.1), t0 + T))
            t0 += T
        H, nz, dt, every = 0.3, 150, 2e-5, 50
        case = os.path.join(tempfile.mkdtemp(prefix="xdem-fluidisation-"), "column")
        cfd = dict(size=(W, W, H), cells=(1, 1, nz), U_in=table, rho=RHO, mu=MU, dt=dt * every, end_time=t0,
                   probes=[(W / 2, W / 2, H - 0.001)], timeout=60)
        dem = dict(every=every, dt=dt, steps=int(round(t0 / dt)), move=True, timeout=60, thermo_every=every * 20)
        xc.write_coupled_case(case, cfd, ((0, W), (0, W), (0, H)), P, dem, skin=0.25 * d)
        xc.run_case(case, timeout=60, wall_timeout=1800)
        t, pb = xc.read_bottom_pressure(os.path.join(case, "cfd"))
        dp = pb - RHO * 9.81 * H                      # bed part of the pressure drop
        weight = len(P) * (rho_p - RHO) * math.pi / 6 * d ** 3 * 9.81 / (W * W)
        cls.levels = [(u, float(dp[(t > a) & (t <= b)].mean()), float(dp[(t > a) & (t <= b)].std()))
                      for (u, _), (a, b) in zip(levels, windows)]
        cls.weight = weight
        cls.case = case
        cls.d, cls.rho_p = d, rho_p

    def plateau(self):
        return float(np.mean([p for u, p, s in self.levels if u >= 1.2]))

    def test_plateau_is_bed_weight_per_area(self):
        for u, p, s in self.levels:
            tu.report("fluidisation: U %.2f m/s  dp %.1f Pa  (%.3f of weight/area, std %.3f)"
                      % (u, p, p / self.weight, s / self.weight))
        err = self.plateau() / self.weight - 1.0
        tu.report("plateau %.1f Pa, buoyant bed weight / area %.1f Pa: %+.2f %%"
                  % (self.plateau(), self.weight, 100 * err))
        self.assertLess(abs(err), 0.05)

    def test_minimum_fluidisation_velocity_near_wen_yu(self):
        plateau = self.plateau()
        packed = np.array([(u, p) for u, p, s in self.levels if p < 0.85 * plateau])
        A = np.column_stack([packed[:, 0], packed[:, 0] ** 2])
        a, b = np.linalg.lstsq(A, packed[:, 1], rcond=None)[0]
        umf = (-a + math.sqrt(a * a + 4 * b * plateau)) / (2 * b)
        wy = xc.wen_yu_umf(self.d, self.rho_p, RHO, MU)
        tu.report("U_mf %.3f m/s (packed branch meets the plateau), Wen-Yu %.3f m/s: %+.1f %%"
                  % (umf, wy, 100 * (umf / wy - 1)))
        self.assertLess(abs(umf / wy - 1), 0.15)

    def test_momentum_exchanged_balances_each_step(self):
        f, s, imbalance, n = xc.momentum_balance(self.case)
        tu.report("fluidisation: max |S + F| / max |F| over %d coupling steps = %.2e" % (n, imbalance))
        self.assertLess(imbalance, 1e-12)


if __name__ == "__main__":
    unittest.main()
