# SPDX-License-Identifier: GPL-3.0-or-later
"""YADE with the xdem engine against LIGGGHTS (yade-thermo/xdem_engine.py,
scripts/compare_conversion_yade.py, scripts/compare-engines; doc
liggghts-plugins/doc/compare-engines.md).

* The engine's parts without YADE: the keywords taken from a fix line, the module's contact
  conductance against the stock heat/gran/conduction law written out here.
* Short forms of the two cross-checks: the packed-bed heating (prescribed gas, contact
  conduction) and the decoupled pyrolysis bed from the same packings agree within 1 % in
  bed-mean temperature and mass loss (the criterion of issue 16); the slot-hopper discharge
  in both engines agrees within 5 % in mass flow and lies in Beverloo's band.
* Bad scene descriptions: a clear error naming the key, before any engine runs."""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import xdem_testutil as tu
from liggghts_util import MPI_ENV, ROOT
from test_python_module import import_xdem

YT = os.path.join(ROOT, "yade-thermo")
ENGINES = os.path.join(ROOT, "scripts", "compare-engines")
CONVERSION = os.path.join(ROOT, "scripts", "compare_conversion_yade.py")


def engine_module():
    import_xdem()
    if YT not in sys.path:
        sys.path.insert(0, YT)
    import xdem_engine
    return xdem_engine


class EngineParts(unittest.TestCase):
    def test_keywords_from_fix_line(self):
        eng = engine_module()
        text = open(os.path.join(ROOT, "cases", "packed-bed-pyrolysis-decoupled", "in.pyrolysis")).read()
        kw, loads = eng.keywords_from_fix(text, {"px": 1})
        words = kw.split()
        self.assertEqual(loads, {"radiation_temperature": "Tg", "gas_temperature": "Tg"})
        for fix_only in ("every", "h5_file", "h5_every", "h5_fields"):
            self.assertNotIn(fix_only, words)
        self.assertEqual(words[words.index("mechanism") + 1], "gronli")
        self.assertEqual(words[words.index("gas_velocity") + 1:words.index("gas_velocity") + 4], ["0", "0", "0.5"])
        import xdem
        self.assertEqual(len(xdem.Batch(kw, [0.0062, 0.0062])), 2)  # the case assembles

    def test_keywords_substitution_and_errors(self):
        eng = engine_module()
        text = open(os.path.join(ROOT, "cases", "packed-bed-heating", "in.gas-prescribed")).read()
        with self.assertRaisesRegex(KeyError, "variable 'T0'"):
            eng.keywords_from_fix(text, {})
        with self.assertRaisesRegex(ValueError, "no 'fix ... xdem/conversion'"):
            eng.keywords_from_fix("fix 1 all nve/sphere\n", {})

    def test_contact_conductance_is_the_stock_law(self):
        """stock heat/gran/conduction (contact_area overlap): G = 4 k1 k2 / (k1 + k2) sqrt(A),
        A = pi a^2 of the lens of the two spheres; the core's overlap/constriction model with
        area_scale pi is the same law (evaluated here from the lens formula)."""
        import_xdem()
        import xdem
        R1, R2 = 0.005, 0.004
        d = np.array([R1 + R2 - 1e-6, R1 + R2 - 1e-5, R1 + R2 - 2e-4, R1 + R2 + 1e-7])
        k1, k2 = 0.1256, 0.3
        a2 = np.clip((d + R1 + R2) * (d - R1 + R2) * (d + R1 - R2) * (R1 + R2 - d) / (4 * d * d), 0, None)
        stock = 4 * k1 * k2 / (k1 + k2) * np.sqrt(np.pi * a2)
        G = xdem.contact_conductance(R1, R2, d, k1, k2, contact_area="overlap", distance="constriction",
                                     area_scale=math.pi)
        np.testing.assert_allclose(G, stock, rtol=1e-12, atol=0)
        with self.assertRaisesRegex(ValueError, "distance 'grid'"):
            xdem.contact_conductance(R1, R2, d, k1, k2, distance="grid")
        with self.assertRaisesRegex(ValueError, "area_scale"):
            xdem.contact_conductance(R1, R2, d, k1, k2, area_scale=-1.0)


def run_tool(args, timeout=900):
    return subprocess.run(["/usr/bin/python3"] + args, env=dict(os.environ, **MPI_ENV), stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, errors="replace", timeout=timeout)


@tu.requires("liggghts-xdem", "yade")
class ConversionInYade(unittest.TestCase):
    def test_quick_cross_check(self):
        tmp = tempfile.mkdtemp(prefix="xdem-convyade-")
        try:
            p = run_tool([CONVERSION, "--quick", "--no-plot", "--out", tmp])
            self.assertEqual(p.returncode, 0, p.stdout[-3000:])
            s = json.load(open(os.path.join(tmp, "summary.json")))
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        h, y = s["heating"], s["pyrolysis"]
        # Issue 16: bed-mean temperature and mass-loss histories within 1 %.
        self.assertLess(h["max_dT_over_rise"], 0.01)
        self.assertLess(y["max_dT_over_rise"], 0.01)
        self.assertLess(y["max_dloss_over_loss_end"], 0.01)
        self.assertLess(y["max_rel_dmass_bed"], 0.01)
        self.assertGreater(y["mass_loss_end_liggghts"], 0.3 * y["mass_initial"])  # the bed did pyrolyse
        # Per particle: same packing, contacts, conductance law and update semantics, so the
        # particles agree to the 6 digits of the LIGGGHTS dump (rounding <= 5e-4 K at
        # 300-800 K, 5e-6 relative in mass) ...
        self.assertLess(h["max_particle_dT_mean"], 1e-3)
        self.assertLess(y["max_particle_dT_surface"], 1e-3)
        self.assertLess(y["max_particle_dmass_rel"], 1e-5)
        # ... while the same YADE scene without contacts is off by far more (measured 0.12 K
        # after 160 s: wood conducts little against the gas film, but clearly above the
        # dump's rounding): the contact conduction is exercised and equal in both engines.
        self.assertGreater(h["no_contacts"]["max_particle_dT_mean"], 0.05)


@tu.requires("liggghts-xdem", "yade")
class HopperDischarge(unittest.TestCase):
    def test_quick_slot_hopper(self):
        tmp = tempfile.mkdtemp(prefix="xdem-hopper-")
        try:
            # one LIGGGHTS rank: a discharge is chaotic, ranks change the round-off and so the
            # realisation (not the statistics); one rank is also the quicker on 2 cores
            p = run_tool([ENGINES, "--quick", "--np", "1", "--no-plot", "--out", tmp])
            self.assertEqual(p.returncode, 0, p.stdout[-3000:])
            self.assertIn("RESULT compare-engines scene=slot-hopper", p.stdout)
            s = json.load(open(os.path.join(tmp, "summary.json")))
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        # Issue 16: LIGGGHTS vs YADE mass flow within 5 % (same packing, same Hertz-Mindlin).
        self.assertLess(abs(s["yade_over_liggghts"] - 1.0), 0.05)
        # Beverloo's slot form with C = 1.03, k = 1.4 (Nedderman 1992) is a band, not a
        # reference value: its constants are fitted to experiments (scatter of order 15 %)
        # in boxes far thicker than these 3 diameters, and this short bed falls to about 7 d
        # over the window.  Measured here 0.77 (LIGGGHTS) and 0.79 (YADE); the band catches
        # a wrong flow law or unit (a factor 2 or sqrt 2), not the constants.
        for key in ("liggghts_over_beverloo", "yade_over_beverloo"):
            self.assertTrue(0.6 < s[key] < 1.2, "%s = %.3f" % (key, s[key]))
        # a random monodisperse packing: 0.55-0.64
        self.assertTrue(0.55 < s["packing_fraction"] < 0.64, s["packing_fraction"])


class BadScenes(unittest.TestCase):
    def check(self, scene, message):
        tmp = tempfile.mkdtemp(prefix="xdem-badscene-")
        try:
            path = os.path.join(tmp, "scene.json")
            with open(path, "w") as f:
                f.write(scene if isinstance(scene, str) else json.dumps(scene))
            p = run_tool([ENGINES, path, "--out", tmp], timeout=60)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        self.assertNotEqual(p.returncode, 0)
        self.assertIn(message, p.stdout)
        self.assertNotIn("Traceback", p.stdout)

    def test_bad_scenes(self):
        good = json.load(open(os.path.join(YT, "scenes", "slot_hopper.json")))
        self.check(dict(good, kind="silo"), "scene 'kind' = 'silo' unknown; allowed: hopper, conversion")
        self.check(dict(good, orifce=0.02), "unknown key(s) orifce")
        self.check(dict(good, orifice=0.001), "orifice = 0.001 must be wider than a particle")
        self.check(dict(good, contact=dict(good["contact"], restitution=1.5)), "restitution in (0, 1]")
        self.check(dict(good, particle={"density": 2500}), "particle: missing key 'diameter'")
        self.check(dict(good, dt=-1), "'dt' = -1 must be a number > 0")
        self.check("{not json", "cannot read the scene")


if __name__ == "__main__":
    unittest.main()
