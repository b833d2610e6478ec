#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Post-processing of the packed-bed-heating case (run by Allrun; needs numpy, matplotlib).

Reads params.lig, log.heat (thermo), dump.probe (particles near the axis, every 1 s) and
dump.bed (whole bed, every 20 s) and, for the coupled variant (GAS=cfd), coupling.dat (fix
xdem/couple per coupling step) and the gas fields and heat balance of cfd/; writes
  fig_histories.png  surface / centre / mean temperature of four particles at different heights
  fig_profiles.png   bed temperature (surface and centre, layer means) vs height at several times
  fig_energy.png     internal-energy change vs cumulative exchanged energy, and the residual
  results.txt, results.json  the key numbers (also printed)
Usage: /usr/bin/python3 plot.py [case directory]"""
import json
import math
import os
import re
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from setup_cfd import read_params  # noqa: E402  (params.lig, one reader for both scripts)

CASE = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__)))


def path(name):
    return os.path.join(CASE, name)


def read_log_overrides(fname, p):
    """Values actually used by LIGGGHTS: the log echoes the fix line after substitution;
    only emissivity can be overridden by Allrun (RADIATION=1)."""
    m = None
    for line in open(fname, errors="replace"):
        if "xdem/conversion" in line and "${" not in line:
            m = re.search(r"emissivity\s+(\S+)", line)
            if m is None:
                p["emissivity"] = 0.0
            else:
                p["emissivity"] = float(m.group(1))
    return p


def read_thermo(fname):
    """Thermo table of the heating run: {column: array}."""
    header, rows = None, []
    for line in open(fname, errors="replace"):
        parts = line.split()
        if parts[:1] == ["Step"]:
            header, rows = parts, []
            continue
        if header is None:
            continue
        if line.startswith("Loop time"):
            break
        if len(parts) == len(header) and re.match(r"^\d+$", parts[0]):
            rows.append([float(x) for x in parts])
    if not rows:
        raise SystemExit("plot.py: no thermo table in %s" % fname)
    a = np.array(rows)
    return {k: a[:, i] for i, k in enumerate(header)}


def read_dump(fname):
    """All snapshots of a 'dump custom' text file: list of (step, {column: array sorted by id})."""
    snaps = []
    with open(fname) as f:
        lines = f.read().splitlines()
    i = 0
    while i < len(lines):
        if not lines[i].startswith("ITEM: TIMESTEP"):
            i += 1
            continue
        step = int(lines[i + 1])
        n = int(lines[i + 3])
        cols = lines[i + 8].split()[2:]
        data = np.array([l.split() for l in lines[i + 9:i + 9 + n]], dtype=float).reshape(n, len(cols))
        data = data[np.argsort(data[:, 0])]
        snaps.append((step, {c: data[:, k] for k, c in enumerate(cols)}))
        i += 9 + n
    if not snaps:
        raise SystemExit("plot.py: no snapshot in %s" % fname)
    return snaps


def gas_column(d):
    """Dump column of the gas temperature at the particle: the prescribed formula (v_Tg) or
    xdemFoam's cells (fix xdem/couple, f_cpl[14])."""
    return "f_cpl[14]" if "f_cpl[14]" in d else "v_Tg"


def read_cfd_gas(p):
    """{time: horizontal mean of the CFD gas temperature per cell layer (bottom to top)}
    from cfd/<time>/T (blockMesh order: x fastest, then y, then z)."""
    nx = int(round(2 * p["half_x"] / p["cfd_dx"]))
    ny = int(round(2 * p["half_y"] / p["cfd_dx"]))
    nz = int(round(p["cfd_top"] / p["cfd_dz"]))
    out = {}
    for name in os.listdir(path("cfd")):
        try:
            t = float(name)
        except ValueError:
            continue
        f = os.path.join(path("cfd"), name, "T")
        if not os.path.isfile(f):
            continue
        text = open(f).read()
        i = text.index("internalField")
        line = text[i:text.index("\n", i)]
        if "nonuniform" not in line:
            out[t] = np.full(nz, float(line.split("uniform")[1].split(";")[0]))
            continue
        body = text[i:].split("(", 1)[1].split(")", 1)[0]
        out[t] = np.array(body.split(), dtype=float).reshape(nz, ny, nx).mean(axis=(1, 2))
    return out, (np.arange(nz) + 0.5) * p["cfd_dz"]


def coupled_heat(p, t_thermo):
    """Heat the gas gave the bed, from coupling.dat (total W per coupling step, last column):
    cumulative J at the thermo times (coupling step k's heat is applied over the fluid step
    after it), and the gas-side checks from cfd/postProcessing/xdemCoupling/0/energy.dat:
    largest difference of the gas and particle views of the heat (relative) and the largest
    relative residual of the gas energy balance."""
    M = np.loadtxt(path("coupling.dat"), ndmin=2)
    dt_f = p["every"] * p["dt_heat"]
    q = M[:, -1]
    cum = np.concatenate([[0.0], np.cumsum(q) * dt_f])
    k = np.clip(np.round(t_thermo / dt_f).astype(int), 0, len(q))
    res = {"Q_gas_J": cum[k]}
    f = os.path.join(path("cfd"), "postProcessing", "xdemCoupling", "0", "energy.dat")
    E = np.loadtxt(f, ndmin=2)
    names = ("step", "time", "Hgas_old", "Hgas_new", "advectedOut", "conductedIn", "heatToParticles_cells",
             "heatToParticles_particles", "releasedEnthalpy", "residual", "reactionHeat")
    header = [w.split("(")[0] for w in open(f).readline().split()]
    col = {name: i for i, name in enumerate(w for w in header if w in names)}   # columns by name
    n = min(len(E), len(q))
    scale = max(float(np.abs(q[:n]).max()), 1e-300)
    res["views"] = float(max(np.abs(E[:n, col["heatToParticles_cells"]] - q[:n]).max(),
                             np.abs(E[:n, col["heatToParticles_particles"]] - q[:n]).max()) / scale)
    res["gas_residual"] = float(np.abs(E[:n, col["residual"]]).max() / scale)
    # gas: enthalpy change + net outflow = heat it gave (J over the run's applied steps)
    K = len(k) and int(k[-1])
    res["gas_enthalpy_change_J"] = float(E[K - 1, col["Hgas_new"]] - E[0, col["Hgas_old"]]) if K > 0 else 0.0
    res["gas_net_outflow_J"] = float(np.sum(E[:K, col["advectedOut"]] - E[:K, col["conductedIn"]]) * dt_f)
    return res


def gas_temperature(p, z, t):
    """The prescribed profile of in.heat (keep the two in step)."""
    zf = p["u_front"] * t
    dT = p["T_in"] - p["T0"]
    return p["T0"] + dT * np.where(z <= zf, 1.0, np.exp(-np.abs(z - zf) / p["L_front"]))


def design_numbers(p):
    """Hand formulas of the README, from params.lig: alpha, Bi, front speed and width."""
    d = 2.0 * p["radius"]
    u_int = p["u_super"] / p["eps_bed"]
    Re = p["rho_g"] * u_int * d / p["mu_g"]
    Nu = 2.0 + 0.6 * math.sqrt(Re) * p["Pr_g"] ** (1.0 / 3.0)
    f = 1.0 + 1.5 * (1.0 - p["eps_bed"])
    alpha = f * Nu * p["k_g"] / d
    a_v = 6.0 * (1.0 - p["eps_bed"]) / d
    G = p["rho_g"] * p["u_super"] * p["cp_g"]
    return {
        "Re": Re, "Nu": Nu, "packed_bed_factor": f, "alpha_W_m2K": alpha,
        "Biot": alpha * p["radius"] / p["k_s"],
        "diffusion_time_R2_over_a_s": p["radius"] ** 2 * p["rho_s"] * p["cp_s"] / p["k_s"],
        "lumped_time_rho_c_R_over_3alpha_s": p["rho_s"] * p["cp_s"] * p["radius"] / (3.0 * alpha),
        "front_speed_m_s": G / ((1.0 - p["eps_bed"]) * p["rho_s"] * p["cp_s"]),
        "front_length_m": G / (alpha * a_v),
    }


def crossing_time(t, T, level):
    """First time T(t) reaches level (linear interpolation), nan if never."""
    k = np.nonzero(T >= level)[0]
    if len(k) == 0:
        return float("nan")
    k = k[0]
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (level - T[k - 1]) * (t[k] - t[k - 1]) / (T[k] - T[k - 1]))


def main():
    p = read_params(path("params.lig"))
    read_log_overrides(path("log.heat"), p)
    design = design_numbers(p)
    th = read_thermo(path("log.heat"))
    probe = read_dump(path("dump.probe"))
    bed = read_dump(path("dump.bed"))
    coupled = gas_column(probe[0][1]) == "f_cpl[14]"
    gcol = gas_column(probe[0][1])
    step0 = th["Step"][0]
    dt = p["dt_heat"]
    R = p["radius"]
    T0, Tin = p["T0"], p["T_in"]
    Tmid = 0.5 * (T0 + Tin)

    last = bed[-1][1]
    n_particles = len(last["id"])
    H = float(last["z"].max() + R)          # bed height (top of the highest sphere)
    # voidage of the interior (two diameters from the walls, bottom and top): solid volume of
    # the spheres centred there over the volume; boundary layers cancel on average
    m = 4 * R
    inner = ((np.abs(last["x"]) < p["half_x"] - m) & (np.abs(last["y"]) < p["half_y"] - m)
             & (last["z"] > m) & (last["z"] < H - m))
    voidage = 1.0 - inner.sum() * 4.0 / 3.0 * math.pi * R ** 3 / (
        (2 * p["half_x"] - 2 * m) * (2 * p["half_y"] - 2 * m) * (H - 2 * m))

    # ---- (a) histories of four probe particles at different heights --------------------
    tp = np.array([(s - step0) * dt for s, _ in probe])
    z0 = probe[0][1]["z"]
    ids0 = probe[0][1]["id"]
    rr = np.hypot(probe[0][1]["x"], probe[0][1]["y"])
    picks = []
    for frac in (0.1, 0.35, 0.6, 0.85):
        score = np.abs(z0 - frac * H) + 0.3 * rr   # near the target height, then near the axis
        for k in np.argsort(score):
            if ids0[k] not in [q[0] for q in picks]:
                picks.append((ids0[k], z0[k]))
                break
    hist = {}
    for pid, _ in picks:
        rows = []
        for _, d in probe:
            k = np.searchsorted(d["id"], pid)
            rows.append([d["f_xc[1]"][k], d["f_xc[2]"][k], d["f_xc[3]"][k], d[gcol][k], d["f_xc[4]"][k]])
        hist[pid] = np.array(rows)

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.8), gridspec_kw={"width_ratios": [1.6, 1]})
    colors = plt.cm.viridis(np.linspace(0.0, 0.85, len(picks)))
    lag_rows = []
    for (pid, z), c in zip(picks, colors):
        h = hist[pid]
        lab = "z = %.0f mm" % (1e3 * z)
        ax1.plot(tp, h[:, 3], color=c, lw=1.0, alpha=0.9, ls=(0, (1, 1.5)))
        ax1.plot(tp, h[:, 0], color=c, lw=1.8, label=lab + ": surface")
        ax1.plot(tp, h[:, 2], color=c, lw=1.2, ls="-.")
        ax1.plot(tp, h[:, 1], color=c, lw=1.8, ls="--")
        ax2.plot(tp, h[:, 0] - h[:, 1], color=c, lw=1.8, label=lab)
        ts, tc, tm = (crossing_time(tp, h[:, j], Tmid) for j in (0, 1, 2))
        kmax = int(np.argmax(h[:, 0] - h[:, 1]))
        lag_rows.append({"id": int(pid), "z_m": float(z), "t_surface_mid_s": ts, "t_mean_mid_s": tm,
                         "t_centre_mid_s": tc, "centre_lag_s": tc - ts,
                         "max_surface_minus_centre_K": float(h[kmax, 0] - h[kmax, 1]),
                         "at_time_s": float(tp[kmax])})
    ax1.plot([], [], color="k", lw=1.8, label="surface $T_R$")
    ax1.plot([], [], color="k", lw=1.2, ls="-.", label="mean $\\bar T$")
    ax1.plot([], [], color="k", lw=1.8, ls="--", label="centre $T_c$")
    ax1.plot([], [], color="k", lw=1.0, ls=(0, (1, 1.5)), label="gas $T_g$ at the particle")
    h1, l1 = ax1.get_legend_handles_labels()
    ax1.legend(h1, [l.replace(": surface", "") for l in l1], fontsize=8, loc="lower right", ncol=2)
    ax1.axhline(Tmid, color="0.7", lw=0.6)
    ax1.set_xlabel("time t (s)")
    ax1.set_ylabel("temperature (K)")
    ax1.set_title("Particles at four heights (near the axis)")
    ax1.set_xlim(0, tp[-1])
    ax1.grid(alpha=0.3)
    ax2.set_xlabel("time t (s)")
    ax2.set_ylabel("$T_R - T_c$ (K)")
    ax2.set_title("Surface minus centre temperature")
    ax2.set_xlim(0, tp[-1])
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8)
    fig.suptitle("Packed bed of %d wood spheres (R = %.0f mm, Bi = %.1f): resolved particles lag their surface"
                 % (n_particles, 1e3 * R, design["Biot"]), fontsize=11)
    fig.tight_layout()
    fig.savefig(path("fig_histories.png"), dpi=110)
    plt.close(fig)

    # ---- (b) profiles over height at several times ----------------------------------------
    tb = np.array([(s - step0) * dt for s, _ in bed])
    want = [t for t in (0, 60, 180, 300, 420, 540, 660, 780, 900) if t <= tb[-1] + 1e-9]
    nb = max(1, int(round(H / (2 * R))))
    edges = np.linspace(0.0, H, nb + 1)
    zc = 0.5 * (edges[1:] + edges[:-1])
    zfine = np.linspace(0.0, H, 300)
    if coupled:
        cfd_T, cfd_z = read_cfd_gas(p)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12.5, 5.5), sharey=True)
    colors = plt.cm.plasma(np.linspace(0.0, 0.85, len(want)))
    profile_rows = []
    for t, c in zip(want, colors):
        k = int(np.argmin(np.abs(tb - t)))
        d = bed[k][1]
        ib = np.clip(np.digitize(d["z"], edges) - 1, 0, nb - 1)
        Ts = np.array([d["f_xc[1]"][ib == j].mean() for j in range(nb)])
        Tc = np.array([d["f_xc[2]"][ib == j].mean() for j in range(nb)])
        for ax, T in ((ax1, Ts), (ax2, Tc)):
            ax.plot(T, 1e3 * zc, "o-", color=c, ms=3.5, lw=1.5, label="t = %.0f s" % tb[k])
            if not coupled:
                ax.plot(gas_temperature(p, zfine, tb[k]), 1e3 * zfine, color=c, lw=0.8, ls=":")
                continue
            tc = min(cfd_T, key=lambda x: abs(x - tb[k])) if cfd_T else None
            if tc is not None and abs(tc - tb[k]) < 1e-6:
                ax.plot(cfd_T[tc], 1e3 * cfd_z, color=c, lw=0.9, ls=":")
        profile_rows.append({"t_s": float(tb[k]), "z_m": zc.tolist(), "T_surface_K": Ts.tolist(),
                             "T_centre_K": Tc.tolist()})
    for ax, what in ((ax1, "surface temperature $T_R$"), (ax2, "centre temperature")):
        ax.set_xlabel("layer mean of the %s (K)" % what)
        ax.set_xlim(T0 - 20, Tin + 20)
        ax.grid(alpha=0.3)
    ax2.plot([], [], color="k", lw=0.8, ls=":",
             label="gas $T_g$ (xdemFoam, layer mean)" if coupled else "gas $T_g(z, t)$ (prescribed)")
    ax1.set_ylabel("height z (mm)")
    ax1.set_ylim(0, 1e3 * H)
    h2, l2 = ax2.get_legend_handles_labels()
    fig.legend(h2, l2, fontsize=9, loc="center right")
    ax1.set_title("Particle surfaces")
    ax2.set_title("Particle centres")
    fig.suptitle("Bed temperature vs height (layers one diameter thick); dotted: gas", fontsize=11)
    fig.tight_layout(rect=(0, 0, 0.84, 1))
    fig.savefig(path("fig_profiles.png"), dpi=110)
    plt.close(fig)

    # ---- (c) energy balance -----------------------------------------------------------------
    t = th["t"]
    dE = th["E"] - th["E"][0]
    Q = th["Qconv"] + th["Qrad"] + th["Qcond"] + th["Qsrc"]
    resid = dE - Q
    # With the CFD gas its heat arrives through heatFlux (Qcond = contacts + gas): split it.
    gas = coupled_heat(p, t) if coupled else None
    Qcontact = th["Qcond"] - gas["Q_gas_J"] if coupled else th["Qcond"]
    scale = float(np.max(np.abs(Q)))
    closure = float(np.max(np.abs(resid)) / scale)
    mass = n_particles * p["rho_s"] * 4.0 / 3.0 * math.pi * R ** 3
    E_full = mass * p["cp_s"] * (Tin - T0)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    ax1.plot(t, 1e-3 * dE, color="C0", lw=3.5, alpha=0.5, label="internal energy change $E(t) - E(0)$")
    ax1.plot(t, 1e-3 * Q, color="k", lw=1.2, ls="--",
             label="cumulative exchange $Q_{conv} + Q_{rad} + Q_{cond} + Q_{src}$")
    if coupled:
        ax1.plot(t, 1e-3 * gas["Q_gas_J"], color="C1", lw=1.0, ls=":", label="of which from the CFD gas (fix xdem/couple)")
    else:
        ax1.plot(t, 1e-3 * th["Qconv"], color="C1", lw=1.0, ls=":", label="of which convection $Q_{conv}$")
    if np.max(np.abs(th["Qrad"])) > 0:
        ax1.plot(t, 1e-3 * th["Qrad"], color="C3", lw=1.0, label="of which radiation $Q_{rad}$")
    ax1.axhline(1e-3 * E_full, color="0.6", lw=0.8, ls="-.", label="$m c_p (T_{in} - T_0)$ (bed at 800 K)")
    ax1.set_ylabel("energy (kJ)")
    ax1.legend(fontsize=8, loc="lower right")
    ax1.grid(alpha=0.3)
    ax1.set_title("Energy balance of the bed (contact conduction: net %.1e J, internal)" % Qcontact[-1],
                  fontsize=10)
    ax2.plot(t, resid / scale, color="C2", lw=1.2, label="$(\\Delta E - \\sum Q) / \\max|\\sum Q|$")
    ax2.set_xlabel("time t (s)")
    ax2.set_ylabel("relative residual")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8)
    ax2.ticklabel_format(axis="y", style="sci", scilimits=(0, 0))
    ax2.set_title("closure: max |residual| = %.2e of the exchanged energy" % closure, fontsize=10)
    ax2.set_xlim(0, t[-1])
    fig.tight_layout()
    fig.savefig(path("fig_energy.png"), dpi=110)
    plt.close(fig)

    # ---- numbers -----------------------------------------------------------------------------
    # whole bed: largest surface-centre difference, contact vs convective power, alpha check
    dmax, dmax_t, pc_sum, pv_sum, alpha_s = 0.0, 0.0, 0.0, 0.0, []
    for (s, d), tt in zip(bed, tb):
        diff = d["f_xc[1]"] - d["f_xc[2]"]
        if diff.max() > dmax:
            dmax, dmax_t = float(diff.max()), float(tt)
        if tt > 0:
            if coupled:   # heatFlux = contacts + the gas: fix xdem/couple's heat (W) and alpha per particle
                pc_sum += np.abs(d["f_xc[6]"] - d["f_cpl[12]"]).sum()
                pv_sum += np.abs(d["f_cpl[12]"]).sum()
                alpha_s.extend(d["f_cpl[13]"])
                continue
            pc_sum += np.abs(d["f_xc[6]"]).sum()
            pv_sum += np.abs(d["f_xc[4]"]).sum()
            drive = d[gcol] - d["f_xc[1]"]
            ok = np.abs(drive) > 20.0
            alpha_s.extend(d["f_xc[4]"][ok] / (4 * math.pi * d["radius"][ok] ** 2 * drive[ok]))
    timing = {}
    if os.path.exists(path("log.timing")):
        for line in open(path("log.timing")):
            parts = line.split()
            if len(parts) == 3:
                timing[parts[0]] = float(parts[2])
                timing["ranks"] = int(parts[1])
    res = {
        "particles": n_particles, "bed_height_m": H, "bed_voidage_measured": voidage,
        "emissivity": p["emissivity"], "design": design,
        "alpha_from_fix_median_W_m2K": float(np.median(alpha_s)) if alpha_s else float("nan"),
        "energy_closure_relative": closure, "energy_residual_max_J": float(np.max(np.abs(resid))),
        "exchanged_energy_J": scale, "bed_energy_fraction_of_full_heating": float(dE[-1] / E_full),
        "gas": "cfd" if coupled else "prescribed",
        "Q_conduction_net_J": float(Qcontact[-1]), "Q_radiation_J": float(th["Qrad"][-1]),
        "contact_over_convective_power": float(pc_sum / pv_sum) if pv_sum > 0 else float("nan"),
        "max_surface_minus_centre_K": dmax, "max_surface_minus_centre_time_s": dmax_t,
        "mass_mean_T_final_K": float(th["Tmean"][-1]), "particles_tracked": lag_rows,
        "heating_time_s": float(t[-1]), "wall_time_s": timing,
    }
    if coupled:
        res["cfd"] = {"heat_views_relative": gas["views"], "gas_energy_residual_relative": gas["gas_residual"],
                      "gas_enthalpy_change_J": gas["gas_enthalpy_change_J"], "gas_net_outflow_J": gas["gas_net_outflow_J"],
                      "heat_to_bed_J": float(gas["Q_gas_J"][-1])}
        # whole system: bed + gas + what the gas carried out = 0 (the inlet enthalpy is the source)
        res["cfd"]["system_balance_relative"] = float(abs(dE[-1] + gas["gas_enthalpy_change_J"] + gas["gas_net_outflow_J"])
                                                      / max(abs(dE[-1]), 1e-300))
    with open(path("results.json"), "w") as f:
        json.dump(res, f, indent=1)
    out = []
    out.append("packed-bed-heating results (gas: %s)" % ("xdemFoam, two-way heat" if coupled else "prescribed"))
    out.append("  particles %d, bed height %.1f mm, bed voidage %.3f (interior, measured), emissivity %g"
               % (n_particles, 1e3 * H, voidage, p["emissivity"]))
    out.append("  Re %.0f, Nu %.2f, f %.2f, alpha %.1f W/(m2 K) (fix: median %.1f), Bi %.2f"
               % (design["Re"], design["Nu"], design["packed_bed_factor"], design["alpha_W_m2K"],
                  res["alpha_from_fix_median_W_m2K"], design["Biot"]))
    out.append("  front speed %.3e m/s (params %.3e), front length %.2e m (params %.2e)"
               % (design["front_speed_m_s"], p["u_front"], design["front_length_m"], p["L_front"]))
    out.append("  ENERGY CLOSURE: max|dE - sum Q| / max|sum Q| = %.2e  (%.2e J of %.4e J)"
               % (closure, res["energy_residual_max_J"], scale))
    out.append("  bed energy after %.0f s: %.1f %% of full heating to %.0f K; mass-mean T %.1f K"
               % (t[-1], 100 * res["bed_energy_fraction_of_full_heating"], Tin, th["Tmean"][-1]))
    out.append("  contact conduction: net %.1e J; |contact power| / |convective power| = %.1e"
               % (res["Q_conduction_net_J"], res["contact_over_convective_power"]))
    if coupled:
        c = res["cfd"]
        out.append("  CFD gas: heat to the bed %.4e J; gas and particle views of the heat differ by %.1e (relative);"
                   " gas energy residual %.1e; bed + gas + outflow balance %.1e (relative)"
                   % (c["heat_to_bed_J"], c["heat_views_relative"], c["gas_energy_residual_relative"],
                      c["system_balance_relative"]))
    out.append("  largest surface - centre difference in the bed: %.1f K (t = %.0f s)" % (dmax, dmax_t))
    out.append("  tracked particles: time to reach %.0f K (surface / mean / centre) and centre lag" % Tmid)
    for r in lag_rows:
        out.append("    id %4d z = %5.1f mm: %6.1f / %6.1f / %6.1f s, lag %5.1f s, max T_R - T_c %5.1f K at %4.0f s"
                   % (r["id"], 1e3 * r["z_m"], r["t_surface_mid_s"], r["t_mean_mid_s"], r["t_centre_mid_s"],
                      r["centre_lag_s"], r["max_surface_minus_centre_K"], r["at_time_s"]))
    if timing:
        out.append("  wall time (s, %d rank(s)): %s" % (timing.get("ranks", 0), ", ".join(
            "%s %.1f" % (k, v) for k, v in timing.items() if k != "ranks")))
    text = "\n".join(out)
    print(text)
    with open(path("results.txt"), "w") as f:
        f.write(text + "\n")


if __name__ == "__main__":
    main()
