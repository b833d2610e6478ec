# SPDX-License-Identifier: GPL-3.0-or-later
"""scripts/fit-kinetics (issue 16, item 4): A and Ea of a reaction fitted to mass-loss
curves with the particle model of the Python module.  Synthetic curves from known
parameters with noise at three heating rates are recovered within their 95 % intervals;
an isoconversional (Friedman) estimate computed here independently agrees on Ea; a large
particle (heat transfer limited) shows the bias of a kinetics-only fit, which the fit with
the particle model removes."""
import importlib.machinery
import importlib.util
import os
import unittest

import numpy as np

import xdem_testutil as tu
from test_python_module import import_xdem

R_GAS = 8.314462618


def load_fit_kinetics():
    import_xdem()  # skips (or fails under CI) without the module
    path = os.path.join(tu.REPO, "scripts", "fit-kinetics")
    loader = importlib.machinery.SourceFileLoader("fit_kinetics", path)
    spec = importlib.util.spec_from_loader("fit_kinetics", loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


def programme(rate_K_per_min, T0=400.0, T1=900.0, points=400):
    t = np.linspace(0.0, (T1 - T0) / (rate_K_per_min / 60.0), points)
    return {"time": t, "temperature": T0 + rate_K_per_min / 60.0 * t}


class FitKinetics(unittest.TestCase):
    RATES = (5.0, 10.0, 20.0)  # K/min, a usual TGA set

    @classmethod
    def setUpClass(cls):
        cls.fk = load_fit_kinetics()
        cls.A, cls.Ea = cls.fk.parameters("kung", "k_G1")  # 5.25e7 1/s, 125.6 kJ/mol (Table 2)
        cls.clean = []
        for r in cls.RATES:
            c = programme(r)
            c["mass"] = cls.fk.simulate(c, cls.A, cls.Ea)
            cls.clean.append(c)

    def test_synthetic_curves_recovered_within_95_percent(self):
        # Noise 2e-3 of the initial mass (a good balance).  A 95 % interval misses the truth
        # in 5 % of the draws: of 10 draws at least 8 must hold it for each parameter
        # (P(<= 7 hits) = 1.2 % for an exact interval).
        hits = np.zeros(2)
        for seed in range(10):
            rng = np.random.default_rng(seed)
            noisy = [dict(c, mass=c["mass"] + rng.normal(0.0, 2e-3, c["mass"].size)) for c in self.clean]
            r = self.fk.fit(noisy, guess=(self.A * 4.0, self.Ea * 1.06))
            hits[0] += r["lnA_95"][0] <= np.log(self.A) <= r["lnA_95"][1]
            hits[1] += r["Ea_95"][0] <= self.Ea <= r["Ea_95"][1]
            self.assertAlmostEqual(r["residual_rms"], 2e-3, delta=2e-4)  # the noise, nothing systematic
        tu.report("fit-kinetics: truth inside the 95 %% interval in %d (ln A) and %d (Ea) of 10 draws"
                  % tuple(hits))
        self.assertGreaterEqual(hits[0], 8)
        self.assertGreaterEqual(hits[1], 8)

    def test_char_yield_fitted_with_the_kinetics(self):
        # Kung with char yield 0.3 (not the preset's 0.22): A, Ea and the yield from the
        # curves.  5 noise draws, at least 4 intervals must hold each truth (P(<= 3) = 2.3 %).
        Y = 0.3
        clean = []
        for r in self.RATES:
            c = programme(r)
            c["mass"] = self.fk.simulate(c, self.A, self.Ea, char_yield=Y)
            clean.append(c)
        hits = np.zeros(3)
        for seed in range(5):
            rng = np.random.default_rng(100 + seed)
            noisy = [dict(c, mass=c["mass"] + rng.normal(0.0, 2e-3, c["mass"].size)) for c in clean]
            r = self.fk.fit(noisy, guess=(self.A * 4.0, self.Ea * 1.06, 0.22), fit_yield=True)
            hits += [r["lnA_95"][0] <= np.log(self.A) <= r["lnA_95"][1], r["Ea_95"][0] <= self.Ea <= r["Ea_95"][1],
                     r["char_yield_95"][0] <= Y <= r["char_yield_95"][1]]
        tu.report("fit-kinetics with the char yield: truth inside the 95 %% intervals in %d (ln A), %d (Ea), "
                  "%d (yield) of 5 draws" % tuple(hits))
        self.assertTrue(np.all(hits >= 4), hits)

    def test_friedman_estimate_agrees(self):
        # Friedman: ln(d alpha/dt) = ln(A f(alpha)) - Ea / (R T) at fixed conversion alpha
        # over the heating rates, with the programme temperature (what a TGA reports),
        # derivatives by central differences of the clean curves (400 samples each).
        Y = 0.22  # char yield of the preset: alpha = (1 - m) / (1 - Y)
        slopes = []
        for alpha in np.linspace(0.2, 0.8, 7):
            x, y = [], []
            for c in self.clean:
                a = (1.0 - c["mass"]) / (1.0 - Y)
                rate = np.gradient(a, c["time"])
                t = np.interp(alpha, a, c["time"])
                x.append(1.0 / np.interp(t, c["time"], c["temperature"]))
                y.append(np.log(np.interp(t, c["time"], rate)))
            slopes.append(np.polyfit(x, y, 1)[0])
        Ea_friedman = -R_GAS * np.mean(slopes)
        r = self.fk.fit(self.clean, guess=(self.A * 4.0, self.Ea * 1.06))
        tu.report("fit-kinetics: Ea fitted %.1f kJ/mol, Friedman %.1f kJ/mol" % (r["Ea"] / 1e3, Ea_friedman / 1e3))
        # Friedman's error here is the difference quotients and interpolation on 400
        # samples per curve (0.1 % measured); 1 % leaves room and still fails a wrong Ea.
        self.assertAlmostEqual(Ea_friedman / r["Ea"], 1.0, delta=0.01)
        self.assertAlmostEqual(r["Ea"] / self.Ea, 1.0, delta=1e-4)  # clean data: the fit is exact

    def test_transport_limits_bias_a_kinetics_only_fit(self):
        # A 5 mm beech sphere in gas of 30 W/(m2 K): heating lags the programme (Bi ~ 1.2),
        # the particle model with its size recovers A and Ea, the kinetics-only (TGA) model
        # does not.
        big = "density 750 specific_heat 2551.3 conductivity 0.1256 heat_transfer_coefficient 30 cells 8 time_step 1"
        curves = []
        for r in (5.0, 20.0):
            c = programme(r, points=300)
            c["mass"] = self.fk.simulate(c, self.A, self.Ea, radius=0.005, keywords=big)
            curves.append(c)
        rng = np.random.default_rng(7)
        noisy = [dict(c, mass=c["mass"] + rng.normal(0.0, 2e-3, c["mass"].size)) for c in curves]
        full = self.fk.fit(noisy, radius=0.005, keywords=big, guess=(self.A * 4.0, self.Ea * 1.06))
        kinetic = self.fk.fit(noisy, guess=(self.A * 4.0, self.Ea * 1.06))
        bias = kinetic["Ea"] / self.Ea - 1.0
        tu.report("fit-kinetics, 5 mm particle: Ea with the particle model %.1f kJ/mol (95 %%: %.1f ... %.1f), "
                  "kinetics only %.1f kJ/mol (bias %+.1f %%, residual rms %.2g vs %.2g)"
                  % (full["Ea"] / 1e3, full["Ea_95"][0] / 1e3, full["Ea_95"][1] / 1e3, kinetic["Ea"] / 1e3,
                     100 * bias, kinetic["residual_rms"], full["residual_rms"]))
        self.assertTrue(full["Ea_95"][0] <= self.Ea <= full["Ea_95"][1])
        self.assertGreater(abs(bias), 0.05)  # the lag of heating is read as slower kinetics
        self.assertGreater(kinetic["residual_rms"], 2 * full["residual_rms"])


if __name__ == "__main__":
    unittest.main()
