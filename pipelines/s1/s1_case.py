#!/usr/bin/python3
"""S1 by capillary number and viscosity ratio (issue #36): the flowsolver keys of one case.

usage: s1_case.py MEMBRANE_H5 SCENE_TOML CA LAMBDA

Prints the overrides that put one RBC of this membrane file in the shear channel of this scene
at capillary number Ca = eta_o g R / mu and viscosity ratio lambda = eta_i / eta_o:
  --set channel.shear_stress=<tau> --set fluid.cytoplasm_viscosity=<lambda eta_o>
with eta_o the scene's plasma viscosity (fluid.plasma_viscosity, default 0.001 Pa s), mu the
membrane's small-strain shear modulus (wlc-pow: mu0; harmonic springs: sqrt(3) K_S / 4), R =
sqrt(A0 / 4 pi) the radius of the sphere of the cell's area, and tau = eta_o g = Ca mu / R
(independent of eta_o). lambda is reached by the cytoplasm's viscosity, not the plasma's: a
viscous outer medium would shorten the viscous step by as much.

Bad input exits 2 with one line naming the file and the item: a missing or unreadable file, a
membrane file without finite positive moduli or A0, a scene that is not TOML or has a non-finite
plasma viscosity, a Ca or lambda that is not a finite positive number.
"""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))  # runs.py
import runs  # noqa: E402

WHO = "s1_case.py"
PLASMA_VISCOSITY_DEFAULT = 0.001  # Pa s, flowsolver's schema default


def positive(text, what):
    try:
        x = float(text)
    except ValueError:
        x = math.nan
    if not (math.isfinite(x) and x > 0):
        raise SystemExit(f"{WHO}: {what}: expected a finite positive number, got '{text}'")
    return x


def membrane(path):
    """(mu in N/m, R in um) of a membrane file."""
    if not os.path.isfile(path):
        raise SystemExit(f"{WHO}: {path}: no such membrane file")
    with runs.h5_file(path, WHO) as f:
        if "moduli" not in f or "reference" not in f:
            raise SystemExit(f"{WHO}: {path}: no group moduli or reference: not a membrane file")
        stretching = runs.h5_text(f["moduli"], "stretching", path, WHO, default="harmonic")
        if stretching == "wlc-pow":
            mu = runs.h5_number(f["moduli"], "mu0_N_per_m", path, WHO, "moduli")
        elif stretching == "harmonic":
            mu = math.sqrt(3.0) / 4.0 * runs.h5_number(f["moduli"], "K_S_N_per_m", path, WHO, "moduli")
        else:
            raise SystemExit(f"{WHO}: {path}: attribute moduli/stretching: expected harmonic or wlc-pow, got "
                             f"'{stretching}'")
        A0 = runs.h5_number(f["reference"], "A0_um2", path, WHO, "reference")
    if not (mu > 0 and A0 > 0):
        raise SystemExit(f"{WHO}: {path}: shear modulus {mu} N/m, A0 {A0} um^2: expected positive values")
    return mu, math.sqrt(A0 / (4 * math.pi))


def plasma_viscosity(path):
    import tomllib
    try:
        with open(path, "rb") as f:
            sc = tomllib.load(f)
    except (OSError, ValueError) as e:
        raise SystemExit(f"{WHO}: {path}: cannot read the scene ({e})")
    v = sc.get("fluid", {}).get("plasma_viscosity", PLASMA_VISCOSITY_DEFAULT) if isinstance(sc.get("fluid", {}), dict) \
        else PLASMA_VISCOSITY_DEFAULT
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
        raise SystemExit(f"{WHO}: {path}: fluid.plasma_viscosity: expected a finite positive number (Pa s), got {v!r}")
    return float(v)


def case(membrane_h5, scene_toml, ca, lam):
    """{"tau": Pa, "eta_i": Pa s, "eta_o": Pa s, "mu": N/m, "R": um, "rate": 1/s} of one case."""
    mu, R = membrane(membrane_h5)
    eta_o = plasma_viscosity(scene_toml)
    tau = ca * mu / (R * 1e-6)
    return {"tau": tau, "eta_i": lam * eta_o, "eta_o": eta_o, "mu": mu, "R": R, "rate": tau / eta_o}


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 4:
        raise SystemExit(f"{WHO}: expected MEMBRANE_H5 SCENE_TOML CA LAMBDA, got {len(argv)} argument(s)")
    c = case(argv[0], argv[1], positive(argv[2], "CA"), positive(argv[3], "LAMBDA"))
    print(f"--set channel.shear_stress={c['tau']:.10g} --set fluid.cytoplasm_viscosity={c['eta_i']:.10g}")


if __name__ == "__main__":
    runs.cli(main)
