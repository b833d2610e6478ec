# SPDX-License-Identifier: GPL-3.0-or-later
"""Helpers for the Python tests and benchmarks of the XDEM programs.

Binaries are looked up in $XDEM_BUILD/bin (XDEM_BUILD = a CMake build
directory), else in <repo>/build/bin.  When a binary is missing the tests are
skipped, except under CI (CI=true) or with XDEM_REQUIRE_BINARIES=1, where a
missing binary is a failure: a broken build must not pass as "skipped".
"""
import concurrent.futures
import copy
import csv
import json
import os
import shutil
import subprocess
import tempfile
import unittest

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Columns the CSV of xdem-particle must have (spec).
PARTICLE_COLUMNS = ("time", "T_surface", "T_center", "T_mean", "mass", "energy",
                    "Q_convection", "Q_radiation", "Q_surface", "Q_volume",
                    "substeps", "lumped")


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
        raise AssertionError(msg)
    raise unittest.SkipTest(msg)


def require_binary(testcase, name="xdem-particle"):
    """In setUpClass/setUp: skip (or fail under CI) when the binary is absent."""
    path = binary(name)
    if os.path.isfile(path) and os.access(path, os.X_OK):
        return path
    skip_or_fail("%s not built (looked for %s; set XDEM_BUILD or build with cmake)" % (name, path))


def require_binaries(*names):
    """In setUpClass/setUp: skip (or fail under CI) unless all these binaries are built."""
    if not all(os.access(binary(n), os.X_OK) for n in names):
        skip_or_fail("%s not built in %s" % (" / ".join(names), build_dir()))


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
