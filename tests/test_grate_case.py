# SPDX-License-Identifier: GPL-3.0-or-later
"""The case cases/grate-furnace, reduced (4 bars, 2 s of grate motion), run through its own
Allrun into temporary folders: the mass balance (fuel in = bed + released + removed) closes
to round-off at every thermo line, particles that no ray bundle of the furnace meets receive
no furnace radiation at all and particles deep in the bed (by their own geometry) none
worth counting, the figures, VTK files and results are written, and 1 and 2 MPI ranks give
the same bed statistics within the spread of two insertion seeds."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import xdem_testutil as tu  # noqa: E402

CASE = os.path.join(ROOT, "cases", "grate-furnace")
grate = tu.load_case_module(CASE)

# 2 s of grate motion after 1 s of fill and settling; dumps every 0.1 s, profiles every 0.5 s
REDUCED = ("t_end 2 t_chunk 1 fill_time 0.6 settle_time 0.4 thermo_every 250 dump_every 250 "
           "h5_every 1250")


def run(out, np_, seed=None):
    env = dict(os.environ, OUT=out, NP=str(np_), VARS=REDUCED, GEOMETRY_ARGS="--bars 4",
               XDEM_BUILD=tu.build_dir(), OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    if seed:
        env["SEED"] = str(seed)
    return subprocess.run(["bash", os.path.join(CASE, "Allrun")], env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, errors="replace", timeout=900)


@tu.requires("liggghts-xdem")
class GrateCase(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="xdem-grate-")
        cls.runs = {}
        for name, np_, seed in (("a1", 1, None), ("a2", 2, None), ("b1", 1, 67867967)):
            out = os.path.join(cls.tmp, name)
            cls.runs[name] = (out, run(out, np_, seed))

    @classmethod
    def tearDownClass(cls):
        if not os.environ.get("XDEM_KEEP_TMP"):
            shutil.rmtree(cls.tmp, ignore_errors=True)

    def thermo(self, name):
        return grate.read_thermo(os.path.join(self.runs[name][0], "log.grate"))

    def test_runs_and_writes_outputs(self):
        for name, (out, proc) in self.runs.items():
            self.assertEqual(proc.returncode, 0, name + ": " + proc.stdout[-3000:])
            for f in ("fig_tracked.png", "fig_snapshot.png", "fig_progress.png", "results.txt"):
                self.assertGreater(os.path.getsize(os.path.join(out, f)), 0, f)
            vtk = sorted(os.listdir(os.path.join(out, "vtk")))
            self.assertGreaterEqual(len(vtk), 4, vtk)
            head = open(os.path.join(out, "vtk", vtk[-1])).read(200)
            self.assertTrue(head.startswith("# vtk DataFile Version 3.0"), head)
        tu.report("grate-furnace (reduced): " + open(os.path.join(self.runs["a1"][0], "results.txt")).readline())

    def test_mass_balance_round_off(self):
        # The balance is three sums of ~500 masses of ~1e-2 kg and the fix's accumulated
        # release: round-off is ~1e-16 x 1e3 terms; 1e-12 of the fuel leaves a margin of 10.
        for name in self.runs:
            th = self.thermo(name)
            err = np.abs(th["m_err"]) / th["m_in"]
            self.assertLess(err.max(), 1e-12, name)
            self.assertGreater(th["m_in"][-1], th["m_in"][0], name + ": the chute fed nothing")
            self.assertGreater(th["n_out"][-1], 0, name + ": nothing left through the outlet")
            # In 2 s no particle reaches the drying temperature (373.15 K) and Groenli's
            # reactions are dormant below 332 K (exactly zero, doc/mechanism.md): the release
            # may be 0 but never negative; the full case's release is in its README.
            self.assertGreaterEqual(th["m_rel"].min(), 0.0, name + ": negative release")
        tu.report("grate-furnace (reduced): max mass error %.1e of the fuel" %
                  max(np.abs(self.thermo(n)["m_err"] / self.thermo(n)["m_in"]).max() for n in self.runs))

    def test_buried_particles_receive_no_furnace_radiation(self):
        out = self.runs["a1"][0]
        frames = grate.read_dump(os.path.join(out, "dump.grate"))
        self.assertGreater(len(frames), 10)
        G = grate.read_lig(os.path.join(out, "geometry.lig"))
        R = grate.read_lig(os.path.join(CASE, "params.lig"))["radius"]
        n_hidden, q_top, q_deep = 0, [], []
        for _, d in frames[1:]:
            area, q = d["f_rad[3]"], d["f_rad[2]"]
            hidden = area <= 0.0
            n_hidden += int(hidden.sum())
            # no ray bundle meets it -> exactly no power from the furnace
            self.assertTrue(np.all(q[hidden] == 0.0))
            # a bundle meets it -> it receives (the furnace is hotter than every particle)
            self.assertTrue(np.all(q[~hidden] > 0.0))
            # own geometry: depth below the highest particle within one diameter along x
            x, z = d["x"], d["z"]
            for k in np.nonzero((x > G["chute_length"] + 4 * R) & (x < G["x_end"] - 2 * R))[0]:
                depth = z[np.abs(x - x[k]) < 2 * R].max() - z[k]
                if depth > 4 * R:        # two diameters down: behind at least one full layer
                    q_deep.append(q[k])
                elif depth < R:
                    q_top.append(q[k])
        self.assertGreater(n_hidden, 0)
        self.assertGreater(len(q_deep), 0)
        self.assertGreater(len(q_top), 0)
        ratio = np.mean(q_deep) / np.mean(q_top)
        # Rays enter the pores a few layers (fix_xdem_radiation.md: in a settled bed particles
        # more than three diameters down get < 0.1 %); two diameters down in this loose moving
        # bed the full case measures ~1 % of the top layer's mean per particle: limit 5 %.
        tu.report("grate-furnace (reduced): %d particle-frames unseen by the furnace (all receive 0 W); "
                  "two diameters down %d particle-frames receive %.2e of the top layer's mean"
                  % (n_hidden, len(q_deep), ratio))
        self.assertLess(ratio, 0.05)

    def test_one_and_two_ranks_statistically_equal(self):
        # DEM trajectories on 1 and 2 ranks diverge (summation order, chaotic contacts), and
        # insert/pack fills each subdomain on its own: 2 ranks put ~3 % fewer particles into
        # the same prefill (measured: 365 against 375 and 372 for the two seeds on 1 rank). The
        # bed's statistics, per kg of fuel (extensive ones) or as the rise above the feed
        # temperature, must agree between the rank counts within 3 x the spread of two seeds
        # plus 3 % (the prefill's difference); a rank-dependent error of the exchange (e.g. a
        # particle shadowed on one rank only, or counted twice across ranks) moves them far more.
        a1, a2, b1 = (self.thermo(n) for n in ("a1", "a2", "b1"))
        T0 = grate.read_lig(os.path.join(CASE, "params.lig"))["T0"]
        stats = {"mean temperature rise (K)": lambda th: th["xc[7]"][-1] - T0,
                 "furnace energy per kg (J/kg)": lambda th: th["rad[7]"][-1] / th["m_in"][-1],
                 "mass out per kg": lambda th: th["m_out"][-1] / th["m_in"][-1],
                 "released per kg": lambda th: th["m_rel"][-1] / th["m_in"][-1]}
        for key, f in stats.items():
            v1, v2, w1 = f(a1), f(a2), f(b1)
            tu.report("grate-furnace (reduced) %s: 1 rank %.6g, 2 ranks %.6g, other seed %.6g" % (key, v1, v2, w1))
            self.assertLessEqual(abs(v1 - v2), 3 * abs(v1 - w1) + 0.03 * abs(v1), key)


if __name__ == "__main__":
    unittest.main()
