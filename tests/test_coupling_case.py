# SPDX-License-Identifier: GPL-3.0-or-later
"""The case cases/fluidised-bed, reduced (150 particles, 0.1 s, 1 x 1 ranks), run through
its own Allrun in a copy of the case folder: both sides end cleanly, no particle is lost,
momentum balances and the mapped volume is conserved at every coupling step on the curved
O-grid with smoothing, and the figures and results are written."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "openfoam"))
import xdem_cases as xc  # noqa: E402
import xdem_testutil as tu  # noqa: E402

CASE = os.path.join(xc.ROOT, "cases", "fluidised-bed")


class FluidisedBedCase(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        tu.require_binaries(*xc.BINARIES)
        cls.work = os.path.join(tempfile.mkdtemp(prefix="xdem-case-"), "fluidised-bed")
        os.makedirs(cls.work)
        for f in ("Allrun", "Allclean", "setup.py", "plot.py"):
            shutil.copy2(os.path.join(CASE, f), cls.work)
        # The reduced run, 0.1 s so that the particles meet the jet's outskirts.
        with open(os.path.join(cls.work, "Allrun")) as f:
            text = f.read().replace('"$PYTHON" setup.py $reduced', '"$PYTHON" setup.py $reduced --end-time 0.1')
        with open(os.path.join(cls.work, "Allrun"), "w") as f:
            f.write(text)
        env = dict(os.environ, XDEM_ROOT=xc.ROOT, XDEM_BUILD=xc.build_dir())
        cls.proc = subprocess.run(["bash", "Allrun", "--reduced"], cwd=cls.work, env=env, stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, text=True, errors="replace", timeout=600)

    def test_runs_cleanly_and_writes_results(self):
        self.assertEqual(self.proc.returncode, 0, self.proc.stdout[-3000:])
        for f in ("snapshot.png", "pressure_drop.png", "pressure_drop.csv", "results.txt"):
            self.assertTrue(os.path.getsize(os.path.join(self.work, f)) > 0, f)
        self.assertIn("particles in the reactor 150 of 150", open(os.path.join(self.work, "results.txt")).read())
        tu.report("fluidised-bed (reduced): " + " | ".join(open(os.path.join(self.work, "results.txt")).read()
                                                             .splitlines()[1:4]))

    def test_momentum_and_volume_conserved_each_step(self):
        f, s, imbalance, n = xc.momentum_balance(self.work)
        tu.report("fluidised-bed (reduced): max |S + F| / max |F| over %d coupling steps = %.2e" % (n, imbalance))
        self.assertLess(imbalance, 1e-12)
        S = xc.read_momentum_cfd(os.path.join(self.work, "cfd"))
        np.testing.assert_allclose(S[:, 6], S[:, 7], rtol=1e-12)

    def test_no_voidage_clipping_and_insertion_without_pressure_pulse(self):
        log = open(os.path.join(self.work, "cfd", "log.xdemFoam")).read()
        self.assertIn("new to the coupling", log)
        self.assertNotIn("voidage below minVoidage", log)
        t, dp = np.loadtxt(os.path.join(self.work, "pressure_drop.csv"), delimiter=",", skiprows=1,
                           usecols=(0, 2), unpack=True)
        late = t > 0.01
        # After the impulsive start the total-pressure drop stays of the order of the
        # bed weight per inlet area, no spike when the particles appear.
        self.assertLess(np.abs(dp[late]).max(), 2000.0)


if __name__ == "__main__":
    unittest.main()
