# SPDX-License-Identifier: GPL-3.0-or-later
"""XDEM particle conversion inside YADE: every sphere of a YADE scene carries the resolved
state of `fix xdem/conversion` (radial temperature profile, species, pore gas), advanced by
the Python module `xdem` (build/python) from the fix's own keywords.

    from xdem_engine import XdemConversion, keywords_from_fix
    kw, loads = keywords_from_fix(open("in.pyrolysis").read(), {"px": 1})
    eng = XdemConversion(kw, O.bodies, ids, surroundings=my_gas, per_particle=loads)
    O.engines = O.engines + [PyRunner(iterPeriod=10, command="eng.update()")]
    eng.start(O)        # the clock starts at the current iteration

Why Python on the module and not a YADE plugin: YADE 2023.02a loads the lib*.so it finds
in its package's library directory (/usr/lib/x86_64-linux-gnu/yade-double, at import), but
Debian ships no YADE headers (the packages are yade, libyade, python3-yade, yade-doc; no
-dev package), so a C++ engine would have to be compiled against YADE's source of exactly
that version and configuration (Real type, Eigen, Boost) and copied into a system
directory: in effect a rebuild.  The module is imported by the same /usr/bin/python3 that
runs YADE, and the per-particle work is still the core's C++ (one `advance` call for all
spheres per update).

Contact conduction comes from the module (`xdem.contact_conductance`, the core's
contact_conduction.h, the model of `fix xdem/conduction`), not from YADE's ThermalEngine:
ThermalEngine integrates its own lumped temperature with `particleCp` (the heat would not
reach the resolved outer cell), needs a FlowEngine triangulation, and its conductance laws
(Kern: 2 (k1 + k2) rc^2 / d; Hertz from the YADE contact force) cannot express the law of
the LIGGGHTS runs (stock heat/gran/conduction: G = 4 k1 k2 / (k1 + k2) sqrt(pi a^2), i.e.
the core's `contact_area overlap distance constriction area_scale pi`).

Semantics follow the fix (doc/fix_xdem_conversion.md, "Sub-cycling"): an update every
`every` YADE steps advances all particles over the elapsed time with the loads evaluated
once, at the end of the interval; the contact power is taken from the surface
temperatures of the previous update and held over the interval (the fix: stock heatFlux
from `Temp`, which changes only at its updates)."""
import re

import numpy as np

import xdem

# Keywords of fix xdem/conversion that belong to the LIGGGHTS adapter, not to the particle
# case (doc/python-module.md), with their number of values.
FIX_ONLY = {"every": 1, "update_mass": 1, "update_radius": 1, "couple_heat_flux": 1, "h5_file": 1, "h5_every": 1,
            "h5_fields": 1, "h5_group": 1}


def substitute(text, variables):
    """LIGGGHTS variable substitution of ${name} and $x in an input line."""
    def value(name):
        if name not in variables:
            raise KeyError("variable '%s' of the input is not given" % name)
        v = variables[name]
        return "%.15g" % v if isinstance(v, float) else str(v)
    text = re.sub(r"\$\{(\w+)\}", lambda m: value(m.group(1)), text)
    return re.sub(r"\$([A-Za-z])", lambda m: value(m.group(1)), text)


def keywords_from_fix(script, variables):
    """Keywords of the particle case of the (first) `fix ... xdem/conversion` statement of a
    LIGGGHTS input text, variables substituted.  Returns (keywords, loads): the keyword
    string for xdem.Batch without the fix-only keywords, and {keyword: variable name} of
    the loads given as v_NAME (per-particle values the scene must pass to advance(); the
    keyword keeps a placeholder number so the case assembles with the same options)."""
    text = re.sub(r"&[ \t]*(#[^\n]*)?\n", " ", script)
    line = next((l for l in text.splitlines() if re.match(r"\s*fix\s+\S+\s+\S+\s+xdem/conversion\b", l)), None)
    if line is None:
        raise ValueError("no 'fix ... xdem/conversion' statement in the input")
    line = substitute(line.split("#")[0], variables)
    words = line.split()[4:]
    out, loads, i = [], {}, 0
    while i < len(words):
        w = words[i]
        if w in FIX_ONLY:
            i += 1 + FIX_ONLY[w]
            continue
        if i + 1 < len(words) and words[i + 1].startswith("v_"):
            loads[w] = words[i + 1][2:]
            out += [w, "1"]
            i += 2
            continue
        out.append(w)
        i += 1
    return " ".join(out), loads


def stock_overlap_ratio(young, young_original, poisson=None, exponent=1.5):
    """Overlap factor of stock `heat/gran/conduction area_correction yes` for one material:
    the overlap the contact would have at the real Young's modulus, (E*/E*_orig)^(1/exponent)
    (Hertz: exponent 3/2; equal Poisson ratios cancel)."""
    return (young / young_original) ** (1.0 / exponent)


class XdemConversion:
    """The engine: a batch of the module for the spheres `ids` of a YADE scene, advanced by
    `update()` (call it from a PyRunner every N steps: the fix's `every`; each update
    advances over the YADE time elapsed since the previous one).

    keywords     the particle keywords (xdem.Batch syntax; e.g. from keywords_from_fix)
    bodies       O.bodies; ids: the body ids of the spheres, in the batch's order
    surroundings callable(t, pos (n,3), vel (n,3)) -> dict of advance() loads (numbers or
                 per-particle arrays) at time t; `per_particle` lists the keywords that must
                 be in it (the v_NAME loads of the fix)
    contact      None (no contact conduction) or a dict for xdem.contact_conductance:
                 contact_area, distance, area_scale, conductivity (W/(m K)) and
                 overlap_ratio (the overlap is scaled by it before the geometry, like the
                 stock area correction; 1: YADE's overlap as it is)
    frozen       positions, velocities and the contact list are read once (a bed that does
                 not move); otherwise at every update
    t0           time of the scene's first step (the loads' clock; LIGGGHTS' `time`)
    update_mass  write the particle mass into the YADE bodies (like `rmass`) at each update"""

    def __init__(self, keywords, bodies, ids, surroundings, per_particle=(), contact=None, frozen=True,
                 t0=0.0, update_mass=True):
        self.bodies, self.ids = bodies, list(ids)
        self.omega = None
        radius = np.array([bodies[i].shape.radius for i in self.ids])
        density = None
        if "density" not in keywords.split():
            # as the fix: rmass / volume where the keyword is not given
            density = np.array([bodies[i].state.mass for i in self.ids]) / (4.0 / 3.0 * np.pi * radius ** 3)
        self.batch = xdem.Batch(keywords, radius, density)
        self.surroundings, self.per_particle = surroundings, tuple(per_particle)
        self.contact, self.frozen, self.t0, self.update_mass = contact, frozen, float(t0), update_mass
        self.index = {b: k for k, b in enumerate(self.ids)}
        self.iter0 = None
        self.time = self.t0
        self.history = []
        self._pos = self._vel = None
        self._pairs = None
        self.contacts = 0
        self.record()

    # --- scene state ---------------------------------------------------------------
    def _read_bodies(self):
        n = len(self.ids)
        pos, vel = np.empty((n, 3)), np.empty((n, 3))
        for k, b in enumerate(self.ids):
            s = self.bodies[b].state
            pos[k] = tuple(s.pos)
            vel[k] = tuple(s.vel)
        self._pos, self._vel = pos, vel

    def _read_contacts(self, interactions):
        """Pairs (i, j) of the batch and their conductance G (W/K) from YADE's overlaps."""
        c = self.contact
        i1, i2, dn = [], [], []
        for I in interactions:
            if not I.isReal:
                continue
            a, b = self.index.get(I.id1), self.index.get(I.id2)
            if a is None or b is None:
                continue  # walls and bodies outside the batch: adiabatic, as in the LIGGGHTS runs
            i1.append(a)
            i2.append(b)
            dn.append(I.geom.penetrationDepth)
        i1, i2, dn = np.array(i1, dtype=int), np.array(i2, dtype=int), np.array(dn)
        R = self.batch.radius
        overlap = dn * c.get("overlap_ratio", 1.0)
        d = R[i1] + R[i2] - overlap
        lam = c["conductivity"]
        G = xdem.contact_conductance(R[i1], R[i2], d, lam, lam, contact_area=c.get("contact_area", "hertz"),
                                     distance=c.get("distance", "constriction"),
                                     area_scale=c.get("area_scale", 1.0))
        self._pairs = (i1, i2, np.asarray(G, dtype=float))
        self.contacts = len(i1)

    def contact_power(self):
        """W into each particle from its contacts, at the current surface temperatures."""
        n = len(self.ids)
        if self._pairs is None or len(self._pairs[0]) == 0:
            return np.zeros(n)
        i1, i2, G = self._pairs
        Ts = self.batch.surface_temperature
        flux = G * (Ts[i2] - Ts[i1])  # into particle i1
        return np.bincount(i1, flux, n) - np.bincount(i2, flux, n)

    # --- the update ------------------------------------------------------------------
    def update(self):
        O = self.omega
        if self.iter0 is None:
            raise RuntimeError("XdemConversion.start(O) must be called before the first update")
        steps = O.iter - self.iter_last
        if steps <= 0:
            return
        dt = steps * O.dt
        if self._pos is None or not self.frozen:
            self._read_bodies()
        if self.contact is not None and (self._pairs is None or not self.frozen):
            self._read_contacts(O.interactions)
        P = self.contact_power() if self.contact is not None else None
        t_end = self.t0 + (O.iter - self.iter0) * O.dt
        loads = dict(self.surroundings(t_end, self._pos, self._vel))
        missing = [k for k in self.per_particle if k not in loads]
        if missing:
            raise ValueError("surroundings() did not give %s (v_NAME loads of the fix)" % ", ".join(missing))
        if P is not None:
            loads["surface_power"] = P + loads.get("surface_power", 0.0)
        self.batch.advance(dt, **loads)
        self.iter_last = O.iter
        self.time = t_end
        if self.update_mass and self.batch.converting:  # inert particles keep their mass
            for k, m in enumerate(self.batch.mass()):
                self.bodies[self.ids[k]].state.mass = m
        self.record()

    def start(self, omega):
        """Bind to the scene: the clock starts at the current iteration."""
        self.omega = omega
        self.iter0 = self.iter_last = omega.iter

    def record(self):
        m = self.batch.mass()
        tm = self.batch.mean_temperature()
        self.history.append((self.time, float(m.sum()), float(np.dot(m, tm) / m.sum()),
                             float(self.batch.surface_temperature.mean())))


