#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Element balances (C, H, O, N, ...) of an xdemFoam run from its species balances.

xdemFoam writes the one mass-balance log, postProcessing/xdemCoupling/<t0>/species.dat
(per coupling step and species: mass in the gas before and after, outflow, release by the
particles, production by gas reactions, residual).  This reads it with the element
composition of every species (the `elements` entries of constant/thermo.gas, which the
chemistry reader needs anyway) and writes elements.dat next to it, the same six columns per
element: mass of the element in the gas before and after the step (kg), outflow (kg/s),
released by the particles (kg/s), produced by the gas reactions (kg/s; zero for reactions
that conserve the element) and residual (kg/s).

An element's mass fraction in species k is n_ek W_e / sum_e' n_e'k W_e' (standard atomic
weights): normalised over the species' own elements, so the element columns sum to the
species' columns exactly (a thermo molWeight may differ from the sum of its atoms in the
5th digit, e.g. N2 28.0134 vs 28.014).

    element_balance.py CFD_CASE      (writes elements.dat, prints the totals over the run)"""
import os
import re
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import foamcase  # noqa: E402

WIDTH = 6          # columns per book in species.dat and elements.dat
FIRST = 2          # step, time


def balance_dir(cfd):
    base = os.path.join(cfd, "postProcessing", "xdemCoupling")
    starts = sorted(os.listdir(base), key=float)
    return os.path.join(base, starts[0])


def read_species(cfd):
    """species.dat as an array and the species names of its books (after the gas book)."""
    path = os.path.join(balance_dir(cfd), "species.dat")
    head = open(path).readline()
    names = head.split("then per species")[1].split("the same six")[0].split()
    return np.loadtxt(path, ndmin=2), names


def book(S, names, name):
    """(old, new, outflow, released, reaction, residual) columns of 'gas' or a species."""
    k = FIRST if name == "gas" else FIRST + WIDTH * (1 + names.index(name))
    return tuple(S[:, k + j] for j in range(WIDTH))


def read_elements(cfd):
    """{species: {element: atoms}} from the `elements { C 1; O 1; }` entries of constant/thermo.gas."""
    text = open(os.path.join(cfd, "constant", "thermo.gas")).read()
    comp = {}
    for m in re.finditer(r"^(\S+)\s*\{(.*?)^\}", text, re.M | re.S):
        e = re.search(r"elements\s*\{([^}]*)\}", m.group(2))
        if e:
            comp[m.group(1)] = {a: int(n) for a, n in re.findall(r"(\w+)\s+(\d+)\s*;", e.group(1))}
    return comp


def mass_fractions(comp):
    """{species: {element: mass fraction}} (normalised over the species' atoms)."""
    out = {}
    for sp, atoms in comp.items():
        w = {e: n * foamcase.ATOMIC_WEIGHTS[e] for e, n in atoms.items()}
        total = sum(w.values())
        out[sp] = {e: v / total for e, v in w.items()}
    return out


def element_books(cfd):
    """(S, names, {element: 6 columns}) of the run."""
    S, names = read_species(cfd)
    comp = read_elements(cfd)
    missing = [n for n in names if n not in comp]
    if missing:
        sys.exit("element_balance: species %s have no elements entry in %s"
                 % (" ".join(missing), os.path.join(cfd, "constant", "thermo.gas")))
    y = mass_fractions(comp)
    elements = sorted({e for sp in names for e in y[sp]})
    books = {}
    for e in elements:
        cols = [np.zeros(len(S)) for _ in range(WIDTH)]
        for sp in names:
            for j, c in enumerate(book(S, names, sp)):
                cols[j] = cols[j] + y[sp].get(e, 0.0) * c
        books[e] = cols
    return S, names, books


def write(cfd):
    S, names, books = element_books(cfd)
    path = os.path.join(balance_dir(cfd), "elements.dat")
    with open(path, "w") as f:
        f.write("# per coupling step: step time; then per element %s the six columns of species.dat: "
                "mass_old mass_new (kg) outflow released reaction residual (kg/s); from species.dat and the "
                "elements entries of constant/thermo.gas (openfoam-coupling/element_balance.py)\n"
                % " ".join(books))
        rows = np.column_stack([S[:, 0], S[:, 1]] + [c for e in books for c in books[e]])
        np.savetxt(f, rows, fmt="%.17g")
    return path, books


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    cfd = sys.argv[1]
    S, _names = read_species(cfd)
    dt = S[1, 1] - S[0, 1] if len(S) > 1 else S[0, 1]
    path, books = write(cfd)
    print("element_balance: %s" % path)
    for e, (old, new, out, rel, reac, res) in books.items():
        gap = new[-1] - old[0] + np.sum(out) * dt - np.sum(rel) * dt - np.sum(reac) * dt
        print("  %-2s in the gas %.6e -> %.6e kg, released %.6e kg, out %.6e kg, by reactions %.3e kg, "
              "balance %.3e kg" % (e, old[0], new[-1], np.sum(rel) * dt, np.sum(out) * dt, np.sum(reac) * dt, gap))


if __name__ == "__main__":
    main()
