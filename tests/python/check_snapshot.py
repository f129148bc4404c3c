#!/usr/bin/env python3
"""Checks that h5py and yt both read an ejecta snapshot and agree with
EXPECTED.json (written by the Rust test that made the snapshot).

usage: check_snapshot.py SNAPSHOT.h5 EXPECTED.json

EXPECTED.json keys: num_part, time, step, dimension, mass_sum, density_min,
density_max, particle_id, particle_coordinates ([x, y, z]). Exits 1 with a
message on the first mismatch.
"""
import json
import math
import sys

import h5py
import numpy as np

RTOL = 1e-12


def fail(msg):
    print(f"check_snapshot: {msg}", file=sys.stderr)
    sys.exit(1)


def close(what, got, want, rtol=RTOL):
    got = float(got)
    if not math.isclose(got, want, rel_tol=rtol, abs_tol=1e-300):
        fail(f"{what}: got {got!r}, expected {want!r}")


def check_h5py(path, exp):
    with h5py.File(path, "r") as f:
        h = f["Header"].attrs
        for name in ("Code", "Scheme", "CodeVersion"):
            if not isinstance(h[name], bytes):
                fail(f"Header/{name} is {type(h[name]).__name__}, expected fixed-length bytes")
        if h["Code"].decode() != "ejecta":
            fail(f"Header/Code is {h['Code']!r}")
        if int(h["NumPart_ThisFile"][0]) != exp["num_part"]:
            fail(f"NumPart_ThisFile[0] = {h['NumPart_ThisFile'][0]}, expected {exp['num_part']}")
        if int(h["Dimension"]) != exp["dimension"] or int(h["Step"]) != exp["step"]:
            fail("Dimension or Step differ")
        close("h5py Time", h["Time"], exp["time"], 0.0)
        p = f["PartType0"]
        close("h5py sum(Masses)", np.sum(p["Masses"][:]), exp["mass_sum"])
        close("h5py min(Density)", p["Density"][:].min(), exp["density_min"], 0.0)
        close("h5py max(Density)", p["Density"][:].max(), exp["density_max"], 0.0)
        coords = p["Coordinates"][:]
        if coords.shape != (exp["num_part"], 3):
            fail(f"Coordinates shape {coords.shape}")
        (k,) = np.nonzero(p["ParticleIDs"][:] == exp["particle_id"])[0]
        for axis, want in enumerate(exp["particle_coordinates"]):
            close(f"h5py Coordinates[{k}][{axis}]", coords[k, axis], want, 0.0)
        names = [n.decode() for n in f["Materials"].attrs["Names"]]
        for i, name in enumerate(names):
            if f["Materials"][str(i)].attrs["Name"].decode() != name:
                fail(f"Materials/{i}/Name differs from Materials/Names[{i}]")
        return coords, float(np.sum(p["InternalEnergy"][:]))


def bounding_box(coords):
    """yt's Gadget reader is 3D and needs a box of non-zero width on every
    axis; the header's BoxSize is 0 for open domains."""
    lo, hi = coords.min(axis=0), coords.max(axis=0)
    pad = 0.01 * max(float((hi - lo).max()), 1.0)
    return [[float(a) - pad, float(b) + pad] for a, b in zip(lo, hi)]


def check_yt(path, exp, coords, energy_sum):
    import yt

    yt.set_log_level(40)
    # The call documented in docs/snapshot-format.md.
    ds = yt.load(
        path,
        unit_base={
            "length": (1.0, "m"),
            "velocity": (1.0, "m/s"),
            "mass": (1.0, "kg"),
            "specific_energy": (1.0, "J/kg"),
        },
        bounding_box=bounding_box(coords),
    )
    if type(ds).__name__ != "GadgetHDF5Dataset":
        fail(f"yt picked {type(ds).__name__}, expected GadgetHDF5Dataset")
    close("yt current_time", ds.current_time.to("s").value, exp["time"])
    ad = ds.all_data()
    masses = ad["PartType0", "Masses"].to("kg").value
    if masses.size != exp["num_part"]:
        fail(f"yt reads {masses.size} particles, expected {exp['num_part']}")
    close("yt sum(Masses)", masses.sum(), exp["mass_sum"])
    rho = ad["PartType0", "Density"].to("kg/m**3").value
    close("yt min(Density)", rho.min(), exp["density_min"])
    close("yt max(Density)", rho.max(), exp["density_max"])
    ids = ad["PartType0", "ParticleIDs"].value
    (k,) = np.nonzero(ids == exp["particle_id"])[0]
    pos = ad["PartType0", "Coordinates"].to("m").value
    for axis, want in enumerate(exp["particle_coordinates"]):
        close(f"yt Coordinates[id {exp['particle_id']}][{axis}]", pos[k, axis], want)
    # Catches a wrong specific-energy unit (yt's default is (km/s)^2).
    close("yt sum(InternalEnergy)", ad["PartType0", "InternalEnergy"].to("J/kg").value.sum(), energy_sum)


def main():
    if len(sys.argv) != 3:
        fail("usage: check_snapshot.py SNAPSHOT.h5 EXPECTED.json")
    path, expected = sys.argv[1], sys.argv[2]
    with open(expected) as f:
        exp = json.load(f)
    coords, energy_sum = check_h5py(path, exp)
    check_yt(path, exp, coords, energy_sum)
    print(f"check_snapshot: {path}: h5py and yt agree ({exp['dimension']}D, {exp['num_part']} particles)")


if __name__ == "__main__":
    main()
