#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Work-precision benchmark of xdem-particle against the exact series.

Heat-up of a particle (default: sphere; R = 0.01 m, k = 1 W/(m K),
rho c = 1e6 J/(m3 K), T0 = 300 K in gas at 400 K, h = Bi k / R, to Fo = 1 =
100 s) at Bi = 1 and 10, for cells N = 2 ... 64 and
  * fixed time steps (dt = 5 s / 2^k, k = 0..6, i.e. dFo = 0.05 ... 7.8e-4), and
  * adaptive steps with local error tolerances 1 K ... 1e-4 K,
with TR-BDF2 and backward Euler.  For every run: the error of the centre and
of the mean temperature (max over the output times Fo = 0.05, 0.10, ..., 1,
normalised by |T0 - T_inf|) against tests/analytic_conduction.py, and the
solver CPU time (cpu_time_s of --summary, the minimum over --repeat = 5 runs
to suppress timer noise; runs are ~1e-5 ... 1e-2 s, so expect scatter).

Writes a log-log plot error vs CPU time (--out, default
build/bench/work_precision.png) and the table as CSV (--csv, default the
--out path with .csv), and prints the table and a summary: the cheapest run
reaching a given error for each method.  The last line is
    RESULT work_precision geometry=sphere bi=1 target_err=0.001 cpu_s_trbdf2_adaptive=...
           cells_trbdf2_adaptive=... cpu_s_euler=... cells_euler=... euler_over_trbdf2=...
the cheapest run reaching max(centre, mean) error <= 1e-3 for sphere, Bi = 1 (else the
first geometry/Biot of the sweep): TR-BDF2 adaptive, backward Euler (fixed or adaptive,
whichever is cheaper), and their CPU-time ratio measured in the same run (robust to load).

Old vs new default (same run): every geometry at Bi = 0.01 ... 100, to Fo = 1, the old
default (10 equal shells, lumped below Bi = 0.1: `cells 10`, which keeps exactly that) and
the new one (no `cells`: the grid for `accuracy` 1e-3 at the particle's Biot number); the
largest error of centre, mean and surface temperature over Fo >= 0.02 and the CPU time.
The RESULT line adds default_worst_err_old/new, default_cpu_old_s/new_s and their ratio.

--grid-study (no binary, a few seconds): the spatial error of the scheme alone (the
semi-discrete equations solved exactly by eigenvectors, no time error) against the series,
for equal shells, shells graded toward the surface (r_j = 1 - sinh(b (1 - j/N)) / sinh b,
and geometric widths q^j) and a quadratic surface closure; and the table C(Bi) = max_N N^2
err of core/xdem/thermal_solver.cpp (cells_for_accuracy).

Run with Debian's interpreter (numpy/scipy/matplotlib):
    /usr/bin/python3 scripts/bench_work_precision.py [--quick] [--out PNG]
Binary: $XDEM_BUILD/bin/xdem-particle or <repo>/build/bin/xdem-particle.
"""
import argparse
import csv
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(REPO, "tests"))

import numpy as np  # noqa: E402

import analytic_conduction as A  # noqa: E402
from bench_result import print_result  # noqa: E402
import xdem_testutil as U  # noqa: E402

OUTPUT_INTERVAL = 5.0     # s = 0.05 Fo: does not limit adaptive steps below 5 s
END_TIME = 100.0          # s = Fo 1 (time scale R^2 rho c / k = 100 s)
FO_MIN = 0.05


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(REPO, "build", "bench", "work_precision.png"),
                    help="PNG plot path (default build/bench/work_precision.png)")
    ap.add_argument("--csv", default=None, help="table as CSV (default: --out with .csv)")
    ap.add_argument("--geometries", default="sphere", help="comma list of slab,cylinder,sphere (default sphere)")
    ap.add_argument("--biots", default="1,10", help="comma list of Biot numbers (default 1,10)")
    ap.add_argument("--cells", default="2,4,8,16,32,64", help="comma list of cell counts")
    ap.add_argument("--dts", default=",".join("%g" % (5.0 / 2 ** k) for k in range(7)),
                    help="fixed time steps in s (each must divide %g s)" % OUTPUT_INTERVAL)
    ap.add_argument("--tols", default="1,0.3,0.1,0.03,0.01,0.003,0.001,3e-4,1e-4",
                    help="adaptive tolerances in K")
    ap.add_argument("--schemes", default="trbdf2,euler", help="comma list of trbdf2,euler")
    ap.add_argument("--repeat", type=int, default=5, help="runs per point; CPU time = minimum (default 5)")
    ap.add_argument("--quick", action="store_true", help="small sweep (a few seconds)")
    ap.add_argument("--grid-study", action="store_true", help="semi-discrete grid study only (no binary)")
    ap.add_argument("--jobs", type=int, default=None, help="parallel runs (default: CPUs, at most 4)")
    a = ap.parse_args(argv)
    if a.quick:
        a.cells, a.dts, a.tols, a.repeat = "4,16,64", "5,1.25,0.3125", "0.1,0.01,0.001", 1
    if a.jobs:
        os.environ["XDEM_TEST_JOBS"] = str(a.jobs)
    a.geometries = [g.strip() for g in a.geometries.split(",") if g.strip()]
    for g in a.geometries:
        if g not in A.GEOMETRIES:
            ap.error("unknown geometry %r" % g)
    a.biots = [float(x) for x in a.biots.split(",")]
    a.cells = [int(x) for x in a.cells.split(",")]
    a.dts = [float(x) for x in a.dts.split(",")]
    a.tols = [float(x) for x in a.tols.split(",")]
    a.schemes = [s.strip() for s in a.schemes.split(",") if s.strip()]
    for dt in a.dts:
        k = OUTPUT_INTERVAL / dt
        if abs(k - round(k)) > 1e-9:
            ap.error("time step %g does not divide the output interval %g s" % (dt, OUTPUT_INTERVAL))
    if a.csv is None:
        a.csv = os.path.splitext(a.out)[0] + ".csv"
    return a


def make_runs(a):
    runs = []
    for g in a.geometries:
        for Bi in a.biots:
            p = A.Case(g, Bi)
            for N in a.cells:
                for scheme in a.schemes:
                    for dt in a.dts:
                        runs.append(dict(geometry=g, Bi=Bi, cells=N, scheme=scheme, mode="fixed", param=dt,
                                         case=U.conduction_case(g, Bi, props=p, cells=N, scheme=scheme, time_step=dt,
                                                                end_time=END_TIME, output_interval=OUTPUT_INTERVAL)))
                    for tol in a.tols:
                        runs.append(dict(geometry=g, Bi=Bi, cells=N, scheme=scheme, mode="adaptive", param=tol,
                                         case=U.conduction_case(g, Bi, props=p, cells=N, scheme=scheme, tolerance=tol,
                                                                end_time=END_TIME, output_interval=OUTPUT_INTERVAL)))
    return runs


def evaluate(run, res_list):
    p = A.Case(run["geometry"], run["Bi"])
    r = res_list[0]
    t = r["time"]
    sel = p.fourier(t) >= FO_MIN * (1 - 1e-9)
    scale = abs(p.T0 - p.T_inf)
    run["err_center"] = float(np.max(np.abs(r["T_center"][sel] - p.center(t[sel])))) / scale
    run["err_mean"] = float(np.max(np.abs(r["T_mean"][sel] - p.mean(t[sel])))) / scale
    run["steps"] = int(r.summary["steps"])
    run["cpu_s"] = float(min(x.summary["cpu_time_s"] for x in res_list))
    # repeated runs must agree bit for bit (deterministic solver)
    run["deterministic"] = all(np.array_equal(x["T_mean"], r["T_mean"]) for x in res_list[1:])


FIELDS = ("geometry", "Bi", "scheme", "mode", "param", "cells", "steps", "cpu_s", "err_center", "err_mean")


def write_csv(path, runs):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(FIELDS)
        for r in runs:
            w.writerow([r[k] if not isinstance(r[k], float) else "%.6g" % r[k] for k in FIELDS])


def print_table(runs):
    print("%-8s %5s %-7s %-8s %9s %5s %7s %10s %10s %10s" % (
        "geometry", "Bi", "scheme", "mode", "dt/tol", "N", "steps", "cpu_s", "err_center", "err_mean"))
    for r in runs:
        print("%-8s %5g %-7s %-8s %9.4g %5d %7d %10.3e %10.3e %10.3e" % (
            r["geometry"], r["Bi"], r["scheme"], r["mode"], r["param"], r["cells"], r["steps"], r["cpu_s"],
            r["err_center"], r["err_mean"]))


def print_summary(runs, targets=(1e-2, 1e-3, 1e-4)):
    print("\nSUMMARY: cheapest run with max(err_center, err_mean) <= target (CPU s; N; dt or tol)")
    keys = sorted({(r["geometry"], r["Bi"]) for r in runs})
    methods = sorted({(r["scheme"], r["mode"]) for r in runs})
    for g, Bi in keys:
        print("%s Bi=%g" % (g, Bi))
        for scheme, mode in methods:
            cells = []
            for tgt in targets:
                b = cheapest(runs, g, Bi, tgt, scheme, mode)
                if b:
                    cells.append("%.0e: %.2e s (N=%d, %s=%g)" % (tgt, b["cpu_s"], b["cells"],
                                                                 "dt" if mode == "fixed" else "tol", b["param"]))
                else:
                    cells.append("%.0e: not reached" % tgt)
            print("  %-7s %-8s %s" % (scheme, mode, " | ".join(cells)))
        # error floor of each N (best over all steps/tolerances): the spatial error
        floor = {}
        for r in runs:
            if (r["geometry"], r["Bi"]) == (g, Bi):
                e = max(r["err_center"], r["err_mean"])
                floor[r["cells"]] = min(floor.get(r["cells"], np.inf), e)
        print("  smallest error per N (spatial floor): " + ", ".join(
            "N=%d %.2e" % (N, floor[N]) for N in sorted(floor)))


def cheapest(runs, geometry, Bi, target, scheme, mode=None):
    ok = [r for r in runs if (r["geometry"], r["Bi"], r["scheme"]) == (geometry, Bi, scheme)
          and (mode is None or r["mode"] == mode) and max(r["err_center"], r["err_mean"]) <= target]
    return min(ok, key=lambda r: r["cpu_s"]) if ok else None


def headline(runs, target=1e-3):
    """RESULT figures: the README's example (sphere, Bi = 1, error 1e-3)."""
    keys = sorted({(r["geometry"], r["Bi"]) for r in runs})
    g, Bi = ("sphere", 1.0) if ("sphere", 1.0) in keys else keys[0]
    tr = cheapest(runs, g, Bi, target, "trbdf2", "adaptive")
    eu = cheapest(runs, g, Bi, target, "euler")
    nan = float("nan")
    return [("geometry", g), ("bi", "%g" % Bi), ("target_err", "%g" % target),
            ("cpu_s_trbdf2_adaptive", tr["cpu_s"] if tr else nan), ("cells_trbdf2_adaptive", tr["cells"] if tr else nan),
            ("cpu_s_euler", eu["cpu_s"] if eu else nan), ("cells_euler", eu["cells"] if eu else nan),
            ("euler_mode", eu["mode"] if eu else nan),
            ("euler_over_trbdf2", eu["cpu_s"] / tr["cpu_s"] if tr and eu else nan)]


def plot(path, runs):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    keys = sorted({(r["geometry"], r["Bi"]) for r in runs})
    cells = sorted({r["cells"] for r in runs})
    methods = sorted({(r["scheme"], r["mode"]) for r in runs})
    style = {("trbdf2", "fixed"): ("-", "o"), ("trbdf2", "adaptive"): ("--", "^"),
             ("euler", "fixed"): (":", "s"), ("euler", "adaptive"): ("-.", "v")}
    cmap = plt.get_cmap("viridis")
    colour = {N: cmap(i / max(1, len(cells) - 1)) for i, N in enumerate(cells)}
    fig, axes = plt.subplots(len(keys), 2, figsize=(12, 4.6 * len(keys)), squeeze=False)
    for row, (g, Bi) in enumerate(keys):
        for col, (q, label) in enumerate((("err_center", "centre"), ("err_mean", "mean"))):
            ax = axes[row][col]
            sel_all = [r for r in runs if (r["geometry"], r["Bi"]) == (g, Bi)]
            for scheme, mode in methods:
                ls, mk = style.get((scheme, mode), ("-", "x"))
                for N in cells:
                    sel = [r for r in sel_all if (r["scheme"], r["mode"], r["cells"]) == (scheme, mode, N)]
                    if not sel:
                        continue
                    sel.sort(key=lambda r: -r["param"])   # coarse to fine
                    ax.loglog([r["cpu_s"] for r in sel], [max(r[q], 1e-16) for r in sel], ls=ls, marker=mk,
                              ms=4, lw=1, color=colour[N])
            # Pareto front (lower-left envelope) over all methods
            pts = sorted((r["cpu_s"], r[q]) for r in sel_all)
            front, best = [], np.inf
            for c, e in pts:
                if e < best:
                    front.append((c, e))
                    best = e
            if front:
                ax.loglog(*zip(*front), color="k", lw=2, alpha=0.35, label="Pareto front")
            ax.set_title("%s, Bi = %g: %s temperature" % (g, Bi, label))
            ax.set_xlabel("solver CPU time [s]")
            ax.set_ylabel("max |T - T_exact| / |T0 - T_inf|, Fo in [%g, 1]" % FO_MIN)
            ax.grid(True, which="both", alpha=0.3)
    # legends: colour = N, line style = method
    from matplotlib.lines import Line2D
    h1 = [Line2D([], [], color=colour[N], lw=2, label="N = %d" % N) for N in cells]
    h2 = [Line2D([], [], color="grey", ls=style.get(m, ("-", "x"))[0], marker=style.get(m, ("-", "x"))[1],
                 label="%s %s" % m) for m in methods]
    h2.append(Line2D([], [], color="k", lw=2, alpha=0.35, label="Pareto front"))
    axes[0][0].legend(handles=h1, loc="lower left", fontsize=8)
    axes[0][1].legend(handles=h2, loc="lower left", fontsize=8)
    fig.suptitle("xdem-particle work-precision (heat-up to Fo = 1, exact series reference)")
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---- the grid study: spatial error of the semi-discrete scheme (no time error) -------------
STUDY_FO = np.concatenate([np.linspace(0.02, 0.1, 17), np.linspace(0.12, 1, 23), np.linspace(1.1, 3, 10)])


def semi_discrete(geometry, Bi, faces, quadratic_closure=False):
    """Centre, mean, surface theta(Fo) of the finite-volume equations of the core
    (cell-centred shells with faces `faces` in r/R, conductances between midpoints, the
    surface eliminated over the outer half cell) solved exactly: theta(Fo) = exp(-V^-1 K Fo) 1."""
    n = A.SHAPE_INDEX[geometry]
    f = np.asarray(faces, dtype=float)
    N = len(f) - 1
    c = 0.5 * (f[:-1] + f[1:])
    V = (f[1:] ** (n + 1) - f[:-1] ** (n + 1)) / (n + 1)
    Af = f ** n
    K = np.zeros((N, N))
    for j in range(1, N):
        k = Af[j] / (c[j] - c[j - 1])
        K[j - 1, j - 1] += k
        K[j, j] += k
        K[j - 1, j] -= k
        K[j, j - 1] -= k
    if quadratic_closure and N >= 2:   # dT/dr(1) from a parabola through c[N-2], c[N-1], 1
        x0, x1 = c[N - 2], c[N - 1]
        d0, d1 = (1 - x1) / ((x0 - x1) * (x0 - 1)), (1 - x0) / ((x1 - x0) * (x1 - 1))
        d2 = (2 - x0 - x1) / ((1 - x0) * (1 - x1))
        s = Af[N] * Bi / (d2 + Bi)
        K[N - 1, N - 1] -= s * d1
        K[N - 1, N - 2] -= s * d0
        surface = lambda th: -(d1 * th[-1] + d0 * th[-2]) / (d2 + Bi)  # noqa: E731
    else:
        KN, S = Af[N] / (f[N] - c[N - 1]), Af[N] * Bi
        K[N - 1, N - 1] += KN * S / (KN + S)
        surface = lambda th: KN * th[-1] / (KN + S)  # noqa: E731
    w, Q = np.linalg.eig(K / V[:, None])
    a = np.linalg.solve(Q, np.ones(N))
    th = np.real(Q @ (a[:, None] * np.exp(-np.outer(w, STUDY_FO))))
    centre = (th[0] * c[1] ** 2 - th[1] * c[0] ** 2) / (c[1] ** 2 - c[0] ** 2) if N > 1 else th[0]
    return centre, (V @ th) / V.sum(), surface(th)


def study_error(geometry, Bi, faces, quadratic_closure=False):
    got = semi_discrete(geometry, Bi, faces, quadratic_closure)
    exact = (A.theta_center(geometry, Bi, STUDY_FO), A.theta_mean(geometry, Bi, STUDY_FO),
             A.theta_surface(geometry, Bi, STUDY_FO))
    return max(float(np.max(np.abs(g - e))) for g, e in zip(got, exact))


def grid_study():
    uniform = lambda N: np.arange(N + 1) / N  # noqa: E731
    sinh = lambda N, b: 1 - np.sinh(b * (1 - np.arange(N + 1) / N)) / np.sinh(b)  # noqa: E731

    def geometric(N, q):
        f = np.concatenate([[0.0], np.cumsum(q ** np.arange(N))])
        return f / f[-1]
    biots = (0.01, 0.1, 0.3, 1, 3, 10, 27, 100)
    grids = [("equal", N, uniform(N), False) for N in (10, 20, 28, 32, 40)]
    grids += [("sinh b=%g" % b, 10, sinh(10, b), False) for b in (1, 2, 3)]
    grids += [("geometric q=%g" % q, N, geometric(N, q), False) for N, q in ((10, 0.9), (16, 0.93), (16, 0.9))]
    grids += [("equal+quadratic closure", N, uniform(N), True) for N in (10, 20, 32)]
    print("GRID STUDY: worst max_{Fo in [0.02, 3]} |theta - theta_exact| over slab/cylinder/sphere, "
          "Bi in %s" % (biots,))
    worst_equal = {}
    for name, N, f, quad in grids:
        worst, where = 0.0, None
        for g in A.GEOMETRIES:
            for Bi in biots:
                e = study_error(g, Bi, f, quad)
                if e > worst:
                    worst, where = e, (g, Bi)
        if name == "equal":
            worst_equal[N] = worst
        print("  %-26s N=%-3d worst %.2e at %s Bi=%g" % (name, N, worst, where[0], where[1]))
    table_bi = (0.003, 0.01, 0.03, 0.1, 0.3, 1, 3, 10, 30, 100, 1000)
    print("C(Bi) = max over N in 2..40 of N^2 x worst error (cells_for_accuracy; the slab is then made "
          "non-decreasing in Bi):")
    print("  Bi       " + " ".join("%8g" % b for b in table_bi))
    for g in A.GEOMETRIES:
        row = [max(study_error(g, Bi, uniform(N)) * N * N for N in (2, 3, 4, 6, 8, 10, 14, 20, 28, 40))
               for Bi in table_bi]
        print("  %-8s " % g + " ".join("%8.3g" % x for x in row))
    return worst_equal


# ---- old vs new default -------------------------------------------------------------------
DEFAULT_BIOTS = (0.01, 0.1, 0.3, 1.0, 5.0, 27.0, 100.0)


def default_runs():
    runs = []
    for g in A.GEOMETRIES:
        for Bi in DEFAULT_BIOTS:
            p = A.Case(g, Bi)
            for which, cells in (("old", 10), ("new", None)):
                runs.append(dict(geometry=g, Bi=Bi, which=which,
                                 case=U.conduction_case(g, Bi, props=p, cells=cells, solver=False,
                                                        end_time=p.time_scale, output_interval=p.time_scale / 100)))
    return runs


def evaluate_default(run, res_list):
    p = A.Case(run["geometry"], run["Bi"])
    r = res_list[0]
    t = r["time"]
    sel = p.fourier(t) >= 0.02 * (1 - 1e-9)
    span = abs(p.T0 - p.T_inf)
    run["err"] = max(float(np.max(np.abs(r[k][sel] - f(t[sel])))) / span
                     for k, f in (("T_center", p.center), ("T_mean", p.mean), ("T_surface", p.surface)))
    run["cells"] = int(r.summary["cells"])
    run["lumped"] = int(r["lumped"][-1])
    run["steps"] = int(r.summary["steps"])
    run["cpu_s"] = float(min(x.summary["cpu_time_s"] for x in res_list))


def print_defaults(runs):
    print("\nOLD vs NEW default (old: 10 equal shells, lumped below Bi = 0.1; new: grid for accuracy 1e-3)")
    print("%-8s %6s | %5s %6s %9s %9s | %5s %6s %9s %9s" % ("geometry", "Bi", "N old", "lumped", "err old",
                                                            "cpu old", "N new", "lumped", "err new", "cpu new"))
    by = {(r["geometry"], r["Bi"], r["which"]): r for r in runs}
    for g in A.GEOMETRIES:
        for Bi in DEFAULT_BIOTS:
            o, n = by[(g, Bi, "old")], by[(g, Bi, "new")]
            print("%-8s %6g | %5d %6d %9.2e %9.2e | %5d %6d %9.2e %9.2e" % (
                g, Bi, o["cells"], o["lumped"], o["err"], o["cpu_s"], n["cells"], n["lumped"], n["err"], n["cpu_s"]))
    old = [r for r in runs if r["which"] == "old"]
    new = [r for r in runs if r["which"] == "new"]
    cpu_old, cpu_new = sum(r["cpu_s"] for r in old), sum(r["cpu_s"] for r in new)
    return [("default_worst_err_old", max(r["err"] for r in old)), ("default_worst_err_new", max(r["err"] for r in new)),
            ("default_cpu_old_s", cpu_old), ("default_cpu_new_s", cpu_new), ("default_new_over_old", cpu_new / cpu_old)]


def main(argv=None):
    a = parse_args(sys.argv[1:] if argv is None else argv)
    if a.grid_study:
        worst = grid_study()
        print_result("grid_study", [("worst_err_equal_n%d" % N, e) for N, e in sorted(worst.items())])
        return 0
    exe = U.binary("xdem-particle")
    if not os.path.isfile(exe):
        print("error: %s not found (build it, or set XDEM_BUILD)" % exe, file=sys.stderr)
        return 2
    runs = make_runs(a)
    druns = default_runs()
    t0 = time.time()
    cases = [r["case"] for r in runs + druns for _ in range(a.repeat)]
    try:
        results = U.run_many(cases)
    except U.RunError as e:
        print("error: %s" % e, file=sys.stderr)
        return 1
    for i, run in enumerate(runs):
        evaluate(run, results[i * a.repeat:(i + 1) * a.repeat])
    for j, run in enumerate(druns):
        i = len(runs) + j
        evaluate_default(run, results[i * a.repeat:(i + 1) * a.repeat])
    wall = time.time() - t0
    print_table(runs)
    print_summary(runs)
    default_figures = print_defaults(druns)
    nondet = [r for r in runs if not r["deterministic"]]
    if nondet:
        print("\nWARNING: %d runs gave different results on repetition" % len(nondet))
    write_csv(a.csv, runs)
    plot(a.out, runs)
    print("\n%d runs (x%d repeats) in %.1f s wall; wrote %s and %s" % (len(runs), a.repeat, wall, a.out, a.csv))
    print_result("work_precision", headline(runs) + default_figures)
    return 0


if __name__ == "__main__":
    sys.exit(main())
