#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Analysis of one packed-bed flow run (README.md): reads the last xdemFoam fields of
RUN/cfd and the packing, writes RUN/analysis/{summary.json, sections.csv,
wall_profile.csv, planes.csv, sections.png}.

    ./analyse.py RUN_DIR [RUN_DIR ...]

What it measures, from the CFD fields: the vertical interstitial gas velocity U_z in two
horizontal sections (lower and upper bed), normalised by the bulk velocity U_b (mean U_z
of the cells >= 2 D from every wall over the bulk height, 2 D above the floor to 2 D below
the bed top); U_z against the distance from the wall and in the corners; the mass flux
through every horizontal plane of faces; the pressure drop over the bed.

The independent check uses only the packing's exact cell voidage (scripts/porosity.py,
sphere-box geometry, not xdemFoam's voidage model) and Ergun's equation evaluated here:
* per cell, the interstitial velocity the cell's voidage implies under the bed's mean
  pressure gradient (Ergun inverted for the superficial velocity, divided by epsilon);
* the pressure drop of parallel, non-communicating columns of cells (each column's Ergun
  resistance summed over its layers, the column fluxes adding up to the inlet flux);
* Ergun's pressure drop of a uniform bed at the bulk porosity.
"""
import json
import math
import os
import re
import sys

import numpy as np

CASE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.environ.get("XDEM_ROOT") or os.path.dirname(os.path.dirname(CASE))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import porosity  # noqa: E402

G_ACC = 9.81


# ------------------------------------------------------------------ OpenFOAM ascii files

def _list_after(text, start):
    """The values of 'N ( ... )' (or 'uniform v') following position start."""
    m = re.compile(r"\s*(uniform|nonuniform)\s+").match(text, start)
    if not m:
        raise ValueError("no value at %d" % start)
    if m.group(1) == "uniform":
        v = text[m.end():text.index(";", m.end())].strip()
        return ("uniform", np.array([float(x) for x in v.strip("()").split()]))
    m2 = re.compile(r"List<(\w+)>\s*(\d+)\s*\(").match(text, m.end())
    n = int(m2.group(2))
    body = text[m2.end():text.index("\n)", m2.end())]
    vals = np.array(body.replace("(", " ").replace(")", " ").split(), dtype=float)
    return ("list", vals.reshape(n, -1) if m2.group(1) == "vector" else vals)


def read_field(path):
    """internalField (array) and {patch: ('uniform'|'list', values)} of a volume or surface field."""
    text = open(path).read()
    i = text.index("internalField") + len("internalField")
    kind, internal = _list_after(text, i)
    patches = {}
    b = text.index("boundaryField")
    for m in re.finditer(r"\n    (\w+)\s*\n    \{(.*?)\n    \}", text[b:], re.S):
        v = re.search(r"\bvalue\b", m.group(2))
        if v:
            patches[m.group(1)] = _list_after(m.group(2), v.end())
    return internal, patches


def read_label_list(path):
    text = open(path).read()
    m = re.search(r"\n(\d+)\s*\n\(", text[text.index("}") + 1:])
    start = text.index("}") + 1 + m.end()
    return np.array(text[start:text.index(")", start)].split(), dtype=np.int64)


def time_dirs(cfd):
    out = []
    for name in os.listdir(cfd):
        try:
            t = float(name)
        except ValueError:
            continue
        if t > 0 and os.path.isfile(os.path.join(cfd, name, "U")):
            out.append((t, name))
    return sorted(out)


# ------------------------------------------------------------------ Ergun (superficial U)

def ergun_coefficients(eps, d, rho, mu):
    """-dp/dz = A U + B U^2 (Ergun 1952, superficial velocity U); A = B = 0 in empty cells
    (eps = 1; cut at 1 against the round-off of the solid volume)."""
    eps = np.minimum(np.asarray(eps, dtype=float), 1.0)
    return 150.0 * (1 - eps) ** 2 * mu / (eps ** 3 * d * d), 1.75 * (1 - eps) * rho / (eps ** 3 * d)


def ergun_gradient(U, eps, d, rho, mu):
    A, B = ergun_coefficients(eps, d, rho, mu)
    return A * U + B * U * U


def ergun_superficial_velocity(G, eps, d, rho, mu):
    """Ergun inverted: the superficial velocity a bed of voidage eps carries under the
    frictional pressure gradient G (Pa/m); the positive root of B U^2 + A U - G = 0.
    NaN where the cell holds no solid (Ergun gives no resistance there: a cell smaller
    than a pore, possible at D/2)."""
    A, B = ergun_coefficients(eps, d, rho, mu)
    den = A + np.sqrt(A * A + 4.0 * B * G)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, 2.0 * G / np.where(den > 0, den, 1.0), np.nan)


def parallel_columns_pressure_drop(eps_cols, dz, U_mean, d, rho, mu):
    """Pressure drop of parallel columns (axis 0: layers of thickness dz[k]) of equal
    cross-section sharing one pressure drop, their fluxes adding up to U_mean: each
    column's drop sum_k dz_k (A_k U + B_k U^2) inverted for U by bisection on the drop."""
    A, B = ergun_coefficients(eps_cols, d, rho, mu)
    a, b = (dz[:, None] * A).sum(axis=0), (dz[:, None] * B).sum(axis=0)

    def mean_flux(dp):
        return (2.0 * dp / (a + np.sqrt(a * a + 4.0 * b * dp))).mean()

    return _bisect(mean_flux, U_mean)


def parallel_layers_pressure_drop(eps_layers, dz, U_mean, d, rho, mu):
    """Pressure drop of layers in series, each of uniform pressure (infinite lateral
    conductance), the cells of a layer in parallel carrying U_mean together."""
    dp = 0.0
    for k in range(eps_layers.shape[0]):
        A, B = ergun_coefficients(eps_layers[k], d, rho, mu)
        if (A == 0).all():
            continue   # an empty layer (plenum, freeboard): no resistance
        dp += dz[k] * _bisect(lambda G: np.nan_to_num(ergun_superficial_velocity(G, eps_layers[k], d, rho, mu),
                                                      nan=np.inf).mean(), U_mean)
    return dp


def _bisect(flux, U_mean):
    """The pressure drop (or gradient) at which the increasing function flux reaches U_mean."""
    lo, hi = 0.0, 1.0
    while flux(hi) < U_mean:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if flux(mid) < U_mean else (lo, mid)
    return 0.5 * (lo + hi)


def box_voidage(pk, W, z0, z1, h, D):
    """Exact voidage of the box of width D (the averaging volume Ergun's law needs; at
    least one particle) centred on each cell of size h = D/m (m integer), cut to the
    domain [0, W]^2 x [z0, z1]: sums of an exact sub-grid of h/2, shape (nz, ny, nx)."""
    m = int(round(D / h))
    if m < 1 or abs(m * h - D) > 1e-9 * D:
        sys.exit("analyse.py: the cell %g m must be D/m (D = %g m, m = 1, 2, ...)" % (h, D))
    nx, nz = int(round(W / h)), int(round((z1 - z0) / h))
    sub = porosity.grid_solid(pk, np.linspace(0, W, 2 * nx + 1), np.linspace(0, W, 2 * nx + 1),
                              np.linspace(z0, z1, 2 * nz + 1))
    c = np.zeros(tuple(n + 1 for n in sub.shape))
    c[1:, 1:, 1:] = sub.cumsum(0).cumsum(1).cumsum(2)

    def span(n):   # sub-cell index range [lo, hi) of each cell's box, cut to the domain
        i = np.arange(n)
        return np.clip(2 * i + 1 - m, 0, 2 * n), np.clip(2 * i + 1 + m, 0, 2 * n)

    (xl, xh), (zl, zh) = span(nx), span(nz)
    K0, J0, I0 = np.meshgrid(zl, xl, xl, indexing="ij")
    K1, J1, I1 = np.meshgrid(zh, xh, xh, indexing="ij")
    solid = (c[K1, J1, I1] - c[K0, J1, I1] - c[K1, J0, I1] - c[K1, J1, I0]
             + c[K0, J0, I1] + c[K0, J1, I0] + c[K1, J0, I0] - c[K0, J0, I0])
    vol = (K1 - K0) * (J1 - J0) * (I1 - I0) * (0.5 * h) ** 3
    return 1.0 - solid / vol


# ------------------------------------------------------------------ one run

def analyse(run_dir, plot=True):
    p = json.load(open(os.path.join(run_dir, "run.json")))
    cfd = os.path.join(run_dir, "cfd")
    out = os.path.join(run_dir, "analysis")
    os.makedirs(out, exist_ok=True)
    W, h = p["width"], p["cell"]
    nx, ny, nz = p["cells"]
    rho, mu, Us = p["rho"], p["mu"], p["superficial_velocity"]
    pk = porosity.read_packing(p["packing"])
    D = porosity.reference_diameter(pk)
    box = [0.0, W, 0.0, W, 0.0, pk.box[5]]
    H = porosity.bed_height(pk, box, D)
    xs = np.linspace(0.0, W, nx + 1)
    zs = np.linspace(-p["plenum_height"], p["domain_top"], nz + 1)
    xc, zc = 0.5 * (xs[1:] + xs[:-1]), 0.5 * (zs[1:] + zs[:-1])
    cellvol = h ** 3
    eps_exact = 1.0 - porosity.grid_solid(pk, xs, xs, zs) / cellvol     # (nz, ny, nx)
    eps_check = box_voidage(pk, W, zs[0], zs[-1], h, D)                  # = eps_exact for h = D

    times = time_dirs(cfd)
    if not times:
        sys.exit("analyse.py: no results in %s" % cfd)
    t_end, name_end = times[-1]
    prev = [tn for tn in times if tn[0] <= t_end - p["steady_window"] + 1e-9]
    U, _ = read_field(os.path.join(cfd, name_end, "U"))
    eps_cfd, _ = read_field(os.path.join(cfd, name_end, "voidage"))
    pr, _ = read_field(os.path.join(cfd, name_end, "p"))
    phi, phi_b = read_field(os.path.join(cfd, name_end, "phi"))
    if len(eps_cfd) != nx * ny * nz:
        sys.exit("analyse.py: %s has %d cells, run.json says %d" % (cfd, len(eps_cfd), nx * ny * nz))
    # single-block blockMesh: cell index i + nx (j + ny k)
    Uz = U[:, 2].reshape(nz, ny, nx)
    eps_cfd = eps_cfd.reshape(nz, ny, nx)
    pr = pr.reshape(nz, ny, nx)
    U_prev = read_field(os.path.join(cfd, prev[-1][1], "U"))[0][:, 2].reshape(nz, ny, nx) if prev else None
    p_prev = read_field(os.path.join(cfd, prev[-1][1], "p"))[0].reshape(nz, ny, nx) if prev else None

    # regions: distance of cell centres from the walls, in particle diameters
    I, J = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    dxw = np.minimum(xc[I], W - xc[I])
    dyw = np.minimum(xc[J], W - xc[J])
    dwall = np.minimum(dxw, dyw)
    corner = (dxw < D) & (dyw < D)
    wall = (dwall < D) & ~corner
    bulk_xy = dwall >= 2 * D
    layers_bulk = (zc > 2 * D) & (zc < H - 2 * D)
    bulk = layers_bulk[:, None, None] & bulk_xy[None]
    Ub = float(Uz[bulk].mean())
    eps_b_cells = float(eps_exact[bulk].mean())

    # mean frictional pressure gradient over the bulk layers (layer means, line fit)
    pl = pr[layers_bulk].mean(axis=(1, 2))
    G = -float(np.polyfit(zc[layers_bulk], pl, 1)[0]) - rho * G_ACC
    # local velocity each cell's voidage implies (independent of the CFD voidage model)
    u_ergun = ergun_superficial_velocity(G, eps_check, D, rho, mu) / eps_check
    Ub_ergun = float(np.nanmean(u_ergun[bulk]))
    empty_cells = int(np.isnan(u_ergun[layers_bulk]).sum())   # left out of the Ergun means

    def region_mean(a, mask2d):
        return float(np.nanmean(a[layers_bulk][:, mask2d]))

    regions = {}
    for name, mask in (("corner", corner), ("wall", wall), ("first_cell_row", (dwall < h) & ~corner),
                       ("bulk", bulk_xy)):
        if not mask.any():
            continue
        regions[name] = dict(
            cfd_velocity_excess=region_mean(Uz, mask) / Ub - 1.0,
            cfd_flux_excess=region_mean(Uz * eps_cfd, mask) / float((Uz * eps_cfd)[bulk].mean()) - 1.0,
            ergun_velocity_excess=region_mean(u_ergun, mask) / Ub_ergun - 1.0,
            voidage_exact=region_mean(eps_exact, mask), voidage_check=region_mean(eps_check, mask),
            voidage_cfd=region_mean(eps_cfd, mask),
            cells=int(mask.sum()))

    # wall profile: rings of cells at equal distance from the nearest wall
    ring = np.minimum(np.minimum(I, nx - 1 - I), np.minimum(J, ny - 1 - J))
    prof = []
    for m in range(ring.max() + 1):
        mk = (ring == m) & ~corner
        if not mk.any():
            continue
        prof.append(((m + 0.5) * h / D, region_mean(Uz, mk) / Ub, region_mean(u_ergun, mk) / Ub_ergun,
                     region_mean(eps_exact, mk), region_mean(eps_check, mk), region_mean(eps_cfd, mk),
                     int(mk.sum())))
    with open(os.path.join(out, "wall_profile.csv"), "w") as f:
        f.write("wall_distance_over_D,Uz_over_Ub_cfd,u_over_Ub_ergun,voidage_exact,voidage_D_box,voidage_cfd,"
                "cells_per_layer\n")
        for r in prof:
            f.write("%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d\n" % r)

    # sections of the lower and upper bed: the cell layers nearest 0.25 H and 0.75 H
    sections = {}
    with open(os.path.join(out, "sections.csv"), "w") as f:
        f.write("section,z,i,j,x,y,voidage_exact,voidage_cfd,Uz,Uz_over_Ub,u_ergun_over_Ub\n")
        for sname, frac in (("lower", 0.25), ("upper", 0.75)):
            k = int(np.argmin(abs(zc - frac * H)))
            sections[sname] = dict(k=k, z=float(zc[k]), Uz_mean=float(Uz[k].mean()),
                                   bulk_Uz_over_Ub=float(Uz[k][bulk_xy].mean() / Ub),
                                   corner_Uz_over_Ub=float(Uz[k][corner].mean() / Ub),
                                   wall_Uz_over_Ub=float(Uz[k][wall].mean() / Ub),
                                   voidage_exact=float(eps_exact[k].mean()))
            for j in range(ny):
                for i in range(nx):
                    f.write("%s,%.6g,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n"
                            % (sname, zc[k], i, j, xc[i], xc[j], eps_exact[k, j, i], eps_cfd[k, j, i],
                               Uz[k, j, i], Uz[k, j, i] / Ub, u_ergun[k, j, i] / Ub_ergun))

    # mass flux through every horizontal plane of internal faces (owner < neighbour: +z)
    owner = read_label_list(os.path.join(cfd, "constant", "polyMesh", "owner"))
    neigh = read_label_list(os.path.join(cfd, "constant", "polyMesh", "neighbour"))
    o = owner[:len(neigh)]
    zf = (neigh - o) == nx * ny
    plane_k = o[zf] // (nx * ny)
    flux = np.bincount(plane_k, weights=phi[zf], minlength=nz - 1)
    Q = rho * Us * W * W
    dev = flux / Q - 1.0
    outlet_kind, outlet = phi_b["outlet"]
    outlet_flux = float(outlet.sum()) if outlet_kind == "list" else float(outlet[0]) * nx * ny
    with open(os.path.join(out, "planes.csv"), "w") as f:
        f.write("z,mass_flux_kg_per_s,relative_deviation\n")
        for k in range(nz - 1):
            f.write("%.6g,%.12g,%.3e\n" % (zs[k + 1], flux[k], dev[k]))

    # pressure drop over the bed: plenum layer below z = 0 to the first layer above the bed
    k0 = int(np.nonzero(zc < 0)[0][-1])
    k1 = int(np.nonzero(zc > H)[0][0])
    def bed_drop(pfield):   # layer means without the hydrostatic part
        pm = pfield.mean(axis=(1, 2)) + rho * G_ACC * zc
        return float(pm[k0] - pm[k1])
    dp = bed_drop(pr)
    dz = np.full(k1 - k0 + 1, h)
    dz[0] = dz[-1] = 0.5 * h
    # Rayleigh monotonicity (a network of monotone resistors): cutting the lateral links
    # (columns) can only raise the drop, shorting each layer laterally can only lower it
    eps_span = eps_check[k0:k1 + 1].reshape(k1 - k0 + 1, -1)
    dp_columns = parallel_columns_pressure_drop(eps_span, dz, Us, D, rho, mu)
    dp_layers = parallel_layers_pressure_drop(eps_span, dz, Us, D, rho, mu)
    # the same bounds on xdemFoam's own voidage field: a check of the solver, not of the model
    eps_span_cfd = eps_cfd[k0:k1 + 1].reshape(k1 - k0 + 1, -1)
    dp_bounds_cfd = [parallel_layers_pressure_drop(eps_span_cfd, dz, Us, D, rho, mu),
                     parallel_columns_pressure_drop(eps_span_cfd, dz, Us, D, rho, mu)]
    bulk_box = porosity.bulk_region(box, H, 2 * D)
    eps_bulk = porosity.region_porosity(pk, bulk_box)[0]
    eps_bed = 1.0 - float(porosity.sphere_box_volumes(pk, [0, W, 0, W, 0, H]).sum()) / (W * W * H)
    dp_ergun_bulk = float(ergun_gradient(Us, eps_bulk, D, rho, mu)) * H
    dp_ergun_bed = float(ergun_gradient(Us, eps_bed, D, rho, mu)) * H

    steady = steady95 = steady_dp = None
    if U_prev is not None:   # change over the last window, cells of the bed
        change = abs(Uz - U_prev)[zc < H] / Ub
        steady, steady95 = float(change.max()), float(np.percentile(change, 95))
        steady_dp = abs(bed_drop(p_prev) / dp - 1.0)
    s = dict(run=p["name"], set=p["set"], D=D, cell=h, cells_per_D=D / h, smoothing=p["smoothing"],
             particles=pk.n, cells=[nx, ny, nz], bed_height=H, time=t_end,
             steady_change_over_window=steady, steady_change_95_percentile=steady95,
             steady_pressure_drop_change=steady_dp, steady_window=p["steady_window"],
             superficial_velocity=Us, bulk_velocity=Ub, bulk_velocity_ergun=Ub_ergun,
             bulk_voidage_cells=eps_b_cells, porosity_bulk=eps_bulk, porosity_bed=eps_bed,
             pressure_gradient_bulk=G, ergun_gradient_bulk=float(ergun_gradient(Us, eps_bulk, D, rho, mu)),
             pressure_drop=dp, pressure_drop_columns=dp_columns, pressure_drop_layers=dp_layers,
             pressure_drop_bounds_cfd_voidage=dp_bounds_cfd,
             pressure_drop_ergun_bulk=dp_ergun_bulk, ergun_cells_without_solid=empty_cells,
             pressure_drop_ergun_bed=dp_ergun_bed, pressure_drop_span=[float(zc[k0]), float(zc[k1])],
             mass_flux_inlet=Q, mass_flux_outlet=-outlet_flux if outlet_flux < 0 else outlet_flux,
             mass_flux_max_rel_deviation=float(abs(dev).max()), regions=regions, sections=sections,
             voidage_cfd_min=float(eps_cfd.min()))
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(s, f, indent=1)
    if plot:
        plot_sections(os.path.join(out, "sections.png"), s, xs, eps_exact, Uz, u_ergun, Ub, Ub_ergun)
    return s


def plot_sections(path, s, xs, eps, Uz, u_ergun, Ub, Ub_ergun):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, 3, figsize=(12, 7.4), constrained_layout=True)
    vmax = max(float(np.percentile(Uz[s["sections"][n]["k"]] / Ub, 99)) for n in ("lower", "upper"))
    for row, name in enumerate(("upper", "lower")):
        k = s["sections"][name]["k"]
        for col, (data, title, cmap, lim) in enumerate((
                (eps[k], "voidage (exact, cells)", "viridis", (0.2, 0.8)),
                (Uz[k] / Ub, "CFD $U_z/U_b$", "inferno", (0.0, vmax)),
                (u_ergun[k] / Ub_ergun, "Ergun from voidage $u/u_b$", "inferno", (0.0, vmax)))):
            im = ax[row, col].pcolormesh(xs, xs, data, cmap=cmap, vmin=lim[0], vmax=lim[1])
            ax[row, col].set_aspect("equal")
            ax[row, col].set_title("%s bed, z = %.3f m: %s" % (name, s["sections"][name]["z"], title), fontsize=9)
            fig.colorbar(im, ax=ax[row, col], shrink=0.8)
    fig.suptitle("%s: D = %g m, cells %g m (%.0f per D), smoothing %g m; $U_b$ = %.4f m/s (superficial %g m/s)"
                 % (s["run"], s["D"], s["cell"], s["cells_per_D"], s["smoothing"], Ub, s["superficial_velocity"]))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for run in sys.argv[1:]:
        s = analyse(run)
        r = s["regions"]
        print("analyse: %s: U_b %.4f m/s; wall %+.1f %% corner %+.1f %% (Ergun from voidage %+.1f %%, %+.1f %%); "
              "dp %.4g Pa (columns %.4g, Ergun bulk %.4g); mass flux dev %.1e; steady %.1e"
              % (s["run"], s["bulk_velocity"], 100 * r["wall"]["cfd_velocity_excess"],
                 100 * r["corner"]["cfd_velocity_excess"], 100 * r["wall"]["ergun_velocity_excess"],
                 100 * r["corner"]["ergun_velocity_excess"], s["pressure_drop"], s["pressure_drop_columns"],
                 s["pressure_drop_ergun_bulk"], s["mass_flux_max_rel_deviation"],
                 s["steady_change_over_window"] or float("nan")))


if __name__ == "__main__":
    main()
