# SPDX-License-Identifier: GPL-3.0-or-later
"""Restart of both sides of a heat-coupled run: the resolved-particle bed of
test_coupling_resolved_bed (fix xdem/conversion with conduction, fix xdem/couple
heat_transfer constant, xdemFoam energy on, ideal gas) run for 20 s in one go, and as 10 s +
write_restart, then read_restart (LIGGGHTS) with xdemFoam continuing from its last
written time (startFrom latestTime).  The continued run must equal the uninterrupted one
to solver tolerance; starting the two sides at different coupling steps must stop both at
the handshake with a message naming the cause."""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "openfoam"))
import resolved_bed as rb  # noqa: E402
import schumann  # noqa: E402
import xdem_cases as xc  # noqa: E402
import xdem_testutil as tu  # noqa: E402

# Ideal gas (rho from T, lagging T by one fluid step: the continued run must read it back,
# measured: 8e-5 K at the end when it recomputed rho from T instead).
P = dict(rb.DEFAULTS, layers=20, cells=20, t_end=20.0, outputs=2, every=10, dt_fluid=0.25, molar_mass=0.028964,
         rho_g=101325.0 * 0.028964 / (8.314462618 * rb.DEFAULTS["T_in"]))
HALF = int(round(P["t_end"] / P["dt_fluid"])) // 2 * P["every"]   # DEM steps of the first part


# Commands that define the box and the atoms (the restart file holds them): replaced by
# read_restart in the continued input; newton, units and processors precede it.
BOX = ("atom_style", "atom_modify", "boundary", "read_data")


def continued_input(text, restart_file, momentum_file):
    """The DEM input of the case, continuing from restart_file instead of the data file."""
    out = []
    for line in text.splitlines():
        word = line.split()[0] if line.split() else ""
        if word in BOX:
            if word == "read_data":
                out.append("read_restart %s" % restart_file)
            continue
        out.append(line.replace("momentum_file momentum.dat", "momentum_file %s" % momentum_file)
                   .replace("temp.txt", "temp-continued.txt"))
    return "\n".join(out) + "\n"


def run(case, dem_input="in.dem", check=True, ranks=1):
    p = subprocess.run(["/usr/bin/python3", xc.RUN_COUPLED, case, "--dem-input", dem_input, "--timeout", "20",
                        "--cfd-ranks", str(ranks), "--dem-ranks", str(ranks), "--quiet"], env=xc.mpi_env(),
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, errors="replace", timeout=600)
    if check and p.returncode != 0:
        raise RuntimeError("coupled run failed: %s\n%s\n%s" % (p.stdout[-2000:],
                                                             xc.tail(os.path.join(case, "cfd", "log.xdemFoam")),
                                                             xc.tail(os.path.join(case, "dem", "log.liggghts"))))
    return p


def set_start(cfd, start):
    path = os.path.join(cfd, "system", "controlDict")
    text = open(path).read()
    new = re.sub(r"startFrom \w+;", "startFrom %s;" % start, text)
    open(path, "w").write(new)


def read_field(cfd, time, name):
    """Internal values of a written scalar or vector field (all components, flat)."""
    lines = open(os.path.join(cfd, time, name)).read().split("internalField", 1)[1].splitlines()
    if "nonuniform" not in lines[0]:
        return np.array([float(v) for v in lines[0].split("uniform")[1].strip(" ;()").split()])
    n = int(lines[1])
    values = " ".join(lines[3:3 + n]).replace("(", " ").replace(")", " ")
    return np.array([float(v) for v in values.split()])


def last_time(cfd):
    times = [d for d in os.listdir(cfd) if re.fullmatch(r"[0-9.e+-]+", d) and float(d) > 0]
    return max(times, key=float)


class RestartBothSides(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        tu.require_binaries(*xc.BINARIES)
        cls.work = tempfile.mkdtemp(prefix="xdem-restart-")
        # the uninterrupted run
        cls.whole = os.path.join(cls.work, "whole")
        schumann.write_case(cls.whole, P)
        run(cls.whole)
        # 10 s, write_restart; then continued from the restart file and the CFD's last time
        cls.split = os.path.join(cls.work, "split")
        schumann.write_case(cls.split, P)
        dem = os.path.join(cls.split, "dem")
        text = open(os.path.join(dem, "in.dem")).read()
        first = re.sub(r"\nrun \d+\n", "\nrun %d\nwrite_restart half.restart\n" % HALF, text)
        open(os.path.join(dem, "in.dem"), "w").write(first)
        open(os.path.join(dem, "in.continued"), "w").write(
            continued_input(re.sub(r"\nrun \d+\n", "\nrun %d\n" % HALF, text), "half.restart", "momentum-continued.dat"))
        run(cls.split)
        cls.half_time = last_time(os.path.join(cls.split, "cfd"))
        # a copy for the mismatched starts, before the continued run writes more times
        cls.mismatch = os.path.join(cls.work, "mismatch")
        shutil.copytree(cls.split, cls.mismatch)
        set_start(os.path.join(cls.split, "cfd"), "latestTime")
        run(cls.split, "in.continued")

    def differences(self, split):
        """Largest differences at the end between the uninterrupted run and the continued
        case `split`: gas T (K), particle T (K), U (m/s), p (Pa), heat per particle and
        per coupling step (relative)."""
        cfd_a, cfd_b = os.path.join(self.whole, "cfd"), os.path.join(split, "cfd")
        t_end = last_time(cfd_a)
        self.assertEqual(t_end, last_time(cfd_b))
        dT = max(np.abs(read_field(cfd_a, t_end, f) - read_field(cfd_b, t_end, f)).max() for f in ("T",))
        dU = np.abs(read_field(cfd_a, t_end, "U") - read_field(cfd_b, t_end, "U")).max()
        dp = np.abs(read_field(cfd_a, t_end, "p") - read_field(cfd_b, t_end, "p")).max()
        dem_a = schumann.read_dem_T(os.path.join(self.whole, "dem"), P["dt_fluid"] / P["every"])
        D = open(os.path.join(split, "dem", "temp-continued.txt")).read()
        open(os.path.join(split, "dem", "temp.txt"), "w").write(D)
        dem_b = schumann.read_dem_T(os.path.join(split, "dem"), P["dt_fluid"] / P["every"])
        t = max(dem_a)
        self.assertEqual(t, max(dem_b))
        A, B = dem_a[t], dem_b[t]
        np.testing.assert_array_equal(A[:, 0], B[:, 0])
        dTp = np.abs(A[:, [3, 11]] - B[:, [3, 11]]).max()      # surface (Temp) and mean temperature
        dQ = np.abs(A[:, 4] - B[:, 4]).max() / np.abs(A[:, 4]).max()
        # per coupling step: the DEM's total heat of the continued part against the same steps
        # of the whole run
        ma = xc.read_momentum_dem(os.path.join(self.whole, "dem"))
        mb = xc.read_momentum_dem(os.path.join(split, "dem"), "momentum-continued.dat")
        rows = {int(r[0]): r for r in ma}
        dH = max(abs(r[10] - rows[int(r[0])][10]) for r in mb) / np.abs(ma[:, 10]).max()
        self.assertEqual(int(mb[0, 0]), HALF // P["every"] + 1)   # the clock continued
        self.assertEqual(len(mb), HALF // P["every"])
        tu.report("restart of both sides at t = %s s (%s): at the end (t = %s s) max |dT| gas %.2e K, particles "
                  "%.2e K, |dU| %.2e m/s, |dp| %.2e Pa, heat per particle %.1e rel., per coupling step %.1e rel. "
                  "(%d steps continued)" % (self.half_time, os.path.basename(split), t_end, dT, dTp, dU, dp, dQ, dH,
                                            len(mb)))
        return dT, dTp, dU, dp, dQ, dH

    def test_continued_equals_uninterrupted(self):
        # The CFD side ran one fluid step past the DEM's last coupling: 41 x 0.25 s.
        self.assertAlmostEqual(float(self.half_time), (HALF // P["every"] + 1) * P["dt_fluid"], places=9)
        dT, dTp, dU, dp, dQ, dH = self.differences(self.split)
        # Fields are written with 12 significant digits (1e-9 K at 600 K) and restarted from
        # them; the solvers' tolerances are 1e-10 (p) and 1e-14 (T): 1e-6 K is 3e-9 of the span.
        self.assertLess(max(dT, dTp), 1e-6)
        self.assertLess(dU, 1e-8)    # U ~ 2 m/s, p ~ 100 Pa, both written with 12 digits
        self.assertLess(dp, 1e-6)
        self.assertLess(max(dQ, dH), 1e-8)

    def test_continued_on_2x2_ranks(self):
        # The serial first part continued on 2 CFD x 2 DEM ranks (decomposePar carries the
        # coupling clock in uniform/ to every processor; LIGGGHTS redistributes the atoms
        # with their per-atom state): equal to the serial uninterrupted run within the
        # differences 2 x 2 ranks make anyway (test_coupling_schumann: 1e-6 K; the pressure
        # solver's tolerance 1e-10 gives ~1e-8 m/s, ~1e-7 Pa here, measured).
        case = self.mismatch + "-2x2"
        shutil.copytree(self.mismatch, case)
        set_start(os.path.join(case, "cfd"), "latestTime")
        path = os.path.join(case, "dem", "in.continued")
        text = open(path).read()
        new = text.replace("processors 1 1 1", "processors 1 1 2")
        self.assertNotEqual(new, text)
        open(path, "w").write(new)
        run(case, "in.continued", ranks=2)
        subprocess.run(["reconstructPar", "-newTimes"], cwd=os.path.join(case, "cfd"),
                       env=dict(xc.mpi_env(), WM_PROJECT_DIR="/usr/share/openfoam"), stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, check=True)
        dT, dTp, dU, dp, dQ, dH = self.differences(case)
        self.assertLess(max(dT, dTp), 1e-6)
        self.assertLess(dU, 1e-6)
        self.assertLess(dp, 1e-4)
        self.assertLess(max(dQ, dH), 1e-6)

    def mismatched(self, name, cfd_start, dem_input):
        case = self.mismatch + "-" + name
        shutil.copytree(self.mismatch, case)
        set_start(os.path.join(case, "cfd"), cfd_start)
        p = run(case, dem_input, check=False)
        self.assertNotEqual(p.returncode, 0)
        return xc.tail(os.path.join(case, "cfd", "log.xdemFoam"), 20000) + \
            xc.tail(os.path.join(case, "dem", "log.liggghts"), 20000)

    def test_fresh_cfd_with_restarted_dem_refused(self):
        log = self.mismatched("fresh-cfd", "startTime", "in.continued")
        self.assertIn("the DEM side starts at coupled time 10.25 s (coupling step 41), the fluid at 0 s "
                      "(coupling step 0)", log)
        self.assertIn("startFrom latestTime", log)

    def test_changed_every_refused(self):
        # Stops at the fix's creation, before the handshake: the CFD side then waits for its
        # timeout (3 s here) and ends too.
        case = self.mismatch + "-every"
        shutil.copytree(self.mismatch, case)
        set_start(os.path.join(case, "cfd"), "latestTime")
        path = os.path.join(case, "cfd", "constant", "couplingProperties")
        open(path, "w").write(re.sub(r"timeout [0-9.e+]+;", "timeout 3;", open(path).read()))
        path = os.path.join(case, "dem", "in.continued")
        text = open(path).read()
        new = text.replace("xdem/couple every 10 ", "xdem/couple every 5 ")
        self.assertNotEqual(new, text)
        open(path, "w").write(new)
        p = run(case, "in.continued", check=False)
        self.assertNotEqual(p.returncode, 0)
        log = xc.tail(os.path.join(case, "dem", "log.liggghts"), 20000)
        self.assertIn("the restart file was written with every = 10; a continued coupled run needs the same", log)

    def test_restarted_cfd_with_fresh_dem_refused(self):
        log = self.mismatched("fresh-dem", "latestTime", "in.dem")
        self.assertIn("the DEM side starts at coupled time 0 s (coupling step 0), the fluid at 10.25 s "
                      "(coupling step 41)", log)
        self.assertIn("read_restart", log)


if __name__ == "__main__":
    unittest.main()
