#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Collects the analysed runs (analyse.py) into results/: results.md, results.csv,
results.json, fig_sections_<run>.png, fig_wall_profile.png, fig_balance.png.

    ./report.py RUNS_DIR RUN_DIR [RUN_DIR ...]      (RUNS_DIR: timing.csv)
"""
import csv
import json
import os
import shutil
import sys

import numpy as np

CASE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(CASE, "results")


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    runs_dir, dirs = sys.argv[1], sys.argv[2:]
    os.makedirs(OUT, exist_ok=True)
    S = [json.load(open(os.path.join(d, "analysis", "summary.json"))) for d in dirs]
    timing = {}
    tpath = os.path.join(runs_dir, "timing.csv")
    if os.path.isfile(tpath):
        timing = {r["step"]: float(r["seconds"]) for r in csv.DictReader(open(tpath))}
    cols = ["run", "D", "cell", "smoothing", "particles", "bed_height", "porosity_bulk", "porosity_bed",
            "bulk_velocity", "wall_excess_cfd", "corner_excess_cfd", "first_row_excess_cfd", "wall_excess_ergun",
            "corner_excess_ergun", "wall_flux_excess_cfd", "corner_flux_excess_cfd", "voidage_wall", "voidage_corner",
            "voidage_bulk_cells", "lower_bulk_Uz_over_Ub", "upper_bulk_Uz_over_Ub", "pressure_drop",
            "pressure_drop_layers", "pressure_drop_columns", "pressure_drop_ergun_bulk", "pressure_drop_ergun_bed",
            "mass_flux_max_rel_deviation", "steady_change_max", "steady_change_95", "steady_pressure_drop_change",
            "wall_time_s"]
    rows = []
    for s in S:
        r = s["regions"]
        rows.append([s["run"], s["D"], s["cell"], s["smoothing"], s["particles"], s["bed_height"],
                     s["porosity_bulk"], s["porosity_bed"], s["bulk_velocity"],
                     r["wall"]["cfd_velocity_excess"], r["corner"]["cfd_velocity_excess"],
                     r["first_cell_row"]["cfd_velocity_excess"], r["wall"]["ergun_velocity_excess"],
                     r["corner"]["ergun_velocity_excess"], r["wall"]["cfd_flux_excess"],
                     r["corner"]["cfd_flux_excess"], r["wall"]["voidage_exact"], r["corner"]["voidage_exact"],
                     s["bulk_voidage_cells"], s["sections"]["lower"]["bulk_Uz_over_Ub"],
                     s["sections"]["upper"]["bulk_Uz_over_Ub"], s["pressure_drop"], s["pressure_drop_layers"],
                     s["pressure_drop_columns"], s["pressure_drop_ergun_bulk"], s["pressure_drop_ergun_bed"],
                     s["mass_flux_max_rel_deviation"], s["steady_change_over_window"],
                     s["steady_change_95_percentile"], s["steady_pressure_drop_change"],
                     timing.get("flow-" + s["run"], float("nan"))])
    with open(os.path.join(OUT, "results.csv"), "w") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for row in rows:
            w.writerow(["%.6g" % v if isinstance(v, float) else v for v in row])
    json.dump({"runs": S, "timing": timing}, open(os.path.join(OUT, "results.json"), "w"), indent=1)
    for s, d in zip(S, dirs):
        shutil.copy(os.path.join(d, "analysis", "sections.png"), os.path.join(OUT, "fig_sections_%s.png" % s["run"]))
        shutil.copy(os.path.join(d, "analysis", "wall_profile.csv"), os.path.join(OUT, "wall_profile_%s.csv" % s["run"]))
        shutil.copy(os.path.join(d, "analysis", "sections.csv"), os.path.join(OUT, "sections_%s.csv" % s["run"]))
    with open(os.path.join(OUT, "results.md"), "w") as f:
        f.write("| run | D (m) | cell (m) | smoothing (m) | U_b (m/s) | wall: CFD / Ergun from voidage | "
                "corner: CFD / Ergun | first cell row (CFD) | voidage wall / corner / bulk | "
                "Δp CFD / layers / columns / Ergun bulk / Ergun bed (Pa) | max mass-flux deviation | "
                "steady: ΔU max / 95 % / Δp | wall time (s) |\n")
        f.write("|" + "---|" * 13 + "\n")
        for s, row in zip(S, rows):
            r = s["regions"]
            f.write("| %s | %g | %g | %g | %.4f | %+.0f %% / %+.0f %% | %+.0f %% / %+.0f %% | %+.0f %% | "
                    "%.3f / %.3f / %.3f | %.3g / %.3g / %.3g / %.3g / %.3g | %.1e | %.0e / %.0e / %.0e | %.0f |\n"
                    % (s["run"], s["D"], s["cell"], s["smoothing"], s["bulk_velocity"],
                       100 * r["wall"]["cfd_velocity_excess"], 100 * r["wall"]["ergun_velocity_excess"],
                       100 * r["corner"]["cfd_velocity_excess"], 100 * r["corner"]["ergun_velocity_excess"],
                       100 * r["first_cell_row"]["cfd_velocity_excess"], r["wall"]["voidage_exact"],
                       r["corner"]["voidage_exact"], s["bulk_voidage_cells"], s["pressure_drop"],
                       s["pressure_drop_layers"], s["pressure_drop_columns"], s["pressure_drop_ergun_bulk"],
                       s["pressure_drop_ergun_bed"], s["mass_flux_max_rel_deviation"],
                       s["steady_change_over_window"], s["steady_change_95_percentile"],
                       s["steady_pressure_drop_change"], row[-1]))
    plot_profiles(S, dirs)
    plot_balance(S, dirs)
    print(open(os.path.join(OUT, "results.md")).read())


def plot_profiles(S, dirs):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sets = sorted({s["set"] for s in S})
    fig, ax = plt.subplots(2, len(sets), figsize=(6 * len(sets), 7.5), squeeze=False, sharex="col",
                           constrained_layout=True)
    for c, name in enumerate(sets):
        for s, d in zip(S, dirs):
            if s["set"] != name:
                continue
            a = np.genfromtxt(os.path.join(d, "analysis", "wall_profile.csv"), delimiter=",", names=True)
            lab = "cells %g m (%g per D)" % (s["cell"], s["cells_per_D"])
            l, = ax[0, c].plot(a["wall_distance_over_D"], a["Uz_over_Ub_cfd"], "o-", label="CFD, " + lab)
            ax[0, c].plot(a["wall_distance_over_D"], a["u_over_Ub_ergun"], "s--", color=l.get_color(), mfc="none",
                          label="Ergun from voidage, " + lab)
            ax[0, c].axhline(1 + s["regions"]["corner"]["cfd_velocity_excess"], color=l.get_color(), ls=":",
                             label="CFD corner (%g m)" % s["cell"])
            ax[1, c].plot(a["wall_distance_over_D"], a["voidage_exact"], "o-", color=l.get_color(),
                          label="exact, " + lab)
            ax[1, c].plot(a["wall_distance_over_D"], a["voidage_cfd"], "s--", color=l.get_color(), mfc="none",
                          label="xdemFoam, " + lab)
        ax[0, c].axhline(1.5, color="k", lw=0.8, ls="-.", label="paper: +50 %")
        ax[0, c].set_title("%s: vertical velocity / bulk velocity (bulk height)" % name)
        ax[0, c].set_ylabel("$U_z / U_b$")
        ax[1, c].set_ylabel("voidage")
        ax[1, c].set_xlabel("distance of the cell centre from the nearest wall / D (corners excluded)")
        ax[0, c].legend(fontsize=7)
        ax[1, c].legend(fontsize=7)
    fig.savefig(os.path.join(OUT, "fig_wall_profile.png"), dpi=110)
    plt.close(fig)


def plot_balance(S, dirs):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5), constrained_layout=True)
    for s, d in zip(S, dirs):
        a = np.genfromtxt(os.path.join(d, "analysis", "planes.csv"), delimiter=",", names=True)
        ax[0].semilogy(a["z"], np.maximum(abs(a["relative_deviation"]), 1e-16), ".-", label=s["run"])
    ax[0].set_xlabel("z of the plane of faces (m)")
    ax[0].set_ylabel("|mass flux / inlet flux - 1|")
    ax[0].set_title("mass flux through every horizontal plane")
    ax[0].legend(fontsize=8)
    names = [s["run"] for s in S]
    x = np.arange(len(S))
    for k, (key, lab) in enumerate((("pressure_drop", "CFD"), ("pressure_drop_layers", "Ergun layers (lower bound)"),
                                     ("pressure_drop_columns", "Ergun columns (upper bound)"),
                                     ("pressure_drop_ergun_bulk", "Ergun, bulk porosity"),
                                     ("pressure_drop_ergun_bed", "Ergun, whole-bed porosity"))):
        ax[1].bar(x + (k - 2) * 0.16, [s[key] for s in S], 0.16, label=lab)
    ax[1].set_xticks(x)
    ax[1].set_xticklabels(names)
    ax[1].set_ylabel("pressure drop over the bed (Pa)")
    ax[1].legend(fontsize=8)
    fig.savefig(os.path.join(OUT, "fig_balance.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
