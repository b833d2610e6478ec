#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Cross-check of particle conversion in YADE against LIGGGHTS on the same packings.

Two beds, each run by LIGGGHTS with its own case inputs and by YADE
(yade-thermo/conversion_scene.py: the engine xdem_engine.XdemConversion on the Python
module, keywords read from the same `fix xdem/conversion` line):

  heating    cases/packed-bed-heating, GAS=prescribed (in.gas-prescribed): inert beech
             spheres, a moving gas front, stock contact conduction (heat/gran/conduction
             contact_area overlap area_correction yes); in YADE the same law from YADE's
             overlaps through xdem.contact_conductance (overlap, constriction, area_scale pi,
             the overlap scaled by (E_dem / E_wood)^(2/3) as the stock area correction).
  pyrolysis  cases/packed-bed-pyrolysis-decoupled: drying and pyrolysis (Groenli), gas
             ramp, radiation; no contact conduction in that case.

LIGGGHTS fills and settles the bed (the case's in.fill), yade-thermo/in.export writes the
settled positions, radii, velocities and masses at 17 digits, YADE builds its scene from
them; both then run the frozen bed.  Compared: the mass-weighted bed-mean temperature
(LIGGGHTS f_xc[7]) and the bed mass (sum of rmass) at the LIGGGHTS thermo times.

Usage: scripts/compare_conversion_yade.py [--quick] [--out DIR] [--np N] [--no-plot]
Outputs in --out (default build/compare_conversion_yade): histories_<case>.csv,
summary.json, compare_conversion_yade.png; a table and a RESULT line on stdout."""
import argparse
import json
import math
import os
import shutil
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
from compare_conduction_yade import LAUNCHER, liggghts, run  # noqa: E402

YT = os.path.join(ROOT, "yade-thermo")
HEATING = os.path.join(ROOT, "cases", "packed-bed-heating")
PYRO = os.path.join(ROOT, "cases", "packed-bed-pyrolysis-decoupled")
sys.path.insert(0, HEATING)
from setup_cfd import read_params  # noqa: E402  (the case's own params.lig reader)
sys.path.insert(0, YT)
from conversion_scene import read_export  # noqa: E402


def thermo_table(log):
    """Rows of the last thermo block of a LIGGGHTS log as {column: array}."""
    lines = open(log).read().splitlines()
    start = max(k for k, l in enumerate(lines) if l.split()[:1] == ["Step"])
    names = lines[start].split()
    rows = []
    for l in lines[start + 1:]:
        w = l.split()
        if len(w) != len(names):
            break
        try:
            rows.append([float(x) for x in w])
        except ValueError:
            break
    a = np.array(rows)
    return {n: a[:, k] for k, n in enumerate(names)}


def liggghts_logged(script, work, log, nranks, **variables):
    """Run a LIGGGHTS input with its log kept (the thermo output); returns the wall time."""
    a = [LAUNCHER, "-in", script, "-log", log]
    for k, v in variables.items():
        a += ["-var", k, str(v)]
    if nranks > 1:
        a = ["mpirun", "-np", str(nranks)] + a
    return run(a, work, "LIGGGHTS")[1]


def yade_scene(work, inp, variables, gas, gas_params, contact, dt, every, steps, t0, tag="yade"):
    for name, obj in (("vars.json", variables), ("gas.json", gas_params), ("contact.json", contact)):
        if obj is not None:
            json.dump(obj, open(os.path.join(work, name), "w"))
    a = ["/usr/bin/python3", os.path.join(YT, "conversion_scene.py"), "--input", inp, "--vars", "vars.json",
         "--packing", "packing.dump", "--gas", gas, "--gas-params", "gas.json", "--dt", repr(dt), "--every",
         str(every), "--steps", str(steps), "--t0", repr(t0), "--out", tag + ".csv", "--particles-out",
         tag + "_particles.csv"]
    if contact is not None:
        a += ["--contact-json", "contact.json"]
    out, wall = run(a, work, "YADE scene")
    h = np.genfromtxt(os.path.join(work, tag + ".csv"), delimiter=",", names=True)
    parts = np.genfromtxt(os.path.join(work, tag + "_particles.csv"), delimiter=",", names=True)
    return h, parts, out.strip().splitlines()[-1], wall


def particle_differences(dump, step, parts, columns):
    """Max |YADE - LIGGGHTS| per particle at the end, {label: value}; columns maps a label to
    (dump column, YADE column).  The dump is LIGGGHTS' default %g output (6 digits); its last
    snapshot must be the last step."""
    last = int(open(dump).read().split("ITEM: TIMESTEP")[-1].split()[0])
    if last != step:
        sys.exit("%s: the last snapshot is step %d, not the last step %d" % (dump, last, step))
    d = read_export(dump)
    if not np.array_equal(d["id"], parts["id"]):
        sys.exit("%s: the particles of YADE and LIGGGHTS differ" % dump)
    # labels ending in _rel: relative to the LIGGGHTS value of each particle
    return {label: float(np.max(np.abs(parts[y] - d[c]) / (np.abs(d[c]) if label.endswith("_rel") else 1.0)))
            for label, (c, y) in columns.items()}


def compare(name, tl, Tl, loss_l, h, T0):
    """Agreement at the LIGGGHTS thermo times (YADE updates fall on them).  loss_l: the
    LIGGGHTS mass-loss history (the fix's cumulative released gas, f_xc[9]) or None; YADE's is
    its initial bed mass minus its bed mass (rmass is set to the core's mass only at the first
    update, so LIGGGHTS' own bed mass is compared from there on)."""
    ty = h["time"]
    k = np.array([int(np.argmin(np.abs(ty - t))) for t in tl])
    if np.max(np.abs(ty[k] - tl)) > 1e-6 * max(1.0, tl[-1]):
        sys.exit("%s: YADE update times do not fall on the LIGGGHTS thermo times" % name)
    Ty, my = h["mean_temperature"][k], h["mass"][k]
    rise = np.max(np.abs(Tl - T0))
    r = {"points": len(tl), "t_end": float(tl[-1]), "T_mean_end_liggghts": float(Tl[-1]),
         "T_mean_end_yade": float(Ty[-1]), "max_abs_dT": float(np.max(np.abs(Ty - Tl))),
         "max_dT_over_rise": float(np.max(np.abs(Ty - Tl)) / rise),
         "max_rel_dT": float(np.max(np.abs(Ty - Tl) / Tl))}
    loss_y = h["mass"][0] - my
    if loss_l is None:
        return r, (tl, Tl, Ty, np.zeros_like(tl), np.zeros_like(tl))
    r.update(mass_initial=float(h["mass"][0]), mass_loss_end_liggghts=float(loss_l[-1]),
             mass_loss_end_yade=float(loss_y[-1]),
             max_dloss_over_loss_end=float(np.max(np.abs(loss_y - loss_l)) / loss_l[-1]))
    return r, (tl, Tl, Ty, loss_l, loss_y)


def heating(out, np_, quick):
    work = os.path.join(out, "heating")
    os.makedirs(work, exist_ok=True)
    for f in ("in.fill", "in.heat", "in.gas-prescribed", "params.lig"):
        shutil.copy(os.path.join(HEATING, f), work)
    p = read_params(os.path.join(HEATING, "params.lig"))
    n = 250 if quick else int(p["nparticles"])
    t_heat = 160.0 if quick else p["t_heat"]  # a multiple of the dumps' 20 s
    steps = int(round(t_heat / p["dt_heat"]))
    every = int(p["every"])
    tw = {}
    _, tw["liggghts_fill"] = liggghts("in.fill", work, {"px": np_, "nparticles": n}, np_)
    liggghts(os.path.join(YT, "in.export"), work, {"px": 1, "restart": "packing.restart", "out": "packing.dump"})
    tw["liggghts_run"] = liggghts_logged("in.heat", work, "log.heat", np_, px=np_, nparticles=n, gas="prescribed",
                                         emissivity=0.0, t_heat=t_heat)
    th = thermo_table(os.path.join(work, "log.heat"))
    # The ${...} of the fix line: params.lig, in.heat's u_int, in.gas-prescribed's empty
    # radiation words (emissivity 0).
    variables = dict(p, u_int=p["u_super"] / p["eps_bed"], rad_kw="", rad_T="", emissivity=0.0)
    gas = {k: p[k] for k in ("T0", "T_in", "u_front", "L_front")}
    contact = {"contact_area": "overlap", "distance": "constriction", "area_scale": math.pi,
               "conductivity": p["k_s"], "overlap_ratio": (p["E_dem"] / p["E_wood"]) ** (2.0 / 3.0)}
    scene = (work, os.path.join(work, "in.gas-prescribed"), variables, "front", gas)
    h, parts, line, tw["yade_run"] = yade_scene(*scene, contact, p["dt_heat"], every, steps, 0.0)
    r, series = compare("heating", th["t"], th["Tmean"], None, h, p["T0"])
    cols = {"max_particle_dT_mean": ("f_xc[3]", "mean_temperature"),
            "max_particle_dT_surface": ("f_xc[1]", "surface_temperature")}
    last = int(th["Step"][-1])
    r.update(particle_differences(os.path.join(work, "dump.bed"), last, parts, cols))
    # The same YADE scene without contact conduction: how much the contacts matter per particle.
    _, parts0, _, _ = yade_scene(*scene, None, p["dt_heat"], every, steps, 0.0, tag="yade_no_contacts")
    r["no_contacts"] = particle_differences(os.path.join(work, "dump.bed"), last, parts0, cols)
    r.update(particles=n, yade=line, wall_s=tw)
    return r, series


def pyrolysis(out, np_, quick):
    work = os.path.join(out, "pyrolysis")
    os.makedirs(work, exist_ok=True)
    for f in ("in.fill", "in.pyrolysis"):
        shutil.copy(os.path.join(PYRO, f), work)
    steps = 5000 if quick else 25000
    tw = {}
    _, tw["liggghts_fill"] = liggghts("in.fill", work, {"px": np_}, np_)
    liggghts(os.path.join(YT, "in.export"), work, {"px": 1, "restart": "bed.restart", "out": "packing.dump"})
    tw["liggghts_run"] = liggghts_logged("in.pyrolysis", work, "log.pyrolysis", np_, px=np_, nsteps=steps)
    th = thermo_table(os.path.join(work, "log.pyrolysis"))
    h, parts, line, tw["yade_run"] = yade_scene(work, os.path.join(work, "in.pyrolysis"), {"px": np_}, "ramp", {},
                                                None, 0.1, 10, steps, float(th["Time"][0]))
    # thermo columns: LIGGGHTS prints c_msum, f_xc[7], f_xc[9] as msum, xc[7], xc[9]
    r, series = compare("pyrolysis", th["Time"], th["xc[7]"], th["xc[9]"], h, 300.0)
    after = th["Time"] > th["Time"][0]
    ty = h["time"]
    k = np.array([int(np.argmin(np.abs(ty - t))) for t in th["Time"][after]])
    r["max_rel_dmass_bed"] = float(np.max(np.abs(h["mass"][k] - th["msum"][after]) / th["msum"][after]))
    r.update(particle_differences(os.path.join(work, "dump.pyrolysis"), int(th["Step"][-1]), parts,
                                  {"max_particle_dT_surface": ("f_xc[1]", "surface_temperature"),
                                   "max_particle_dmass_rel": ("mass", "mass")}))
    r.update(particles=int(len(np.genfromtxt(os.path.join(work, "packing.dump"), skip_header=9))), yade=line,
             wall_s=tw)
    return r, series


def plot(series, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    tl, Tl, Ty, _, _ = series["heating"]
    ax[0].plot(tl, Tl, "k-", label="LIGGGHTS")
    ax[0].plot(tl, Ty, "r--", label="YADE + xdem")
    ax[0].set(xlabel="t (s)", ylabel="bed-mean T (K)", title="packed-bed heating (prescribed gas)")
    tl, Tl, Ty, ll, ly = series["pyrolysis"]
    ax[1].plot(tl, Tl, "k-", label="LIGGGHTS")
    ax[1].plot(tl, Ty, "r--", label="YADE + xdem")
    ax[1].set(xlabel="t (s)", ylabel="bed-mean T (K)", title="pyrolysis bed")
    ax[2].plot(tl, ll * 1e3, "k-", label="LIGGGHTS")
    ax[2].plot(tl, ly * 1e3, "r--", label="YADE + xdem")
    ax[2].set(xlabel="t (s)", ylabel="mass lost (g)", title="pyrolysis bed: mass loss")
    for a in ax:
        a.legend()
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def run_all(out, nranks, quick, with_plot):
    """Both beds in both engines; prints the table and the RESULT line, returns the summary."""
    if nranks < 1:
        sys.exit("--np = %d must be >= 1" % nranks)
    os.makedirs(out, exist_ok=True)
    t0 = time.time()
    summary, series = {"quick": quick, "np": nranks}, {}
    for name, fn in (("heating", heating), ("pyrolysis", pyrolysis)):
        summary[name], series[name] = fn(out, nranks, quick)
        tl, Tl, Ty, ll, ly = series[name]
        np.savetxt(os.path.join(out, "histories_%s.csv" % name), np.column_stack([tl, Tl, Ty, ll, ly]),
                   delimiter=",", header="time,T_mean_liggghts,T_mean_yade,mass_loss_liggghts,mass_loss_yade",
                   comments="")
    summary["wall_s"] = time.time() - t0
    json.dump(summary, open(os.path.join(out, "summary.json"), "w"), indent=1)
    if with_plot:
        plot(series, os.path.join(out, "compare_conversion_yade.png"))
    h, p = summary["heating"], summary["pyrolysis"]
    print("%-44s %14s %14s" % ("", "LIGGGHTS", "YADE + xdem"))
    print("%-44s %14.6f %14.6f" % ("heating: bed-mean T at %g s (K)" % h["t_end"], h["T_mean_end_liggghts"],
                                   h["T_mean_end_yade"]))
    print("%-44s %14.6f %14.6f" % ("pyrolysis: bed-mean T at %g s (K)" % p["t_end"], p["T_mean_end_liggghts"],
                                   p["T_mean_end_yade"]))
    print("%-44s %14.9g %14.9g" % ("pyrolysis: mass lost (kg)", p["mass_loss_end_liggghts"], p["mass_loss_end_yade"]))
    print("heating: max |dT| / rise %.3g; pyrolysis: max |dT| / rise %.3g, max |d loss| / loss %.3g" %
          (h["max_dT_over_rise"], p["max_dT_over_rise"], p["max_dloss_over_loss_end"]))
    print("per particle at the end: heating max |dT_mean| %.3g K (%.3g K if YADE had no contacts), pyrolysis "
          "max |dT_surface| %.3g K, max |dm|/m %.3g" % (h["max_particle_dT_mean"], h["no_contacts"]["max_particle_dT_mean"],
                                                      p["max_particle_dT_surface"], p["max_particle_dmass_rel"]))
    print("RESULT compare-conversion-yade heating_dT_over_rise=%.3g pyrolysis_dT_over_rise=%.3g "
          "pyrolysis_dloss_over_loss=%.3g wall=%.0fs" % (h["max_dT_over_rise"], p["max_dT_over_rise"],
                                                        p["max_dloss_over_loss_end"], summary["wall_s"]))

    return summary


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="250-sphere heating bed over 160 s, pyrolysis over 500 s")
    ap.add_argument("--out", default=os.path.join(os.environ.get("XDEM_BUILD", os.path.join(ROOT, "build")),
                                                  "compare_conversion_yade"))
    ap.add_argument("--np", type=int, default=2, help="LIGGGHTS MPI ranks")
    ap.add_argument("--no-plot", action="store_true")
    args = ap.parse_args()
    if not os.access(LAUNCHER, os.X_OK):
        sys.exit("%s not found: build first (scripts/bootstrap)" % LAUNCHER)
    run_all(args.out, args.np, args.quick, not args.no_plot)


if __name__ == "__main__":
    main()
