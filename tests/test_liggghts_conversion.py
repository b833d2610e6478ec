"""fix xdem/conversion inside LIGGGHTS: MPI identity, exact restart, energy balance,
coupling with stock heat/gran/conduction, agreement with the single-particle program,
per-atom outputs in dumps, and input errors.

The packing (about 300 spheres, R = 3 mm) is settled once, serially, and written to a
restart file; the heating runs read it and keep the particles frozen (no time
integration), so that 1 and 2 ranks see exactly the same contacts."""
import json
import os
import shutil
import subprocess
import tempfile
import unittest

import numpy as np

import xdem_testutil as tu
from liggghts_util import BUILD, INPUTS, read_dump_last, read_thermo, run_liggghts

HEAT = os.path.join(INPUTS, "in.heat")
SETTLE = os.path.join(INPUTS, "in.settle")
XDEM_PARTICLE = os.path.join(BUILD, "bin", "xdem-particle")


@tu.requires("liggghts-xdem")
class LiggghtsConversion(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="xdem-lig-")
        run_liggghts(SETTLE, cls.tmp, {"restart_out": "settled.restart"})

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def heat(self, name, restart_in="settled.restart", px=1, cond=1, every=7, nsteps=2000,
             scheme="trbdf2", xcopts="", np_ranks=1):
        v = {"restart_in": restart_in, "px": px, "cond": cond, "every": every, "nsteps": nsteps,
             "dumpfile": name + ".dump", "restart_out": name + ".restart", "scheme": scheme,
             "xcopts": xcopts or "cells 8"}
        _, screen = run_liggghts(HEAT, self.tmp, v, np_ranks=np_ranks)
        names, data = read_dump_last(os.path.join(self.tmp, name + ".dump"))
        return names, data, read_thermo(screen)

    def test_two_ranks_equal_one_rank(self):
        names, a, ta = self.heat("serial")
        _, b, tb = self.heat("mpi2", px=2, np_ranks=2)
        self.assertEqual(a.shape, b.shape)
        # Per-particle state: the same arithmetic on each particle, only sums differ by round-off.
        scale = np.abs(a).max(axis=0) + 1e-300
        self.assertLess((np.abs(a - b) / scale).max(), 1e-12)
        self.assertEqual(ta[-1]["Step"], tb[-1]["Step"])
        for k in ("xc", "xc[2]", "xc[7]"):
            self.assertAlmostEqual(ta[-1][k] / tb[-1][k], 1.0, delta=1e-12, msg="%s: %r %r" % (k, ta[-1], tb[-1]))

    def test_two_ranks_equal_one_rank_without_conduction(self):
        _, a, _ = self.heat("serial0", cond=0)
        _, b, _ = self.heat("mpi0", cond=0, px=2, np_ranks=2)
        scale = np.abs(a).max(axis=0) + 1e-300
        self.assertLess((np.abs(a - b) / scale).max(), 1e-12)

    def test_state_migrates_with_particles(self):
        # Particles inserted during the run fly through a box periodic in x (0.6 m/s for
        # 0.3 s: three box lengths), crossing the rank boundary of 'processors 2 1 1'
        # repeatedly; the gas is uniform, so every profile must end identical and equal to
        # the serial run.  A wrong exchange/pack would scramble them.
        results = {}
        for px in (1, 2):
            dump = "mig%d.dump" % px
            run_liggghts(os.path.join(INPUTS, "in.migrate"), self.tmp, {"px": px, "dumpfile": dump},
                         np_ranks=px)
            names, results[px] = read_dump_last(os.path.join(self.tmp, dump))
        col = {n: k for k, n in enumerate(names)}
        a, b = results[1], results[2]
        self.assertGreater(len(a), 40)
        self.assertEqual(len(a), len(b))
        x = b[:, col["x"]]
        self.assertTrue((x < 0).any() and (x > 0).any())
        for k in ("f_xc[1]", "f_xc[2]", "f_xc[3]", "f_xc[9]", "f_xc[14]"):
            for d in (a, b):
                self.assertLess(np.ptp(d[:, col[k]]), 1e-10, k)
            self.assertLess(abs(a[0, col[k]] - b[0, col[k]]), 1e-10, k)
        self.assertGreater(a[0, col["f_xc[3]"]], 320.0)  # it was heated

    def test_restart_continues_exactly(self):
        # every 7 does not divide 1000: the restart falls inside an update interval, so the
        # accumulated heat flux and the update schedule must both be carried by the file.
        _, full, _ = self.heat("full", nsteps=2000)
        self.heat("first", nsteps=1000)
        _, cont, _ = self.heat("second", restart_in="first.restart", nsteps=1000)
        scale = np.abs(full).max(axis=0) + 1e-300
        self.assertLess((np.abs(full - cont) / scale).max(), 1e-13)

    def test_energy_balance_and_conduction(self):
        # Quiescence off: the exact antisymmetry below needs every particle on the same linear
        # dynamics (a particle at rest follows the lumped one; test_quiescence.py bounds that).
        names, a, th = self.heat("cond", cond=1, xcopts="cells 8 quiescence off")
        _, b, thb = self.heat("nocond", cond=0, xcopts="cells 8 quiescence off")
        for t in (th, thb):
            e0, e1 = t[0]["xc"], t[-1]["xc"]
            q = t[-1]["xc[2]"] + t[-1]["xc[3]"] + t[-1]["xc[4]"] + t[-1]["xc[5]"]
            # Implicit FV with exact flux bookkeeping: the balance closes to round-off
            # (~1e-15 per update, 300 particles x 286 updates).
            self.assertLess(abs((e1 - e0) - q), 1e-10 * abs(q))
        # Contact conduction is internal: its net sum over the bed is zero (stock fix is
        # antisymmetric), yet it moves heat from the hot half to the cold half.
        self.assertLess(abs(th[-1]["xc[4]"]), 1e-9 * th[-1]["xc[2]"])
        col = {n: k for k, n in enumerate(names)}
        Tm = col["f_xc[3]"]
        x = a[:, col["x"]]
        cold_near = (x < 0) & (x > -0.004)
        hot_near = (x > 0) & (x < 0.004)
        gain = a[:, Tm] - b[:, Tm]
        self.assertGreater(gain[cold_near].mean(), 0.05)   # heated by neighbours across x = 0
        self.assertLess(gain[hot_near].mean(), -0.05)      # cooled by them
        m = a[:, col["mass"]]
        # Energy moved by conduction sums to zero: sum m c dT over the bed.
        self.assertLess(abs((m * gain).sum()), 1e-9 * (m * np.abs(gain)).sum())

    def test_dump_shows_profiles(self):
        names, a, _ = self.heat("dump", cond=0, nsteps=500)
        col = {n: k for k, n in enumerate(names)}
        Ts, Tc, Tm, Temp = (a[:, col[k]] for k in ("f_xc[1]", "f_xc[2]", "f_xc[3]", "f_Temp[0]"))
        cell0, cell7 = a[:, col["f_xc[9]"]], a[:, col["f_xc[16]"]]
        hot = a[:, col["x"]] > 0
        # Stock 'Temp' is the surface temperature of the profile.
        np.testing.assert_array_equal(Temp, Ts)
        # Heated from outside: centre < mean < surface; cells ordered from centre to surface.
        self.assertTrue(np.all(Tc[hot] < Tm[hot]) and np.all(Tm[hot] < Ts[hot]))
        self.assertTrue(np.all(cell0[hot] < cell7[hot]))
        self.assertTrue(np.all(np.abs(Tc[~hot] - 300.0) < 1e-9))  # gas at 300 K: nothing happens

    @tu.requires("xdem-particle")
    def test_isolated_particles_match_single_particle_program(self):
        # Without contact conduction each particle is a single particle in its gas: the fix
        # must give what xdem-particle gives for the same sphere (fixed steps of 0.01 s in both).
        names, a, _ = self.heat("single", cond=0, every=10, nsteps=2000, xcopts="cells 8 time_step 0.01")
        col = {n: k for k, n in enumerate(names)}
        case = {"geometry": "sphere", "radius": 0.003, "cells": 8,
                "material": {"density": 2500.0, "specific_heat": 500.0, "conductivity": 2.0},
                "initial_temperature": 300.0,
                "ambient": {"temperature": 800.0, "heat_transfer_coefficient": 200.0},
                "end_time": 2.0, "output_interval": 2.0,
                "solver": {"scheme": "trbdf2", "time_step": 0.01, "lumped": "auto"}}
        with open(os.path.join(self.tmp, "single.json"), "w") as f:
            json.dump(case, f)
        subprocess.run([XDEM_PARTICLE, "--case", "single.json", "--output", "single.csv", "--quiet"],
                       cwd=self.tmp, check=True)
        ref = np.genfromtxt(os.path.join(self.tmp, "single.csv"), delimiter=",", names=True)[-1]
        hot = a[:, col["x"]] > 0
        self.assertGreater(hot.sum(), 50)
        # rmass is LIGGGHTS' 4.18879020479 r^3 rho (11 digits of 4 pi/3): 1e-10 relative in density.
        for k, name in (("f_xc[1]", "T_surface"), ("f_xc[2]", "T_center"), ("f_xc[3]", "T_mean")):
            err = np.abs(a[hot, col[k]] - ref[name]).max()
            self.assertLess(err, 1e-6, "%s differs from xdem-particle by %g K" % (name, err))


@tu.requires("liggghts-xdem")
class LiggghtsConversionBadInput(unittest.TestCase):
    BASE = ("atom_style granular\natom_modify map array sort 0 0\ncommunicate single vel yes\nunits si\n"
            "region r block 0 1 0 1 0 1 units box\ncreate_box 1 r\n")
    GOOD = ("initial_temperature 300 specific_heat 500 conductivity 2 gas_temperature 800 "
            "heat_transfer_coefficient 10")

    def run_fix(self, args):
        tmp = tempfile.mkdtemp(prefix="xdem-bad-")
        try:
            with open(os.path.join(tmp, "in.bad"), "w") as f:
                f.write(self.BASE + "fix xc all xdem/conversion " + args + "\nrun 0\n")
            rc, out = run_liggghts("in.bad", tmp, check=False, timeout=60)
            return rc, out
        finally:
            shutil.rmtree(tmp, ignore_errors=True)

    def check_error(self, args, *words):
        rc, out = self.run_fix(args)
        self.assertGreater(rc, 0, out)  # an error exit, not a signal
        err = [l for l in out.splitlines() if "ERROR" in l]
        self.assertTrue(err, out)
        self.assertIn("xdem/conversion", err[0])
        for w in words:
            self.assertIn(w, err[0])

    def test_good_input_runs(self):
        rc, out = self.run_fix(self.GOOD)
        self.assertEqual(rc, 0, out)

    def test_missing_keyword(self):
        self.check_error("initial_temperature 300 specific_heat 500 gas_temperature 800 heat_transfer_coefficient 10",
                         "conductivity")

    def test_unknown_keyword(self):
        self.check_error(self.GOOD + " celss 4", "celss")

    def test_zero_cells(self):
        self.check_error(self.GOOD + " cells 0", "cells")

    def test_non_positive_properties(self):
        self.check_error(self.GOOD.replace("specific_heat 500", "specific_heat -5"), "specific_heat")
        self.check_error(self.GOOD.replace("conductivity 2", "conductivity 0"), "conductivity")
        self.check_error(self.GOOD + " density 0", "density")

    def test_bad_values(self):
        self.check_error(self.GOOD + " scheme rk4", "scheme", "rk4")
        self.check_error(self.GOOD + " lumped maybe", "lumped")
        self.check_error(self.GOOD + " every x", "every")
        self.check_error(self.GOOD + " tolerance 0", "tolerance")
        self.check_error(self.GOOD.replace("gas_temperature 800", "gas_temperature v_nothere"), "nothere")
        self.check_error(self.GOOD + " gas_velocity 1 0 0", "exactly one")
        self.check_error(self.GOOD.replace("initial_temperature 300", "initial_temperature -1"),
                         "initial_temperature")
        self.check_error(self.GOOD + " cells", "cells")
        self.check_error(self.GOOD + " quiescence maybe", "quiescence", "on")

    def test_lumped_auto_without_own_convection_warns(self):
        # heat through heatFlux only (the coupled case): auto would lump every particle
        args = self.GOOD.replace("heat_transfer_coefficient 10", "heat_transfer_coefficient 0")
        rc, out = self.run_fix(args)
        self.assertEqual(rc, 0, out)
        self.assertIn("lumped never", out)
        rc, out = self.run_fix(args + " lumped never")
        self.assertEqual(rc, 0, out)
        self.assertNotIn("heat_transfer_coefficient 0 with lumped auto", out)
        rc, out = self.run_fix(self.GOOD)
        self.assertNotIn("heat_transfer_coefficient 0 with lumped auto", out)

    def test_conductivity_keywords(self):
        self.check_error(self.GOOD + " skeleton_conductivity 0.3", "conductivity", "skeleton_conductivity")
        self.check_error(self.GOOD + " char_conductivity 0.1", "char_conductivity", "preset")
        self.check_error(self.GOOD + " pore_gas_conductivity -0.1", "pore_gas_conductivity")
        self.check_error(self.GOOD.replace("conductivity 2", "conductivity 0.015") +
                         " porosity 0.64 density 750 mechanism gronli", "conductivity", "pores")
        rc, out = self.run_fix(self.GOOD.replace("conductivity 2", "skeleton_conductivity 2") +
                               " porosity 0.5 pore_gas_conductivity poly 2 0.01 1e-5 pore_diameter 1e-4")
        self.assertEqual(rc, 0, out)
        rc, out = self.run_fix(self.GOOD + " porosity 0.5 pore_gas_conductivity air density 750 mechanism kung "
                               "char_conductivity 0.1")
        self.assertEqual(rc, 0, out)


@tu.requires("liggghts-xdem", "xdem-particle")
class LiggghtsAutomaticGrid(unittest.TestCase):
    """Without `cells` the fix holds the grid for `accuracy` at the Biot bound `biot_max`
    (default 100), the same core rule as xdem-particle (compared with solver.biot_max);
    converting particles keep 10 shells; `accuracy`/`biot_max` exclude `cells`."""
    BASE, GOOD = LiggghtsConversionBadInput.BASE, LiggghtsConversionBadInput.GOOD
    run_fix = LiggghtsConversionBadInput.run_fix
    check_error = LiggghtsConversionBadInput.check_error

    def fix_cells(self, args):
        rc, out = self.run_fix(self.GOOD + args)
        self.assertEqual(rc, 0, out)
        line = [l for l in out.splitlines() if l.startswith("fix xdem/conversion:") and " cells," in l]
        self.assertTrue(line, out)
        return int(line[0].split(":")[1].split()[0])

    def particle_cells(self, solver):
        c = {"geometry": "sphere", "radius": 0.01, "initial_temperature": 300, "end_time": 1.0,
             "material": {"density": 1000, "specific_heat": 500, "conductivity": 2},
             "ambient": {"temperature": 800, "heat_transfer_coefficient": 10}, "solver": solver}
        return tu.run_particle(c).summary["cells"]

    def test_same_rule_as_xdem_particle(self):
        for extra, solver in (("", {"biot_max": 100}), (" biot_max 1", {"biot_max": 1}),
                              (" accuracy 0.004 biot_max 10", {"accuracy": 0.004, "biot_max": 10})):
            with self.subTest(extra=extra):
                self.assertEqual(self.fix_cells(extra), self.particle_cells(solver))
        self.assertEqual(self.fix_cells(" cells 10"), 10)
        self.assertEqual(self.fix_cells(" density 750 mechanism gronli"), 10)
        self.assertEqual(self.fix_cells(" lumped always"), 1)

    def test_refusals(self):
        self.check_error(self.GOOD + " cells 10 accuracy 1e-3", "accuracy", "cells")
        self.check_error(self.GOOD + " cells 10 biot_max 5", "biot_max", "cells")
        self.check_error(self.GOOD + " accuracy 0", "accuracy")
        self.check_error(self.GOOD + " accuracy 1e-8", "accuracy", "1000")


if __name__ == "__main__":
    unittest.main()
