# SPDX-License-Identifier: GPL-3.0-or-later
"""Hot gas into a cold fixed bed of resolved particles (Biot number about 5): the
coupled run (xdemFoam energy on, LIGGGHTS fix xdem/conversion with intraparticle
conduction, fix xdem/couple heat_transfer) against an independent 1-D two-phase model
written here.  Used by tests/test_coupling_resolved_bed.py and scripts/verify-schumann --lambda-solid.

Reference model (constant properties, no axial conduction; u_s superficial velocity,
a = 6 (1 - eps) / d the particle surface per bed volume, R = d / 2):
    eps rho_g c_g (dT/dt + (u_s/eps) dT/dz) = alpha a (T_R - T),     T(0, t) = T_in
    rho_s c_s dT_s/dt = lambda / r^2 d/dr (r^2 dT_s/dr),              dT_s/dr(0) = 0
    lambda dT_s/dr (R) = alpha (T - T_R),                            T_R = T_s(R)
Method of lines on its own grids: gas on nodes z_i = i dz (second-order upwind, central
at the first node), each particle column on nodes r_j = j dr (second-order finite
differences, the flux condition through a ghost node), integrated by SciPy's BDF with the
exact (constant) sparse Jacobian.  The particle mean temperature is Simpson's
int T r^2 dr / int r^2 dr.  Nothing here comes from the code under test."""
import os

import numpy as np
from scipy import integrate, sparse

import schumann

# Schumann's bed (5 mm spheres, eps 0.5, alpha 100 W/(m^2 K), rho c 2e6 J/(m^3 K)) with the
# particle conductivity lowered to 0.05 W/(m K): Bi = alpha R / lambda = 5; the particles'
# conduction time R^2 rho c / lambda is 250 s.
DEFAULTS = dict(schumann.DEFAULTS, lam_s=0.05, particles="resolved", particle_cells=10, t_end=150.0)


def biot(p):
    return schumann.alpha_value(p) * 0.5 * p["d"] / p["lam_s"]


def reference(p, L, times, nz=200, nr=16, rtol=1e-8, alpha_z=None):
    """Reference solution on [0, L] (nr even): (z nodes, T_gas, T_surface, T_mean), each temperature
    array [len(times), nz + 1] in K at the nodes z_i = i L / nz.  alpha_z: alpha (W/(m^2 K))
    at each node instead of the uniform alpha of p."""
    eps, d, R = p["eps"], p["d"], 0.5 * p["d"]
    lam = p["lam_s"]
    alpha = np.full(nz + 1, schumann.alpha_value(p)) if alpha_z is None else np.asarray(alpha_z, float)
    a = 6.0 * (1.0 - eps) / d
    dz, dr = L / nz, R / nr
    ng = nz                      # gas unknowns at nodes 1..nz (node 0 is the inlet)
    m = nr + 1                   # particle nodes 0..nr at every z node 0..nz
    N = ng + (nz + 1) * m

    def P(i, j):                 # index of particle node j at z node i
        return ng + i * m + j

    rows, cols, vals = [], [], []
    b = np.zeros(N)              # the inlet's contribution (theta_in = 1)

    def add(r, c, v):
        rows.append(r)
        cols.append(c)
        vals.append(v)

    # gas: dtheta/dt = -(u_s/eps) D_z theta + k_g (theta_R - theta)
    u = p["u_s"] / eps
    kg = alpha * a / (eps * p["rho_g"] * p["cp_g"])   # per node
    for i in range(1, nz + 1):
        g = i - 1
        if i == 1:   # central: (theta_2 - theta_0) / (2 dz), theta_0 = 1
            add(g, g + 1, -u / (2 * dz))
            b[g] += u / (2 * dz)
        else:        # second-order upwind: (3 theta_i - 4 theta_{i-1} + theta_{i-2}) / (2 dz)
            add(g, g, -3 * u / (2 * dz))
            add(g, g - 1, 4 * u / (2 * dz))
            if i - 2 >= 1:
                add(g, g - 2, -u / (2 * dz))
            else:
                b[g] += -u / (2 * dz)
        add(g, g, -kg[i])
        add(g, P(i, nr), kg[i])
    # particles: dtheta/dt = D (theta'' + 2/r theta'), D = lambda / (rho c)
    D = lam / (p["rho_s"] * p["cp_s"])
    for i in range(nz + 1):
        h = alpha[i] / lam
        for j in range(m):
            r = P(i, j)
            if j == 0:   # 3 theta'' at the centre
                add(r, r, -6 * D / dr ** 2)
                add(r, P(i, 1), 6 * D / dr ** 2)
                continue
            rj = j * dr
            if j < nr:
                add(r, P(i, j - 1), D * (1 / dr ** 2 - 1 / (rj * dr)))
                add(r, r, -2 * D / dr ** 2)
                add(r, P(i, j + 1), D * (1 / dr ** 2 + 1 / (rj * dr)))
                continue
            # surface, ghost theta_{nr+1} = theta_{nr-1} + 2 dr h (theta_g - theta_nr)
            add(r, P(i, j - 1), 2 * D / dr ** 2)
            add(r, r, -2 * D / dr ** 2 - (2 * D / dr + 2 * D / R) * h)
            gas = (2 * D / dr + 2 * D / R) * h
            if i == 0:
                b[r] += gas
            else:
                add(r, i - 1, gas)
    A = sparse.csr_matrix((vals, (rows, cols)), shape=(N, N))
    sol = integrate.solve_ivp(lambda t, y: A @ y + b, (0.0, max(times)), np.zeros(N), method="BDF",
                              jac=A, t_eval=sorted(times), rtol=rtol, atol=1e-10)
    if not sol.success:
        raise RuntimeError("reference: " + sol.message)
    Y = sol.y.T                                   # [time, N]
    tg = np.hstack([np.ones((len(times), 1)), Y[:, :ng]])
    part = Y[:, ng:].reshape(len(times), nz + 1, m)
    # Simpson's rule of T r^2 (nr even), normalised by the same rule of r^2 (exact for a
    # uniform profile)
    w = (np.arange(m) * dr) ** 2 * np.where(np.arange(m) % 2 == 1, 4.0, 2.0)
    w[0] = 0.0
    w[-1] = R ** 2
    tmean = (part * w).sum(axis=2) / w.sum()
    span, T0 = p["T_in"] - p["T0"], p["T0"]
    z = np.arange(nz + 1) * dz
    return z, T0 + span * tg, T0 + span * part[:, :, -1], T0 + span * tmean


_reference_cache = {}


def cached_reference(p, L, times, nz, nr, alpha_z=None):
    """reference() once per physical set-up, bed length, output times and grid: the
    convergence runs share it."""
    phys = ("d", "eps", "u_s", "rho_g", "cp_g", "rho_s", "cp_s", "lam_s", "alpha", "kappa_g", "mu_g", "T0", "T_in")
    key = (tuple(p[k] for k in phys), L, tuple(times), nz, nr, None if alpha_z is None else tuple(alpha_z))
    if key not in _reference_cache:
        _reference_cache[key] = reference(p, L, times, nz=nz, nr=nr, alpha_z=alpha_z)
    return _reference_cache[key]


def richardson_reference(p, L, times, nz, nr, alpha_z=None):
    """The reference on nr and nr/2 shells extrapolated in dr, (4 f(nr) - f(nr/2)) / 3: the
    radial error dominates (second order, test_coupling_resolved_bed); left below 2e-5 of
    the span at nz = 400, nr = 32 (measured against nr = 128)."""
    z, g1, s1, m1 = cached_reference(p, L, times, nz, nr // 2, alpha_z)
    _, g2, s2, m2 = cached_reference(p, L, times, nz, nr, alpha_z)
    return (z,) + tuple((4 * b - a) / 3 for a, b in ((g1, g2), (s1, s2), (m1, m2)))


def run(work, overrides=None, name="resolved", ref=None):
    """One coupled run against the reference: largest errors (fraction of T_in - T0) of
    the gas (cells), particle surface and mean temperatures (layer means) over the output
    times, the rows z,t,T_gas,T_surface,T_mean (and the reference's), and the balances."""
    p = dict(DEFAULTS, **(overrides or {}))
    s = schumann.simulate(work, p, name)
    geo, Tg, Ts = s["geometry"], s["T_gas"], s["T_particles"]
    times = sorted(t for t in Ts if t > 0 and any(abs(t - tc) < 1e-6 * p["dt_fluid"] for tc in Tg))
    ref = ref or {}
    nz, nr = ref.get("nz", 400), ref.get("nr", 32)
    alpha_z = None
    if isinstance(p["alpha"], str):
        # A correlation: alpha is not uniform near the inlet (the first cells' gas velocity is
        # below u_s / eps, a momentum-side effect), so the reference takes each layer's alpha
        # as the particles had it (steady flow: the last output), piecewise constant over the
        # layer; those values are checked against the correlation per particle in the test.
        D = Ts[max(Ts)]
        layer = np.clip(np.round(D[:, 1] / geo["spacing"] - 0.5).astype(int), 0, p["layers"] - 1)
        a_layer = np.array([D[layer == j, 5].mean() for j in range(p["layers"])])
        zn = np.arange(nz + 1) * geo["L"] / nz
        alpha_z = a_layer[np.clip((zn / geo["spacing"]).astype(int), 0, p["layers"] - 1)]
    z, rg, rs, rm = richardson_reference(p, geo["L"], times, nz, nr, alpha_z)
    span = p["T_in"] - p["T0"]
    dzc = geo["L"] / p["cells"]
    zc = (np.arange(p["cells"]) + 0.5) * dzc
    zl = (np.arange(p["layers"]) + 0.5) * geo["spacing"]
    err = dict(gas=0.0, surface=0.0, mean=0.0)
    rows = []
    for k, t in enumerate(times):
        tc = min(Tg, key=lambda x: abs(x - t))
        gas = Tg[tc]
        D = Ts[t]
        layer = np.clip(np.round(D[:, 1] / geo["spacing"] - 0.5).astype(int), 0, p["layers"] - 1)
        surf = np.array([D[layer == j, 3].mean() for j in range(p["layers"])])
        mean = np.array([D[layer == j, 11].mean() for j in range(p["layers"])])
        # The cell value is the cell average of the gas: the reference is averaged over
        # the cell by the trapezoidal rule on its nodes (cell edges are nodes).
        per = nz // p["cells"]
        wts = np.ones(per + 1)
        wts[0] = wts[-1] = 0.5
        ref_cell = np.array([(rg[k, c * per:(c + 1) * per + 1] * wts).sum() / per for c in range(p["cells"])])
        ref_s, ref_m = np.interp(zl, z, rs[k]), np.interp(zl, z, rm[k])
        err["gas"] = max(err["gas"], float(np.abs(gas - ref_cell).max()) / span)
        err["surface"] = max(err["surface"], float(np.abs(surf - ref_s).max()) / span)
        err["mean"] = max(err["mean"], float(np.abs(mean - ref_m).max()) / span)
        cell_of_layer = np.minimum((zl / dzc).astype(int), p["cells"] - 1)
        for j in range(p["layers"]):
            c = cell_of_layer[j]
            rows.append((zl[j], t, gas[c], surf[j], mean[j], ref_cell[c], ref_s[j], ref_m[j]))
    return dict(params=p, geometry=geo, err_gas=err["gas"], err_surface=err["surface"], err_mean=err["mean"],
                rows=rows, times=times, reference=(z, rg, rs, rm), case=os.path.join(work, name), **s["balance"])
