# Steps per wall second along a run, from the progress lines its watchdog prints ("[name] t=1.3 s, step N, W s
# wall ..."), per window of simulated time: how a run's cost per step changes as it goes (e.g. the memory
# order decaying as the material flows, and renewed at each checkpoint's reload).
#
#   /usr/bin/python3 bench/log_rate.py RUN.log [OTHER.log ...] [--window 1.0] [--phase extrusion] [--after-reload 0.15]
#
# Prints, per window [s of simulated time], the steps per wall second of each log side by side, and the ratio
# of the later logs to the first. With --after-reload W, for a log with checkpoints (extrudem.experiments.checkpoint): the
# steps per second in the first W simulated seconds after each checkpoint's reload against the last W before
# the next one, in one run on one machine state: whether a reload (interactions in their bodies' order again)
# makes the steps cheaper, and how fast that decays.
import argparse
import re

import numpy as np

LINE = re.compile(r"^\[(?P<name>[^\]]+)\] t=(?P<t>[0-9.eE+-]+) s, step (?P<step>\d+), (?P<wall>[0-9.]+) s wall")
SAVED = re.compile(r"^checkpoint: saved at t=(?P<t>[0-9.eE+-]+) s, step \d+ \(run\)")


def progress(path, phase):
    """(simulated time [s], step, wall [s]) of the lines of ``phase`` (the watchdog's name) in ``path``."""
    rows = []
    for line in open(path, errors="replace"):
        m = LINE.match(line)
        if m and m["name"] == phase:
            rows.append((float(m["t"]), int(m["step"]), float(m["wall"])))
    if len(rows) < 2:
        raise SystemExit(f"{path}: fewer than two '[{phase}] t=... s, step ..., ... s wall' lines")
    return np.array(rows)


def rates(rows, window):
    """Steps per wall second in windows of ``window`` simulated seconds: {window start: rate}."""
    t, step, wall = rows.T
    out = {}
    for lo in np.arange(np.floor(t[0] / window) * window, t[-1], window):
        inside = (t >= lo) & (t < lo + window)
        if inside.sum() >= 2:
            k = np.flatnonzero(inside)
            out[round(float(lo), 6)] = (step[k[-1]] - step[k[0]]) / (wall[k[-1]] - wall[k[0]])
    return out


def reload_rates(path, phase, width):
    """[(checkpoint time, steps/s in the ``width`` [s] after its reload, steps/s in the ``width`` before the next)]."""
    saved = [float(m["t"]) for m in map(SAVED.match, open(path, errors="replace")) if m]
    t, step, wall = progress(path, phase).T

    def rate(lo, hi):
        k = np.flatnonzero((t >= lo) & (t <= hi))
        return (step[k[-1]] - step[k[0]]) / (wall[k[-1]] - wall[k[0]]) if len(k) >= 2 else float("nan")
    # after: from the first line past the reload (the line at the checkpoint's own time was printed before the save,
    # so the interval from it holds the save and load); before: up to the line printed just before the next save
    return [(a, rate(a + 1e-6, a + width), rate(b - width, b)) for a, b in zip(saved, saved[1:])]


def main():
    parser = argparse.ArgumentParser(prog="log_rate.py")
    parser.add_argument("logs", nargs="+")
    parser.add_argument("--window", type=float, default=1.0, help="[s] of simulated time")
    parser.add_argument("--phase", default="extrusion", help="the watchdog's name in the progress lines")
    parser.add_argument("--after-reload", type=float, default=0.0,
                        help="[s] of simulated time after each checkpoint's reload and before the next (0: no such table)")
    args = parser.parse_args()
    if args.after_reload > 0:
        rows = [r for r in reload_rates(args.logs[0], args.phase, args.after_reload) if np.isfinite(r[1:]).all()]
        print("checkpoint t [s]  steps/s after the reload  before the next  ratio")
        for t, after, before in rows:
            print(f"{t:16.3f}  {after:24.1f}  {before:15.1f}  {after / before:5.2f}")
        ratios = np.array([a / b for _, a, b in rows])
        if len(ratios):
            print(f"{len(ratios)} intervals: after / before = {np.mean(ratios):.3f} (mean), {np.median(ratios):.3f} "
                  f"(median), standard error {np.std(ratios, ddof=1) / np.sqrt(len(ratios)) if len(ratios) > 1 else float('nan'):.3f}")
        return
    table = [rates(progress(p, args.phase), args.window) for p in args.logs]
    print("window [s]  " + "  ".join(f"steps/s ({i})" for i in range(len(table))) + "  ratio to (0)")
    for lo in sorted(set().union(*table)):
        values = [r.get(lo, float("nan")) for r in table]
        ratios = "  ".join(f"{v / values[0]:.2f}" for v in values[1:])
        print(f"{lo:9.2f}  " + "  ".join(f"{v:12.1f}" for v in values) + f"  {ratios}")
    for i, p in enumerate(args.logs):
        rows = progress(p, args.phase)
        print(f"({i}) {p}: {rows[-1, 1] - rows[0, 1]:.0f} steps in {rows[-1, 2] - rows[0, 2]:.0f} s wall, "
              f"t = {rows[0, 0]:.2f} .. {rows[-1, 0]:.2f} s")


if __name__ == "__main__":
    main()
