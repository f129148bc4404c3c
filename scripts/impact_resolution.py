#!/usr/bin/env python3
"""The ejected-mass and rim-height sections of docs/results/impacts-resolution.md.

usage: impact_resolution.py RUNS_DIR OUT.csv FIGURE_DIR

Reads RUNS_DIR/<test>_rz_<c>cppr_<scheme>/impact_frames.csv (written by
`ejecta analyze`), writes every frame of every run to OUT.csv, the figures
ejected_mass.png and rim_height.png to FIGURE_DIR, and the Markdown sections
(tables against time and the verdict on the seed's finding) to stdout.
Called by scripts/impact_resolution.sh.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

TESTS = [("al_rz", "Al on Al at 5 km/s", "s", 1.0), ("glass_rz", "glass on water at 4.64 km/s", "µs", 1e6)]
CPPRS = [5, 10, 20]
SCHEMES = ["ssph", "disph"]
# A ratio SSPH/DISPH within this band of 1 is "about the same".
BAND = 0.05


def frames(runs, test, cppr, scheme):
    """The run's frames as a list of dicts of floats, and whether it stopped."""
    d = os.path.join(runs, f"{test}_{cppr}cppr_{scheme}")
    with open(os.path.join(d, "impact_frames.csv")) as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    # The end time's snapshot can follow an output at the same time.
    rows = [r for k, r in enumerate(rows) if k == 0 or r["time_s"] > rows[k - 1]["time_s"]]
    return rows, os.path.exists(os.path.join(d, "failed"))


def load(runs):
    return {
        (t, c, s): frames(runs, t, c, s) for t, _, _, _ in TESTS for c in CPPRS for s in SCHEMES
    }


def write_csv(data, path):
    with open(path, "w", newline="") as f:
        w = None
        for (test, cppr, scheme), (rows, _) in data.items():
            for r in rows:
                if w is None:
                    w = csv.writer(f)
                    w.writerow(["test", "cppr", "scheme", *r.keys()])
                w.writerow([test, cppr, scheme, *(repr(v) for v in r.values())])


def ratio(a, b):
    return a / b if b > 0 else float("nan")


def word(r):
    if r != r:
        return "no DISPH value"
    if r > 1 + BAND:
        return "SSPH more"
    if r < 1 - BAND:
        return "SSPH less"
    return "about the same"


def table(data, test, unit, scale, key, label):
    """A Markdown table of `key` against time, SSPH, DISPH and their ratio per CPPR."""
    print(f"| t ({unit}) | " + " | ".join(f"{c} CPPR SSPH | {c} CPPR DISPH | ratio" for c in CPPRS) + " |")
    print("|---|" + "---|---|---|" * len(CPPRS))
    n = min(len(data[(test, c, s)][0]) for c in CPPRS for s in SCHEMES)
    for k in range(1, n):
        t = data[(test, CPPRS[0], "ssph")][0][k]["time_s"]
        cells = []
        for c in CPPRS:
            a, b = (data[(test, c, s)][0][k][key] for s in SCHEMES)
            cells.append(f"{a:.3e} | {b:.3e} | {ratio(a, b):.3f}")
        print(f"| {t * scale:.4g} | " + " | ".join(cells) + " |")
    print()
    print(f"{label}; ratio = SSPH / DISPH.")
    print()


def verdict(data, test, name, unit, scale, key, finding):
    """Whether SSPH's `key` exceeds DISPH's at the end, per CPPR, and from which CPPR on."""
    words = {}
    parts = []
    for c in CPPRS:
        (a_rows, a_stop), (b_rows, b_stop) = (data[(test, c, s)] for s in SCHEMES)
        n = min(len(a_rows), len(b_rows))
        t = a_rows[n - 1]["time_s"]
        r = ratio(a_rows[n - 1][key], b_rows[n - 1][key])
        more = sum(a_rows[k][key] > (1 + BAND) * b_rows[k][key] for k in range(1, n))
        stopped = " (a run stopped early)" if a_stop or b_stop else ""
        words[c] = word(r)
        parts.append(
            f"{c} CPPR: SSPH/DISPH {r:.3f} at t = {t * scale:.4g} {unit} ({words[c]}){stopped}; "
            f"SSPH more by over {100 * BAND:.0f} % in {more} of {n - 1} frames"
        )
    holds = [c for c in CPPRS if all(words[d] == "SSPH more" for d in CPPRS if d >= c)]
    top = CPPRS[-1]
    if holds:
        summary = f"holds from {holds[0]} CPPR on"
    elif words[top] == "about the same":
        summary = f"does not hold at {top} CPPR: the two agree within {100 * BAND:.0f} %"
    else:
        summary = f"does not hold at {top} CPPR: SSPH's is the smaller"
    print(f"- **{name}**, {finding} {summary}.")
    for p in parts:
        print(f"  - {p}.")


def figure(data, key, ylabel, path):
    fig, axes = plt.subplots(1, len(TESTS), figsize=(11, 4.2))
    styles = {5: ":", 10: "--", 20: "-"}
    colours = {"ssph": "tab:red", "disph": "tab:blue"}
    for ax, (test, name, unit, scale) in zip(axes, TESTS):
        for c in CPPRS:
            for s in SCHEMES:
                rows = data[(test, c, s)][0]
                ax.plot(
                    [r["time_s"] * scale for r in rows],
                    [r[key] for r in rows],
                    styles[c],
                    color=colours[s],
                    label=f"{s.upper()} {c} CPPR",
                )
        ax.set_title(name)
        ax.set_xlabel(f"t ({unit})")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    runs, out_csv, figures = sys.argv[1:]
    data = load(runs)
    write_csv(data, out_csv)
    os.makedirs(figures, exist_ok=True)
    figure(data, "ejected_mass_kg", "ejected mass (kg)", os.path.join(figures, "ejected_mass.png"))
    figure(data, "ejected_beyond_rim_kg", "ejected beyond two crater radii (kg)", os.path.join(figures, "ejected_beyond_rim.png"))
    figure(data, "rim_height_m", "rim height (m)", os.path.join(figures, "rim_height.png"))
    print("## The seed's finding")
    print()
    for test, name, unit, scale in TESTS:
        verdict(data, test, name, unit, scale, "ejected_mass_kg", "ejected mass: \"SSPH generates greater amounts of ejected mass\"")
        verdict(data, test, name, unit, scale, "ejected_beyond_rim_kg", "the same for the mass ejected beyond two crater radii, moving out,")
        verdict(data, test, name, unit, scale, "rim_height_m", "rim height: \"the higher crater rim ... with SSPH\"")
    print()
    print(f"\"SSPH more\": SSPH's value exceeds DISPH's by more than {100 * BAND:.0f} %. Figures:")
    print("`impacts-resolution/ejected_mass.png`, `impacts-resolution/ejected_beyond_rim.png`,")
    print("`impacts-resolution/rim_height.png`; every frame:")
    print("`impacts-resolution.csv`.")
    print()
    for test, name, unit, scale in TESTS:
        print(f"## {name[0].upper()}{name[1:]}: ejected mass against time")
        print()
        table(data, test, unit, scale, "ejected_mass_kg", "Ejected mass (kg)")
        print(f"## {name[0].upper()}{name[1:]}: mass ejected beyond two crater radii against time")
        print()
        table(data, test, unit, scale, "ejected_beyond_rim_kg", "Ejected beyond the rim (kg)")
        print(f"## {name[0].upper()}{name[1:]}: rim height against time")
        print()
        table(data, test, unit, scale, "rim_height_m", "Rim height (m)")


if __name__ == "__main__":
    main()
