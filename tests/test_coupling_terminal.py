# SPDX-License-Identifier: GPL-3.0-or-later
"""A single glass sphere released from rest in quiescent water (two-way coupled:
the fluid feels the particle's drag and the particle the fluid's hydrostatic pressure
gradient, i.e. buoyancy) reaches the terminal velocity of the Schiller-Naumann drag law
within 3 %, at Re ~ 12 and Re ~ 150, with the isolated-sphere law and with Gidaspow
(Wen-Yu branch at eps -> 1).  Cells are 10-20 particle diameters, so the particle's
own disturbance of the fluid in its cell stays small."""
import concurrent.futures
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
from liggghts_util import read_thermo  # noqa: E402

RHO, MU, RHO_P = 1000.0, 1e-3, 2500.0


def settle_one(work, d, cell, drag, T, sample="centre"):
    n = (3, 3, 10)
    size = (n[0] * cell, n[1] * cell, n[2] * cell)
    P = np.array([[1, 0.5 * size[0], 0.5 * size[1], size[2] - 1.5 * cell, d, RHO_P]])
    case = os.path.join(work, "terminal-%g-%s-%s" % (d, drag, sample))
    dt, every = 1e-4, 10
    cfd = dict(size=size, cells=n, U_in=0, dt=dt * every, end_time=T, rho=RHO, mu=MU, timeout=60)
    dem = dict(every=every, dt=dt, steps=int(round(T / dt)), move=True, periodic_xy=False, bottom_wall=False,
               drag=drag, timeout=60, thermo_every=every, sample=sample, track_atom=1)
    xc.write_coupled_case(case, cfd, ((0, size[0]), (0, size[1]), (0, size[2])), P, dem, skin=d)
    xc.run_case(case, timeout=60)
    rows = [r for r in read_thermo(open(os.path.join(case, "dem", "log.liggghts"), errors="replace").read())
            if r["Atoms"] > 0]
    t = np.array([r["Step"] for r in rows]) * dt
    v = np.array([r["pvz"] for r in rows])
    z = np.array([r["pz"] for r in rows])
    f, s, imbalance, nsteps = xc.momentum_balance(case)
    return dict(t=t, v=v, z=z, imbalance=imbalance, steps=nsteps)


class TerminalVelocity(unittest.TestCase):
    CASES = [  # d (m), cell (m), drag law, simulated time (s)
        (3e-4, 6e-3, "schiller_naumann", 0.25),
        (3e-4, 6e-3, "gidaspow", 0.25),
        (1e-3, 1e-2, "schiller_naumann", 0.4),
        (1e-3, 1e-2, "gidaspow", 0.4),
    ]

    @classmethod
    def setUpClass(cls):
        tu.require_binaries(*xc.BINARIES)
        cls.work = tempfile.mkdtemp(prefix="xdem-terminal-")
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as ex:
            cls.results = list(ex.map(lambda c: settle_one(cls.work, *c), cls.CASES))

    def test_terminal_velocity_within_3_percent_of_schiller_naumann(self):
        for (d, cell, drag, T), r in zip(self.CASES, self.results):
            vt = xc.schiller_naumann_terminal_velocity(d, RHO_P, RHO, MU)
            late = r["t"] > 0.6 * r["t"][-1]
            v = -r["v"][late].mean()
            err = v / vt - 1.0
            tu.report("terminal velocity d = %g mm, %s: %.5f m/s, Schiller-Naumann %.5f m/s (Re %.1f), "
                      "error %+.2f %%, spread %.1e" % (1e3 * d, drag, v, vt, RHO * vt * d / MU, 100 * err,
                                                       r["v"][late].std() / vt))
            self.assertLess(abs(err), 0.03)
            self.assertLess(r["v"][late].std() / vt, 0.01, "not settled")

    def test_momentum_exchanged_balances_each_step(self):
        for r in self.results:
            self.assertLess(r["imbalance"], 1e-12)


if __name__ == "__main__":
    unittest.main()
