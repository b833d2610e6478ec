# SPDX-License-Identifier: GPL-3.0-or-later
"""A wet beech sphere (Table 1, Groenli + drying) in 1000 K gas with the heat held over each
1 s update as fix xdem/couple holds it, at core level (Python module, no CFD): the
surroundings of the coupled bed (cases/packed-bed-pyrolysis at 1000 K) that was reported as
a particle-solver failure.

Measured there (this worktree, 30 spheres, SET="T_start=1000 T_end=1000 t_ramp=1 t_end=150"):
the gas solution went below 200 K (out of the JANAF range) from fluid step 3, the flow blew
up, and at fluid step 5 the coupling sent one particle a held surface power of -1.4421e5 W,
which no step size can integrate.  So: (1) ordinary held heat from a 1000 K gas runs, closes
its energy and mass books and converges as the tolerance shrinks; (2) the impossible held
power of the reported run stops with an error that names it (no NaN, no hang)."""
import math
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import xdem_testutil as tu  # noqa: E402
from test_python_module import import_xdem  # noqa: E402

R = 0.0062                 # m, the bed's spheres (cases/packed-bed-pyrolysis-decoupled/in.fill)
AREA = 4.0 * math.pi * R * R
T_GAS = 1000.0             # K
# The case's fix xdem/conversion (in.pyrolysis, params.lig): heat only through the held power.
KEYWORDS = ("initial_temperature 300 cells 10 specific_heat 2551.3 conductivity 0.1256 density 750 porosity 0.64 "
            "pore_diameter 50e-6 gas_temperature 300 heat_transfer_coefficient 0 lumped never "
            "mechanism gronli moisture 0.1 tolerance %g")
# Ranz-Marshall for N2 at 1000 K (k = 0.066 W/(m K), nu = 1.5e-4 m2/s, Pr = 0.7) around a
# 12.4 mm sphere at 0.3 m/s: Re = 25, Nu = 2 + 0.6 Re^0.5 Pr^(1/3) = 4.7, alpha = Nu k / d
# = 25 W/(m2 K); times 2 for the packed-bed factor and slip in the sparse bed: 50.
ALPHA = 50.0


def run_held(xdem, tol, t_end=150.0):
    """The coupling's scheme: every 1 s the gas side's Q = alpha A (T_gas - T_s) with the
    particle's surface temperature at the start, held over the update (alpha A h / C of the
    outer cell is 0.04 here, below the 0.5 where fix xdem/couple would relax it)."""
    b = xdem.Batch(KEYWORDS % tol, radius=[R])
    m0, e0 = b.mass()[0], b.energy()[0]
    q_in = 0.0
    steps = 0
    for _ in range(int(t_end)):
        P = ALPHA * AREA * (T_GAS - b.surface_temperature[0])
        out = b.advance(1.0, surface_power=[P])
        q_in += abs(P)
        steps += int(out["substeps"][0])
    return b, m0, e0, q_in, steps


class HotGasHeldHeat(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.xdem = import_xdem()

    def test_runs_books_close_and_converges(self):
        b, m0, e0, q_in, steps = run_held(self.xdem, 0.01)
        T = b.T[0]
        self.assertTrue(np.all(np.isfinite(T)) and np.all(T > 0.0))
        tot = b.totals()
        lost = m0 - b.mass()[0]
        released = sum(tot["released"].values())
        self.assertGreater(lost, 0.05 * m0)          # it dries (10 % water) and pyrolyses
        self.assertGreater(b.surface_temperature[0], 700.0)
        self.assertLess(b.surface_temperature[0], T_GAS)
        # mass: the particle's loss = its release counter (round-off of ~500 step sums)
        self.assertLess(abs(lost - released) / lost, 1e-10)
        # energy (mechanism.md): E(t) - E(0) = sum Q - Q_reaction - H_released, relative to the
        # heat that went through (round-off of ~500 steps' sums)
        q = tot["q_convection"] + tot["q_radiation"] + tot["q_surface"] + tot["q_volume"]
        gap = (b.energy()[0] - e0) - (q - tot["q_reaction"] - tot["enthalpy_released"])
        self.assertLess(abs(gap) / q_in, 1e-9)
        # 10x smaller tolerance (local error 0.001 K per step): the global error is at most the
        # sum of the local ones, steps x 0.01 K for the run at 0.01 (errors of the reaction
        # step also in kg/m3: species_tolerance, unchanged); the mass loss to the same order
        # relative to the particle's sensible heat scale (1 K in 700 K: 0.2 % of the loss per K).
        b2, _, _, _, steps2 = run_held(self.xdem, 0.001)
        dT = abs(b.mean_temperature()[0] - b2.mean_temperature()[0])
        dm = abs((m0 - b2.mass()[0]) - lost) / lost
        tu.report("hot gas held heat: %d steps (tol 0.01) vs %d (tol 0.001): mean T %.4f vs %.4f K (diff %.2e K), "
              "mass loss %.6e vs %.6e kg (rel diff %.2e); mass books %.1e, energy books %.1e"
              % (steps, steps2, b.mean_temperature()[0], b2.mean_temperature()[0], dT, lost, m0 - b2.mass()[0], dm,
                 abs(lost - released) / lost, abs(gap) / q_in))
        self.assertGreater(steps2, steps)
        self.assertLess(dT, steps * 0.01)
        self.assertLess(dm, 0.002 * steps * 0.01)

    def test_impossible_held_power_names_it(self):
        # the held power the coupling sent at the failure of the reported run
        b = self.xdem.Batch(KEYWORDS % 0.01, radius=[R])
        with self.assertRaises(self.xdem.ParticleError) as cm:
            b.advance(1.0, surface_power=[-1.4421e5])
        msg = str(cm.exception)
        self.assertIn("held surface power -144210 W", msg)
        self.assertIn("fails at any step", msg)
        self.assertIn("particle 0", msg)


if __name__ == "__main__":
    unittest.main()
