#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""YADE side of the hopper discharge of scripts/compare-engines: the settled packing exported
by LIGGGHTS (yade-thermo/in.hopper), at rest, discharges through the slot of a flat floor.

    /usr/bin/python3 yade-thermo/hopper_scene.py --scene resolved.json --packing packing.dump --out yade.csv

Hertz-Mindlin as in LIGGGHTS' `pair gran model hertz tangential history` (how the parameters
map, doc/compare-engines.md):
  * Ip2_FrictMat_FrictMat_MindlinPhys + Law2_ScGeom_MindlinPhys_Mindlin: Fn = 4/3 E* sqrt(R*)
    delta^1.5, ks = 8 G* sqrt(R* delta) (for equal materials G* = G / (2 (2 - nu)), the same
    as LIGGGHTS), Coulomb limit tan(frictionAngle) = mu;
  * `en` = the coefficient of restitution: YADE's normal damping 2 sqrt(5/6) beta
    sqrt(2 E* sqrt(R* delta) m*), beta = -ln e / sqrt(ln^2 e + pi^2), is LIGGGHTS' gamma_n;
    YADE damps the shear with the same coefficient (LIGGGHTS: sqrt(S_t / S_n) = 0.91 of it
    at nu = 0.3) and clamps an attractive normal force to 0;
  * walls: YADE's sphere-wall and sphere-box contacts take R* = R/2 (refR1 = refR2 = R),
    LIGGGHTS R* = R; the walls get E_w = E / (sqrt 2 - 1) so that E* sqrt(R*) and with it
    the normal force and damping are the same (the wall shear stiffness is then 1.21 times
    LIGGGHTS'; the Coulomb limit is the same);
  * no numerical damping (NewtonIntegrator damping 0), the same time step.
Front and back walls are frictionless, the side walls and the floor have the particles'
friction.  Bodies 0.05 m below the floor are removed (LIGGGHTS: they leave the box).
Output CSV: time (s from the opening), particles still above the floor."""
import argparse
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from conduction_scene import yade_python_dir  # noqa: E402
from conversion_scene import read_export  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", required=True, help="JSON: hx hy hz b d rho E nu e mu dt discharge_steps out_every")
    ap.add_argument("--packing", required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    s = json.load(open(args.scene))
    sys.path.insert(0, yade_python_dir())
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import yade  # noqa: F401
    from yade import utils
    from yade import wrapper as W
    O = yade.Omega()

    E_wall = s["E"] / (math.sqrt(2.0) - 1.0)
    O.materials.append(W.FrictMat(young=s["E"], poisson=s["nu"], frictionAngle=math.atan(s["mu"]),
                                  density=s["rho"], label="particles"))
    O.materials.append(W.FrictMat(young=E_wall, poisson=s["nu"], frictionAngle=math.atan(s["mu"]), density=0.0,
                                  label="walls"))
    O.materials.append(W.FrictMat(young=E_wall, poisson=s["nu"], frictionAngle=0.0, density=0.0, label="smooth"))
    hx, hy, b = s["hx"], s["hy"], s["b"]
    t = 0.01  # floor thickness (m)
    half = 0.5 * (hx - 0.5 * b)
    for sign in (-1, 1):
        O.bodies.append(utils.box((sign * (0.5 * b + half), 0.0, -0.5 * t), (half, hy + t, 0.5 * t), fixed=True,
                                  material="walls"))
        O.bodies.append(utils.wall(sign * hx, axis=0, material="walls"))
        O.bodies.append(utils.wall(sign * hy, axis=1, material="smooth"))
    pk = read_export(args.packing)
    spheres = [O.bodies.append(utils.sphere((pk["x"][k], pk["y"][k], pk["z"][k]), pk["radius"][k],
                                            material="particles")) for k in range(len(pk["id"]))]
    for k, i in enumerate(spheres):
        O.bodies[i].state.mass = pk["mass"][k]  # the exported mass (the same density and radius)
    left = set(spheres)
    rows = []

    def count():
        gone = [i for i in left if O.bodies[i].state.pos[2] < -0.05]
        for i in gone:
            O.bodies.erase(i)
            left.discard(i)
        rows.append((O.iter * O.dt, sum(1 for i in left if O.bodies[i].state.pos[2] > 0.0)))

    import builtins
    builtins.hopper_count = count  # PyRunner commands run in YADE's global namespace
    O.engines = [W.ForceResetter(),
                 W.InsertionSortCollider([W.Bo1_Sphere_Aabb(), W.Bo1_Box_Aabb(), W.Bo1_Wall_Aabb()],
                                         verletDist=0.1 * s["d"]),
                 W.InteractionLoop([W.Ig2_Sphere_Sphere_ScGeom(), W.Ig2_Box_Sphere_ScGeom(),
                                    W.Ig2_Wall_Sphere_ScGeom()],
                                   [W.Ip2_FrictMat_FrictMat_MindlinPhys(en=s["e"])],
                                   [W.Law2_ScGeom_MindlinPhys_Mindlin()]),
                 W.NewtonIntegrator(gravity=(0, 0, -9.81), damping=0.0),
                 W.PyRunner(iterPeriod=int(s["out_every"]), command="hopper_count()")]
    O.dt = s["dt"]
    rows.append((0.0, len(left)))
    O.run(int(s["discharge_steps"]) + 1, True)
    with open(args.out, "w") as f:
        f.write("time,particles\n")
        for r in rows:
            f.write("%.10g,%d\n" % r)
    print("yade hopper scene: %d spheres, %d above the floor after %g s" % (len(spheres), rows[-1][1], rows[-1][0]))


if __name__ == "__main__":
    main()
