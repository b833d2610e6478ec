# SPDX-License-Identifier: GPL-3.0-or-later
"""A liquid-fluidised bed in a 1-D column: 1 mm glass spheres in water, fluidised by a
uniform inflow, Di Felice drag, CFD cells one column wide (1 x 1 x nz), periodic in x and y
for the particles.  Used by scripts/bench_fluidisation.py and
tests/test_coupling_liquid_fluidisation.py.

References written here, independent of the code under test:
* Richardson & Zaki (1954): U / U_t = eps^n, with the exponent of Rowe (1987),
  "A convenient empirical equation for estimation of the Richardson-Zaki exponent",
  Chem. Eng. Sci. 42, 2795: (4.7 - n) / (n - 2.35) = 0.175 Re_t^(3/4), i.e.
  n = (4.7 + 0.41125 Re_t^0.75) / (1 + 0.175 Re_t^0.75), Re_t = rho U_t d / mu, and
  U_t the single-sphere terminal velocity with Schiller & Naumann's drag curve.
* the homogeneous bed of the drag law itself (Di Felice 1994, evaluated here): in
  model A the drag on each particle balances eps times its buoyant weight
  (xdemFoam.md), F_d(eps, U) = eps V_p (rho_p - rho) g; its root eps is what a
  perfectly homogeneous coupled bed converges to, and its distance to Richardson-Zaki is
  the law's own bias, not an error of the coupling."""
import math
import os

import numpy as np

import xdem_cases as xc

G = 9.81
# Glass in water; 2000 spheres in a 10 mm x 10 mm column 80 mm tall (2 mm cells); DEM step
# 1e-5 s (Hertz contact time of the default material at 1 cm/s impact ~3e-4 s, so the
# fluid step of every = 10 is a third of it); U chosen so that Richardson-Zaki gives
# eps = 0.65.
DEFAULTS = dict(d=1e-3, rho_p=2500.0, rho=1000.0, mu=1e-3, n=2000, width=0.010, height=0.080, cells=40, cells_xy=1,
                dt=1e-5, every=10, eps_rz=0.65, eps0=0.65, t_end=0.8, t_avg=0.3, dump_dt=0.005, seed=1,
                couple_keywords="", cfd_extra=None, timeout=60)


def terminal_velocity(p):
    return xc.schiller_naumann_terminal_velocity(p["d"], p["rho_p"], p["rho"], p["mu"])


def rowe_exponent(re_t):
    r = 0.175 * re_t ** 0.75
    return (4.7 + 2.35 * r) / (1.0 + r)


def richardson_zaki(p):
    """(eps for the inflow U, U, U_t, n): the inflow is chosen from eps_rz."""
    ut = terminal_velocity(p)
    n = rowe_exponent(p["rho"] * ut * p["d"] / p["mu"])
    u = ut * p["eps_rz"] ** n
    return p["eps_rz"], u, ut, n


def di_felice_force(d, eps, u_s, rho, mu):
    """Di Felice (1994) drag on one sphere at superficial slip u_s (model A's drag law)."""
    re = rho * u_s * d / mu
    cd = (0.63 + 4.8 / math.sqrt(re)) ** 2
    chi = 3.7 - 0.65 * math.exp(-(1.5 - math.log10(re)) ** 2 / 2.0)
    return cd * rho * math.pi * d * d / 8.0 * u_s * u_s * eps ** (-chi)


def di_felice_homogeneous_voidage(p, u):
    """Root of F_d(eps, U) = eps V_p (rho_p - rho) g (bisection; F_d / eps falls with eps)."""
    vp = math.pi / 6.0 * p["d"] ** 3
    f = lambda e: di_felice_force(p["d"], e, u, p["rho"], p["mu"]) - e * vp * (p["rho_p"] - p["rho"]) * G
    lo, hi = 0.3, 0.999
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if f(mid) > 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def initial_particles(p):
    """A jittered lattice at voidage eps0 (the Richardson-Zaki voidage by default: the bed
    starts near its equilibrium), periodic in x and y."""
    rng = np.random.default_rng(p["seed"])
    nxy = int(round(p["width"] / (1.1 * p["d"])))
    s = p["width"] / nxy
    vp = math.pi / 6.0 * p["d"] ** 3
    sz = nxy * nxy * vp / (p["width"] ** 2 * (1.0 - p["eps0"]))
    if min(s, sz) <= 1.02 * p["d"]:
        raise ValueError("width %g m: lattice spacing %g x %g m too tight for the voidage" % (p["width"], s, sz))
    jitter = 0.45 * (min(s, sz) - p["d"])
    rows = []
    for k in range(p["n"]):
        layer, r = divmod(k, nxy * nxy)
        i, j = divmod(r, nxy)
        x, y, z = (i + 0.5) * s, (j + 0.5) * s, 0.5 * p["d"] + 0.2 * p["d"] + layer * sz
        x, y, z = np.array([x, y, z]) + rng.uniform(-jitter, jitter, 3)
        rows.append((k + 1, x, y, z, p["d"], p["rho_p"]))
    return np.array(rows)


def write_case(case, p):
    _, u, _, _ = richardson_zaki(p)
    W, H = p["width"], p["height"]
    dtf = p["dt"] * p["every"]
    steps = int(round(p["t_end"] / p["dt"]))
    steps -= steps % p["every"]
    dump_every = int(round(p["dump_dt"] / p["dt"]))
    cfd = dict(size=(W, W, H), cells=(p["cells_xy"], p["cells_xy"], p["cells"]), U_in=u, rho=p["rho"], mu=p["mu"], dt=dtf,
               end_time=steps * p["dt"] + 2 * dtf, timeout=p["timeout"], **(p["cfd_extra"] or {}))
    dem = dict(every=p["every"], dt=p["dt"], steps=steps, move=True, drag="di_felice", timeout=p["timeout"],
               thermo_every=p["every"] * max(1, 1000 // p["every"]), couple_keywords=p["couple_keywords"])
    xc.write_coupled_case(case, cfd, ((0, W), (0, W), (0, H)), initial_particles(p), dem, skin=0.25 * p["d"])
    with open(os.path.join(case, "dem", "in.dem")) as f:
        text = f.read()
    # positions only: the voidage is measured from them
    text = text.replace("run %d" % steps, "dump zd all custom %d zpos.txt id z\ndump_modify zd sort id\nrun %d"
                        % (dump_every, steps))
    with open(os.path.join(case, "dem", "in.dem"), "w") as f:
        f.write(text)
    return u


def read_positions(path):
    """[(step, z of every particle sorted by id)] from the dump."""
    out, lines = [], open(path).read().split("ITEM: TIMESTEP\n")[1:]
    for block in lines:
        ls = block.splitlines()
        step = int(ls[0])
        i = next(k for k, l in enumerate(ls) if l.startswith("ITEM: ATOMS"))
        z = np.array([float(l.split()[1]) for l in ls[i + 1:] if l.strip()])
        out.append((step, z))
    return out


def bed_voidage(z, p):
    """Voidage of the whole bed from its height H = 2 <z> (exact for a homogeneous bed
    between the distributor and a flat top; robust against the voidage waves a 1-D column
    develops, which make any fixed slab fluctuate): 1 - N V_p / (A H)."""
    return 1.0 - len(z) * math.pi / 6.0 * p["d"] ** 3 / (p["width"] ** 2 * 2.0 * float(np.mean(z)))


def slab_voidage(z, p):
    """Voidage of the middle half of the bed: bed height H = 2 <z> (a homogeneous bed),
    solid volume between 0.25 H and 0.75 H from the exact sphere-slab volumes."""
    H = 2.0 * float(np.mean(z))
    a, b = 0.25 * H, 0.75 * H
    r = 0.5 * p["d"]
    solid = sum(xc.sphere_slab_volume(r, zc, a, b) for zc in z if a - r < zc < b + r)
    return 1.0 - solid / (p["width"] ** 2 * (b - a))


def analyse(case, p):
    """Time-averaged voidage over the last t_avg (of the bed height, and of the middle
    slab), the summed pressure-gradient force's
    statistics over the same window (relative to the bed's buoyant weight), the momentum
    balance."""
    dem = os.path.join(case, "dem")
    pos = read_positions(os.path.join(dem, "zpos.txt"))
    t_end = pos[-1][0] * p["dt"]
    late = [z for s, z in pos if s * p["dt"] >= t_end - p["t_avg"] - 1e-12]
    eps = [bed_voidage(z, p) for z in late]
    eps_mid = [slab_voidage(z, p) for z in late]
    m = xc.read_momentum_dem(dem)
    t = m[:, 1]
    win = t >= t_end - p["t_avg"] - 1e-12
    fp = m[win, 7]
    vp = math.pi / 6.0 * p["d"] ** 3
    weight = p["n"] * vp * (p["rho_p"] - p["rho"]) * G
    x = fp - fp.mean()
    lag1 = float(np.sum(x[1:] * x[:-1]) / np.sum(x * x)) if np.sum(x * x) > 0 else 0.0
    f, s, imbalance, nsteps = xc.momentum_balance(case)
    return dict(eps=float(np.mean(eps)), eps_std=float(np.std(eps)), eps_mid=float(np.mean(eps_mid)), fp_mean=float(fp.mean() / weight),
                fp_std=float(fp.std() / weight), fp_lag1=lag1, imbalance=imbalance, steps=nsteps,
                eps_series=np.array(eps), fp_series=fp / weight, t_series=t[win])
