# SPDX-License-Identifier: GPL-3.0-or-later
"""Resolved pore gas in converting particles (xdem-particle, "pore_gas": "resolved"): the
beech sphere of Table 1 pyrolysing with Groenli's mechanism (tar cracking in the pores).

* mass (condensed + gas held in the pores + released) and energy close to round-off with
  every option on (Darcy-Forchheimer, storage, diffusion, ambient vapour, drying);
* an independent cross-check: without diffusion and storage the resolved model is plug
  flow, the same physics as the quasi-steady model (a different discretisation: exp(-k tau)
  per cell instead of a backward-Euler transport step): the tar cracked agrees as the
  cells are refined;
* physics trends: diffusion and dilution by the ambient gas let tar escape uncracked,
  the storage term (pores filling with heavy tar-laden gas) adds residence time;
* the pore-gas solve is skipped where nothing is released and the pores hold ambient gas,
  without changing the result;
* temporal convergence of the released tar with fixed steps (order reported)."""
import unittest

import numpy as np

import xdem_testutil as xt
from reaction_util import balances, beech_case


def run(pore_gas, cells=10, solver=None, moisture=0.0, end_time=1500.0, **conv):
    c = {"pore_gas": pore_gas}
    c.update(conv)
    case = beech_case("gronli", moisture=moisture, end_time=end_time, output_interval=50.0, cells=cells,
                      conversion=c, solver=solver if solver is not None else {"time_step": 1.0})
    return xt.run_particle(case)


def tar_out(r):
    """Tar that left or is still held uncracked (= produced - cracked)."""
    d = r.data
    return d["released_tar"][-1] + (d["held_tar"][-1] if "held_tar" in d else 0.0)


class PoreGasParticle(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        xt.require_binary(cls, "xdem-particle")

    def test_balances_all_options(self):
        r = run("resolved", moisture=0.2, solver={"tolerance": 0.01}, end_time=2500.0, permeability=1e-14,
                forchheimer=1e5, ambient_mass_fractions={"vapour": 0.1}, tortuosity=2.0)
        d = r.data
        e, m = balances(d)
        xt.report("resolved pore gas, all options: energy balance %.1e, mass balance %.1e, max overpressure "
                  "%.0f Pa, pore-gas solves %d of %d steps" % (e, m, r.summary["pore_overpressure_max"],
                                                            r.summary["pore_gas_steps"], r.summary["steps"]))
        self.assertLess(e, 1e-11)
        self.assertLess(m, 1e-12)
        self.assertTrue(np.all(d["pore_gas_mass"] >= 0.0))
        self.assertGreater(d["pore_gas_mass"].max(), 0.0)
        self.assertGreater(r.summary["pore_overpressure_max"], 1e3)
        # Ambient vapour (10 %) fills the dry pores at the end: vapour is held, not only released.
        self.assertGreater(d["held_vapour"][-1], 0.0)

    def test_plug_flow_limit_matches_quasi_steady(self):
        # D -> 0 and no storage: both models are plug flow with tar cracking; the two
        # discretisations converge to each other with the cells.
        diffs = []
        for N in (10, 20, 40):
            off = tar_out(run("off", N))
            q = off - tar_out(run("quasi_steady", N))
            r = off - tar_out(run("resolved", N, diffusivity=1e-14, pore_storage=False))
            diffs.append(r / q - 1.0)
            self.assertGreater(q, 0.01 * off)  # a few per cent of the tar cracks: a real test
        xt.report("plug-flow limit: tar cracked, resolved / quasi-steady - 1 = %s (N = 10, 20, 40)" % (
            " ".join("%.2e" % x for x in diffs)))
        self.assertLess(abs(diffs[2]), 0.01)
        self.assertLess(abs(diffs[1]), abs(diffs[0]))
        self.assertLess(abs(diffs[2]), abs(diffs[1]))

    def test_diffusion_dilution_and_storage_trends(self):
        off = tar_out(run("off"))
        cr = {}
        for label, kw in (("D->0, no storage", {"diffusivity": 1e-14, "pore_storage": False}),
                          ("D->0", {"diffusivity": 1e-14}),
                          ("D 2e-6", {"diffusivity": 2e-6}),
                          ("D 2e-5 (default)", {})):
            cr[label] = off - tar_out(run("resolved", **kw))
        xt.report("tar cracked in the pores (kg): " + ", ".join("%s %.3e" % kv for kv in cr.items()))
        self.assertGreater(cr["D->0"], cr["D->0, no storage"])   # pores filling: longer residence
        self.assertGreater(cr["D->0"], cr["D 2e-6"])             # diffusion and dilution
        self.assertGreater(cr["D 2e-6"], cr["D 2e-5 (default)"])
        self.assertGreater(cr["D 2e-5 (default)"], 0.0)

    def test_skipping_changes_nothing(self):
        a = run("resolved", solver={"tolerance": 0.01}, end_time=4000.0)
        b = run("resolved", solver={"tolerance": 0.01}, end_time=4000.0, pore_skip=0.0)
        self.assertLess(a.summary["pore_gas_steps"], b.summary["pore_gas_steps"])
        self.assertEqual(b.summary["pore_gas_steps"], b.summary["steps"])
        for k in ("released_tar", "released_gas", "mass"):
            self.assertLess(abs(a.data[k][-1] / b.data[k][-1] - 1.0), 1e-6, k)
        e, m = balances(a.data)
        self.assertLess(e, 1e-11)
        self.assertLess(m, 1e-12)
        # Nothing released (inert species only): never solved.
        c = beech_case("none", end_time=600.0, output_interval=100.0, conversion={"pore_gas": "resolved"})
        rc = xt.run_particle(c)
        self.assertEqual(rc.summary["pore_gas_steps"], 0)
        xt.report("pore-gas solves with skipping %d of %d steps (0 for an inert particle)" % (
            a.summary["pore_gas_steps"], a.summary["steps"]))

    def test_temporal_convergence_of_released_tar(self):
        ref = tar_out(run("resolved", solver={"time_step": 0.01}, permeability=1e-14))
        errs = [abs(tar_out(run("resolved", solver={"time_step": h}, permeability=1e-14)) / ref - 1.0)
                for h in (2.0, 1.0, 0.5, 0.25)]
        orders = np.log2(np.array(errs[:-1]) / errs[1:])
        xt.report("released tar vs fixed step 2, 1, 0.5, 0.25 s: rel. errors %s, orders %s" % (
            " ".join("%.2e" % e for e in errs), " ".join("%.2f" % o for o in orders)))
        self.assertTrue(np.all(orders > 1.3), orders)
        self.assertLess(errs[0], 2e-5)

    def test_bad_input(self):
        c = beech_case("gronli", end_time=10.0, output_interval=10.0, conversion={"tortuosity": 2.0})
        r = xt.run_particle(c, check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("resolved", r.stderr)
        c = beech_case("gronli", end_time=10.0, output_interval=10.0,
                       conversion={"pore_gas": "resolved", "ambient_mass_fractions": {"coal": 0.1}})
        r = xt.run_particle(c, check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("coal", r.stderr)
        c = beech_case("gronli", end_time=10.0, output_interval=10.0, conversion={"pore_gas": "maybe"})
        r = xt.run_particle(c, check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("resolved", r.stderr)


if __name__ == "__main__":
    unittest.main()
