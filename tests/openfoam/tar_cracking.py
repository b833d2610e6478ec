# SPDX-License-Identifier: GPL-3.0-or-later
"""Tar cracking in the gas (Table 2's k_G2, tar -> gas, through OpenFOAM's chemistry
model in xdemFoam): nitrogen with a little tar flows up an empty 0.1 m column at
1000 K.  One tiny particle near the outlet keeps the coupling alive (alpha 0: no heat).
Used by tests/test_coupling_species.py.

At constant density (the tar is dilute) and temperature the steady tar fraction obeys
    D Y'' - u Y' - k Y = 0,  Y(0) = Y_in,  Y'(L) = 0
(axial diffusion D = mu / (Sc rho) with Sc = 1, k = A exp(-Ea / (R T)) of Table 2), whose
solution is Y = a exp(r1 z) + c exp(r2 (z - L)), r = (u -+ sqrt(u^2 + 4 k D)) / (2 D).  (Plug
flow, Y_in exp(-k L / u), would be 3.4 % lower at the outlet: the Peclet number u L / D is 80.)"""
import os

import numpy as np

import foamcase
import xdem_cases as xc

R = 8.314462618
# Table 2, k_G2 (Groenli): tar -> gas, A 2.3e4 1/s, Ea 80 kJ/mol, dh -50 kJ/kg (exothermic)
K_G2 = dict(A=2.3e4, Ea=80e3, dh=-50e3)
DEFAULTS = dict(T=1000.0, u=0.1, L=0.1, W=0.01, cells=50, Y_tar=1e-3, t_end=2.0, dt_fluid=0.01, every=10,
                timeout=20)
M_TAR, M_GAS, M_N2 = 0.110, 0.030, 0.0280134   # kg/mol; tar and gas as in the presets (mechanism.md)
MU = 4.2e-5   # Pa s, all three gases (nitrogen near 1000 K)


def rate_constant(T):
    return K_G2["A"] * np.exp(-K_G2["Ea"] / (R * T))


def steady_profile(p, z):
    """The exact steady Y_tar at heights z (the ODE above)."""
    k = rate_constant(p["T"])
    m_mix = 1.0 / ((1.0 - p["Y_tar"]) / M_N2 + p["Y_tar"] / M_TAR)
    rho = 101325.0 * m_mix / (R * p["T"])
    D = MU / rho
    u, L = p["u"], p["L"]
    q = np.sqrt(u * u + 4 * k * D)
    r1, r2 = (u - q) / (2 * D), (u + q) / (2 * D)
    # Y = a exp(r1 z) + c exp(r2 (z - L)): Y(0) = Y_in and Y'(L) = 0 (no overflow for r2 L >> 1)
    c_per_a = -r1 * np.exp(r1 * L) / r2
    a = p["Y_tar"] / (1.0 + c_per_a * np.exp(-r2 * L))
    return a * np.exp(r1 * z) + a * c_per_a * np.exp(r2 * (z - L))


def write_case(case, p):
    # Constant-property gases (hConst, const transport, ideal gas at 101325 Pa); the heat of
    # formation of 'gas' carries the reaction heat: Hf_tar - Hf_gas = -dh per kg of tar.
    species = [foamcase.constant_specie("N2", M_N2, 1040.0, MU, 0.066, p_ref=101325.0),
               foamcase.constant_specie("tar", M_TAR, 1500.0, MU, 0.066, p_ref=101325.0),
               foamcase.constant_specie("gas", M_GAS, 1100.0, MU, 0.066, p_ref=101325.0, hf=K_G2["dh"])]
    thermo = foamcase.thermophysical_properties(species, constant=True, inert="N2", reacting=True)
    nu = M_TAR / M_GAS   # moles of gas per mole of tar: the mass yield 1 of Table 2
    extra = {"reactions": foamcase.reactions(["N2", "tar", "gas"],
                                             [("k_G2", "tar = %.17ggas" % nu, K_G2["A"], K_G2["Ea"] / R)]),
             "thermo.gas": foamcase.species_blocks(species),
             "chemistryProperties": foamcase.chemistry_properties()}
    energy = dict(T0=p["T"], T_in=p["T"], scheme="Gauss linearUpwind grad(T)", thermo=thermo, extra=extra,
                  species=[("N2", 1.0 - p["Y_tar"], 1.0 - p["Y_tar"]), ("tar", p["Y_tar"], p["Y_tar"]),
                           ("gas", 0.0, 0.0)])
    n_steps = int(round(p["t_end"] / p["dt_fluid"]))
    cfd = dict(size=(p["W"], p["W"], p["L"]), cells=(1, 1, p["cells"]), U_in=p["u"], dt=p["dt_fluid"],
               end_time=(n_steps + 2) * p["dt_fluid"], write_interval=n_steps, gravity=(0.0, 0.0, 0.0),
               voidage_model="centre", timeout=p["timeout"], energy=energy, p_tolerance=1e-13)
    d = 2e-4
    particles = np.array([(1, 0.5 * p["W"], 0.5 * p["W"], p["L"] - 0.5 * p["L"] / p["cells"], d, 2500.0)])
    heat = "\n".join(["fix ftco all property/global thermalConductivity peratomtype 1.0",
                      "fix ftca all property/global thermalCapacity peratomtype 1000",
                      "fix hc all heat/gran/conduction initial_temperature %.17g" % p["T"]])
    dem = dict(every=p["every"], dt=p["dt_fluid"] / p["every"], steps=n_steps * p["every"], move=False,
               gravity=False, bottom_wall=False, sample="average", timeout=p["timeout"],
               couple_keywords="heat_transfer constant heat_transfer_coefficient 0", extra_fix=heat)
    xc.write_coupled_case(case, cfd, ((0, p["W"]), (0, p["W"]), (0, p["L"])), particles, dem, skin=0.1 * d)
    return n_steps


def read_cells(cfd, field, t):
    path = os.path.join(cfd, t, field)
    text = open(path).read()
    body = text[text.index("internalField"):]
    if "nonuniform" not in body.split("\n")[0]:
        return None
    return np.array([float(v) for v in body.split("(", 1)[1].split(")", 1)[0].split()])


def run(work, overrides=None, name="cracking"):
    p = dict(DEFAULTS, **(overrides or {}))
    case = os.path.join(work, name)
    n = write_case(case, p)
    xc.run_case(case, timeout=60, wall_timeout=600)
    cfd = os.path.join(case, "cfd")
    times = sorted((d for d in os.listdir(cfd) if d.replace(".", "").isdigit() and float(d) > 0), key=float)
    t = times[-1]
    S = np.loadtxt(os.path.join(cfd, "postProcessing", "xdemCoupling", "0", "species.dat"), ndmin=2)
    E = np.loadtxt(os.path.join(cfd, "postProcessing", "xdemCoupling", "0", "energy.dat"), ndmin=2)
    return dict(params=p, case=case, Y_tar=read_cells(cfd, "tar", t), T=read_cells(cfd, "T", t), species=S,
                energy=E, steps=n)
