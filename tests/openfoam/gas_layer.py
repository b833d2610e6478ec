# SPDX-License-Identifier: GPL-3.0-or-later
"""A stagnant gas layer between a wall at z = 0 and a fixed-temperature boundary at
z = L (xdemFoam, energy on, constant properties, no gravity, no particles in the mesh):
OpenFOAM's own temperature conditions on the wall with xdemFoam's voidage-weighted
energy equation.  Used by tests/test_coupling_walls.py.

Wall conditions (`wall`):
  robin     stock externalWallHeatFluxTemperature, mode coefficient, h and Ta, with
            kappaMethod lookup of xdemFoam's epsKappa (the conductivity of its flux;
            kappa_method fluidThermo: the thermo's kappa, without the voidage);
  fixed     fixedValue T_wall;
  adiabatic zeroGradient.
Steady state, 1-D, constant kappa (exact, written here from Fourier's law): the profile
is linear and the heat into the gas through the wall (W/m^2)
  robin: q = (Ta - T_top) / (1/h + L/kappa), wall temperature Tw = Ta - q/h;
  fixed: q = kappa (T_wall - T_top) / L;  adiabatic: q = 0.
With voidage < 1 one fixed particle sits at the centre of every cell (voidage model
'centre': the voidage is the same in every cell) and exchanges no heat (alpha = 0): the
gas conducts eps kappa, and the same formulas hold with kappa -> eps kappa, the wall
coefficient h unchanged (the wall condition takes epsKappa).  With voidage 1 the DEM side
has one particle outside the fluid mesh (xdemFoam needs a DEM partner with heat
transfer; the particle exchanges nothing)."""
import os

import numpy as np

import foamcase
import xdem_cases as xc

DEFAULTS = dict(L=0.02, W=0.01, cells=8, kappa=0.5, cp=1000.0, rho=1.0, mu=1.8e-5, h=50.0, Ta=500.0,
                T_wall=450.0, T_top=300.0, T0=300.0, t_end=20.0, dt=0.1, every=10, wall="robin", voidage=1.0,
                kappa_method="lookup", timeout=20)


def wall_condition(p):
    if p["wall"] == "robin":
        kappa = "kappaMethod lookup; kappa epsKappa;" if p["kappa_method"] == "lookup" else "kappaMethod fluidThermo;"
        return ("type externalWallHeatFluxTemperature; mode coefficient; h uniform %.17g; Ta constant %.17g; "
                "%s value uniform %.17g;" % (p["h"], p["Ta"], kappa, p["T0"]))
    if p["wall"] == "fixed":
        return "type fixedValue; value uniform %.17g;" % p["T_wall"]
    if p["wall"] == "adiabatic":
        return "type zeroGradient;"
    raise ValueError("wall must be robin, fixed or adiabatic, not %r" % p["wall"])


def exact(p):
    """(q into the gas through the wall, W/m^2; wall temperature, K) of the steady state."""
    L, k = p["L"], p["voidage"] * p["kappa"]
    if p["wall"] == "robin":
        q = (p["Ta"] - p["T_top"]) / (1.0 / p["h"] + L / k)
        return q, p["Ta"] - q / p["h"]
    if p["wall"] == "fixed":
        return k * (p["T_wall"] - p["T_top"]) / L, p["T_wall"]
    return 0.0, p["T_top"]


def write_case(case, p):
    L, W = p["L"], p["W"]
    n_steps = int(round(p["t_end"] / p["dt"]))
    cfd_dir = os.path.join(case, "cfd")
    energy = dict(T0=p["T0"], T_in=p["T0"], cp=p["cp"], kappa=p["kappa"], scheme="Gauss linear")
    xc.write_cfd_case(cfd_dir, size=(W, W, L), cells=(1, 1, p["cells"]), U_in=0.0, dt=p["dt"],
                      end_time=(n_steps + 2) * p["dt"], write_interval=n_steps, rho=p["rho"], mu=p["mu"],
                      top="outlet", gravity=(0.0, 0.0, 0.0), timeout=p["timeout"], energy=energy,
                      voidage_model="centre", min_voidage=0.05)
    # The bottom (a wall: no inflow) gets the condition under test, the top a fixed T.
    xc._write(cfd_dir, "T", foamcase.field("T", "%.17g" % p["T0"], [
        ("bottom", wall_condition(p)), ("top", "type fixedValue; value uniform %.17g;" % p["T_top"]),
        ("sides", "type symmetry;")]) + "\n")
    os.makedirs(os.path.join(case, "dem"), exist_ok=True)
    n, dz = p["cells"], L / p["cells"]
    if p["voidage"] < 1.0:   # one particle per cell, at its centre: eps = 1 - V_p / V_cell
        d = (6.0 / np.pi * (1.0 - p["voidage"]) * W * W * dz) ** (1.0 / 3.0)
        particles = np.array([(k + 1, 0.5 * W, 0.5 * W, (k + 0.5) * dz, d, 1000.0) for k in range(n)])
    else:
        d = 0.002
        particles = np.array([(1, 0.5 * W, 0.5 * W, 1.5 * L, d, 1000.0)])   # above the fluid mesh
    extra = "\n".join(["fix ftco all property/global thermalConductivity peratomtype 0.1",
                       "fix ftca all property/global thermalCapacity peratomtype 1000",
                       "fix heat all heat/gran/conduction initial_temperature %.17g" % p["T0"]])
    dem = dict(every=p["every"], dt=p["dt"] / p["every"], steps=n_steps * p["every"], move=False, gravity=False,
               bottom_wall=False, timeout=p["timeout"], couple_keywords="heat_transfer constant "
               "heat_transfer_coefficient 0", extra_fix=extra)
    xc.write_data_file(os.path.join(case, "dem", "bed.data"), ((0, W), (0, W), (0, 2 * L)), particles)
    with open(os.path.join(case, "dem", "in.dem"), "w") as f:
        f.write(xc.coupled_input(((0, W), (0, W), (0, 2 * L)), **dem).replace("${skin}", "%.17g" % (0.1 * d)))
    return n_steps


def wall_value(cfd, patch="bottom"):
    """The wall temperature (K, the patch value) of the last time written."""
    text = open(os.path.join(cfd, xc.last_time(cfd), "T")).read()
    block = text.split("boundaryField")[1].split(patch)[1].split("}")[0]
    if "value " not in block:   # zeroGradient: the patch value is the cell's
        return float(xc.read_last_scalar_field(cfd, "T")[0])
    v = block.split("value ")[-1].split(";")[0]
    return float(v.split("(")[1].split(")")[0]) if "nonuniform" in v else float(v.split("uniform")[1])


def run(work, overrides=None, name=None):
    """Run the layer; returns dict(params, T (cell temperatures, bottom to top), z (cell
    centres), energy (energy.dat rows), q_exact, Tw_exact)."""
    p = dict(DEFAULTS, **(overrides or {}))
    case = os.path.join(work, name or "%s-%d" % (p["wall"], p["cells"]))
    write_case(case, p)
    xc.run_case(case, timeout=60, wall_timeout=600)
    cfd = os.path.join(case, "cfd")
    E = np.loadtxt(os.path.join(cfd, "postProcessing", "xdemCoupling", "0", "energy.dat"), ndmin=2)
    T = xc.read_last_scalar_field(cfd, "T")
    z = (np.arange(p["cells"]) + 0.5) * p["L"] / p["cells"]
    q, Tw = exact(p)
    return dict(params=p, T=T, z=z, energy=E, q_exact=q, Tw_exact=Tw, Tw=wall_value(cfd), case=case)
