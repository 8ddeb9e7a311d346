# The tables of docs/performance.md and docs/contact-law.md from bench/time_step.py's --json files: per setting
# the mean and standard deviation over the packings, and Welch's t of each observable against the reference
# setting (plain Python 3; runs that blew up are left out, time_step.py printed them).
#
#   python3 bench/time_step_table.py --reference 0.2 slump.json ext15-*.json            # safety, same core ratio
#   python3 bench/time_step_table.py --vary core_ratio --reference 10 core-*.json       # core ratio, same safety
#   python3 bench/time_step_table.py --vary setting --reference defaults sens-*.json    # time_step.py --set
import argparse
import json
import math
import statistics

parser = argparse.ArgumentParser(prog="time_step_table.py")
parser.add_argument("files", nargs="+")
parser.add_argument("--vary", choices=("safety", "core_ratio", "setting"), default="safety",
                    help="the setting compared; any other one is held")
parser.add_argument("--reference", default="0.2", help="the value of --vary the others are compared with")
args = parser.parse_args()

rows = [r for f in args.files for r in json.load(open(f)) if "blew_up" not in r]
HELD = ("safety", "core_ratio", "setting")
skip = {*HELD, "seed", "dt_s", "steps", "wall_s", "particles", "clogged"}
keys = [k for k in rows[0] if k not in skip]


def setting_of(r):
    return tuple(r.get(k) for k in HELD)


def reference_of(setting):
    value = args.reference if args.vary == "setting" else float(args.reference)
    return tuple(value if k == args.vary else v for k, v in zip(HELD, setting))


def values(setting, key):
    return [r[key] for r in rows if setting_of(r) == setting and r.get(key) is not None]


for setting in sorted({setting_of(r) for r in rows}, key=str):
    reference = reference_of(setting)
    n = len(values(setting, "wall_s"))
    cells = []
    for k in keys:
        v, ref = values(setting, k), values(reference, k)
        text = f"{k} {statistics.mean(v):.4g} ± {statistics.stdev(v):.2g}" if len(v) > 1 else f"{k} n={len(v)}"
        if setting != reference and len(v) > 1 and len(ref) > 1:
            se = math.sqrt(statistics.variance(v) / len(v) + statistics.variance(ref) / len(ref))
            text += f" (t {(statistics.mean(v) - statistics.mean(ref)) / se:+.2f})"
        cells.append(text)
    wall = statistics.mean(values(setting, "wall_s"))
    steps = statistics.mean(values(setting, "steps"))
    clogged = sum(1 for r in rows if setting_of(r) == setting and r.get("clogged"))
    name = ", ".join(f"{k.replace('_', ' ')} {v:g}" if isinstance(v, float) else f"{k} {v}"
                     for k, v in zip(HELD, setting) if v is not None)
    print(f"{name}: {n} packings, {steps:.0f} steps, wall {wall:.1f} s, clogged {clogged}/{n}; " + "; ".join(cells))
