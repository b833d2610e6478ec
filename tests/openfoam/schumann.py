# SPDX-License-Identifier: GPL-3.0-or-later
"""Schumann (1929) / Anzelius (1926): hot gas entering a cold fixed bed of lumped
particles (constant properties, no conduction in either phase).  The exact solution,
the coupled case (xdemFoam + LIGGGHTS with fix xdem/couple heat_transfer) and the
comparison; used by scripts/verify-schumann and tests/test_coupling_schumann.py.

Model (per bed volume, u_s the superficial velocity, a = 6 (1 - eps) / d):
    eps rho_g c_g (dT/dt + (u_s/eps) dT/dz) = alpha a (T_s - T)
    (1 - eps) rho_s c_s dT_s/dt             = alpha a (T - T_s)
With xi = alpha a z / (rho_g c_g u_s), eta = alpha a (t - eps z / u_s) / ((1 - eps) rho_s c_s)
and theta = (T - T0) / (T_in - T0) it becomes
    d theta_g / d xi = theta_s - theta_g,   d theta_s / d eta = theta_g - theta_s,
    theta_g(0, eta) = 1,  theta_s(xi, 0) = 0,  theta = 0 for eta < 0,
whose solution (Anzelius 1926; Schumann 1929, J. Franklin Inst. 208, 405; in the form
of Goldstein's J function, Goldstein 1953, Proc. R. Soc. A 219, 151) is
    theta_g = 1 - int_0^xi exp(-s - eta) I0(2 sqrt(s eta)) ds
    theta_s = theta_g - exp(-xi - eta) I0(2 sqrt(xi eta)).
The gas hold-up term is exact in these variables (the front travels at u_s / eps)."""
import math
import os

import numpy as np
from scipy import integrate, special

import xdem_cases as xc

# Default physical set-up of scripts/verify-schumann (SI): 5 mm spheres, eps 0.5, in a
# 0.2 m bed; constant alpha 100 W/(m^2 K): xi at the outlet 12, solid time scale 16.7 s.
DEFAULTS = dict(d=0.005, eps=0.5, layers=40, nxy=2, u_s=1.0, rho_g=1.0, cp_g=1000.0, mu_g=1.8e-5,
                kappa_g=0.0, rho_s=2500.0, cp_s=800.0, alpha=100.0, T0=300.0, T_in=600.0, t_end=150.0,
                dt_fluid=0.25, every=10, cells=40, outputs=6, scheme="Gauss linearUpwind grad(T)",
                cfd_ranks=1, dem_ranks=1)


def theta(xi, eta):
    """(theta_g, theta_s) of the Schumann problem at xi >= 0 and eta (arrays broadcast)."""
    xi, eta = np.broadcast_arrays(np.asarray(xi, float), np.asarray(eta, float))
    tg, ts = np.zeros(xi.shape), np.zeros(xi.shape)
    for k in np.ndindex(xi.shape):
        x, e = xi[k], eta[k]
        if e < 0:
            continue
        # exp(-s - e) I0(2 sqrt(s e)) = i0e(2 sqrt(s e)) exp(-(sqrt s - sqrt e)^2): no overflow
        f = lambda s: special.i0e(2.0 * math.sqrt(s * e)) * math.exp(-(math.sqrt(s) - math.sqrt(e)) ** 2)
        pts = [e] if 0 < e < x else None
        val, _ = integrate.quad(f, 0.0, x, points=pts, epsabs=1e-13, epsrel=1e-12, limit=400)
        tg[k] = 1.0 - val
        ts[k] = tg[k] - special.i0e(2.0 * math.sqrt(x * e)) * math.exp(-(math.sqrt(x) - math.sqrt(e)) ** 2)
    return tg, ts


def alpha_value(p, eps=None, slip=None):
    """alpha (W/(m^2 K)) of the run: the number given, or the correlation at the voidage
    eps and interstitial slip speed (default: the bed's, u_s / eps), written here from
    the publications."""
    a = p["alpha"]
    if not isinstance(a, str):
        return float(a)
    eps = p["eps"] if eps is None else eps
    slip = p["u_s"] / eps if slip is None else slip
    d = p["d"]
    pr = p["mu_g"] * p["cp_g"] / p["kappa_g"]
    re_i = p["rho_g"] * slip * d / p["mu_g"]
    if a == "gunn":   # Gunn 1978, eq. 22, Re on the superficial velocity
        re = eps * re_i
        nu = ((7 - 10 * eps + 5 * eps ** 2) * (1 + 0.7 * re ** 0.2 * pr ** (1 / 3))
              + (1.33 - 2.4 * eps + 1.2 * eps ** 2) * re ** 0.7 * pr ** (1 / 3))
    elif a == "wakao_kaguei":   # Wakao, Kaguei & Funazkri 1979: Nu = 2 + 1.1 Re^0.6 Pr^1/3, Re superficial
        nu = 2 + 1.1 * (eps * re_i) ** 0.6 * pr ** (1 / 3)
    elif a == "ranz_marshall":   # Ranz & Marshall 1952 x Gnielinski's bed factor (paper eq. 19-21)
        nu = (1 + 1.5 * (1 - eps)) * (2 + 0.6 * re_i ** 0.5 * pr ** (1 / 3))
    else:
        raise ValueError("alpha: a number, 'gunn', 'wakao_kaguei' or 'ranz_marshall', not %r" % a)
    return nu * p["kappa_g"] / d


def orders(e):
    """Convergence orders between consecutive errors of a series halving its parameter."""
    return [math.log(e[k] / e[k + 1], 2) for k in range(len(e) - 1)]


def differences(runs, ref, cols, span):
    """Largest |difference| of each run's rows (z, t, temperatures...) to the rows ref in the
    columns cols, as a fraction of span (the (z, t) columns must agree), and their orders."""
    ref = np.asarray(ref)
    e = []
    for rows in runs:
        rows = np.asarray(rows)
        np.testing.assert_allclose(rows[:, :2], ref[:, :2], rtol=1e-12)   # same (z, t)
        e.append(float(np.abs(rows[:, cols] - ref[:, cols]).max()) / span)
    return e, orders(e)


def spacing(p):
    """Cubic lattice spacing giving the voidage eps (particles do not touch for eps > 1 - pi/6)."""
    s = p["d"] * (math.pi / (6.0 * (1.0 - p["eps"]))) ** (1.0 / 3.0)
    if s < p["d"] * (1 + 1e-9):
        raise ValueError("eps = %g is below the touching cubic lattice (%.4f)" % (p["eps"], 1 - math.pi / 6))
    return s


def exact(p, z, t):
    """Exact (T_gas, T_solid) in K at heights z and times t."""
    a = 6.0 * (1.0 - p["eps"]) / p["d"]
    ha = alpha_value(p) * a
    xi = ha * np.asarray(z) / (p["rho_g"] * p["cp_g"] * p["u_s"])
    eta = ha * (np.asarray(t) - p["eps"] * np.asarray(z) / p["u_s"]) / ((1 - p["eps"]) * p["rho_s"] * p["cp_s"])
    tg, ts = theta(xi, eta)
    span = p["T_in"] - p["T0"]
    return p["T0"] + span * tg, p["T0"] + span * ts


def write_case(case, p):
    s = spacing(p)
    W, L = p["nxy"] * s, p["layers"] * s
    if p["layers"] % p["cells"]:
        raise ValueError("cells (%d) must divide layers (%d): each cell holds whole layers" % (p["cells"], p["layers"]))
    dt_f = p["dt_fluid"]
    n_steps = int(round(p["t_end"] / dt_f))
    out_every = max(1, n_steps // p["outputs"])
    rows, k = [], 1
    for j in range(p["layers"]):
        for iy in range(p["nxy"]):
            for ix in range(p["nxy"]):
                rows.append((k, (ix + 0.5) * s, (iy + 0.5) * s, (j + 0.5) * s, p["d"], p["rho_s"]))
                k += 1
    P = np.array(rows)
    # A constant-property gas (hConst, const transport); with molar_mass an ideal gas at
    # p0 = 101325 Pa, rho from the gas temperature.  The mass flux G = rho(T_in) u_s is
    # what Schumann's xi needs (run() sets rho_g to rho(T_in)).
    energy = dict(T0=p["T0"], T_in=p["T_in"], cp=p["cp_g"], kappa=p["kappa_g"], scheme=p["scheme"],
                  molar_mass=p.get("molar_mass"))
    transport = None
    # The bed fills the column from the inlet: inflow at the bed's voidage (interstitial
    # velocity), so the cell velocities are u_s / eps right from the first cell.
    cfd = dict(size=(W, W, L), cells=(1, 1, p["cells"]), U_in=p["u_s"] / p["eps"], inlet_voidage=p["eps"], dt=dt_f, end_time=(n_steps + 2) * dt_f,
               write_interval=out_every, rho=p["rho_g"], mu=p["mu_g"], gravity=(0.0, 0.0, 0.0),
               voidage_model="centre", min_voidage=0.05, timeout=p.get("timeout", 120), energy=energy,
               decomposition=(1, 1, p["cfd_ranks"]), transport=transport)
    if isinstance(p["alpha"], str):
        heat = "heat_transfer %s" % p["alpha"]
    else:
        heat = "heat_transfer constant heat_transfer_coefficient %.17g" % p["alpha"]
    dt_dem = dt_f / p["every"]
    kind = p.get("particles", "lumped")
    mean_T = ""
    if kind in ("conversion", "resolved"):
        # fix xdem/conversion particles without their own convection: the coupled heat
        # reaches them through heatFlux (couple_heat_flux).  "conversion": isothermal
        # (lumped always); "resolved": radial conduction on particle_cells shells, the
        # conductivity lam_s (lumped never), updated every particle_every DEM steps
        # (default 1; Temp = surface).
        if kind == "conversion":
            shells = "conductivity 1.0 lumped always"
        else:
            shells = "conductivity %.17g lumped never cells %d every %d" % (p["lam_s"], p["particle_cells"],
                                                                          p.get("particle_every", 1))
            mean_T = " f_xc[3]"
        heat_fix = ["fix xc all xdem/conversion initial_temperature %.17g specific_heat %.17g %s "
                    "gas_temperature %.17g heat_transfer_coefficient 0 couple_heat_flux yes"
                    % (p["T0"], p["cp_s"], shells, p["T0"])]
    else:   # stock lumped particles: heat/gran/conduction's Temp (no contacts: no conduction)
        heat_fix = ["fix ftco all property/global thermalConductivity peratomtype 1.0",
                    "fix ftca all property/global thermalCapacity peratomtype %.17g" % p["cp_s"],
                    "fix hc all heat/gran/conduction initial_temperature %.17g" % p["T0"]]
    extra = "\n".join(heat_fix + [
        "dump dT all custom %d temp.txt id z mass f_Temp[0] f_cpl[12] f_cpl[13] f_cpl[14] f_cpl[7] f_cpl[8] "
        "f_cpl[9] f_cpl[10]%s" % (out_every * p["every"], mean_T),
        'dump_modify dT sort id format "%d' + ' %.17g' * (11 if mean_T else 10) + '"'])
    dem = dict(every=p["every"], dt=dt_dem, steps=n_steps * p["every"], move=False, gravity=False,
               bottom_wall=False, sample="average", timeout=p.get("timeout", 120), couple_keywords=heat, extra_fix=extra,
               thermo_every=out_every * p["every"], processors=(1, 1, p["dem_ranks"]))
    xc.write_coupled_case(case, cfd, ((0, W), (0, W), (0, L)), P, dem, skin=0.1 * p["d"])
    return dict(spacing=s, W=W, L=L, n_steps=n_steps, out_every=out_every, particles=len(P))


def read_cfd_T(cfd, nz):
    """{time: T of the cells (bottom to top)} from the written time directories."""
    out = {}
    for name in os.listdir(cfd):
        try:
            t = float(name)
        except ValueError:
            continue
        path = os.path.join(cfd, name, "T")
        if t == 0 or not os.path.isfile(path):
            continue
        text = open(path).read()
        i = text.index("internalField")
        head = text[i:i + 200]
        if "nonuniform" not in head.split("\n")[0]:
            out[t] = np.full(nz, float(head.split("uniform")[1].split(";")[0]))
            continue
        body = text[i:].split("(", 1)[1].split(")", 1)[0]
        out[t] = np.array([float(v) for v in body.split()])
    return out


def read_dem_T(dem, dt_dem):
    """{time: rows (id z mass Temp Q alpha Tg eps ux uy uz [T_mean])} from the DEM dump
    (time from the step): fix xdem/couple's heat (W), alpha (W/(m^2 K)), gas temperature,
    voidage and gas velocity at the particle; resolved particles add their mean temperature."""
    out = {}
    for block in open(os.path.join(dem, "temp.txt")).read().split("ITEM: TIMESTEP")[1:]:
        lines = block.strip().splitlines()
        step = int(lines[0])
        i = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
        out[step * dt_dem] = np.array([[float(x) for x in l.split()] for l in lines[i + 1:]])
    return out


def simulate(work, p, name):
    """Write and run one coupled bed case with the parameters p: {geometry, T_gas (read_cfd_T),
    T_particles (read_dem_T), balance (energy_balance)}."""
    case = os.path.join(work, name)
    geo = write_case(case, p)
    xc.run_case(case, cfd_ranks=p["cfd_ranks"], dem_ranks=p["dem_ranks"], timeout=120, wall_timeout=3600)
    cfd, dem = os.path.join(case, "cfd"), os.path.join(case, "dem")
    if p["cfd_ranks"] > 1:
        import subprocess
        subprocess.run(["reconstructPar", "-newTimes"], cwd=cfd, env=dict(xc.mpi_env(), WM_PROJECT_DIR="/usr/share/openfoam"),
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    Ts = read_dem_T(dem, p["dt_fluid"] / p["every"])
    return dict(geometry=geo, T_gas=read_cfd_T(cfd, p["cells"]), T_particles=Ts,
                balance=energy_balance(case, p, Ts))


def run(work, overrides=None, name="schumann"):
    """Run one coupled Schumann case; returns the comparison and balances."""
    p = dict(DEFAULTS, **(overrides or {}))
    if p.get("molar_mass"):
        p["rho_g"] = 101325.0 * p["molar_mass"] / (8.314462618 * p["T_in"])
    s = simulate(work, p, name)
    geo, Tg, Ts = s["geometry"], s["T_gas"], s["T_particles"]
    dz = geo["L"] / p["cells"]
    zc = (np.arange(p["cells"]) + 0.5) * dz
    span = p["T_in"] - p["T0"]
    rows, err_g, err_s = [], 0.0, 0.0
    for t in sorted(Ts):
        if t <= 0:
            continue
        # the CFD time directory of the same instant (the fluid step ending at t)
        tc = min(Tg, key=lambda x: abs(x - t)) if Tg else None
        if tc is None or abs(tc - t) > 1e-6 * p["dt_fluid"]:
            continue
        eg, _ = exact(p, zc, t)
        err_g = max(err_g, float(np.abs(Tg[tc] - eg).max()) / span)
        D = Ts[t]
        zl = (np.arange(p["layers"]) + 0.5) * geo["spacing"]
        layer = np.clip(np.round(D[:, 1] / geo["spacing"] - 0.5).astype(int), 0, p["layers"] - 1)
        Tl = np.array([D[layer == j, 3].mean() for j in range(p["layers"])])
        _, es = exact(p, zl, t)
        err_s = max(err_s, float(np.abs(Tl - es).max()) / span)
        cell_of_layer = (zl / dz).astype(int)
        for j in range(p["layers"]):
            rows.append((zl[j], t, Tg[tc][cell_of_layer[j]], Tl[j]))
    return dict(params=p, geometry=geo, err_gas=err_g, err_solid=err_s, rows=rows, **s["balance"])


def energy_balance(case, p, Ts):
    """Gas/particle views of the exchanged heat per coupling step and the total energy
    balance particles + gas + boundary over the DEM run."""
    E = np.loadtxt(os.path.join(case, "cfd", "postProcessing", "xdemCoupling", "0", "energy.dat"), ndmin=2)
    M = xc.read_momentum_dem(os.path.join(case, "dem"))
    n = min(len(E), len(M))
    cells, parts, dem_heat = E[:n, 6], E[:n, 7], M[:n, 10]
    scale = max(np.abs(cells).max(), 1e-300)
    views = float(max(np.abs(cells - dem_heat).max(), np.abs(parts - dem_heat).max()) / scale)
    gas_residual = float(np.abs(E[:n, 9]).max() / scale)
    # DEM run: coupling steps 0 .. K-1 were applied in full (the last coupling's heat
    # belongs to a fluid step past the end of the DEM run).
    K = int(round(p["t_end"] / p["dt_fluid"]))
    dt = p["dt_fluid"]
    t_last = max(Ts)
    D0, D1 = Ts[min(Ts)], Ts[t_last]
    if abs(t_last - K * dt) > 1e-9 * dt or min(Ts) != 0:
        raise RuntimeError("DEM dump lacks the first or the last step")
    T = 11 if D1.shape[1] > 11 else 3   # the mean temperature of resolved particles, else Temp
    dE_particles = float(np.sum(D1[:, 2] * p["cp_s"] * (D1[:, T] - D0[:, T])))
    dH_gas = E[K - 1, 3] - E[0, 2]
    boundary = float(np.sum(E[:K, 4] - E[:K, 5]) * dt)
    heat = float(np.sum(dem_heat[:K]) * dt)
    total = dE_particles + dH_gas + boundary
    return dict(views=views, gas_residual=gas_residual, steps=n, dE_particles=dE_particles, heat=heat,
                dH_gas=dH_gas, boundary=boundary, balance=abs(total) / max(abs(dE_particles), 1e-300),
                particles_vs_heat=abs(dE_particles - heat) / max(abs(heat), 1e-300))
