# SPDX-License-Identifier: GPL-3.0-or-later
"""xdemSolidFoam standalone against analytic solutions: a clamped beam under a uniform
load (Timoshenko), a constrained heated bar (-E alpha dT), a thick wall heated through
the coupled heat-flux boundary condition (semi-infinite wall), and bad input."""
import math
import os
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "openfoam"))
import solid_cases as sc  # noqa: E402
import solidcase  # noqa: E402
import xdem_testutil as tu  # noqa: E402


def traction_free(extra=""):
    return "type xdemTraction; traction uniform (0 0 0); pressure uniform 0;" + extra


@tu.requires("xdemSolidFoam")
class StaticBeam(unittest.TestCase):
    """Beam clamped at both ends (D = 0 on the end faces), length L, depth h, plane stress,
    uniform pressure q0 on the top face through xdemTraction.  Timoshenko (clamped-clamped,
    uniform load q per length, width b): w(L/2) = q L^4/(384 E I) + q L^2/(8 kappa G A),
    kappa = 5/6.  The FV mid-span deflection (mean over the depth) must be within 5 %: beam
    theory neglects the local effects at the clamps (a fully fixed end face is stiffer than
    the beam's clamp, of relative order (h/L)^2 ~ 0.3 %), the mesh (100 x 8 cells, second
    order) and the segregated iteration stopped at a residual of 1e-6 (about 2100
    iterations) add about 1 %."""

    L, h, E, nu, q0 = 1.0, 0.05, 2e11, 0.3, 1e5

    def test_mid_span_deflection(self):
        L, h, E, nu, q0 = self.L, self.h, self.E, self.nu, self.q0
        nx, ny = 100, 8
        with tempfile.TemporaryDirectory() as work:
            case = os.path.join(work, "beam")
            patches = {"xmin": ("clamped", "patch"), "xmax": ("clamped", "patch"), "ymin": ("bottom", "patch"),
                       "ymax": ("top", "patch"), "zmin": ("frontBack", "empty"), "zmax": ("frontBack", "empty")}
            D = ("\ndimensions [0 1 0 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField\n{\n"
                 "    clamped { type fixedValue; value uniform (0 0 0); }\n"
                 "    bottom { %s }\n    top { type xdemTraction; traction uniform (0 %.17g 0); pressure uniform 0; }\n"
                 "    frontBack { type empty; }\n}\n" % (traction_free(), -q0))
            sc.write_case(case, ((0, 0, 0), (L, h, 0.01), (nx, ny, 1), patches), D,
                          solidcase.mechanical_properties(7800.0, E, nu, plane_stress=True),
                          end_time=1, dt=1, write_interval=1, steady=True, n_correctors=4000, tolerance=1e-6)
            log = sc.run(case, tu.build_dir()).stdout
            Dy = solidcase.read_internal(case, 1, "D")[:, 1].reshape(ny, nx)
        w = -0.5 * (Dy[:, nx // 2 - 1] + Dy[:, nx // 2]).mean()
        b = 1.0   # per unit width: q = q0 b, I = b h^3/12, A = b h
        EI, G, A = E * b * h ** 3 / 12, E / (2 * (1 + nu)), b * h
        w_timoshenko = q0 * b * L ** 4 / (384 * EI) + q0 * b * L ** 2 / (8 * 5.0 / 6.0 * G * A)
        err = w / w_timoshenko - 1
        print("beam: mid-span deflection %.6e m, Timoshenko %.6e m, error %+.2f %%; %s" % (
            w, w_timoshenko, 100 * err, [l for l in log.splitlines() if l.startswith("solid:")][-1]))
        self.assertLess(abs(err), 0.05)


@tu.requires("xdemSolidFoam")
class HeatedBar(unittest.TestCase):
    """Bar held between two symmetry planes at its ends (no axial displacement), free
    laterally, heated uniformly by dT = 100 K: exactly sigma_xx = -E alpha dT, sigma_yy =
    sigma_zz = 0 and D_y = (1 + nu) alpha dT y.  The solution is linear, which the finite
    volumes represent exactly: 1 % is the brief's bound, round-off and the iteration
    tolerance are far below it."""

    def test_constrained_thermal_stress(self):
        E, nu, alpha, T0, T1 = 2e11, 0.3, 1.2e-5, 300.0, 400.0
        with tempfile.TemporaryDirectory() as work:
            case = os.path.join(work, "bar")
            patches = {"xmin": ("endMin", "symmetryPlane"), "xmax": ("endMax", "symmetryPlane"),
                       "ymin": ("symY", "symmetryPlane"), "zmin": ("symZ", "symmetryPlane"),
                       "ymax": ("free", "patch"), "zmax": ("free", "patch")}
            D = ("\ndimensions [0 1 0 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField\n{\n"
                 "    \"end.*\" { type symmetryPlane; }\n    symY { type symmetryPlane; }\n    symZ { type symmetryPlane; }\n"
                 "    free { %s }\n}\n" % traction_free())
            T = ("\ndimensions [0 0 0 1 0 0 0];\ninternalField uniform %.17g;\nboundaryField\n{\n"
                 "    \"(end.*|symY|symZ)\" { type symmetryPlane; }\n    free { type zeroGradient; }\n}\n" % T1)
            sc.write_case(case, ((0, 0, 0), (1.0, 0.1, 0.1), (10, 3, 3), patches), D,
                          solidcase.mechanical_properties(7800.0, E, nu),
                          end_time=1, dt=1, write_interval=1, steady=True, n_correctors=2000, tolerance=1e-10,
                          T=T, thermal=solidcase.thermal_properties(False, True, alpha=alpha, Tref=T0))
            sc.run(case, tu.build_dir())
            sigma = solidcase.read_internal(case, 1, "sigma")   # xx xy xz yy yz zz
            Dy = solidcase.read_internal(case, 1, "D")[:, 1]
        expected = -E * alpha * (T1 - T0)
        err_xx = np.abs(sigma[:, 0] / expected - 1).max()
        lateral = np.abs(sigma[:, [3, 5]]).max() / abs(expected)
        y = np.tile(np.repeat((np.arange(3) + 0.5) * 0.1 / 3, 10), 3)
        err_dy = np.abs(Dy - (1 + nu) * alpha * (T1 - T0) * y).max() / ((1 + nu) * alpha * (T1 - T0) * 0.1)
        print("heated bar: sigma_xx max rel. error %.2e (expected %.4e Pa), |sigma_yy|,|sigma_zz| <= %.2e of it, "
              "D_y error %.2e" % (err_xx, expected, lateral, err_dy))
        self.assertLess(err_xx, 0.01)
        self.assertLess(lateral, 0.01)
        self.assertLess(err_dy, 0.01)


@tu.requires("xdemSolidFoam")
class HeatedWall(unittest.TestCase):
    """A thick steel wall (1-D, 0.2 m) at T0 takes a heat flux q through xdemHeatFlux on
    one face.  Semi-infinite wall (Carslaw & Jaeger): T - T0 = (2q/k) sqrt(a t/pi)
    exp(-x^2/(4 a t)) - (q x/k) erfc(x/(2 sqrt(a t))).  After t = 100 s the heated depth
    2 sqrt(a t) = 39 mm is a fifth of the wall, so the far face does not matter
    (erfc(5) ~ 1e-12).  Tolerance 1 % of the surface rise: backward Euler with 1000 steps and
    1 mm cells (second order in space) are estimated at a few 0.1 %.  Energy: the stored
    heat must equal q A t to round-off (the finite volumes are conservative)."""

    def test_semi_infinite_wall(self):
        rho, C, k, q, T0, t_end, n = 8000.0, 500.0, 15.0, 2e4, 300.0, 100.0, 200
        Lx = 0.2
        with tempfile.TemporaryDirectory() as work:
            case = os.path.join(work, "wall")
            patches = {"xmin": ("heated", "patch"), "xmax": ("far", "patch"), "ymin": ("sides", "empty"),
                       "ymax": ("sides", "empty"), "zmin": ("sides", "empty"), "zmax": ("sides", "empty")}
            D = ("\ndimensions [0 1 0 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField\n{\n"
                 "    \"(heated|far)\" { type fixedValue; value uniform (0 0 0); }\n    sides { type empty; }\n}\n")
            T = ("\ndimensions [0 0 0 1 0 0 0];\ninternalField uniform %.17g;\nboundaryField\n{\n"
                 "    heated { type xdemHeatFlux; heatFlux uniform %.17g; }\n    far { type zeroGradient; }\n"
                 "    sides { type empty; }\n}\n" % (T0, q))
            sc.write_case(case, ((0, 0, 0), (Lx, 0.01, 0.01), (n, 1, 1), patches), D,
                          solidcase.mechanical_properties(rho, 2e11, 0.3),
                          end_time=t_end, dt=0.1, write_interval=1000, steady=False, n_correctors=1, tolerance=0,
                          T=T, thermal=solidcase.thermal_properties(True, False, C=C, k=k))
            sc.run(case, tu.build_dir())
            Tn = solidcase.read_internal(case, "100", "T")
        a = k / (rho * C)
        x = (np.arange(n) + 0.5) * Lx / n
        s = 2 * math.sqrt(a * t_end)
        exact = T0 + (2 * q / k) * math.sqrt(a * t_end / math.pi) * np.exp(-(x / s) ** 2) \
            - (q * x / k) * np.array([math.erfc(v) for v in x / s])
        rise = (2 * q / k) * math.sqrt(a * t_end / math.pi)
        err = np.abs(Tn - exact).max() / rise
        stored = rho * C * (Tn - T0).sum() * (Lx / n) * 0.01 * 0.01
        supplied = q * 0.01 * 0.01 * t_end
        print("semi-infinite wall: max error %.3e of the surface rise %.2f K; stored/supplied heat - 1 = %.1e"
              % (err, rise, stored / supplied - 1))
        self.assertLess(err, 0.01)
        self.assertLess(abs(stored / supplied - 1), 1e-8)


if __name__ == "__main__":
    unittest.main()
