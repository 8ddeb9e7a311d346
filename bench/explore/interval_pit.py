"""Where the likelihood's 68 % intervals fall short: the deviance rise to the truth against the F(1, ν) the
intervals assume, from scored calibration datasets (no run).

Each row of a calibration-datasets.json holds its scores (s68, s95): the rise to the hidden strength over the
uncalibrated 68 and 95 % rises, inflation × F(1, ν)'s quantiles (extrudem.diagnosis.statistics.coverage_scores).
Their ratio gives ν; s68 × F(1, ν)'s 68 % quantile gives the rise over the inflation, u. If the intervals were
right, F(1, ν)'s CDF at u (the PIT) would be uniform on [0, 1].

    python3 bench/explore/interval_pit.py bench/results/calibrate-intervals-demo/calibration-datasets.json \\
        bench/results/calibrate-intervals-demo/judged-2101/calibration-datasets.json
"""
import json
import math
import sys

from scipy import optimize, stats

P68 = math.erf(1 / math.sqrt(2))


def level(q, nu):
    return stats.f.ppf(q, 1, nu) if math.isfinite(nu) else stats.chi2.ppf(q, 1)


def pit(s68, s95):
    """(ν, u, PIT) of one dataset's scores; None where a score is infinite (truth outside the probed span)."""
    if not (math.isfinite(s68) and math.isfinite(s95)) or s95 <= 0:
        return None
    ratio, gaussian = s68 / s95, level(0.95, math.inf) / level(P68, math.inf)
    nu = math.inf if ratio <= gaussian * (1 + 1e-9) else math.exp(optimize.brentq(
        lambda ln: level(0.95, math.exp(ln)) / level(P68, math.exp(ln)) - ratio, math.log(0.3), math.log(1e6)))
    u = s68 * level(P68, nu)
    return nu, u, float(stats.f.cdf(u, 1, nu) if math.isfinite(nu) else stats.chi2.cdf(u, 1))


def main(files):
    values = []
    for f in files:
        for r in json.load(open(f))["rows"]:
            got = pit(*r["scores"])
            if got:
                values.append(got[2])
                print(f"{r['dataset']:>12} {r['effect']:<18} {r['strength']:<10.3g} nu {got[0]:6.3g}  u {got[1]:8.3g}  "
                      f"PIT {got[2]:.3f}")
    n = len(values)
    for edge in (0.3, P68, 0.95):
        k = sum(v <= edge for v in values)
        lo, hi = stats.binom.interval(0.95, n, edge)
        print(f"PIT <= {edge:.2f}: {k} of {n} (uniform: {edge * n:.1f}, central 95 % {lo:.0f}-{hi:.0f})")


if __name__ == "__main__":
    main(sys.argv[1:])
