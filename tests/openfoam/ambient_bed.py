# SPDX-License-Identifier: GPL-3.0-or-later
"""The coupled gas as every particle's ambient (fix xdem/couple -> fix xdem/conversion):
dry wood spheres with the resolved pore gas in a stagnant, isothermal column of nitrogen
and water vapour (xdemFoam, constant-property species, no gas diffusion), one particle
per CFD cell (2 x 1 x 4, voidage 0.5 in every cell).  Used by tests/test_coupling_ambient.py.

  composition='split':   Y_H2O = y_wet in the cells of the x < W/2 half, 0 in the other;
                         the particles' pores start with the carrier only
                         (ambient_mass_fraction 0): each pore gas fills from its own cells.
  composition='uniform': Y_H2O = y_wet everywhere and in the pores from the start
                         (ambient_mass_fraction y_wet): nothing is exchanged, the gas stays
                         uniform and steady; with reference() the uncoupled fix with the
                         same constant ambient.
heat: the couple's heat_transfer keywords (default Gunn's correlation); p_ref: the gas's
thermodynamic pressure (Pa, the species' pRef and the couple's reference_pressure; the
particles' own pore_pressure stays 101325 Pa).

N2 and H2O have the same constant cp, mu and kappa (only their molar masses differ), so the
mixture's kappa is kappa whatever the composition: alpha of Gunn's correlation at rest
(Re = 0) is (7 - 10 eps + 5 eps^2) kappa / d, written in the test."""
import os
import subprocess

import numpy as np

import foamcase
import xdem_cases as xc

DEFAULTS = dict(d=0.005, eps=0.5, nx=2, layers=4, T0=330.0, t_end=4.0, dt_fluid=0.05, every=10, y_wet=0.2,
                wood=600.0, cells=4, cp=1060.0, mu=2.6e-5, kappa=0.038, composition="split", timeout=20,
                lam=0.1256, heat="heat_transfer gunn", p_ref=101325.0, cfd_ranks=1,
                dem_ranks=1)
M_N2, M_H2O = 0.0280134, 0.018    # kg/mol; H2O as the mechanism's vapour
WOOD_DENSITY = 2083.33             # intrinsic (the mechanism below)

MECHANISM = """species wood solid cp 2551.3 conductivity 0.1256 density 2083.33
species water liquid cp 4186 conductivity 0.6 density 1000
species vapour gas cp 1900 molar_mass 0.018
drying water -> vapour boiling 373.15 latent 2.257e6
"""
# fix xdem/conversion per-atom columns (doc): 1 T_surface, 7 Biot, 8 lumped; with 4 cells and
# one gas: 17 the mechanism gas held in the pores (kg).
HELD = 8 + 4 + 3 + 1 + 1


def spacing(p):
    return p["d"] * (np.pi / (6.0 * (1.0 - p["eps"]))) ** (1.0 / 3.0)


def particles(p):
    s = spacing(p)
    rows, k = [], 1
    for j in range(p["layers"]):
        for ix in range(p["nx"]):
            rows.append((k, (ix + 0.5) * s, 0.5 * s, (j + 0.5) * s, p["d"], p["wood"]))
            k += 1
    return np.array(rows)


def conversion_fix(p, alpha):
    y_amb = p["y_wet"] if p["composition"] == "uniform" else 0.0
    return ("fix xc all xdem/conversion initial_temperature %.17g mechanism ambient.mech composition wood %.17g "
            "specific_heat 2551.3 conductivity %.17g cells %d gas_temperature %.17g heat_transfer_coefficient %.17g "
            "pore_gas resolved ambient_molar_mass %.17g ambient_mass_fraction vapour %.17g lumped auto"
            % (p["T0"], p["wood"], p["lam"], p["cells"], p["T0"], alpha, M_N2, y_amb))


def dump_lines(p, n_dem, coupled):
    cols = "id x z f_xc[1] f_xc[7] f_xc[8] f_xc[%d]" % HELD + (" f_cpl[13] f_cpl[14] f_cpl[15]" if coupled else "")
    n = len(cols.split())
    return ["dump da all custom %d ambient.txt %s" % (n_dem, cols),
            'dump_modify da sort id format "%d' + " %.17g" * (n - 1) + '"']


def write_case(case, p):
    s = spacing(p)
    W, L = p["nx"] * s, p["layers"] * s
    n_steps = int(round(p["t_end"] / p["dt_fluid"]))
    gas = [foamcase.constant_specie("N2", M_N2, p["cp"], p["mu"], p["kappa"], p_ref=p["p_ref"]),
           foamcase.constant_specie("H2O", M_H2O, p["cp"], p["mu"], p["kappa"], p_ref=p["p_ref"])]
    thermo = foamcase.thermophysical_properties(gas, constant=True, inert="N2", schmidt=1e8)
    energy = dict(T0=p["T0"], T_in=p["T0"], scheme="Gauss linearUpwind grad(T)", thermo=thermo,
                  species=[("N2", 1.0, 1.0), ("H2O", 0.0, 0.0)])
    cfd = os.path.join(case, "cfd")
    xc.write_cfd_case(cfd, size=(W, s, L), cells=(p["nx"], 1, p["layers"]), U_in=0.0, dt=p["dt_fluid"],
                      end_time=(n_steps + 2) * p["dt_fluid"], write_interval=n_steps, gravity=(0.0, 0.0, 0.0),
                      voidage_model="centre", min_voidage=0.05, timeout=p["timeout"], energy=energy,
                      decomposition=(1, 1, p["cfd_ranks"]), p_tolerance=1e-13)
    # The initial composition, cell by cell (blockMesh order: x fastest).
    ncell = p["nx"] * p["layers"]
    y = [p["y_wet"] if (p["composition"] == "uniform" or c % p["nx"] < p["nx"] // 2) else 0.0 for c in range(ncell)]
    for name, vals in (("H2O", y), ("N2", [1.0 - v for v in y])):
        internal = "nonuniform List<scalar> %d (%s)" % (ncell, " ".join("%.17g" % v for v in vals))
        xc._write(cfd, name, foamcase.field(name, "0", [("bottom", "type zeroGradient;"), ("top", "type zeroGradient;"),
                                                        ("sides", "type symmetry;")]).replace("uniform 0;", internal + ";", 1)
                  + "\n")
    dem = os.path.join(case, "dem")
    os.makedirs(dem, exist_ok=True)
    with open(os.path.join(dem, "ambient.mech"), "w") as f:
        f.write(MECHANISM)
    every = p["every"]
    extra = "\n".join([conversion_fix(p, 0.0)] + dump_lines(p, n_steps * every, True))
    demkw = dict(every=every, dt=p["dt_fluid"] / every, steps=n_steps * every, move=False, gravity=False,
                 bottom_wall=False, sample="centre", timeout=p["timeout"],
                 couple_keywords=p["heat"] + " species yes species_name vapour:H2O reference_pressure %.17g" % p["p_ref"],
                 extra_fix=extra, processors=(1, 1, p["dem_ranks"]))
    xc.write_data_file(os.path.join(dem, "bed.data"), ((0, W), (0, s), (0, L)), particles(p))
    with open(os.path.join(dem, "in.dem"), "w") as f:
        f.write(xc.coupled_input(((0, W), (0, s), (0, L)), **demkw).replace("${skin}", "%.17g" % (0.1 * p["d"])))
    return dict(spacing=s, W=W, L=L, n_steps=n_steps)


def read_dump(path):
    """{step: rows} of ambient.txt."""
    out = {}
    for block in open(path).read().split("ITEM: TIMESTEP")[1:]:
        lines = block.strip().splitlines()
        i = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
        out[int(lines[0])] = np.array([[float(x) for x in l.split()] for l in lines[i + 1:]])
    return out


def run(work, overrides=None, name=None):
    p = dict(DEFAULTS, **(overrides or {}))
    case = os.path.join(work, name or p["composition"])
    geo = write_case(case, p)
    xc.run_case(case, cfd_ranks=p["cfd_ranks"], dem_ranks=p["dem_ranks"], timeout=60, wall_timeout=600)
    cfd, dem = os.path.join(case, "cfd"), os.path.join(case, "dem")
    if p["cfd_ranks"] > 1:
        subprocess.run(["reconstructPar", "-latestTime"], cwd=cfd,
                       env=dict(xc.mpi_env(), WM_PROJECT_DIR="/usr/share/openfoam"),
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    Y = xc.read_last_scalar_field(cfd, "H2O")
    return dict(params=p, geometry=geo, dump=read_dump(os.path.join(dem, "ambient.txt")), Y_H2O=Y, case=case)


def reference(work, alpha, overrides=None, name="reference"):
    """The same particles with the uncoupled fix: the constant ambient of 'uniform' and the
    given alpha (W/(m^2 K)); LIGGGHTS alone, the same steps."""
    p = dict(DEFAULTS, **(overrides or {}))
    s = spacing(p)
    W, L = p["nx"] * s, p["layers"] * s
    n_steps = int(round(p["t_end"] / p["dt_fluid"]))
    every = p["every"]
    run_dir = os.path.join(work, name)
    os.makedirs(run_dir, exist_ok=True)
    with open(os.path.join(run_dir, "ambient.mech"), "w") as f:
        f.write(MECHANISM)
    xc.write_data_file(os.path.join(run_dir, "bed.data"), ((0, W), (0, s), (0, L)), particles(p))
    lines = ["atom_style granular", "atom_modify map array", "boundary p p f", "newton off",
             "communicate single vel yes", "units si", "read_data bed.data",
             "neighbor %.17g bin" % (0.1 * p["d"]), "neigh_modify delay 0", xc.material().strip(),
             "timestep %.17g" % (p["dt_fluid"] / every), conversion_fix(p, alpha)] + \
        dump_lines(p, n_steps * every, False) + ["run %d" % (n_steps * every)]
    with open(os.path.join(run_dir, "in.ref"), "w") as f:
        f.write("\n".join(lines) + "\n")
    exe = os.path.join(xc.build_dir(), "bin", "liggghts-xdem")
    r = subprocess.run([exe, "-in", "in.ref", "-log", "log.ref"], cwd=run_dir, env=xc.mpi_env(),
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, errors="replace", timeout=600)
    if r.returncode != 0:
        raise RuntimeError("reference run failed:\n" + r.stdout[-3000:])
    return read_dump(os.path.join(run_dir, "ambient.txt"))
