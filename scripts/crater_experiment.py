#!/usr/bin/env python3
"""A run's crater against a measured one.

Usage: crater_experiment.py RUN_DIR EXPERIMENT.csv

RUN_DIR holds `ejecta analyze`'s impact_frames.csv (crater radius and depth
per snapshot, docs/impacts.md). EXPERIMENT.csv holds measured points: `#`
lines with the source, then the header `quantity,time_UNIT,length_UNIT,phase`
(time in s or us, length in m, mm or cm) and one row per point: `radius` or
`depth`, time, value, and `growth`, `plateau` or `-` (neither). The Prater
(1970) shots ship as workflows/validation/prater1970_*.csv.

The run's value at each measured time is interpolated linearly between its
snapshots. Writes into RUN_DIR:
- impact_experiment.csv: every point with the run's value at its time
  (empty past the run's end);
- impact_experiment.md: per quantity and phase, the points within the run
  (and those past its end), the measured mean, the run's mean at the same
  times and their relative difference;
- impact_crater_experiment.png: the run's R(t) and D(t) with the points.
A line that cannot be read stops it with exit code 1, naming FILE:LINE.
"""
import bisect
import csv
import os
import sys

TIME_UNITS = {"s": 1.0, "us": 1e6}
LENGTH_UNITS = {"m": 1.0, "mm": 1e3, "cm": 1e2}
QUANTITIES = ("radius", "depth")
PHASES = ("growth", "plateau", "-")


class BadLine(Exception):
    pass


def unit(column, name, units):
    prefix = name + "_"
    if column.startswith(prefix) and column[len(prefix):] in units:
        return units[column[len(prefix):]]
    raise BadLine(f"column `{column}` should be one of " + ", ".join(prefix + u for u in units))


def number(field, what):
    try:
        x = float(field)
    except ValueError:
        x = float("nan")
    if not (x == x and abs(x) != float("inf") and x >= 0.0):
        raise BadLine(f"the {what} `{field}` is not a finite number >= 0")
    return x


def read_experiment(path):
    """The source lines and the points (quantity, time s, value m, phase)."""
    source, points, units = [], [], None
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    for k, raw in enumerate(lines, 1):
        line = raw.strip()
        try:
            if line.startswith("#"):
                source.append(line[1:].strip())
            elif not line:
                continue
            elif units is None:
                cols = [c.strip() for c in line.split(",")]
                if len(cols) != 4 or cols[0] != "quantity" or cols[3] != "phase":
                    raise BadLine(f"the header should be `quantity,time_UNIT,length_UNIT,phase`, not `{line}`")
                units = (unit(cols[1], "time", TIME_UNITS), unit(cols[2], "length", LENGTH_UNITS))
            else:
                fields = [c.strip() for c in line.split(",")]
                if len(fields) != 4:
                    raise BadLine(f"expected 4 fields (quantity,time,length,phase), found {len(fields)}")
                q, t, v, phase = fields
                if q not in QUANTITIES:
                    raise BadLine(f"the quantity `{q}` is neither `radius` nor `depth`")
                if phase not in PHASES:
                    raise BadLine(f"the phase `{phase}` is none of `growth`, `plateau`, `-`")
                points.append((q, number(t, "time") / units[0], number(v, "length") / units[1], phase))
        except BadLine as e:
            sys.exit(f"error: {path}:{k}: {e}")
    if not points:
        sys.exit(f"error: {path}:{len(lines)}: the file holds no measured point")
    return source, points


def read_frames(run):
    path = os.path.join(run, "impact_frames.csv")
    try:
        with open(path, encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"error: {path}: {e.strerror} (run `ejecta analyze {run}` first)")
    t = [float(r["time_s"]) for r in rows]
    return t, {"radius": [float(r["crater_radius_m"]) for r in rows],
               "depth": [float(r["crater_depth_m"]) for r in rows]}


def interpolate(times, values, t):
    """The run's value at t, linear between snapshots; None outside them."""
    k = bisect.bisect_left(times, t)
    if k == len(times):
        return None
    if times[k] == t:
        return values[k]
    if k == 0:
        return None
    t0, t1, v0, v1 = times[k - 1], times[k], values[k - 1], values[k]
    return v0 + (v1 - v0) * (t - t0) / (t1 - t0)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__.split("\n\n")[1])
    run, experiment = sys.argv[1], sys.argv[2]
    source, points = read_experiment(experiment)
    times, curves = read_frames(run)
    simulated = [interpolate(times, curves[q], t) for q, t, _, _ in points]
    with open(os.path.join(run, "impact_experiment.csv"), "w", encoding="utf-8") as f:
        f.write("quantity,phase,time_s,measured_m,simulated_m\n")
        for (q, t, v, phase), s in zip(points, simulated):
            f.write(f"{q},{phase},{t!r},{v!r},{'' if s is None else repr(s)}\n")
    md = [f"Measured crater: `{experiment}`"] + [f"> {line}" for line in source]
    md += ["", "| quantity | phase | points | measured mean | simulated mean | difference |",
           "|---|---|---|---|---|---|"]
    for q in QUANTITIES:
        for phase in ("growth", "plateau"):
            pairs = [(v, s) for (pq, _, v, pp), s in zip(points, simulated) if pq == q and pp == phase]
            inside = [(v, s) for v, s in pairs if s is not None]
            beyond = len(pairs) - len(inside)
            more = f" ({beyond} more past the run's end)" if beyond else ""
            if not inside:
                md.append(f"| {q} | {phase} | 0{more} | | | |")
                continue
            measured = sum(v for v, _ in inside) / len(inside)
            run_mean = sum(s for _, s in inside) / len(inside)
            md.append(f"| {q} | {phase} | {len(inside)}{more} | {100 * measured:.4f} cm | "
                      f"{100 * run_mean:.4f} cm | {100 * (run_mean - measured) / measured:+.1f} % |")
    with open(os.path.join(run, "impact_experiment.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(md) + "\n")
    plot(run, times, curves, points)
    print("\n".join(md))


def plot(run, times, curves, points):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.2, 4.8))
    for q, color in (("radius", "tab:orange"), ("depth", "tab:blue")):
        ax.plot([1e6 * t for t in times], [1e2 * v for v in curves[q]], color=color, label=f"{q}, run")
        shots = [(1e6 * t, 1e2 * v) for pq, t, v, _ in points if pq == q]
        ax.plot(*zip(*shots), "o", color=color, markerfacecolor="none", label=f"{q}, measured")
    ax.set_xlabel("time (µs)")
    ax.set_ylabel("crater radius and depth (cm)")
    ax.set_title(os.path.basename(os.path.normpath(run)))
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(run, "impact_crater_experiment.png"), dpi=100)


if __name__ == "__main__":
    main()
