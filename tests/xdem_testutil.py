# SPDX-License-Identifier: GPL-3.0-or-later
"""Helpers for the Python tests and benchmarks of the XDEM programs.

Binaries are looked up in $XDEM_BUILD/bin (XDEM_BUILD = a CMake build
directory), else in <repo>/build/bin.

The missing-binary rule, for every suite (`require`, `requires`): a test whose
program, Debian tool or Python module is missing is skipped with a message that
names what is missing and how to get it; under CI (CI=true) or with
XDEM_REQUIRE_BINARIES=1 it fails instead: a broken build must not pass as "skipped".
"""
import concurrent.futures
import copy
import csv
import functools
import glob
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Columns the CSV of xdem-particle must have (spec).
PARTICLE_COLUMNS = ("time", "T_surface", "T_center", "T_mean", "mass", "energy",
                    "Q_convection", "Q_radiation", "Q_surface", "Q_volume",
                    "substeps", "lumped")


def load_case_module(case_dir, name="plot"):
    """Import a case's script (e.g. its plot.py) under a name of its own, with the case's own
    sibling modules (e.g. setup_cfd.py): several cases have a plot.py and a setup_cfd.py, and a
    plain import would hand every test the first one imported."""
    path = os.path.join(case_dir, name + ".py")
    unique = os.path.basename(os.path.normpath(case_dir)).replace("-", "_") + "_" + name
    siblings = [f[:-3] for f in os.listdir(case_dir) if f.endswith(".py")]
    saved = {m: sys.modules.pop(m) for m in siblings if m in sys.modules}
    sys.path.insert(0, case_dir)
    try:
        spec = importlib.util.spec_from_file_location(unique, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(case_dir)
        for m in siblings:
            sys.modules.pop(m, None)
        sys.modules.update(saved)
    return module


def build_dir():
    return os.path.abspath(os.environ.get("XDEM_BUILD") or os.path.join(REPO, "build"))


def binary(name):
    """Path of build/bin/<name> (may not exist)."""
    return os.path.join(build_dir(), "bin", name)


def binaries_required():
    return (os.environ.get("CI", "").lower() == "true"
            or os.environ.get("XDEM_REQUIRE_BINARIES", "") not in ("", "0"))


def skip_or_fail(msg):
    """Skip the test for a missing binary or tool, or fail it where binaries are required."""
    if binaries_required():
        raise AssertionError(msg + " (a failure under CI / XDEM_REQUIRE_BINARIES)")
    raise unittest.SkipTest(msg)


BUILD_HOWTO = "run scripts/bootstrap (or cmake --build build), or point XDEM_BUILD at a build directory"
LIGGGHTS_EXAMPLES = "/usr/share/doc/liggghts/examples/LIGGGHTS/Tutorials_public"


def _yade():
    # The launcher (imported as a module by cases/packed-bed-porosity/yade_fill.py) and
    # the Python package (yade-thermo/conduction_scene.py): both ship with Debian's yade.
    py = [d for d in glob.glob("/usr/lib/*/yade*/py") if os.path.isfile(os.path.join(d, "yade", "__init__.py"))]
    return "/usr/bin/yade" if py and os.path.isfile("/usr/bin/yade") else None


# What the tests need besides the programs of this build: how to find it, how to get it
# (scripts/bootstrap installs all of these Debian packages).
EXTERNAL = {
    "mpirun": (lambda: shutil.which("mpirun"), "Debian package openmpi-bin"),
    "liggghts": (lambda: shutil.which("liggghts"), "Debian package liggghts"),
    "liggghts-examples": (lambda: LIGGGHTS_EXAMPLES if os.path.isdir(LIGGGHTS_EXAMPLES) else None,
                          "Debian package liggghts-doc"),
    "yade": (_yade, "Debian packages yade and python3-yade"),
    "h5py": (lambda: "h5py" if importlib.util.find_spec("h5py") else None, "Debian package python3-h5py"),
}


def require(*needs):
    """The missing-binary rule.  Each need is a program of this build (build/bin/NAME,
    e.g. liggghts-xdem, xdemFoam, xdem-particle), a file of it given as a path relative
    to the build directory (lib/libxdem_porosity.so), or a key of EXTERNAL.  Returns the
    path (the list of paths for several needs); otherwise skips, or fails under CI,
    naming everything missing and how to get it."""
    found, missing = [], []
    for n in needs:
        if n in EXTERNAL:
            where, how = EXTERNAL[n]
            path = where()
            if path is None:
                missing.append("%s (install the %s; scripts/bootstrap installs it)" % (n, how))
        else:
            is_file = "/" in n  # a file of the build, e.g. lib/libxdem_porosity.so
            path = os.path.join(build_dir(), n) if is_file else binary(n)
            if not (os.path.isfile(path) and os.access(path, os.R_OK if is_file else os.X_OK)):
                missing.append("%s not built (looked for %s; %s)" % (n, path, BUILD_HOWTO))
                path = None
        found.append(path)
    if missing:
        skip_or_fail("missing: " + "; ".join(missing))
    return found[0] if len(found) == 1 else found


def requires(*needs):
    """Decorator form of require(), for a TestCase class (checked in setUpClass, before the
    class's own) or a test method (checked when it runs)."""
    def decorate(obj):
        if isinstance(obj, type):
            own = obj.__dict__.get("setUpClass")

            def setUpClass(cls):
                require(*needs)
                if own is not None:
                    own.__func__(cls)
                else:
                    super(obj, cls).setUpClass()
            obj.setUpClass = classmethod(setUpClass)
            return obj

        @functools.wraps(obj)
        def test(*args, **kw):
            require(*needs)
            return obj(*args, **kw)
        return test
    return decorate


def require_binary(testcase, name="xdem-particle"):
    """In setUpClass/setUp: path of build/bin/<name> (the rule of require)."""
    return require(name)


def require_binaries(*names):
    """In setUpClass/setUp: all these programs of the build (the rule of require)."""
    return require(*names)


def workers():
    """Parallel runs of the program (default: number of CPUs, at most 4)."""
    try:
        return max(1, int(os.environ.get("XDEM_TEST_JOBS", "")))
    except ValueError:
        return max(1, min(4, os.cpu_count() or 1))


class RunError(RuntimeError):
    def __init__(self, msg, result):
        super().__init__(msg)
        self.result = result


class Result:
    """Outcome of one xdem-particle run."""

    def __init__(self, case, proc, data, summary, header):
        self.case = case
        self.returncode = proc.returncode
        self.stdout = proc.stdout
        self.stderr = proc.stderr
        self.data = data          # dict column -> numpy array (None on failure)
        self.summary = summary    # dict from --summary (None if not asked / failed)
        self.header = header      # list of CSV column names

    def __getitem__(self, key):
        return self.data[key]


def read_csv(path):
    """Read a CSV with one header line -> (header, dict of float arrays)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError("%s is empty" % path)
    header = [h.strip() for h in rows[0]]
    body = [r for r in rows[1:] if r and any(c.strip() for c in r)]
    arr = np.array([[float(c) for c in r] for r in body], dtype=float).reshape(len(body), len(header))
    return header, {h: arr[:, i] for i, h in enumerate(header)}


def run_particle(case, summary=True, check=True, timeout=300, extra_args=(), raw_case=None,
                 case_path=None):
    """Run xdem-particle on `case` (a dict, written to a temp JSON file).

    raw_case: a string written verbatim instead of json.dumps(case) (bad input);
    case_path: pass this path as --case instead of writing a file.
    Returns a Result (with .output_exists and .leftover: files other than the
    case left in the run directory); with check=True a non-zero exit raises RunError.
    """
    exe = binary("xdem-particle")
    tmp = tempfile.mkdtemp(prefix="xdem-test-")
    try:
        out_path = os.path.join(tmp, "out.csv")
        sum_path = os.path.join(tmp, "summary.json")
        if case_path is None:
            case_path = os.path.join(tmp, "case.json")
            with open(case_path, "w") as f:
                f.write(raw_case if raw_case is not None else json.dumps(case, indent=1))
        cmd = [exe, "--case", case_path, "--output", out_path]
        if summary:
            cmd += ["--summary", sum_path]
        cmd += list(extra_args)
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              universal_newlines=True, timeout=timeout)
        data = header = summ = None
        if proc.returncode == 0:
            header, data = read_csv(out_path)
            if summary:
                with open(sum_path) as f:
                    summ = json.load(f)
        res = Result(case, proc, data, summ, header)
        res.output_exists = os.path.exists(out_path)
        res.leftover = sorted(set(os.listdir(tmp)) - {"case.json"})
        if check and proc.returncode != 0:
            raise RunError("xdem-particle failed (exit %d): %s\ncase: %s"
                           % (proc.returncode, proc.stderr.strip(), json.dumps(case)), res)
        return res
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def run_many(cases, **kw):
    """run_particle on a list of cases, in parallel (order preserved)."""
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers()) as ex:
        return list(ex.map(lambda c: run_particle(c, **kw), cases))


def conduction_case(geometry, Bi, cells=None, scheme=None, time_step=None, tolerance=None,
                    lumped="never", end_time=None, output_interval=None, props=None,
                    solver=True):
    """A case dict for the Robin problem `props` (an analytic_conduction.Case).

    solver=False leaves out the whole solver block and `cells` when None
    (program defaults).
    """
    p = props
    case = {
        "geometry": geometry,
        "radius": p.radius,
        "material": {"density": p.density, "specific_heat": p.specific_heat,
                     "conductivity": p.conductivity},
        "initial_temperature": p.T0,
        "ambient": {"temperature": p.T_inf, "heat_transfer_coefficient": p.h},
        "end_time": end_time if end_time is not None else p.time_scale,
        "output_interval": output_interval if output_interval is not None else p.time_scale / 100.0,
    }
    if cells is not None:
        case["cells"] = int(cells)
    if solver:
        s = {}
        if scheme is not None:
            s["scheme"] = scheme
        if time_step is not None:
            s["time_step"] = time_step
        if tolerance is not None:
            s["tolerance"] = tolerance
        if lumped is not None:
            s["lumped"] = lumped
        case["solver"] = s
    return case


def deep(case):
    return copy.deepcopy(case)


def orders(errors, ratio=2.0):
    """Observed orders log_ratio(e_k / e_{k+1}) between consecutive levels."""
    e = np.asarray(errors, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.log(e[:-1] / e[1:]) / np.log(ratio)


def verbose():
    return os.environ.get("XDEM_TEST_QUIET", "") in ("", "0")


def report(text):
    """Print measured numbers (unittest shows them with the test output)."""
    if verbose():
        print(text, flush=True)
