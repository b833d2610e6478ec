# SPDX-License-Identifier: GPL-3.0-or-later
"""The Python module `xdem` (liggghts-plugins/python, doc/python-module.md): the same
numbers as xdem-particle on the same case, an analytic check, the correlations and drag
laws against formulas written here, the fix's messages for bad keywords, views that share
memory with the core's state."""
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import analytic_conduction as ac
import xdem_testutil as tu

PYTHON_DIR = os.path.join(tu.build_dir(), "python")


def import_xdem():
    built = os.path.isdir(PYTHON_DIR) and any(f.startswith("xdem.") and f.endswith(".so")
                                              for f in os.listdir(PYTHON_DIR))
    if not built:
        tu.skip_or_fail("the Python module is not built (build/python/xdem*.so; " + tu.BUILD_HOWTO + ")")
    if PYTHON_DIR not in sys.path:
        sys.path.insert(0, PYTHON_DIR)
    import xdem
    return xdem


# Flat keywords (the fix's) -> xdem-particle JSON paths: one description, both front ends.
JSON_PATH = {
    "density": "material.density", "specific_heat": "material.specific_heat",
    "conductivity": "material.conductivity", "porosity": "material.porosity",
    "pore_diameter": "material.pore_diameter", "emissivity": "material.emissivity",
    "gas_temperature": "ambient.temperature", "heat_transfer_coefficient": "ambient.heat_transfer_coefficient",
    "radiation_temperature": "ambient.radiation_temperature", "gas_velocity": "ambient.velocity",
    "gas_conductivity": "ambient.gas.conductivity", "gas_viscosity": "ambient.gas.viscosity",
    "gas_density": "ambient.gas.density", "gas_prandtl": "ambient.gas.prandtl",
    "mechanism": "conversion.mechanism", "moisture": "conversion.moisture", "pore_gas": "conversion.pore_gas",
    "cells": "cells", "initial_temperature": "initial_temperature", "tolerance": "solver.tolerance",
    "lumped": "solver.lumped",
}


def particle_json(keywords, radius, end_time, output_interval):
    case = {"radius": radius, "end_time": end_time, "output_interval": output_interval}
    for k, v in keywords.items():
        path = JSON_PATH[k].split(".")
        d = case
        for p in path[:-1]:
            d = d.setdefault(p, {})
        d[path[-1]] = v[0] if k == "gas_velocity" else v  # xdem-particle: the speed along x
    return case


INERT = {"initial_temperature": 300.0, "density": 750.0, "specific_heat": 2551.3,
         "conductivity": [0.1256, 2e-4], "emissivity": 0.9, "gas_temperature": 900.0,
         "heat_transfer_coefficient": 25.0, "radiation_temperature": 1000.0, "cells": 12}
# Table 1 beech sphere with Groenli's mechanism and 10 % moisture (tests/reaction_util.py).
BEECH = {"initial_temperature": 300.0, "density": 750.0, "specific_heat": 2551.3, "conductivity": 0.1256,
         "porosity": 0.64, "pore_diameter": 50e-6, "emissivity": 0.9, "gas_temperature": 773.15,
         "heat_transfer_coefficient": 40.0, "radiation_temperature": 773.15, "mechanism": "gronli",
         "moisture": 0.1, "cells": 10}
# Gas velocity (Ranz-Marshall alpha and beta0) and the resolved pore gas.
FLOW = {"initial_temperature": 300.0, "density": 650.0, "specific_heat": 1500.0, "conductivity": 0.15,
        "porosity": 0.5, "gas_temperature": 900.0, "gas_velocity": [2.0, 0.0, 0.0], "gas_conductivity": 0.06,
        "gas_viscosity": 4e-5, "gas_density": 0.4, "gas_prandtl": 0.7, "mechanism": "kung",
        "pore_gas": "resolved", "cells": 6}


class PythonModuleAgainstXdemParticle(unittest.TestCase):
    """The module and xdem-particle run the same core on the same case: the same numbers.
    xdem-particle prints 15 significant digits (5e-16 relative); 1e-13 of the column's scale
    allows for the round-off of the CSV and of the summed heats, nothing else (a different
    film coefficient or grid moves the numbers by orders of magnitude more)."""

    @classmethod
    def setUpClass(cls):
        cls.xdem = import_xdem()
        tu.require("xdem-particle")

    def compare(self, keywords, radius, end_time, interval):
        ref = tu.run_particle(particle_json(keywords, radius, end_time, interval))
        b = self.xdem.Batch(keywords, radius=[radius])
        rows = {k: [] for k in ("T_surface", "T_center", "T_mean", "mass", "energy", "Q_convection",
                                "Q_radiation")}
        qc = qr = 0.0
        for t in ref["time"][1:]:
            out = b.advance(t - b.time)
            qc += out["q_convection"][0]
            qr += out["q_radiation"][0]
            rows["T_surface"].append(b.surface_temperature[0])
            rows["T_center"].append(b.center_temperature()[0])
            rows["T_mean"].append(b.mean_temperature()[0])
            rows["mass"].append(b.mass()[0])
            rows["energy"].append(b.energy()[0])
            rows["Q_convection"].append(qc)
            rows["Q_radiation"].append(qr)
        for k, v in rows.items():
            want = ref[k][1:]
            scale = np.abs(want).max()
            err = np.abs(np.array(v) - want).max()
            self.assertLessEqual(err, 1e-13 * scale, "%s: module vs xdem-particle differ by %g (scale %g)"
                                 % (k, err, scale))
        if b.converting:
            totals = b.totals()
            for g, m in totals["released"].items():
                self.assertAlmostEqual(m, ref["released_" + g][-1], delta=1e-13 * max(ref["released_" + g][-1], 1e-30))
        return ref, b

    def test_inert_with_radiation_and_varying_conductivity(self):
        ref, b = self.compare(INERT, 0.005, 400.0, 20.0)
        self.assertGreater(ref["T_mean"][-1], 800.0)  # the case really heats up

    def test_reacting_beech_sphere(self):
        ref, b = self.compare(BEECH, 0.0062, 600.0, 30.0)
        self.assertLess(ref["mass"][-1], 0.5 * ref["mass"][0])  # really converted

    def test_gas_velocity_and_resolved_pore_gas(self):
        ref, b = self.compare(FLOW, 0.004, 300.0, 30.0)
        self.assertLess(ref["mass"][-1], 0.9 * ref["mass"][0])
        self.assertEqual(b.pore_gas.shape, (1, 6, 4))  # gas, tar, vapour + carrier

    def test_mechanism_text_as_xdem_particle_prints_it(self):
        for preset in ("kung", "gronli"):
            p = subprocess.run([tu.binary("xdem-particle"), "--mechanism", preset], stdout=subprocess.PIPE,
                               text=True, check=True)
            m = self.xdem.Mechanism(preset)
            self.assertEqual(m.text(), p.stdout)
            self.assertEqual(self.xdem.Mechanism.parse(m.text()).text(), m.text())


class PythonModuleInYade(unittest.TestCase):
    """The module imported inside YADE (Debian's yade runs /usr/bin/python3): the same batch
    gives the same numbers there (the same library: equal to the last bit)."""

    @tu.requires("yade")
    def test_batch_in_yade_script(self):
        xdem = import_xdem()
        b = xdem.Batch(INERT, radius=[0.004, 0.005])
        b.advance(100.0)
        tmp = tempfile.mkdtemp(prefix="xdem-pyyade-")
        try:
            script = os.path.join(tmp, "scene.py")
            with open(script, "w") as f:
                f.write("import sys\nsys.path.insert(0, %r)\nimport xdem\n"
                        "b = xdem.Batch(%r, radius=[0.004, 0.005])\nb.advance(100.0)\n"
                        "print('MEAN', *[repr(float(x)) for x in b.mean_temperature()])\n" % (PYTHON_DIR, INERT))
            p = subprocess.run([tu.require("yade"), "-n", "-x", script], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, timeout=120, cwd=tmp)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        line = [l for l in p.stdout.splitlines() if l.startswith("MEAN ")]
        self.assertTrue(line, p.stdout[-2000:])
        self.assertEqual([float(x) for x in line[0].split()[1:]], list(b.mean_temperature()))


class PythonModuleAnalytic(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.xdem = import_xdem()

    def test_lumped_spheres_with_per_particle_surroundings(self):
        # Lumped sphere: T - T_inf = (T0 - T_inf) exp(-3 alpha t / (rho c R)).  Each particle
        # its own radius, gas temperature and alpha (arrays passed to advance).  The adaptive
        # control keeps each step's local error below `tolerance`; for this contracting ODE
        # the global error is at most the sum over steps: steps x tolerance.
        tol = 1e-5
        b = self.xdem.Batch("initial_temperature 300 density 700 specific_heat 1500 conductivity 0.2 "
                            "gas_temperature 800 heat_transfer_coefficient 10 lumped always cells 1 "
                            "tolerance %g" % tol, radius=[0.002, 0.003, 0.005])
        Tg = np.array([600.0, 800.0, 1000.0])
        alpha = np.array([5.0, 20.0, 50.0])
        steps = np.zeros(3)
        for k in range(20):
            out = b.advance(25.0, gas_temperature=Tg, heat_transfer_coefficient=alpha)
            steps += out["substeps"]
            self.assertTrue(np.all(out["lumped"] == 1))
        exact = Tg + (300.0 - Tg) * np.exp(-3 * alpha * 500.0 / (700.0 * 1500.0 * b.radius))
        err = np.abs(b.mean_temperature() - exact)
        self.assertTrue(np.all(err <= steps * tol), "error %s K > steps x tolerance %s" % (err, steps * tol))

    def test_conduction_series_sphere(self):
        # Robin problem, Bi = 2: the automatic grid for accuracy 1e-3 (at biot_max 2) keeps the
        # mean and centre within accuracy x |T0 - T_inf| for Fo >= 0.02 (doc: "Accuracy").
        lam, rho, cp, R, h = 0.5, 1000.0, 1000.0, 0.01, 100.0
        Bi = h * R / lam
        b = self.xdem.Batch({"initial_temperature": 300, "density": rho, "specific_heat": cp,
                             "conductivity": lam, "gas_temperature": 400, "heat_transfer_coefficient": h,
                             "lumped": "never", "accuracy": 1e-3, "biot_max": Bi, "tolerance": 1e-4}, radius=R)
        tau = rho * cp * R * R / lam
        for Fo in (0.02, 0.1, 0.3, 1.0):
            b.advance(Fo * tau - b.time)
            mean = 400 - 100 * ac.theta_mean("sphere", Bi, [Fo])[0]
            centre = 400 - 100 * ac.theta_center("sphere", Bi, [Fo])[0]
            self.assertLess(abs(b.mean_temperature()[0] - mean), 1e-3 * 100, "mean at Fo %g" % Fo)
            self.assertLess(abs(b.center_temperature()[0] - centre), 1e-3 * 100, "centre at Fo %g" % Fo)


class PythonModuleCorrelations(unittest.TestCase):
    """Against the published formulas, written out here (not the code under test)."""

    @classmethod
    def setUpClass(cls):
        cls.xdem = import_xdem()

    def test_heat_and_mass_transfer(self):
        x = self.xdem
        Re = np.array([0.0, 1.0, 50.0, 2000.0])
        Pr = 0.71
        np.testing.assert_allclose(x.nusselt_ranz_marshall(Re, Pr), 2 + 0.6 * Re ** 0.5 * Pr ** (1 / 3), rtol=1e-14)
        eps = np.array([0.36, 0.5, 0.9])
        np.testing.assert_allclose(x.packed_bed_factor(eps), 1 + 1.5 * (1 - eps), rtol=1e-14)
        # Gunn (1978) eq. 22.
        e, R2 = np.meshgrid(eps, Re)
        gunn = ((7 - 10 * e + 5 * e ** 2) * (1 + 0.7 * R2 ** 0.2 * Pr ** (1 / 3))
                + (1.33 - 2.4 * e + 1.2 * e ** 2) * R2 ** 0.7 * Pr ** (1 / 3))
        np.testing.assert_allclose(x.nusselt_gunn(R2, Pr, e), gunn, rtol=1e-14)
        # alpha = f Nu lambda / d with Re = rho |u| d / mu.
        R, u, lam, mu, rho = 0.003, np.array([0.0, 0.5, 3.0]), 0.05, 3.5e-5, 0.5
        Re_p = rho * u * 2 * R / mu
        nu = 2 + 0.6 * Re_p ** 0.5 * Pr ** (1 / 3)
        np.testing.assert_allclose(x.heat_transfer_coefficient(R, u, lam, mu, rho, Pr), nu * lam / (2 * R), rtol=1e-14)
        np.testing.assert_allclose(x.heat_transfer_coefficient(R, u, lam, mu, rho, Pr, 0.4),
                                   1.9 * nu * lam / (2 * R), rtol=1e-14)
        D = 2e-5
        Sc = mu / (rho * D)
        sh = 2 + 0.6 * Re_p ** 0.5 * Sc ** (1 / 3)
        np.testing.assert_allclose(x.mass_transfer_coefficient(R, u, mu, rho, D), sh * D / (2 * R), rtol=1e-14)
        # Coupled particles (fix xdem/couple): alpha = Nu lambda / d and, by the analogy, beta0 =
        # Sh D / d with Sc in place of Pr, on the interstitial (ranz_marshall, with f(eps)) or the
        # superficial slip (gunn, wakao_kaguei).
        d, slip = 2 * R, np.array([0.0, 0.4, 2.5])
        for law in ("ranz_marshall", "gunn", "wakao_kaguei"):
            for ee in (0.4, 0.7):
                Re_i, Re_s = rho * slip * d / mu, rho * ee * slip * d / mu
                if law == "ranz_marshall":
                    number = lambda n: (1 + 1.5 * (1 - ee)) * (2 + 0.6 * Re_i ** 0.5 * n ** (1 / 3))
                elif law == "gunn":
                    number = lambda n: ((7 - 10 * ee + 5 * ee ** 2) * (1 + 0.7 * Re_s ** 0.2 * n ** (1 / 3))
                                        + (1.33 - 2.4 * ee + 1.2 * ee ** 2) * Re_s ** 0.7 * n ** (1 / 3))
                else:
                    number = lambda n: 2 + 1.1 * Re_s ** 0.6 * n ** (1 / 3)
                np.testing.assert_allclose(x.gas_heat_transfer_coefficient(law, d, ee, slip, lam, mu, rho, Pr),
                                           number(Pr) * lam / d, rtol=1e-13)
                np.testing.assert_allclose(x.gas_mass_transfer_coefficient(law, d, ee, slip, mu, rho, D),
                                           number(Sc) * D / d, rtol=1e-13)
        # Stefan correction: beta0 x / (e^x - 1), x = blowing / beta0.
        blow = np.array([-0.02, 1e-9, 0.01, 0.05])
        xx = blow / 0.01
        np.testing.assert_allclose(x.stefan_correction(0.01, blow), 0.01 * xx / np.expm1(xx), rtol=1e-9)

    def test_drag_laws(self):
        x = self.xdem
        d, rho, mu = 1e-3, 1.2, 1.8e-5
        slip = np.array([1e-3, 0.1, 1.0, 20.0])
        eps = np.array([0.4, 0.6, 0.95])
        Re = rho * slip * d / mu
        cd = np.where(Re < 1000, 24 / Re * (1 + 0.15 * Re ** 0.687), 0.44)
        np.testing.assert_allclose(x.schiller_naumann_cd(Re), cd, rtol=1e-14)
        # Isolated sphere: F = Cd rho pi d^2 / 8 |u - v| (u - v).
        np.testing.assert_allclose(x.drag_coefficient("schiller_naumann", d, 1.0, slip, rho, mu),
                                   cd * rho * math.pi * d * d / 8 * slip, rtol=1e-12)
        # Ergun (Gidaspow's beta): K = beta V_p / (1 - eps).
        e, s = np.meshgrid(eps, slip)
        beta = 150 * (1 - e) ** 2 * mu / (e * d * d) + 1.75 * (1 - e) * rho * s / d
        np.testing.assert_allclose(x.drag_coefficient("ergun", d, e, s, rho, mu),
                                   beta * math.pi * d ** 3 / 6 / (1 - e), rtol=1e-12)
        # Wen & Yu: beta = 3/4 Cd eps (1 - eps) rho |u - v| / d eps^-2.65, Cd at Re = eps rho |u-v| d / mu.
        Re_e = e * rho * s * d / mu
        cd_e = np.where(Re_e < 1000, 24 / Re_e * (1 + 0.15 * Re_e ** 0.687), 0.44)
        beta = 0.75 * cd_e * e * (1 - e) * rho * s / d * e ** -2.65
        np.testing.assert_allclose(x.drag_coefficient("wen_yu", d, e, s, rho, mu),
                                   beta * math.pi * d ** 3 / 6 / (1 - e), rtol=1e-12)
        self.assertIn("tenneti", x.drag_laws())
        with self.assertRaisesRegex(ValueError, "drag.*'stokes' is unknown; known drag laws: schiller_naumann"):
            x.drag_coefficient("stokes", d, 0.5, 1.0, rho, mu)


class PythonModuleErrorsAndViews(unittest.TestCase):
    GOOD = ("initial_temperature 300 specific_heat 500 conductivity 2 gas_temperature 800 "
            "heat_transfer_coefficient 10")

    @classmethod
    def setUpClass(cls):
        cls.xdem = import_xdem()

    def fix_error(self, args):
        """The ERROR line of fix xdem/conversion with these keywords (LIGGGHTS)."""
        from liggghts_util import run_liggghts
        tmp = tempfile.mkdtemp(prefix="xdem-pybad-")
        try:
            with open(os.path.join(tmp, "in.bad"), "w") as f:
                f.write("atom_style granular\natom_modify map array sort 0 0\ncommunicate single vel yes\n"
                        "units si\nregion r block 0 1 0 1 0 1 units box\ncreate_box 1 r\n"
                        "fix xc all xdem/conversion " + args + "\nrun 0\n")
            rc, out = run_liggghts("in.bad", tmp, check=False, timeout=60)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        self.assertGreater(rc, 0, out)
        return next(l for l in out.splitlines() if "ERROR" in l)

    @tu.requires("liggghts-xdem")
    def test_bad_keywords_raise_the_fix_message(self):
        # (cells: the fix allows at most 1000 for its per-atom columns, the module the core's 100000.)
        for args in (self.GOOD + " accuracy 0", self.GOOD + " celss 4", self.GOOD + " scheme rk4",
                     self.GOOD.replace("gas_temperature 800", "gas_temperature -5"),
                     self.GOOD + " skeleton_conductivity 0.3", self.GOOD + " composition wood 700"):
            with self.assertRaises(ValueError) as cm:
                self.xdem.Batch(args, radius=0.01, density=1000)
            message = str(cm.exception)
            self.assertTrue(message)
            self.assertIn(message, self.fix_error(args))

    def test_dict_keywords_same_messages(self):
        good = {"initial_temperature": 300, "specific_heat": 500, "conductivity": 2, "gas_temperature": 800,
                "heat_transfer_coefficient": 10}
        for extra, text in (({"cells": 0}, self.GOOD + " cells 0"), ({"scheme": "rk4"}, self.GOOD + " scheme rk4")):
            with self.assertRaises(ValueError) as a:
                self.xdem.Batch(dict(good, **extra), radius=0.01, density=1000)
            with self.assertRaises(ValueError) as b:
                self.xdem.Batch(text, radius=0.01, density=1000)
            self.assertEqual(str(a.exception), str(b.exception))
        with self.assertRaisesRegex(ValueError, "gas_temperature.*must be > 0"):
            b = self.xdem.Batch(dict(good, cells=4), radius=[0.01, 0.02], density=1000)
            b.advance(1.0, gas_temperature=[800.0, -1.0])
        with self.assertRaisesRegex(ValueError, "radius"):
            self.xdem.Batch(dict(good, cells=4), radius=[0.01, -1], density=1000)

    def test_particle_error_is_an_exception(self):
        b = self.xdem.Batch(self.GOOD + " cells 20 lumped never max_substeps 2 tolerance 1e-6",
                            radius=0.01, density=1000)
        with self.assertRaisesRegex(self.xdem.ParticleError, "max_substeps.*particle 0"):
            b.advance(100.0)
        self.assertTrue(issubclass(self.xdem.ParticleError, RuntimeError))

    def test_views_share_memory_with_the_state(self):
        b = self.xdem.Batch(self.GOOD + " cells 5", radius=[0.01, 0.02], density=1000)
        T = b.T
        self.assertEqual(T.shape, (2, 5))
        self.assertFalse(T.flags.owndata)
        self.assertTrue(np.shares_memory(T, b.T))
        T[1, :] = 500.0  # a write through the view is the particle's state
        self.assertTrue(np.all(b.T[1] == 500.0))
        self.assertAlmostEqual(b.mean_temperature()[1], 500.0, delta=1e-12)  # volume weights: round-off
        b.advance(10.0)
        self.assertTrue(np.array_equal(T, b.T))  # the old view sees the advanced profile
        self.assertGreater(T[0, -1], 300.0)
        R = b.radius
        R[0] = 0.005  # radius too: the mass follows
        self.assertAlmostEqual(b.mass()[0], 1000 * 4 / 3 * math.pi * 0.005 ** 3, delta=1e-15)
        m = b.mass()  # computed arrays are copies
        self.assertFalse(np.shares_memory(m, b.radius))
        c = self.xdem.Batch(BEECH, radius=[0.005, 0.006])
        Y = c.species
        self.assertEqual(Y.shape, (2, 10, len(c.species_names)))
        self.assertFalse(Y.flags.owndata)
        c.advance(100.0)
        self.assertTrue(np.array_equal(Y, c.species))
        del c  # the view keeps the batch alive
        self.assertTrue(np.all(np.isfinite(Y)))


if __name__ == "__main__":
    unittest.main()
