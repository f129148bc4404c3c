"""Energy budget of a run, snapshot by snapshot.

For every snapshot of a run folder: the time, the kinetic energy, the
internal energy, the potential energy in uniform gravity, what absorbing
layers took (`EnergyAbsorbed` header attribute) and what energy floors
injected (`EnergyInjected`). The balance KE + U + potential + absorbed -
injected is what the equations conserve; its drift from the first snapshot,
relative to it, is the run's own energy error, with the floors' injection
taken out (docs/impacts.md, "Crater growth to 200 us"). Where a snapshot
does not record the injection, it and the balance print as nan.

Usage: python energy_budget.py RUN_DIR [G_Z]
G_Z: the gravity's last component in m/s2 (0 by default; -9.81 for the
impact scenes). Prints a Markdown table.
"""
import glob
import sys

import h5py
import numpy as np


def budget(path, g_z):
    with h5py.File(path, "r") as f:
        p, h = f["PartType0"], f["Header"].attrs
        m = p["Masses"][:]
        v = p["Velocities"][:]
        up = p["Coordinates"][:, int(h["Dimension"]) - 1]
        kinetic = float((0.5 * m * (v**2).sum(axis=1)).sum())
        internal = float((m * p["InternalEnergy"][:]).sum())
        potential = float((-g_z * m * up).sum())
        # No EnergyAbsorbed: the scene has no absorbing layers. No
        # EnergyInjected: a run resumed from a checkpoint that did not book
        # it, so the injection (and the balance) is unknown, not 0.
        absorbed = float(h.get("EnergyAbsorbed", 0.0))
        injected = float(h.get("EnergyInjected", float("nan")))
        return float(h["Time"]), kinetic, internal, potential, absorbed, injected


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    g_z = float(sys.argv[2]) if len(sys.argv) == 3 else 0.0
    paths = sorted(glob.glob(f"{sys.argv[1]}/snapshot_*.h5"))
    if not paths:
        sys.exit(f"{sys.argv[1]}: no snapshot_*.h5 files")
    print("| t (us) | KE (J) | U (J) | potential (J) | absorbed (J) | injected (J) | balance (J) | drift |")
    print("|---|---|---|---|---|---|---|---|")
    first = None
    for path in paths:
        t, ke, u, pot, ab, inj = budget(path, g_z)
        balance = ke + u + pot + ab - inj
        first = balance if first is None else first
        drift = (balance - first) / abs(first) if first else 0.0
        print(f"| {t * 1e6:.1f} | {ke:.3f} | {u:.3f} | {pot:.4f} | {ab:.3f} | {inj:.3f} | {balance:.3f} | {drift:+.2e} |")


if __name__ == "__main__":
    main()
