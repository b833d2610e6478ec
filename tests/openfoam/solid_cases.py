# SPDX-License-Identifier: GPL-3.0-or-later
"""Standalone xdemSolidFoam cases of the tests: write, mesh, run, read."""
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "openfoam-coupling"))
import foamcase  # noqa: E402
import solidcase  # noqa: E402


def environment(build):
    env = dict(os.environ)
    env["WM_PROJECT_DIR"] = "/usr/share/openfoam"   # enough to run Debian's OpenFOAM binaries
    env["PATH"] = os.path.join(build, "bin") + os.pathsep + env.get("PATH", "")
    return env


def run(case, build, solver="xdemSolidFoam", check=True):
    """blockMesh, then the solver; returns the completed solver process (log in case/log.SOLVER)."""
    env = environment(build)
    with open(os.path.join(case, "log.blockMesh"), "w") as out:
        subprocess.run(["blockMesh"], cwd=case, env=env, stdout=out, stderr=subprocess.STDOUT, check=True)
    p = subprocess.run([os.path.join(build, "bin", solver)], cwd=case, env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, errors="replace", timeout=600)
    with open(os.path.join(case, "log." + solver), "w") as out:
        out.write(p.stdout)
    if check and p.returncode != 0:
        raise RuntimeError("%s failed (%d):\n%s" % (solver, p.returncode, p.stdout[-3000:]))
    return p


def write_case(case, mesh, D, mechanical, end_time, dt, write_interval, steady, n_correctors, tolerance,
               T=None, thermal=None, extra=()):
    """A box case: mesh (lo, hi, cells, patches) for solidcase.box_mesh, D and T the 0/ field bodies,
    mechanical/thermal the property dictionaries' bodies; extra: more (object, body) pairs."""
    foamcase.write(case, "blockMeshDict", solidcase.box_mesh(*mesh))
    foamcase.write(case, "D", D)
    if T is not None:
        foamcase.write(case, "T", T)
    foamcase.write(case, "mechanicalProperties", mechanical)
    foamcase.write(case, "thermalProperties", thermal or solidcase.thermal_properties(False, False))
    foamcase.write(case, "controlDict", foamcase.control_dict(end_time, dt, write_interval, write_precision=12,
                                                              application="xdemSolidFoam"))
    foamcase.write(case, "fvSchemes", solidcase.fv_schemes(steady))
    foamcase.write(case, "fvSolution", solidcase.fv_solution(n_correctors, tolerance))
    for obj, body in extra:
        foamcase.write(case, obj, body)
