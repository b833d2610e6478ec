# SPDX-License-Identifier: GPL-3.0-or-later
"""A liquid-fluidised bed (tests/openfoam/liquid_bed.py): 1 mm glass spheres in water in a
1-D column, Di Felice drag, inflow chosen for Richardson-Zaki eps = 0.65 (Rowe's
exponent).  The reduced bed of the suite: 600 spheres in a 4.5 mm x 4.5 mm column (the
benchmark scripts/bench_fluidisation.py runs 2000 in 10 mm x 10 mm).  Checked, with the
default continuity rate (voidageRate solidFlux):
* no fluid-step oscillation of the summed pressure-gradient force: its lag-1
  autocorrelation > 0 and its standard deviation < 5 % of the bed's buoyant weight.  The
  mapped rate, run here too, shows what this rules out: pieces of particles crossing cell
  faces give d(eps)/dt spikes, the pressure answers with their second difference (lag-1
  autocorrelation of a second difference of white noise: -2/3), std ~ the bed weight;
* convergence in the coupling step: voidage at 10 and at 4 DEM steps per fluid step equal
  within 0.01 (the mapped rate, measured on the 2000-sphere bed, moved by more);
* the voidage within 5 % of Richardson-Zaki (the Di Felice homogeneous bed, evaluated in
  liquid_bed.py, is itself +3.4 % from it) and within 3 % of that homogeneous bed;
* the momentum exchanged balances at every coupling step (Newton's third law, round-off)."""
import concurrent.futures
import os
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
RUNS = [("solidFlux", 10), ("solidFlux", 4), ("mapped", 10)]


def run(work, rate, every):
    p = dict(REDUCED, every=every, cfd_extra=dict(voidage_rate=rate))
    case = os.path.join(work, "%s-%d" % (rate, every))
    lb.write_case(case, p)
    xc.run_case(case, timeout=60, wall_timeout=900)
    return lb.analyse(case, p)


class LiquidFluidisedBed(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        tu.require_binaries(*xc.BINARIES)
        work = tempfile.mkdtemp(prefix="xdem-liquid-bed-")
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as ex:
            res = list(ex.map(lambda r: run(work, *r), RUNS))
        cls.r = dict(zip(RUNS, res))
        cls.eps_rz, u, _, _ = lb.richardson_zaki(REDUCED)
        cls.eps_law = lb.di_felice_homogeneous_voidage(REDUCED, u)
        for (rate, every), r in cls.r.items():
            tu.report("liquid bed %s every %d: eps %.4f (RZ %+.2f %%, Di Felice bed %+.2f %%), sum Fp lag-1 %.3f, "
                      "std %.3f of the buoyant weight" % (rate, every, r["eps"], 100 * (r["eps"] / cls.eps_rz - 1),
                                                          100 * (r["eps"] / cls.eps_law - 1), r["fp_lag1"], r["fp_std"]))

    def test_no_fluid_step_oscillation(self):
        for every in (10, 4):
            r = self.r[("solidFlux", every)]
            self.assertGreater(r["fp_lag1"], 0.0)
            self.assertLess(r["fp_std"], 0.05)
        old = self.r[("mapped", 10)]   # the criterion tells the two apart
        self.assertLess(old["fp_lag1"], -0.3)
        self.assertGreater(old["fp_std"], 0.2)

    def test_voidage_converged_in_the_coupling_step(self):
        self.assertLess(abs(self.r[("solidFlux", 10)]["eps"] - self.r[("solidFlux", 4)]["eps"]), 0.01)

    def test_voidage_near_richardson_zaki(self):
        for every in (10, 4):
            eps = self.r[("solidFlux", every)]["eps"]
            self.assertLess(abs(eps / self.eps_rz - 1), 0.05)
            self.assertLess(abs(eps / self.eps_law - 1), 0.03)

    def test_momentum_exchanged_balances_each_step(self):
        for r in self.r.values():
            self.assertLess(r["imbalance"], 1e-12)


if __name__ == "__main__":
    unittest.main()
