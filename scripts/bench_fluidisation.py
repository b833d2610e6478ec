#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Liquid-fluidised bed, coupling-step convergence: 2000 spheres of 1 mm glass in water in
a 1-D column (tests/openfoam/liquid_bed.py: Di Felice drag, 10 mm x 10 mm periodic column,
2 mm cells, DEM step 1e-5 s, inflow chosen for Richardson-Zaki eps = 0.65), one coupled run
per value of --every (DEM steps per fluid step) and per --voidage-rate.  Opt-in benchmark.

    scripts/bench_fluidisation.py [--every 10 5 2] [--voidage-rate mapped solidFlux]
                                  [--t-end 0.8] [--t-avg 0.3] [--particles 2000] [--work DIR]
                                  [--smoothing LENGTH]

--voidage-rate: xdemFoam's couplingProperties voidageRate of a run set (solidFlux, the
default: d(eps)/dt from the particles' velocities; mapped: the difference of two mappings,
the scheme before); each set is run at every --every.  --smoothing: xdemFoam's diffusion
smoothing of the voidage over LENGTH (m; 0, the default: none).  Runs already finished in --work
are reused (only analysed).  Per run it prints the bed voidage of the last t_avg (from the
bed height H = 2 <z>: 1 - N V_p / (A H); also that of the slab between a quarter and three
quarters of H from exact sphere-slab volumes, which the voidage waves make noisier), its
error against Richardson-Zaki with Rowe's exponent and against the drag law's own
homogeneous bed (Di Felice, model A: drag = eps x buoyant weight; their difference is
the law's bias), and the lag-1 autocorrelation and standard deviation of the summed
pressure-gradient force (relative to the bed's buoyant weight) over the same window.
Writes build/bench/fluidisation.csv and build/bench/fluidisation.png; the last line is
    RESULT fluidisation law_bias_pct=... eps_rz=... err_rz_pct_<old|new>_e<N>=...
           lag1_<old|new>_e<N>=... fp_std_<old|new>_e<N>=...
(old = voidageRate mapped, new = solidFlux, N = --every).
"""
import argparse
import concurrent.futures
import csv
import os
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tests", "openfoam"))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import liquid_bed as lb  # noqa: E402
import xdem_cases as xc  # noqa: E402
from bench_result import print_result  # noqa: E402


def run(work, p, tag):
    """One coupled run in work/tag; a run that finished there before (--work of an earlier
    invocation, marker file 'done' with its wall time) is only analysed again."""
    case = os.path.join(work, tag)
    done = os.path.join(case, "done")
    if os.path.exists(done):
        wall = float(open(done).read())
    else:
        lb.write_case(case, p)
        t0 = time.time()
        xc.run_case(case, timeout=p["timeout"], wall_timeout=7200)
        wall = time.time() - t0
        with open(done, "w") as f:
            f.write("%.1f\n" % wall)
    r = lb.analyse(case, p)
    r["wall_s"] = wall
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--every", type=int, nargs="+", default=[10, 5, 2])
    ap.add_argument("--voidage-rate", dest="variant", nargs="+", default=["mapped", "solidFlux"],
                    choices=["mapped", "solidFlux"])
    ap.add_argument("--t-end", type=float, default=lb.DEFAULTS["t_end"])
    ap.add_argument("--t-avg", type=float, default=lb.DEFAULTS["t_avg"])
    ap.add_argument("--particles", type=int, default=lb.DEFAULTS["n"])
    ap.add_argument("--smoothing", type=float, default=0.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--work", default=None)
    a = ap.parse_args()
    work = a.work or tempfile.mkdtemp(prefix="xdem-bench-fluidisation-")
    base = dict(lb.DEFAULTS, t_end=a.t_end, t_avg=a.t_avg, n=a.particles)
    # the column keeps its width; its height follows the bed
    base["height"] = max(base["height"], 2.6 * base["height"] * a.particles / lb.DEFAULTS["n"] / 2.0)
    eps_rz, u, ut, n = lb.richardson_zaki(base)
    eps_law = lb.di_felice_homogeneous_voidage(base, u)
    law_bias = eps_law / eps_rz - 1.0
    print("1 mm glass in water: U_t %.4f m/s (Schiller-Naumann, Re_t %.0f), Rowe n = %.3f, inflow U = %.4f m/s"
          % (ut, base["rho"] * ut * base["d"] / base["mu"], n, u))
    print("Richardson-Zaki eps %.4f; Di Felice homogeneous bed eps %.4f (law's own bias %+.2f %%)"
          % (eps_rz, eps_law, 100 * law_bias))
    jobs = []
    for k, v in enumerate(a.variant):
        for e in a.every:
            jobs.append((k, v, e, dict(base, every=e, cfd_extra=dict(voidage_rate=v, smoothing_length=a.smoothing))))
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        res = list(ex.map(lambda j: run(work, j[3], "%s-e%d" % (j[1], j[2])), jobs))
    rows = []
    print("\n%-12s %5s %9s %8s %8s %9s %9s %8s %8s %9s %7s" % ("variant", "every", "dt_f (s)", "eps", "eps mid",
                                                               "err RZ %",
                                                        "err law %", "lag1 Fp", "std Fp", "|S+F|", "wall s"))
    figures = [("law_bias_pct", 100 * law_bias), ("eps_rz", eps_rz)]
    for (k, v, e, p), r in zip(jobs, res):
        err_rz, err_law = r["eps"] / eps_rz - 1.0, r["eps"] / eps_law - 1.0
        print("%-12s %5d %9.1e %8.4f %8.4f %+9.2f %+9.2f %8.3f %8.3f %9.1e %7.0f" % (
            v, e, e * p["dt"], r["eps"], r["eps_mid"], 100 * err_rz, 100 * err_law, r["fp_lag1"], r["fp_std"],
            r["imbalance"], r["wall_s"]))
        rows.append(dict(variant=v, every=e, dt_fluid=e * p["dt"], eps=r["eps"], eps_std=r["eps_std"], eps_mid=r["eps_mid"],
                         err_rz=err_rz, err_law=err_law, fp_lag1=r["fp_lag1"], fp_std=r["fp_std"],
                         fp_mean=r["fp_mean"], imbalance=r["imbalance"], wall_s=r["wall_s"]))
        sfx = "_%s_e%d" % ("new" if v == "solidFlux" else "old", e)
        figures += [("err_rz_pct" + sfx, 100 * err_rz), ("lag1" + sfx, r["fp_lag1"]), ("fp_std" + sfx, r["fp_std"])]
    out = os.path.join(xc.build_dir(), "bench")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "fluidisation.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 2, figsize=(10, 4))
        for k, v in enumerate(a.variant):
            rr = [r for r in rows if r["variant"] == v]
            ax[0].plot([r["dt_fluid"] for r in rr], [100 * r["err_rz"] for r in rr], "o-", label=v)
            ax[1].plot([r["dt_fluid"] for r in rr], [r["fp_lag1"] for r in rr], "o-", label=v)
        ax[0].axhline(100 * law_bias, ls="--", c="k", label="Di Felice homogeneous bed")
        ax[0].set_xscale("log")
        ax[0].set_xlabel("fluid step (s)")
        ax[0].set_ylabel("bed voidage vs Richardson-Zaki (%)")
        ax[0].legend()
        ax[1].set_xscale("log")
        ax[1].set_xlabel("fluid step (s)")
        ax[1].set_ylabel("lag-1 autocorrelation of sum Fp")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "fluidisation.png"), dpi=100)
    except ImportError:
        print("(matplotlib missing: no plot)")
    print("table: %s, plot: %s" % (os.path.join(out, "fluidisation.csv"), os.path.join(out, "fluidisation.png")))
    print_result("fluidisation", figures)


if __name__ == "__main__":
    main()
