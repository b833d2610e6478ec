# SPDX-License-Identifier: GPL-3.0-or-later
"""The main job, cases/packed-bed-heating with the CFD gas (its default), shortened (a
0.5 s fill of the 1500 spheres, 30 s of coupled heating = 60 coupling steps), run through
its own Allrun in a copy of the case folder on 1 CFD + 2 DEM ranks.  Checks what the
demo's README claims from the outputs: both sides end cleanly after all coupling steps on
2 DEM ranks, the bed's energy changes by what it received, the gas's and particles' views
of the exchanged heat agree, and bed + gas + inlet/outlet enthalpy balance — all from the
files of both codes, evaluated here."""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "openfoam"))
import xdem_cases as xc  # noqa: E402
import xdem_testutil as tu  # noqa: E402

CASE = os.path.join(xc.ROOT, "cases", "packed-bed-heating")


class DemoCaseCoupled(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        tu.require_binaries(*xc.BINARIES)
        cls.work = os.path.join(tempfile.mkdtemp(prefix="xdem-demo-"), "packed-bed-heating")
        shutil.copytree(CASE, cls.work, ignore=shutil.ignore_patterns("figures", "cfd", "log.*", "dump.*",
                                                                      "*.restart", "fig_*", "results.*"))
        p = os.path.join(cls.work, "params.lig")
        text = open(p).read()
        for name, value in (("fill_steps", "10000"), ("t_heat", "30.0"), ("bed_every", "1000")):
            text, n = re.subn(r"^(variable\s+%s\s+index\s+)\S+" % name, r"\g<1>%s" % value, text, flags=re.M)
            assert n == 1, name
        open(p, "w").write(text)
        env = dict(os.environ, XDEM_ROOT=xc.ROOT, XDEM_BUILD=xc.build_dir(), NP="2", CFD_NP="1")
        cls.proc = subprocess.run(["bash", "Allrun"], cwd=cls.work, env=env, stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, text=True, errors="replace", timeout=900)
        cls.res = None
        if cls.proc.returncode == 0:
            cls.res = json.load(open(os.path.join(cls.work, "results.json")))

    def test_runs_cleanly_with_the_cfd_gas(self):
        self.assertEqual(self.proc.returncode, 0, self.proc.stdout[-3000:])
        self.assertEqual(self.res["gas"], "cfd")
        steps = sum(1 for _ in open(os.path.join(self.work, "coupling.dat")) if not _.startswith("#"))
        self.assertGreaterEqual(steps, 60)
        for f in ("fig_histories.png", "fig_profiles.png", "fig_energy.png", "results.txt"):
            self.assertTrue(os.path.getsize(os.path.join(self.work, f)) > 0, f)

    def test_energy_balances(self):
        self.assertIsNotNone(self.res, self.proc.stdout[-3000:])
        c = self.res["cfd"]
        tu.report("demo (30 s coupled): bed closure %.1e, heat views %.1e, gas residual %.1e, bed+gas+flow %.1e; "
                  "heat to bed %.4g J" % (self.res["energy_closure_relative"], c["heat_views_relative"],
                                          c["gas_energy_residual_relative"], c["system_balance_relative"],
                                          c["heat_to_bed_J"]))
        # Round-off of sums over 1500 particles and ~60 steps: 1e-12 leaves two orders of margin
        # over the 1e-14 measured; a lost or doubled fluid step of heat would be ~1e-2.
        self.assertLess(self.res["energy_closure_relative"], 1e-12)
        self.assertLess(c["heat_views_relative"], 1e-12)
        self.assertLess(c["gas_energy_residual_relative"], 1e-10)   # linear-solver tolerance 1e-14 on T
        self.assertLess(c["system_balance_relative"], 1e-10)
        # the gas heats the bed: in 30 s at most the inlet's enthalpy flux above T0,
        # G (h(T_in) - h(T0)) A with G = rho(T_in) u_s, nitrogen's h from the NASA polynomial
        # coefficients evaluated here, plus what the fixed-temperature inlet face conducts
        # into the first cell, at most lambda (T_in - T0) A / (dz / 2) with lambda <= 0.06
        # W/(m K) (nitrogen up to 800 K, Incropera & DeWitt A.4: 0.0548); and at least half
        # of the inflow (the bed is 21 transfer units long: the gas leaves it nearly at T0)
        p = {m.group(1): float(m.group(2)) for m in re.finditer(r"^variable\s+(\w+)\s+index\s+([-0-9.eE+]+)",
                                                                 open(os.path.join(self.work, "params.lig")).read(), re.M)}
        sys.path.insert(0, os.path.join(xc.ROOT, "openfoam-coupling"))
        import foamcase
        a = foamcase.JANAF["N2"]["low"]
        R = 8.314462618
        M = foamcase.JANAF["N2"]["W"] * 1e-3

        def h(T):   # J/kg, sensible up to a constant
            return R / M * sum(a[i] * T ** (i + 1) / (i + 1) for i in range(5))
        rho_in = p["p0"] * M / (R * p["T_in"])
        inflow = rho_in * p["u_super"] * (h(p["T_in"]) - h(p["T0"])) * 4 * p["half_x"] * p["half_y"] * 30.0
        area = 4 * p["half_x"] * p["half_y"]
        conducted = 0.06 * (p["T_in"] - p["T0"]) * area / (0.5 * p["cfd_dz"]) * 30.0
        self.assertLess(c["heat_to_bed_J"], inflow + conducted)
        self.assertGreater(c["heat_to_bed_J"], 0.5 * inflow)


if __name__ == "__main__":
    unittest.main()
