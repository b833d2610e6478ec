#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Randomized stability sweep of the particle core (xdem-particle), fixed seeds.

Each case is drawn by numpy's Generator(PCG64(seed)) for seeds seed0 ... seed0 + count - 1:
geometry slab/cylinder/sphere; radius 1e-5 ... 0.1 m (log-uniform); Biot number 1e-3 ... 1e3
(h = Bi k / R); initial 250 ... 1000 K (wet particles: up to 373.15 K), gas 250 ... 1500 K; a third with emissivity up to 1
and black surroundings up to 2500 K (strong radiation); output intervals 1e-3 ... 1e4 s,
adaptive steps or fixed steps of up to the whole interval (up to 1e4 s); cells default or
1 ... 40; trbdf2 or euler; lumped auto/never.  Half the cases convert: a preset (gronli,
kung, balci, drying) with moisture 0 ... 90 %, a stiff extra reaction wood -> char + gas
with Ea up to 250 kJ/mol and A such that k(1500 K) = 1e2 ... 1e6 1/s, endothermic or
exothermic, sometimes an exothermic surface reaction (shrinking); pore gas off,
quasi_steady or resolved (sometimes with Darcy permeability).

Checks of every run (counts):
  nonfinite      a NaN/inf anywhere in the output
  negative_mass  mass, a species mass or the radius below -1e-12 of the initial mass (radius <= 0)
  t_bound        a cell temperature (--h5 profiles), T_surface or T_mean outside [min, max]
                 of the initial, gas and (with emissivity) radiation temperatures by more
                 than 1e-6 K + 1e-12 T; only the side no heat release can move: inert both
                 sides; converting particles with an exothermic reaction not above, with an
                 endothermic one or drying not below
  t_center       the same for T_center alone (extrapolated to r = 0; cells inside)
  energy_balance |energy(t) - energy(0) - (sum Q_ - Q_reaction - H_released)| above 1e-10 of
                 the energy moved (max sum of |Q|) plus the round-off bound of the implicit
                 solves 64 eps T_max ((alpha_eff A + lambda A N^2 / R) t + C (steps + 1))
  mass_balance   |mass + pore_gas_mass + sum released - initial| above 1e-9 of the initial mass
  crash          exit status other than 0 and 2, or a timeout (hang)
  refused        exit 2: the core refused with a message (listed); not a failure by itself
The RESULT line:
    RESULT stability_sweep cases=... nonfinite=... negative_mass=... t_bound=... t_center=...
           energy_balance=... mass_balance=... crash=... refused=... worst_energy_rel=...
           worst_mass_rel=... worst_t_excess_adaptive_k=... worst_t_excess_fixed_k=...
           worst_t_excess_fixed_euler_k=... worst_t_center_excess_k=... wall_s=...

Run with Debian's interpreter:
    /usr/bin/python3 scripts/bench_stability_sweep.py [--count 1000] [--seed 1] [--reduced]
Binary: $XDEM_BUILD/bin/xdem-particle or <repo>/build/bin/xdem-particle.
"""
import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(REPO, "tests"))
sys.path.insert(0, HERE)

import h5py  # noqa: E402
import numpy as np  # noqa: E402

from bench_result import print_result  # noqa: E402
import xdem_testutil as U  # noqa: E402

R_GAS = 8.314462618
PRESETS = ("gronli", "kung", "balci", "drying")
EXOTHERMIC_PRESETS = ("gronli", "balci")   # gronli: tar -> gas in the pores; balci: dh < 0 (mechanism.md)


def log_uniform(rng, lo, hi):
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def draw_case(seed):
    """One case dict and what its checks need to know (heat-release signs, temperature bounds)."""
    rng = np.random.Generator(np.random.PCG64(seed))
    g = ("slab", "cylinder", "sphere")[int(rng.integers(3))]
    R = log_uniform(rng, 1e-5, 0.1)
    converting = bool(rng.random() < 0.5)
    moisture = 0.0
    if converting:
        k = log_uniform(rng, 0.05, 0.5)
        porosity = float(rng.uniform(0.4, 0.8))
        moisture = float(rng.uniform(0, 0.9)) if rng.random() < 0.7 else 0.0
        # the water must fit the pores: X/(1-X) rho / 1000 <= 0.9 porosity
        rho = float(rng.uniform(300, 900))
        if moisture > 0:
            rho = min(rho, 0.9 * porosity * 1000.0 * (1 - moisture) / moisture)
        cp = float(rng.uniform(1200, 2600))
    else:
        k = log_uniform(rng, 0.05, 50.0)
        rho, cp = float(rng.uniform(200, 8000)), float(rng.uniform(300, 3000))
    Bi = log_uniform(rng, 1e-3, 1e3)
    T0, Tg = float(rng.uniform(250, 1000)), float(rng.uniform(250, 1500))
    interval = log_uniform(rng, 1e-3, 1e4)
    rows = int(rng.integers(2, 8))
    if moisture > 0:  # liquid water above its boiling point is refused (particle_case.cpp)
        T0 = float(rng.uniform(250, 373.15))
    case = {"geometry": g, "radius": R, "initial_temperature": T0,
            "material": {"density": rho, "specific_heat": cp, "conductivity": k},
            "ambient": {"temperature": Tg, "heat_transfer_coefficient": Bi * k / R},
            "end_time": interval * rows, "output_interval": interval}
    temps = [T0, Tg]
    if rng.random() < 1.0 / 3.0:
        case["material"]["emissivity"] = float(rng.uniform(0.1, 1.0))
        Trad = float(rng.uniform(250, 2500))
        case["ambient"]["radiation_temperature"] = Trad
        temps.append(Trad)
    if rng.random() < 0.5:
        case["cells"] = int(rng.integers(1, 41))
    solver = {"scheme": ("trbdf2", "euler")[int(rng.integers(2))], "lumped": ("auto", "never")[int(rng.integers(2))]}
    if rng.random() < 0.5:
        solver["time_step"] = interval / int(rng.integers(1, 21))
    case["solver"] = solver
    exo = endo = False
    if converting:
        preset = PRESETS[int(rng.integers(len(PRESETS)))]
        case["material"]["porosity"] = porosity
        conv = {"mechanism": preset, "moisture": moisture,
                "pore_gas": ("off", "quasi_steady", "resolved")[int(rng.integers(3))]}
        endo = conv["moisture"] > 0 or preset != "drying"   # drying, the endothermic primary reactions
        exo = preset in EXOTHERMIC_PRESETS
        st = []
        if rng.random() < 0.6:   # stiff Arrhenius: Ea up to 250 kJ/mol, k(1500 K) = 1e2 ... 1e6 1/s
            Ea = float(rng.uniform(100e3, 250e3))
            A = log_uniform(rng, 1e2, 1e6) * math.exp(Ea / (R_GAS * 1500.0))
            dh = float(rng.uniform(-2e6, 2e6))
            st.append("reaction k_stiff wood -> 0.3 char + 0.7 gas A %.6g Ea %.6g order 1 dh %.6g" % (A, Ea, dh))
            exo, endo = exo or dh < 0, endo or dh > 0
        if rng.random() < 0.2:   # exothermic surface reaction: the particle shrinks
            st.append("reaction burn char -> gas A %.3g Ea 0 dh -9e6 surface" % log_uniform(rng, 1e-3, 1.0))
            exo = True
        if st:
            conv["statements"] = st
        if conv["pore_gas"] == "resolved" and rng.random() < 0.5:
            conv["permeability"] = log_uniform(rng, 1e-16, 1e-11)
        case["conversion"] = conv
    n = ("slab", "cylinder", "sphere").index(g)
    area, volume = (1.0, 2 * math.pi * R, 4 * math.pi * R * R)[n], (R, math.pi * R * R, 4 / 3 * math.pi * R ** 3)[n]
    eps = case["material"].get("emissivity", 0.0)
    alpha_eff = case["ambient"]["heat_transfer_coefficient"] + 4 * eps * 5.670374419e-8 * max(temps) ** 3
    capacity = volume * rho * (cp if not converting else 4186.0 / (1 - moisture))  # bound: all water c_p
    lam = max(k, 0.6) if converting else k  # water 0.6 W/(m K): the most conductive phase
    return case, dict(seed=seed, converting=converting, exo=exo, endo=endo, T_lo=min(temps), T_hi=max(temps),
                      alpha_eff_area=alpha_eff * area, capacity=capacity, lambda_area_per_radius=lam * area / R)


def check(res, info):
    """Counts (0/1) of every failure class of one run, with the worst balance errors."""
    out = dict(nonfinite=0, negative_mass=0, t_bound=0, t_center=0, energy_balance=0, mass_balance=0, crash=0,
               refused=0, energy_rel=0.0, mass_rel=0.0, t_excess=-np.inf, t_center_excess=-np.inf, message="")
    if res is None:
        out["crash"] = 1
        out["message"] = "timeout"
        return out
    if res.returncode != 0:
        out["refused" if res.returncode == 2 else "crash"] = 1
        out["message"] = (res.stderr.strip().splitlines() or ["(no message)"])[-1][:300]
        return out
    d = res.data
    if any(not np.all(np.isfinite(v)) for v in d.values()):
        out["nonfinite"] = 1
        return out
    m0 = d["mass"][0]
    masses = [d["mass"]] + [v for k, v in d.items() if k.startswith("m_")]
    if any(np.min(m) < -1e-12 * m0 for m in masses) or ("radius" in d and np.min(d["radius"]) <= 0):
        out["negative_mass"] = 1
    def outside(T):  # K beyond the bounds on the sides that apply (<= 0: inside)
        below = -np.inf if info["endo"] else info["T_lo"] - np.min(T)
        above = -np.inf if info["exo"] else np.max(T) - info["T_hi"]
        return max(below, above)
    slack = 1e-6 + 1e-12 * info["T_hi"]
    cells = np.concatenate([res.cells_T.ravel(), d["T_surface"], d["T_mean"]])
    out["t_excess"] = outside(cells)
    if out["t_excess"] > slack:
        out["t_bound"] = 1
        out["message"] = "cell/surface/mean T %.3g K outside the bounds" % out["t_excess"]
    out["t_center_excess"] = outside(d["T_center"])
    if out["t_center_excess"] > slack and not out["t_bound"]:
        out["t_center"] = 1
        out["message"] = "T_center (extrapolated) %.3g K outside the bounds, cells inside" % out["t_center_excess"]
    Q = d["Q_convection"] + d["Q_radiation"] + d["Q_surface"] + d["Q_volume"]
    moved = np.abs(d["Q_convection"]) + np.abs(d["Q_radiation"]) + np.abs(d["Q_surface"]) + np.abs(d["Q_volume"])
    if "Q_reaction" in d:
        Q = Q - d["Q_reaction"] - d["H_released"]
        moved = moved + np.abs(d["Q_reaction"]) + np.abs(d["H_released"])
    # Round-off bound of the bookkeeping.  Each implicit step solves for the temperatures
    # themselves, with a backward error ~eps T times the step's conductances h (alpha_eff A +
    # sum of the face conductances <= lambda A N^2 / R): at equilibrium the rounded map keeps
    # a fixed point ~eps cond T off T_g while the books count the film flux of that offset
    # (seen: 2e-10 K, seed 35).  So the books may drift by ~eps T ((alpha_eff A + lambda A N^2
    # / R) t + C (steps + 1)) however exact the scheme (64 eps: the sums).
    imbalance = float(np.max(np.abs(d["energy"] - d["energy"][0] - Q)))
    scale = float(np.max(moved)) + 1e-300
    out["energy_rel"] = imbalance / scale
    N = res.summary["cells"]
    conductance = info["alpha_eff_area"] + info["lambda_area_per_radius"] * N * N
    roundoff = 64 * 2.2e-16 * info["T_hi"] * (conductance * d["time"][-1] + info["capacity"] * (d["substeps"][-1] + 1))
    out["energy_balance"] = int(imbalance > 1e-10 * scale + roundoff)
    if info["converting"]:
        held = d["pore_gas_mass"] if "pore_gas_mass" in d else 0.0 * d["mass"]
        released = sum((v for k, v in d.items() if k.startswith("released_")), 0.0 * d["mass"])
        total = d["mass"] + held + released
        out["mass_rel"] = float(np.max(np.abs(total - total[0]))) / m0
        out["mass_balance"] = int(out["mass_rel"] > 1e-9)
    return out


REDUCED = 200  # cases of the suite's sweep (tests/test_stability_sweep.py)
COUNTS = ("nonfinite", "negative_mass", "t_bound", "t_center", "energy_balance", "mass_balance", "crash", "refused")


def run_sweep(seeds, timeout=60):
    """Run the cases of these seeds; returns (list of (info, check, case), wall seconds)."""
    drawn = [draw_case(s) for s in seeds]

    def one(c):
        tmp = tempfile.mkdtemp(prefix="xdem-sweep-")
        try:
            h5 = os.path.join(tmp, "profiles.h5")
            r = U.run_particle(c, check=False, timeout=timeout, extra_args=["--h5", h5])
            r.cells_T = None
            if r.returncode == 0:
                with h5py.File(h5, "r") as f:
                    r.cells_T = np.array(f["temperature"])
            return r
        except subprocess.TimeoutExpired:  # a hang
            return None
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    import concurrent.futures
    t0 = time.time()
    with concurrent.futures.ThreadPoolExecutor(max_workers=U.workers()) as ex:
        results = list(ex.map(one, [c for c, _ in drawn]))
    wall = time.time() - t0
    return [(info, check(r, info), c) for (c, info), r in zip(drawn, results)], wall


def summarise(rows):
    tot = {k: sum(r[1][k] for r in rows) for k in COUNTS}
    tot["worst_energy_rel"] = max(r[1]["energy_rel"] for r in rows)
    tot["worst_mass_rel"] = max(r[1]["mass_rel"] for r in rows)
    fixed = [r for r in rows if "time_step" in r[2]["solver"]]
    adaptive = [r for r in rows if "time_step" not in r[2]["solver"]]
    worst = lambda rs, k: max([0.0] + [r[1][k] for r in rs if np.isfinite(r[1][k])])  # noqa: E731
    tot["worst_t_excess_adaptive_k"] = worst(adaptive, "t_excess")
    tot["worst_t_excess_fixed_k"] = worst(fixed, "t_excess")
    tot["worst_t_excess_fixed_euler_k"] = worst([r for r in fixed if r[2]["solver"]["scheme"] == "euler"], "t_excess")
    tot["worst_t_center_excess_k"] = worst(rows, "t_center_excess")
    return tot


def result_figures(rows, wall):
    tot = summarise(rows)
    return [("cases", len(rows))] + [(k, tot[k]) for k in COUNTS] + [
        (k, tot[k]) for k in ("worst_energy_rel", "worst_mass_rel", "worst_t_excess_adaptive_k",
                              "worst_t_excess_fixed_k", "worst_t_excess_fixed_euler_k",
                              "worst_t_center_excess_k")] + [("wall_s", round(wall, 1))]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--count", type=int, default=1000, help="cases (default 1000)")
    ap.add_argument("--seed", type=int, default=1, help="first seed (default 1)")
    ap.add_argument("--reduced", action="store_true", help="the suite's reduced sweep (REDUCED cases)")
    ap.add_argument("--timeout", type=float, default=60.0, help="s per case before it counts as a hang")
    a = ap.parse_args(sys.argv[1:] if argv is None else argv)
    if a.reduced:
        a.count = REDUCED
    if not os.path.isfile(U.binary("xdem-particle")):
        print("error: %s not found (build it, or set XDEM_BUILD)" % U.binary("xdem-particle"), file=sys.stderr)
        return 2
    rows, wall = run_sweep(range(a.seed, a.seed + a.count), timeout=a.timeout)
    for info, c, case in rows:
        bad = [k for k in COUNTS if c[k]]
        if bad:
            print("seed %d (%s%s): %s %s" % (info["seed"], case["geometry"],
                                           ", " + case["conversion"]["mechanism"] if "conversion" in case else "",
                                           ",".join(bad), c["message"]))
    tot = summarise(rows)
    print("\n%d cases in %.1f s wall: " % (len(rows), wall) + ", ".join("%s %d" % (k, tot[k]) for k in COUNTS))
    print("worst energy imbalance %.2e of the energy moved, worst mass imbalance %.2e of the initial mass"
          % (tot["worst_energy_rel"], tot["worst_mass_rel"]))
    print("worst excess over the temperature bounds: cells/surface/mean %.3g K (adaptive steps), %.3g K (fixed "
          "steps; backward Euler %.3g K); extrapolated centre %.3g K"
          % (tot["worst_t_excess_adaptive_k"], tot["worst_t_excess_fixed_k"], tot["worst_t_excess_fixed_euler_k"],
             tot["worst_t_center_excess_k"]))
    print_result("stability_sweep", result_figures(rows, wall))
    return 0


if __name__ == "__main__":
    sys.exit(main())
