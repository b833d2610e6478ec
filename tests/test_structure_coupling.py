# SPDX-License-Identifier: GPL-3.0-or-later
"""xdemSolidFoam coupled to LIGGGHTS (fix xdem/structure): 480 glass spheres (d = 4 mm)
fall 2 mm onto a plate (L = 0.2 m, h = 0.01 m, E = 5 MPa, plane strain, clamped ends,
mass damping 100 1/s) in a box with frictionless side walls.  Checks: the impulse the
structure receives equals the particles' momentum change in every coupling step; the
settled bed's weight sits on the plate and its deflection matches Timoshenko's clamped
beam under the measured uniform load; 2 DEM ranks give the 1-rank loads; bad input stops
both sides before the first step with the reason."""
import os
import shutil
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "openfoam"))
import structure_cases as stc  # noqa: E402
import xdem_testutil as tu  # noqa: E402


def timoshenko_clamped(q, L, h, E, nu):
    """Mid-span deflection of a plate strip clamped at both ends under the uniform
    pressure q, in plane strain (cylindrical bending, per unit width): bending with
    E/(1 - nu^2) plus shear with kappa = 5/6."""
    EI = E / (1 - nu ** 2) * h ** 3 / 12
    G = E / (2 * (1 + nu))
    return q * L ** 4 / (384 * EI) + q * L ** 2 / (8 * 5.0 / 6.0 * G * h)


@tu.requires("xdemSolidFoam", "liggghts-xdem")
class SettledBedOnPlate(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.mkdtemp(prefix="xdem-structure-")
        cls.case = os.path.join(cls.work, "bed")
        cls.info = stc.write_plate_case(cls.case, steps=30000, cells=(80, 6))
        stc.run(cls.case)
        cls.loads = stc.read_loads(cls.case)
        cls.momentum = stc.read_momentum(cls.case)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.work, ignore_errors=True)

    def test_impulse_equals_momentum_change(self):
        """Per coupling step n (DEM steps 50(n-1) .. 50n): P_z(50n) - P_z(50(n-1)) =
        -M g dt_s - F_z(n) dt_s, F_z the mean force the structure received.  The side walls
        are frictionless planes normal to x and y (no z force), particle-particle forces
        cancel; momentum.dat prints 15 digits, so the residual is bounded by 1e-9 of the
        largest impulse (round-off of the print, not of the coupling)."""
        m, info = self.momentum, self.info
        dt_s, Mg = info["solid_dt"], info["mass"] * info["g"]
        steps = m[:, 0].astype(int)
        n = steps // 50
        by_step = {int(r[0]): r for r in self.loads}
        residual, biggest = [], 0.0
        for k in range(1, len(m)):
            J = by_step[int(n[k])][4] * dt_s
            residual.append((m[k, 1] - m[k - 1, 1]) + Mg * dt_s + J)
            biggest = max(biggest, abs(J))
        worst = np.abs(residual).max() / biggest
        print("structure impulse vs particle momentum change: %d coupling steps, max residual %.2e of the largest "
              "impulse %.3e N s" % (len(residual), worst, biggest))
        self.assertGreater(biggest, 0.5 * Mg * dt_s)   # the bed did land on the plate
        self.assertLess(worst, 1e-9)

    def test_static_deflection(self):
        """The last 40 coupling steps (0.02 s): the bed rests (kinetic energy tiny), its
        weight is on the plate (frictionless walls carry none: within 1 %) and the largest
        node displacement (mid-span) equals Timoshenko's deflection under the measured mean
        pressure within 5 % (the mesh, 80 x 6 cells, -1 ... -2 %; the bed's load is not
        exactly uniform)."""
        info = self.info
        last = self.loads[-40:]
        Fz = -last[:, 4].mean()
        Mg = info["mass"] * info["g"]
        q = Fz / (info["L"] * info["W"])
        w = self.momentum[-40:, 3].mean()
        wt = timoshenko_clamped(q, info["L"], info["h"], info["E"], info["nu"])
        print("settled bed: weight %.5f N, on the plate %.5f N (%+.2f %%); deflection %.4e m, Timoshenko %.4e m "
              "(%+.2f %%); kinetic energy %.2e J" % (Mg, Fz, 100 * (Fz / Mg - 1), w, wt, 100 * (w / wt - 1),
                                                    self.momentum[-1, 2]))
        self.assertLess(abs(Fz / Mg - 1), 0.01)
        self.assertLess(abs(w / wt - 1), 0.05)


@tu.requires("xdemSolidFoam", "liggghts-xdem", "mpirun")
class TwoDemRanks(unittest.TestCase):
    """The impact (first 2000 steps) with the DEM split in two along x gives the 1-rank
    loads: the sums run in another order, so they agree to round-off amplified by the
    contacts (1e-6 of the largest force)."""

    def test_two_ranks_equal_one(self):
        with tempfile.TemporaryDirectory() as work:
            loads = []
            for px in (1, 2):
                case = os.path.join(work, "r%d" % px)
                stc.write_plate_case(case, steps=3000, px=px)
                stc.run(case, dem_ranks=px)
                loads.append(stc.read_loads(case))
        a, b = loads
        self.assertEqual(a.shape, b.shape)
        diff = np.abs(a[:, 2:5] - b[:, 2:5]).max() / np.abs(a[:, 2:5]).max()
        print("2 vs 1 DEM ranks: %d coupling steps, max load difference %.2e of the largest" % (len(a), diff))
        self.assertGreater(np.abs(a[:, 4]).max(), 0.0)
        self.assertLess(diff, 1e-6)


@tu.requires("xdemSolidFoam", "liggghts-xdem")
class BadInput(unittest.TestCase):
    """Each mistake stops both sides before the first step, both logs naming it."""

    def run_bad(self, edit, dem_words, solid_words):
        with tempfile.TemporaryDirectory() as work:
            case = os.path.join(work, "bad")
            stc.write_plate_case(case, steps=100, timeout=20)
            edit(case)
            p = stc.run(case, timeout=20, check=False)
            dem = stc.tail(os.path.join(case, "dem", "log.liggghts"), 20000)
            solid = stc.tail(os.path.join(case, "cfd", "log.xdemSolidFoam"), 20000)
            loads = os.path.join(case, "cfd", "postProcessing", "xdemStructure", "loads.dat")
            rows = len(stc.read_loads(case)) if os.path.exists(loads) and os.path.getsize(loads) > 80 else 0
        self.assertNotEqual(p.returncode, 0)
        for w in dem_words:
            self.assertIn(w, dem)
        for w in solid_words:
            self.assertIn(w, solid)
        self.assertEqual(rows, 0)   # no coupling step was made
        self.assertNotIn("Step Atoms", dem.split("Setting up run")[-1] if "Setting up run" in dem else "")

    def test_face_outside_patch(self):
        def lift(case):
            path = os.path.join(case, "dem", "in.dem")
            text = open(path).read().replace("file plate.stl type 1", "file plate.stl type 1 move 0 0 0.05")
            open(path, "w").write(text)
        self.run_bad(lift, ["lies outside the structure's coupled patch"], ["lies outside the structure's coupled"])

    def test_mismatched_time_step(self):
        def step(case):
            path = os.path.join(case, "cfd", "system", "controlDict")
            text = open(path).read().replace("deltaT 0.00050000000000000001;", "deltaT 0.001;")
            open(path, "w").write(text)
        self.run_bad(step, ["must equal every x DEM timestep"], ["must equal every x DEM timestep"])

    def test_patch_without_coupled_condition(self):
        def clamp_top(case):
            path = os.path.join(case, "cfd", "0", "D")
            text = open(path).read().replace("\"(top|bottom)\"", "bottom") \
                .replace("    frontBack", "    top { type fixedValue; value uniform (0 0 0); }\n    frontBack")
            open(path, "w").write(text)
        self.run_bad(clamp_top, ["has the displacement boundary condition fixedValue", "xdemTraction"],
                     ["has the displacement boundary condition fixedValue"])


if __name__ == "__main__":
    unittest.main()
