#!/usr/bin/env python3
"""Plots one field of an ejecta snapshot.

usage: plot_snapshot.py SNAPSHOT.h5 [--field Density] [--out FILE.png]

1D: the field against x. 2D: x-y scatter coloured by the field. 3D: the same
for a thin slab around the middle z (two median smoothing lengths thick).
Vector fields are shown by magnitude. Needs h5py and matplotlib
(scripts/python-env.sh sets them up).
"""
import argparse
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

UNITS = {
    "Coordinates": "m",
    "Velocities": "m/s",
    "Masses": "kg",
    "Density": "kg/m³",
    "InternalEnergy": "J/kg",
    "SmoothingLength": "m",
    "Pressure": "Pa",
    "SoundSpeed": "m/s",
}


def text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("snapshot")
    parser.add_argument("--field", default="Density")
    parser.add_argument("--out", help="image file (default: SNAPSHOT with .png)")
    args = parser.parse_args()
    out = args.out or os.path.splitext(args.snapshot)[0] + ".png"

    with h5py.File(args.snapshot, "r") as f:
        header = f["Header"].attrs
        dim = int(header["Dimension"])
        time = float(header["Time"])
        step = int(header["Step"])
        scheme = text(header["Scheme"])
        particles = f["PartType0"]
        if args.field not in particles:
            available = ", ".join(particles.keys())
            sys.exit(f"plot_snapshot: no field {args.field} (available: {available})")
        pos = particles["Coordinates"][:]
        values = particles[args.field][:].astype(float)
        h = particles["SmoothingLength"][:] if "SmoothingLength" in particles else None

    label = args.field
    if values.ndim == 2:
        values = np.linalg.norm(values, axis=1)
        label = f"|{args.field}|"
    if args.field in UNITS:
        label += f" ({UNITS[args.field]})"

    fig, ax = plt.subplots(figsize=(7, 5) if dim == 1 else (7, 6))
    if dim == 1:
        order = np.argsort(pos[:, 0])
        ax.plot(pos[order, 0], values[order], ".", markersize=3)
        ax.set_xlabel("x (m)")
        ax.set_ylabel(label)
    else:
        keep = np.ones(len(pos), dtype=bool)
        title_extra = ""
        if dim == 3 and len(pos):
            z = pos[:, 2]
            zmid = 0.5 * (z.min() + z.max())
            half = np.median(h) if h is not None and len(h) else 0.05 * (z.max() - z.min())
            keep = np.abs(z - zmid) <= half
            title_extra = f", slab z = {zmid:.3g} ± {half:.3g} m"
        size = max(1.0, 2.0e4 / max(int(keep.sum()), 1))
        sc = ax.scatter(pos[keep, 0], pos[keep, 1], c=values[keep], s=min(size, 20.0), linewidths=0)
        fig.colorbar(sc, ax=ax, label=label)
        if len(pos):
            # The whole body in view, also when only a slab is drawn.
            ax.set_xlim(pos[:, 0].min(), pos[:, 0].max())
            ax.set_ylim(pos[:, 1].min(), pos[:, 1].max())
            ax.margins(0.02)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title(f"t = {time:.4g} s, step {step} ({scheme}){title_extra}", fontsize=10)
    if dim == 1:
        ax.set_title(f"t = {time:.4g} s, step {step} ({scheme})", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    main()
