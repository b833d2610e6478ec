# SPDX-License-Identifier: GPL-3.0-or-later
"""A liquid-fluidised bed (tests/openfoam/liquid_bed.py): 1 mm glass spheres in water in a
1-D column, Di Felice drag, inflow chosen for Richardson-Zaki eps = 0.65 (Rowe's
exponent).  The reduced bed of the suite: 600 spheres in a 4.5 mm x 4.5 mm column for
0.5 s (the benchmark scripts/bench_fluidisation.py runs 2000 in 10 mm x 10 mm), with the
recommended voidage kernel (diffusion smoothing over 2 d).  Checked, with the default
continuity rate (voidageRate solidFlux):
* no fluid-step oscillation of the summed pressure-gradient force: its lag-1
  autocorrelation > 0 and its standard deviation < 5 % of the bed's buoyant weight.  The
  mapped rate, run here too, shows what this rules out: pieces of particles crossing cell
  faces give d(eps)/dt spikes, the pressure answers with their second difference (lag-1
  autocorrelation of a second difference of white noise: -2/3), std ~ the bed weight;
* convergence in the coupling step: the bed voidage at 10 and 20 DEM steps per fluid
  step (fluid steps 1e-4 and 2e-4 s, below and near the contact time) equal within 0.005
  (the 2000-sphere bed: 0.002 between 10, 20 and 50 steps over 0.8 s; the DEM is chaotic,
  so runs are compared as realisations, not step by step);
* the momentum exchanged balances at every coupling step (Newton's third law, round-off).
The voidage against Richardson-Zaki and against the drag law's own homogeneous bed (Di
Felice, +3.4 % from Richardson-Zaki) is reported, not asserted: at 0.5 s this bed is still
expanding (the 2000-sphere bed levels off after about 0.6 s; its figures are in
fix_xdem_couple.md)."""
import concurrent.futures
import os
import shutil
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "openfoam"))
import liquid_bed as lb  # noqa: E402
import xdem_cases as xc  # noqa: E402
import xdem_testutil as tu  # noqa: E402

REDUCED = dict(lb.DEFAULTS, n=600, width=0.0045, t_end=0.5, t_avg=0.25)
RUNS = [("solidFlux", 10), ("solidFlux", 20), ("mapped", 10)]
# The recommended voidage kernel for liquid-fluidised beds: diffusion smoothing over 2 d
# (fix_xdem_couple.md, *Liquids; choosing every*: without it the 2-d cells let voidage
# waves grow and the bed expands past Richardson-Zaki).
SMOOTHING = 2e-3


def run(work, rate, every):
    p = dict(REDUCED, every=every, cfd_extra=dict(voidage_rate=rate, smoothing_length=SMOOTHING))
    case = os.path.join(work, "%s-%d" % (rate, every))
    lb.write_case(case, p)
    xc.run_case(case, timeout=60, wall_timeout=900)
    return lb.analyse(case, p)


class LiquidFluidisedBed(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        tu.require_binaries(*xc.BINARIES)
        work = cls.work = tempfile.mkdtemp(prefix="xdem-liquid-bed-")
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as ex:
            res = list(ex.map(lambda r: run(work, *r), RUNS))
        cls.r = dict(zip(RUNS, res))
        cls.eps_rz, u, _, _ = lb.richardson_zaki(REDUCED)
        cls.eps_law = lb.di_felice_homogeneous_voidage(REDUCED, u)
        for (rate, every), r in cls.r.items():
            tu.report("liquid bed %s every %d: eps %.4f (RZ %+.2f %%, Di Felice bed %+.2f %%), sum Fp lag-1 %.3f, "
                      "std %.3f of the buoyant weight" % (rate, every, r["eps"], 100 * (r["eps"] / cls.eps_rz - 1),
                                                          100 * (r["eps"] / cls.eps_law - 1), r["fp_lag1"], r["fp_std"]))

    @classmethod
    def tearDownClass(cls):
        if not os.environ.get("XDEM_KEEP_TMP"):
            shutil.rmtree(cls.work, ignore_errors=True)

    def test_no_fluid_step_oscillation(self):
        for every in (10, 20):
            r = self.r[("solidFlux", every)]
            self.assertGreater(r["fp_lag1"], 0.0)
            self.assertLess(r["fp_std"], 0.05)
        old = self.r[("mapped", 10)]   # the criterion tells the two apart
        self.assertLess(old["fp_lag1"], -0.3)
        self.assertGreater(old["fp_std"], 0.2)

    def test_voidage_converged_in_the_coupling_step(self):
        self.assertLess(abs(self.r[("solidFlux", 10)]["eps"] - self.r[("solidFlux", 20)]["eps"]), 0.005)

    def test_momentum_exchanged_balances_each_step(self):
        for r in self.r.values():
            self.assertLess(r["imbalance"], 1e-12)


if __name__ == "__main__":
    unittest.main()
