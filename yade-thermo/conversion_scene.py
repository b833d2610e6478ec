#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""YADE side of the conversion cross-check: a frozen packing exported from LIGGGHTS (id x y
z radius vx vy vz mass), every sphere with the resolved state of fix xdem/conversion
(xdem_engine.XdemConversion on the Python module), the keywords taken from the LIGGGHTS
input's own `fix ... xdem/conversion` line, the gas of that input evaluated here.

    /usr/bin/python3 yade-thermo/conversion_scene.py --input in.gas-prescribed \\
        --vars vars.json --packing packing.dump --gas front --gas-params gas.json \\
        --dt 0.01 --every 50 --steps 90000 --out yade.csv [--contact-json contact.json]

YADE is imported as a module (no telnet/XML-RPC servers, see conduction_scene.py).  Nothing
moves (no NewtonIntegrator): YADE's collider and InteractionLoop give the contacts and their
overlaps; one YADE step is one update interval (every x dt), which for a frozen bed is
the same as `every` steps of dt (the contacts cannot change in between).

Gas laws (--gas), the formulas of the LIGGGHTS inputs written again here:
  front  packed-bed-heating in.gas-prescribed: Tg = T0 + (T_in - T0) ((z <= zf) +
         (z > zf) exp(-|z - zf| / L_front)), zf = u_front t
  ramp   packed-bed-pyrolysis-decoupled in.pyrolysis: Tg = 300 + 473 clip((t - 2000 z)/300, 0, 1)
Output CSV: time, bed mass (kg), mass-weighted mean temperature (K), mean surface
temperature (K) after every update; --particles-out: every sphere at the end."""
import argparse
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
# the module xdem: $XDEM_BUILD/python (default <repo>/build/python)
sys.path.insert(0, os.path.join(os.environ.get("XDEM_BUILD", os.path.join(os.path.dirname(HERE), "build")), "python"))
from conduction_scene import yade_python_dir  # noqa: E402


def read_export(path):
    """{name: array} of the last snapshot of a LIGGGHTS 'dump custom', rows sorted by id."""
    text = open(path).read().split("ITEM: TIMESTEP")[-1].splitlines()
    i = next(k for k, l in enumerate(text) if l.startswith("ITEM: ATOMS"))
    names = text[i].split()[2:]
    data = np.array([[float(x) for x in l.split()] for l in text[i + 1:] if l.strip()])
    data = data[np.argsort(data[:, names.index("id")])]
    return {n: data[:, k] for k, n in enumerate(names)}


def gas_front(p):
    def loads(t, pos, vel):
        z = pos[:, 2]
        zf = p["u_front"] * t
        Tg = p["T0"] + (p["T_in"] - p["T0"]) * np.where(z <= zf, 1.0, np.exp(-np.abs(z - zf) / p["L_front"]))
        return {"gas_temperature": Tg, "particle_velocity": np.zeros_like(vel)}  # in.heat zeroes them
    return loads


def gas_ramp(p):
    def loads(t, pos, vel):
        ramp = (t - 2000.0 * pos[:, 2]) / 300.0
        Tg = 300.0 + 473.0 * np.clip(ramp, 0.0, 1.0)
        return {"gas_temperature": Tg, "radiation_temperature": Tg, "particle_velocity": vel}
    return loads


GAS = {"front": gas_front, "ramp": gas_ramp}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--input", required=True, help="LIGGGHTS input with the fix xdem/conversion line")
    ap.add_argument("--vars", required=True, help="JSON {name: value} for the ${...} of that line")
    ap.add_argument("--packing", required=True, help="dump with id x y z radius vx vy vz (full precision)")
    ap.add_argument("--gas", choices=sorted(GAS), required=True)
    ap.add_argument("--gas-params", default=None, help="JSON parameters of the gas law")
    ap.add_argument("--contact-json", default=None,
                    help="JSON for xdem.contact_conductance (contact_area, distance, area_scale, conductivity, "
                         "overlap_ratio); none: no contact conduction")
    ap.add_argument("--dt", type=float, required=True, help="LIGGGHTS step (s)")
    ap.add_argument("--every", type=int, required=True, help="steps per update (the fix's every)")
    ap.add_argument("--steps", type=int, required=True, help="LIGGGHTS steps (a multiple of --every)")
    ap.add_argument("--t0", type=float, default=0.0, help="gas clock at the first step (s)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--particles-out", default=None,
                    help="CSV of every sphere at the end: id, surface and mean temperature (K), mass (kg)")
    args = ap.parse_args()
    if args.steps % args.every:
        sys.exit("--steps %d is not a multiple of --every %d" % (args.steps, args.every))

    sys.path.insert(0, yade_python_dir())
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import yade  # noqa: F401
    from yade import utils
    from yade import wrapper as W
    from xdem_engine import XdemConversion, keywords_from_fix
    O = yade.Omega()

    keywords, loads = keywords_from_fix(open(args.input).read(), json.load(open(args.vars)))
    pk = read_export(args.packing)
    O.materials.append(W.FrictMat(young=5e6, poisson=0.3, frictionAngle=0.5, density=750.0, label="spheres"))
    ids = []
    for k in range(len(pk["id"])):
        b = utils.sphere((pk["x"][k], pk["y"][k], pk["z"][k]), pk["radius"][k], material="spheres")
        b.state.vel = (pk["vx"][k], pk["vy"][k], pk["vz"][k])
        b.state.mass = pk["mass"][k]
        ids.append(O.bodies.append(b))
    gas = GAS[args.gas](json.load(open(args.gas_params)) if args.gas_params else {})
    contact = json.load(open(args.contact_json)) if args.contact_json else None
    eng = XdemConversion(keywords, O.bodies, ids, surroundings=gas, per_particle=loads, contact=contact,
                         frozen=True, t0=args.t0)
    O.engines = [W.ForceResetter(),
                 W.InsertionSortCollider([W.Bo1_Sphere_Aabb()], verletDist=0),
                 W.InteractionLoop([W.Ig2_Sphere_Sphere_ScGeom()], [W.Ip2_FrictMat_FrictMat_FrictPhys()],
                                   [W.Law2_ScGeom_FrictPhys_CundallStrack()]),
                 W.PyRunner(iterPeriod=1, command="xdem_scene_engine.update()")]
    import builtins
    builtins.xdem_scene_engine = eng  # PyRunner commands run in YADE's global namespace
    O.dt = args.dt * args.every
    # The first step finds the contacts (the engine's clock starts there, at t0).
    eng.start(O)
    O.run(args.steps // args.every + 1, True)
    with open(args.out, "w") as f:
        f.write("time,mass,mean_temperature,surface_temperature\n")
        for row in eng.history:
            f.write("%.17g,%.17g,%.17g,%.17g\n" % row)
    if args.particles_out:
        b = eng.batch
        np.savetxt(args.particles_out, np.column_stack([pk["id"], b.surface_temperature, b.mean_temperature(),
                                                        b.mass()]),
                   delimiter=",", header="id,surface_temperature,mean_temperature,mass", comments="", fmt="%.17g")
    print("yade conversion scene: %d spheres, %s, %d updates of %g s; keywords: %s" %
          (len(ids), "%d sphere-sphere contacts" % eng.contacts if contact else "no contact conduction",
           len(eng.history) - 1, O.dt, keywords))


if __name__ == "__main__":
    main()
