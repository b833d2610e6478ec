# SPDX-License-Identifier: GPL-3.0-or-later
"""Writes and reads xdemSolidFoam cases (OpenFOAM v1912, ascii) from Python.

Dictionaries beyond foamcase.py's: a box mesh with one named patch per face,
mechanicalProperties, thermalProperties, the solid's fvSchemes/fvSolution; and a
reader of written internal fields.  Keywords: doc/xdemSolidFoam.md."""
import os
import re

import numpy as np

import foamcase

FACES = {"xmin": "(0 4 7 3)", "xmax": "(1 2 6 5)", "ymin": "(0 1 5 4)", "ymax": "(3 7 6 2)",
         "zmin": "(0 3 2 1)", "zmax": "(4 5 6 7)"}


def box_mesh(lo, hi, cells, patches):
    """blockMeshDict of the box [lo, hi] (m), cells (nx, ny, nz); patches: {face: (name, type)}
    for the faces xmin ... zmax (faces with the same name form one patch)."""
    groups = {}
    for face in FACES:
        name, kind = patches[face]
        groups.setdefault((name, kind), []).append(FACES[face])
    (x0, y0, z0), (X, Y, Z) = lo, hi
    vertices = [(x0, y0, z0), (X, y0, z0), (X, Y, z0), (x0, Y, z0), (x0, y0, Z), (X, y0, Z), (X, Y, Z), (x0, Y, Z)]
    return ("\nconvertToMeters 1;\nvertices\n(\n%s\n);\nblocks ( hex (0 1 2 3 4 5 6 7) (%d %d %d) simpleGrading (1 1 1) );\n"
            "edges ();\nboundary\n(\n%s);\nmergePatchPairs ();\n"
            % ("\n".join("    " + foamcase.vector(v) for v in vertices), cells[0], cells[1], cells[2],
               "".join("    %s { type %s; faces (%s); }\n" % (name, kind, " ".join(faces))
                       for (name, kind), faces in groups.items())))


def mechanical_properties(rho, E, nu, plane_stress=False, mass_damping=0.0):
    """constant/mechanicalProperties: density (kg/m3), Young's modulus (Pa), Poisson's ratio,
    plane stress for 2-D sections, mass-proportional damping (1/s)."""
    return foamcase._entries([("rho", rho), ("E", E), ("nu", nu), ("planeStress", "true" if plane_stress else "false"),
                              ("massDamping", mass_damping)])


def thermal_properties(energy, thermal_stress, C=None, k=None, alpha=None, Tref=None):
    """constant/thermalProperties: solve the solid energy equation (specific heat C J/(kg K),
    conductivity k W/(m K)); thermal stress of T - Tref (K) with expansion alpha (1/K)."""
    rows = [("energy", "true" if energy else "false"), ("thermalStress", "true" if thermal_stress else "false")]
    rows += [(key, v) for key, v in (("C", C), ("k", k), ("alpha", alpha), ("Tref", Tref)) if v is not None]
    return foamcase._entries(rows)


def fv_schemes(steady):
    """fvSchemes: static (steadyState time derivatives) or dynamic (Euler, central d2dt2)."""
    time = "steadyState" if steady else "Euler"
    return ("\nd2dt2Schemes { default %s; }\nddtSchemes { default %s; }\ngradSchemes { default leastSquares; }\n"
            "divSchemes { default none; div(sigmaD) Gauss linear; }\n"
            "laplacianSchemes { default Gauss linear corrected; }\ninterpolationSchemes { default linear; }\n"
            "snGradSchemes { default corrected; }\n" % (time, time))


def fv_solution(n_correctors, tolerance, d_tolerance=1e-12, rel_tol=0.1):
    """fvSolution: GAMG for D (relTol rel_tol: each segregated iteration needs only an
    approximate solve) and T (converged: the heat balance closes); `solid` { nCorrectors,
    convergenceTolerance } of the segregated iteration per time step."""
    return ("\nsolvers\n{\n    D { solver GAMG; smoother GaussSeidel; tolerance %s; relTol %s; }\n"
            "    T { solver PCG; preconditioner DIC; tolerance 1e-15; relTol 0; }\n}\n"
            "solid { nCorrectors %d; convergenceTolerance %s; }\n"
            % (foamcase.value(d_tolerance), foamcase.value(rel_tol), n_correctors, foamcase.value(tolerance)))


def read_internal(case, time, name):
    """The internal field `name` at `time` as an array (n,) or (n, components); a uniform
    field as one row."""
    with open(os.path.join(case, str(time), name)) as f:
        text = f.read()
    body = text[text.index("internalField"):]
    m = re.match(r"internalField\s+uniform\s+([^;]+);", body)
    if m:
        return np.array([float(x) for x in m.group(1).strip("() ").split()])
    n = int(re.search(r"nonuniform\s+List<\w+>\s*(\d+)", body).group(1))
    start = body.index("(", body.index("List<")) + 1
    numbers = re.findall(r"[-+0-9.eE]+", body[start:body.index(";", start)])
    data = np.array([float(x) for x in numbers[:n * (len(numbers) // n)]])
    return data.reshape(n, -1).squeeze()
