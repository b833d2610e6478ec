# SPDX-License-Identifier: GPL-3.0-or-later
"""The run-time choices of xdemFoam and fix xdem/couple on one small 3-D case (a falling,
drifting cloud of 2 mm spheres, two touching a wall): each voidage model, the diffusion
smoothing, cell sampling with volume-averaged fluid values, and one-way coupling.  Each
must run, map the whole particle volume (before and after smoothing, to solver
tolerance), and conserve momentum across the coupling (one-way: the fluid gets nothing)."""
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
from test_coupling_parallel import D, SIZE, CELLS, cloud  # noqa: E402

VARIANTS = {
    "divided": (dict(), dict()),
    "centre": (dict(voidage_model="centre"), dict()),
    "smoothing": (dict(smoothing_length=0.006), dict()),
    "cell-average": (dict(interpolation="cell"), dict(sample="average")),
    "one-way": (dict(), dict(two_way=False)),
    "beetstra": (dict(), dict(drag="beetstra")),
}


def run(work, name):
    cfd_extra, dem_extra = VARIANTS[name]
    case = os.path.join(work, name)
    dt, every, steps = 1e-5, 20, 1000
    cfd = dict(size=SIZE, cells=CELLS, U_in=0, dt=dt * every, end_time=steps * dt, sides="wall", timeout=60,
               probes=[(0.012, 0.012, 0.03)])
    cfd.update(cfd_extra)
    dem = dict(every=every, dt=dt, steps=steps, move=True, periodic_xy=False, walls_xy=True, timeout=60,
               velocity=(0.4, 0.0, -0.3), dump_every=steps)
    dem.update(dem_extra)
    box = ((0, SIZE[0]), (0, SIZE[1]), (0, SIZE[2]))
    xc.write_coupled_case(case, cfd, box, cloud(), dem, skin=0.25 * D)
    xc.run_case(case, timeout=60)
    S = xc.read_momentum_cfd(os.path.join(case, "cfd"))
    F = xc.read_momentum_dem(os.path.join(case, "dem"))
    return dict(S=S, F=F, dump=xc.read_dump_rows(os.path.join(case, "dem", "dump.txt")), case=case)


class RunTimeOptions(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        tu.require_binaries(*xc.BINARIES)
        work = tempfile.mkdtemp(prefix="xdem-options-")
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as ex:
            cls.r = dict(zip(VARIANTS, ex.map(lambda n: run(work, n), VARIANTS)))

    def test_whole_particle_volume_mapped(self):
        for name, r in self.r.items():
            S = r["S"]
            np.testing.assert_allclose(S[:, 6], S[:, 7], rtol=1e-12, err_msg=name)     # before smoothing
            np.testing.assert_allclose(S[:, 9], S[:, 7], rtol=1e-8, err_msg=name)      # after smoothing / bound
            tu.report("%-12s solid volume after smoothing / particle volume - 1: %.1e"
                      % (name, np.abs(S[:, 9] / S[:, 7] - 1).max()))

    def test_momentum_balance_and_one_way(self):
        for name, r in self.r.items():
            f, s = r["F"][:, 2:5], r["S"][:, 2:5]
            self.assertGreater(np.abs(f).max(), 0.0, name)
            if name == "one-way":
                self.assertEqual(np.abs(s).max(), 0.0)
            else:
                self.assertLess(np.abs(s + f).max() / np.abs(f).max(), 1e-12, name)

    def test_variants_agree_roughly(self):
        # Same physics, different discretisation choices: the cloud's final mean height and
        # velocity agree within a few per cent (one-way coupling: the fluid is not
        # dragged along, so the cloud falls a little faster).
        ref = self.r["divided"]["dump"]
        for name, r in self.r.items():
            d = r["dump"]
            dz = abs(d[:, 3].mean() - ref[:, 3].mean()) / abs(ref[:, 3].mean() - cloud()[:, 3].mean())
            dv = abs(d[:, 6].mean() - ref[:, 6].mean()) / abs(ref[:, 6].mean())
            tu.report("%-12s mean fall %.5f m, mean vz %.4f m/s (vs divided: %.1e, %.1e)"
                      % (name, cloud()[:, 3].mean() - d[:, 3].mean(), d[:, 6].mean(), dz, dv))
            self.assertLess(dv, 0.05, name)


if __name__ == "__main__":
    unittest.main()
