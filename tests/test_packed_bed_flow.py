# SPDX-License-Identifier: GPL-3.0-or-later
"""The case cases/packed-bed-flow, reduced (`Allrun --reduced`, run in a copy of the case
folder): a LIGGGHTS gravity fill of 440 spheres of D = 0.05 m in a 0.4 m square box (the
packed-bed-porosity fill), held fixed, gas through it with xdemFoam on cells of one D
(two-way Ergun drag) to a steady state.  Checked against evaluations written here or in
the case's analysis from the packing's exact voidage and Ergun's equation only:

* the mass flux through every horizontal plane of faces equals the inlet flux;
* the bed's pressure drop lies between the two resistor-network bounds of Ergun columns
  and Ergun layers, and below Ergun's drop at the bulk porosity (the wall bypass);
* the velocity excess near the walls and in the corners is positive, larger in the
  corners, and agrees with the excess the cells' voidage implies under Ergun;
* 2 CFD x 2 DEM ranks give the serial answer."""
import json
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

CASE = os.path.join(xc.ROOT, "cases", "packed-bed-flow")
RHO_G, MU_G = 1.16, 1.76e-5   # the case's gas (case.json), for the Ergun check written here


def ergun_gradient(U, eps, d):
    """Ergun (1952), superficial velocity U: frictional -dp/dz (Pa/m)."""
    return (150.0 * (1 - eps) ** 2 * MU_G * U / (eps ** 3 * d * d)
            + 1.75 * (1 - eps) * RHO_G * U * U / (eps ** 3 * d))


class PackedBedFlowReduced(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        tu.require(*xc.BINARIES, "liggghts", "lib/libxdem_porosity.so")
        cls.work = os.path.join(tempfile.mkdtemp(prefix="xdem-case-"), "packed-bed-flow")
        os.makedirs(cls.work)
        for f in ("Allrun", "setup.py", "analyse.py", "report.py", "case.json"):
            shutil.copy2(os.path.join(CASE, f), cls.work)
        env = dict(os.environ, XDEM_ROOT=xc.ROOT, XDEM_BUILD=xc.build_dir())
        cls.proc = subprocess.run(["bash", "Allrun", "--reduced"], cwd=cls.work, env=env, stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, text=True, errors="replace", timeout=600)
        if cls.proc.returncode != 0:
            raise RuntimeError("Allrun --reduced failed:\n" + cls.proc.stdout[-3000:])
        run = os.path.join(cls.work, "runs", "reduced", "flow")
        cls.s = json.load(open(os.path.join(run, "analysis", "summary.json")))
        cls.planes = np.genfromtxt(os.path.join(run, "analysis", "planes.csv"), delimiter=",", names=True)
        cls.case = json.load(open(os.path.join(cls.work, "case.json")))

    def test_steady(self):
        # the last second changes U_z by less than 1 % of the bulk velocity anywhere in the bed
        # (drag relaxes the gas in ~0.2 s; the freeboard's jets settle within ~1 s)
        tu.report("packed-bed-flow (reduced): largest change of U_z over the last %g s: %.1e U_b"
                  % (self.s["steady_window"], self.s["steady_change_over_window"]))
        self.assertLess(self.s["steady_change_over_window"], 1e-2)

    def test_mass_flux_conserved_through_every_cross_section(self):
        # The particles are fixed, so d(eps rho)/dt = 0 and every plane carries the inlet
        # flux rho U_s W^2 (computed here from case.json) up to the pressure solver's
        # tolerance: the log's continuity errors are ~1e-9 per step; 1e-6 is a margin of
        # 100, while one face lost from a plane of 64 would be 1.6e-2.
        W = self.case["reduced"]["width"]
        Q = RHO_G * self.case["superficial_velocity"] * W * W
        dev = self.planes["mass_flux_kg_per_s"] / Q - 1.0
        tu.report("packed-bed-flow (reduced): mass flux through %d planes: max |flux/inlet - 1| = %.1e, "
                  "outlet %.1e" % (len(dev), abs(dev).max(), self.s["mass_flux_outlet"] / Q - 1.0))
        self.assertLess(abs(dev).max(), 1e-6)
        self.assertLess(abs(self.s["mass_flux_outlet"] / Q - 1.0), 1e-6)

    def test_pressure_drop_between_network_bounds_and_below_bulk_ergun(self):
        s = self.s
        # Ergun at the bulk porosity, evaluated here (independent of the case's analysis)
        ergun = ergun_gradient(s["superficial_velocity"], s["porosity_bulk"], s["D"]) * s["bed_height"]
        self.assertAlmostEqual(ergun / s["pressure_drop_ergun_bulk"], 1.0, places=9)
        tu.report("packed-bed-flow (reduced): dp %.4f Pa; Ergun layers %.4f, columns %.4f; Ergun at the bulk "
                  "porosity %.3f: %.4f Pa (ratio %.2f), at the whole-bed porosity %.3f: %.4f Pa"
                  % (s["pressure_drop"], s["pressure_drop_layers"], s["pressure_drop_columns"], s["porosity_bulk"],
                     ergun, s["pressure_drop"] / ergun, s["porosity_bed"], s["pressure_drop_ergun_bed"]))
        # Rayleigh monotonicity for a network of Ergun resistors on the cells (exact voidage):
        # cutting the lateral links (columns) can only raise the drop, shorting every layer
        # laterally (layers) can only lower it.  The CFD is such a network up to its
        # advection term and its divided-model voidage (within 0.01 of the exact one: ~5 % of
        # the resistance), hence 10 % margins.
        self.assertGreater(s["pressure_drop"], 0.9 * s["pressure_drop_layers"])
        self.assertLess(s["pressure_drop"], 1.1 * s["pressure_drop_columns"])
        # The looser wall and corner channels carry more gas than the bulk: the drop is
        # below a uniform bed at the bulk porosity.
        self.assertLess(s["pressure_drop"], ergun)

    def test_near_wall_excess_positive_and_consistent_with_voidage(self):
        r = self.s["regions"]
        for name in ("wall", "corner"):
            tu.report("packed-bed-flow (reduced): %s velocity excess CFD %+.1f %%, Ergun from voidage %+.1f %% "
                      "(voidage %.3f vs bulk %.3f)"
                      % (name, 100 * r[name]["cfd_velocity_excess"], 100 * r[name]["ergun_velocity_excess"],
                         r[name]["voidage_exact"], r["bulk"]["voidage_exact"]))
            self.assertGreater(r[name]["voidage_exact"], r["bulk"]["voidage_exact"])
            self.assertGreater(r[name]["cfd_velocity_excess"], 0.0)
            # The Ergun prediction applies the bed's mean gradient to each cell on its own;
            # the CFD lets columns exchange gas (its drop sits 15 % above the layer bound and
            # 30 % below the column bound), so the two excesses agree to within 25 % of the
            # predicted one, not exactly.
            self.assertLess(abs(r[name]["cfd_velocity_excess"] / r[name]["ergun_velocity_excess"] - 1.0), 0.25)
        self.assertGreater(r["corner"]["cfd_velocity_excess"], r["wall"]["cfd_velocity_excess"])

    def test_two_by_two_ranks_equal_one_by_one(self):
        # The same bed on 2 CFD x 2 DEM ranks (CFD split in z, reconstructed): the fields
        # equal the serial run to the linear solvers' tolerance (p to 1e-9 Pa absolute
        # against a drop of 0.6 Pa), so 1e-6 relative is a margin of ~100.
        tu.require("mpirun")
        run = os.path.join(self.work, "runs", "reduced", "flow-2x2")
        packing = os.path.join(self.work, "runs", "reduced", "dump.fill")
        env = dict(os.environ, XDEM_ROOT=xc.ROOT, XDEM_BUILD=xc.build_dir())
        for cmd in (["setup.py", "reduced", packing, run, "--cfd-ranks", "2"],
                    [os.path.join(xc.ROOT, "scripts", "run-coupled"), run, "--cfd-ranks", "2", "--dem-ranks", "2",
                     "--timeout", "60", "--reconstruct", "--quiet"],
                    ["analyse.py", run]):
            p = subprocess.run(["/usr/bin/python3"] + cmd, cwd=self.work, env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, errors="replace", timeout=300)
            self.assertEqual(p.returncode, 0, p.stdout[-3000:])
        b = json.load(open(os.path.join(run, "analysis", "summary.json")))
        a = self.s
        tu.report("packed-bed-flow (reduced): 2 x 2 ranks vs 1 x 1: dp %+.1e, U_b %+.1e (relative), wall excess %+.1e"
                  % (b["pressure_drop"] / a["pressure_drop"] - 1, b["bulk_velocity"] / a["bulk_velocity"] - 1,
                     b["regions"]["wall"]["cfd_velocity_excess"] - a["regions"]["wall"]["cfd_velocity_excess"]))
        self.assertAlmostEqual(b["pressure_drop"] / a["pressure_drop"], 1.0, delta=1e-6)
        self.assertAlmostEqual(b["bulk_velocity"] / a["bulk_velocity"], 1.0, delta=1e-6)
        for name in ("wall", "corner"):
            self.assertAlmostEqual(b["regions"][name]["cfd_velocity_excess"],
                                   a["regions"][name]["cfd_velocity_excess"], delta=1e-6)
        self.assertLess(b["mass_flux_max_rel_deviation"], 1e-6)


if __name__ == "__main__":
    unittest.main()
