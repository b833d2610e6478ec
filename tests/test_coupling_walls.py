# SPDX-License-Identifier: GPL-3.0-or-later
"""OpenFOAM's own temperature conditions on walls with xdemFoam's voidage-weighted gas
energy (tests/openfoam/gas_layer.py): a stagnant layer between the wall under test and a
fixed temperature, against the exact steady state of 1-D conduction (Fourier's law,
written in gas_layer.exact), and the wall heat in energy.dat's balance.

Tolerances.  Cell-centred finite volumes with a linear face interpolation reproduce a
linear profile exactly, and so does the stock mixed (Robin) condition, whose boundary
value closes the half cell: the steady discrete solution equals the exact one, on any
mesh, up to the linear solver's tolerance (1e-14 for h) and the undecayed transient.  Over
20 s the slowest mode (rate >= (pi/2)^2 eps kappa / (rho c_p L^2) = 1.5 /s here) has
decayed by e^-30; so 1e-9 relative is a bound with room, measured at two meshes.  The
energy balance residual is the solver's round-off (1e-10 relative, as elsewhere)."""
import os
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "openfoam"))
sys.path.insert(0, os.path.join(HERE, "..", "openfoam-coupling"))
import gas_layer  # noqa: E402
import xdem_cases as xc  # noqa: E402
import xdem_testutil as tu  # noqa: E402

# energy.dat columns (particleCoupling.C writeEnergyBalance)
HOLD, HNEW, OUT, IN, CELLS, RESID, WALL = 2, 3, 4, 5, 6, 9, 11


def relative_residual(E, dt):
    """Largest |residual| of energy.dat over the run, relative to the run's largest flow: at
    the steady state the wall heat leaves through the top and the net flows vanish, so the
    scale is the gross one (2 |wall heat| bounds the two boundaries' share of it)."""
    scale = np.abs(E[:, OUT]) + np.abs(E[:, IN]) + 2 * np.abs(E[:, WALL]) + np.abs(E[:, CELLS]) \
        + np.abs(E[:, HNEW] - E[:, HOLD]) / dt
    return float(np.max(np.abs(E[:, RESID])) / max(float(np.max(scale)), 1e-300))


class GasLayerWalls(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        tu.require_binaries(*xc.BINARIES)
        cls.work = tempfile.mkdtemp(prefix="xdem-walls-")
        cls.r = {}
        for wall, cells, eps in (("robin", 8, 1.0), ("robin", 16, 1.0), ("fixed", 8, 1.0), ("adiabatic", 8, 1.0),
                                 ("robin", 8, 0.6), ("robin-fluidThermo", 8, 0.6)):
            extra = dict(T0=400.0) if wall == "adiabatic" else {}   # cools through the top only
            if wall == "robin-fluidThermo":
                extra = dict(kappa_method="fluidThermo")
            cls.r[(wall, cells, eps)] = gas_layer.run(cls.work, dict(wall=wall.split("-")[0], cells=cells, voidage=eps,
                                                                     **extra), "%s-%d-%g" % (wall, cells, eps))

    def check_steady(self, key):
        r = self.r[key]
        p, E = r["params"], r["energy"]
        A = p["W"] ** 2
        wall = E[-1, WALL] / A
        q = r["q_exact"]
        err_q = abs(wall - q) / abs(q)
        err_Tw = abs(r["Tw"] - r["Tw_exact"]) / (p["Ta"] - p["T_top"])
        # the profile: linear from Tw to T_top
        T_lin = r["Tw_exact"] + (p["T_top"] - r["Tw_exact"]) * r["z"] / p["L"]
        err_T = float(np.max(np.abs(r["T"] - T_lin))) / (p["Ta"] - p["T_top"])
        res = relative_residual(E, p["dt"])
        tu.report("gas layer, %s wall, %d cells, voidage %g: wall heat %.10g W/m2 (exact %.10g, rel. %.2e), "
                  "wall T %.10g K (exact %.10g, %.2e of the span), profile %.2e, energy residual %.2e"
                  % (p["wall"], p["cells"], p["voidage"], wall, q, err_q, r["Tw"], r["Tw_exact"], err_Tw, err_T, res))
        self.assertLess(err_q, 1e-9)
        self.assertLess(err_Tw, 1e-9)
        self.assertLess(err_T, 1e-9)
        self.assertLess(res, 1e-10)

    def test_robin_wall_two_meshes(self):
        self.check_steady(("robin", 8, 1.0))
        self.check_steady(("robin", 16, 1.0))

    def test_fixed_temperature_wall(self):
        self.check_steady(("fixed", 8, 1.0))

    def test_robin_wall_with_voidage(self):
        # eps kappa in the gas, the wall's h as given: q = (Ta - T_top) / (1/h + L/(eps kappa))
        self.check_steady(("robin", 8, 0.6))

    def test_robin_wall_without_voidage_in_its_kappa(self):
        # kappaMethod fluidThermo: the condition sets kappa dT/dn = h (Ta - Tw), the gas
        # conducts eps kappa dT/dn: the wall acts with eps h, q = eps (Ta - T_top) / (1/h + L/kappa)
        r, p = self.r[("robin-fluidThermo", 8, 0.6)], gas_layer.DEFAULTS
        q = r["energy"][-1, WALL] / p["W"] ** 2
        q_eps_h = 0.6 * (p["Ta"] - p["T_top"]) / (1.0 / p["h"] + p["L"] / p["kappa"])
        tu.report("robin wall with kappaMethod fluidThermo at voidage 0.6: %.10g W/m2 (eps h: %.10g; with "
                  "epsKappa: %.10g)" % (q, q_eps_h, r["q_exact"]))
        self.assertLess(abs(q - q_eps_h) / q_eps_h, 1e-9)

    def test_adiabatic_wall(self):
        r = self.r[("adiabatic", 8, 1.0)]
        E = r["energy"]
        self.assertTrue(np.all(E[:, WALL] == 0.0))      # zeroGradient: no heat through the wall
        self.assertLess(float(E[0, IN]), 0.0)             # while the gas cools through the top
        # it relaxes to the top temperature (from 400 K; decay e^-30 over the run)
        self.assertLess(float(np.max(np.abs(r["T"] - r["params"]["T_top"]))), 1e-9 * 100.0)
        self.assertLess(relative_residual(E, r["params"]["dt"]), 1e-10)

    def test_wall_heat_is_in_the_balance(self):
        # transient of the Robin layer: over the run the gas gained what the walls and the
        # top boundary conducted in (Euler: the books of each step add up)
        r = self.r[("robin", 8, 1.0)]
        E, dt = r["energy"], r["params"]["dt"]
        gained = E[-1, HNEW] - E[0, HOLD]
        conducted = float(np.sum(E[:, IN] - E[:, OUT]) * dt)
        self.assertGreater(float(np.sum(E[:, WALL]) * dt), 0.5 * abs(gained))
        self.assertLess(abs(gained - conducted) / abs(gained), 1e-10)


if __name__ == "__main__":
    unittest.main()
