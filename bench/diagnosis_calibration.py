"""Are the diagnosis's verdicts calibrated? Its false-claim rate on null data and the coverage of its 68 / 95 %
intervals, measured on a closed-form random specimen (no YADE: thousands of datasets in minutes).

The fake specimen, fixed before the first run (it mimics the `test` design's structure, not its numbers): 16
observations in 3 runs (8 of a slump test, two extrusions of 4); a packing moves each run by a common relative
shift (sd ``--common``, default 8 %) and each observation by its own (sd ``--own``, 4 %); the data add
``--noise`` (3 %) measurement noise. Three effects, each a saturating response tanh(x) along its own pattern:
``a`` the slump run, ``b`` both extrusions, ``c`` a pattern of both signs over all three (and a strength of either
sign). Each dataset gets its own base ensemble (seeds never used by another dataset or by the data): the rate is
the one a user meets, averaged over ensembles as well as specimens.

    python3 bench/diagnosis_calibration.py --datasets 400 --packings 4 8
"""
import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))
from extrudem.evidence import misfit
from extrudem.diagnosis import statistics, ensemble  # noqa: E402

N = 16
GROUPS = np.array([0] * 8 + [1] * 4 + [2] * 4)
BASE = np.array([150, 160, 170, 180, 380, 370, 360, 350, 20, 35, 50, 9, 10, 18, 26, 5.0])
PATTERN = {"a": np.r_[np.linspace(.1, .2, 8), [0] * 8],
           "b": np.r_[[0] * 8, [.1, .15, .2, .1], [.2, .25, .3, .2]],
           "c": np.r_[np.linspace(-.1, .05, 8), [.1, .1, .1, 0], [-.1, -.1, -.1, 0]]}
PROBES = {"a": (0.5, 1, 2, 3), "b": (0.5, 1, 2, 3), "c": (-2, -1, 1, 2)}
HIDDEN = [("a", 0.3), ("a", 1.5), ("b", 0.4), ("b", 2.5), ("c", -1.2), ("c", 0.6)]


class Obs:
    bound = ""

    def __init__(self, value):
        self.value = value


def specimen(seed, effect=None, x=0.0, common=0.08, own=0.04, response=0.0):
    """One packing's observations; with ``response`` > 0 its response pattern is PATTERN ⊙ (1 + response ε), ε its
    own standard normal draw per observation (the same for every strength: a shape of its own, not a scale)."""
    rng = np.random.default_rng(seed)
    y = BASE * (1 + common * rng.standard_normal(3)[GROUPS] + own * rng.standard_normal(N))
    if not effect:
        return y
    pattern = PATTERN[effect] * (1 + response * rng.standard_normal(N)) if response > 0 else PATTERN[effect]
    return y * (1 + pattern * np.tanh(x))


def diagnose(data, noise, seeds, probe_seeds, **kw):
    Y = np.array([specimen(s, **kw) for s in seeds])
    scatter = ensemble.estimate_scatter(Y, GROUPS)
    lik = ensemble.Likelihood(misfit.Measured([Obs(v) for v in data]), noise * np.abs(data), Y.mean(0), scatter,
                              deviations=Y - Y.mean(0))  # as extrudem.diagnosis.diagnose: the test along the fit's direction
    base = {s: Y[i] for i, s in enumerate(seeds) if s in probe_seeds}
    responses = [ensemble.Response.from_runs(e, base, {x: {s: specimen(s, e, x, **kw) for s in probe_seeds}
                                                        for x in PROBES[e]}, GROUPS) for e in PATTERN]
    return statistics.rank(lik, responses)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--datasets", type=int, default=400, help="null datasets per setting (and as many hidden)")
    ap.add_argument("--packings", type=int, nargs="+", default=[4, 8])
    ap.add_argument("--probe-packings", type=int, default=3)
    ap.add_argument("--noise", type=float, default=0.03)
    ap.add_argument("--response-own", type=float, default=0.0,
                    help="each packing's own relative spread of the response pattern, per observation (0: none)")
    ap.add_argument("--hidden-only", action="store_true", help="skip the null datasets (coverage only)")
    a = ap.parse_args()
    kw = {"response": a.response_own}
    print(f"alpha {statistics.ALPHA} over {len(PATTERN)} candidates (Bonferroni); noise {a.noise:.0%}; "
          f"{a.datasets} null and {a.datasets} hidden datasets per row")
    print("| packings | false claims (rate, 95 % upper) | hidden: top-1 right | inside 68 % | inside 95 % | s per dataset |")
    print("|---|---|---|---|---|---|")
    for P in a.packings:
        t0 = time.time()
        claims = 0
        top1 = in68 = in95 = 0
        for k in range(a.datasets):
            seeds = list(range(1000 * k + 1, 1000 * k + P + 1))
            probe_seeds = seeds[:a.probe_packings]
            rng = np.random.default_rng(10 ** 7 + k)
            data = specimen(10 ** 6 + k) * (1 + a.noise * rng.standard_normal(N))
            if not a.hidden_only:
                claims += bool(diagnose(data, a.noise, seeds, probe_seeds, **kw).claimed)
            e, x = HIDDEN[k % len(HIDDEN)]
            data = specimen(2 * 10 ** 6 + k, e, x, **kw) * (1 + a.noise * rng.standard_normal(N))
            r = diagnose(data, a.noise, seeds, probe_seeds, **kw)
            f = next(f for f in r.singles if f.effects == (e,))
            top1 += r.claimed[:1] == (e,)
            in68 += f.interval[0] <= x <= f.interval[1]
            in95 += f.interval95[0] <= x <= f.interval95[1]
        from scipy import stats
        upper = stats.beta.ppf(0.975, claims + 1, a.datasets - claims) if claims < a.datasets else 1.0
        n = a.datasets
        nulls = "not run" if a.hidden_only else f"{claims}/{n} = {claims / n:.3f} (≤ {upper:.3f})"
        print(f"| {P} | {nulls} | {top1}/{n} | {in68}/{n} = {in68 / n:.2f} | {in95}/{n} = {in95 / n:.2f} | "
              f"{(time.time() - t0) / ((1 if a.hidden_only else 2) * n):.2f} |", flush=True)


if __name__ == "__main__":
    main()
