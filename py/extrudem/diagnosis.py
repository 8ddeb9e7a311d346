"""Where the model fails and which effect is missing: statistics only (arrays in, verdicts out).

Conventions (residual = model − measurement, SI):

* **Uncertainty of a residual.** σ² = σ_meas² + 2 σ_seed². σ_meas is the stated uncertainty, or the
  comparison's relative tolerance times the value where none is stated. σ_seed is the scatter of our
  prediction with the packing seed, estimated from baseline runs at three seeds: the sample variance over
  the squared mean, pooled over the observations of one run (a slump test, an extrusion). It counts twice:
  the measured specimen is itself one random arrangement of aggregate, independent of the packing we
  simulate.
* **Signature.** How each prediction moves with an effect's strength: runs with the effect on the same
  packing as the baseline, minus the baseline (so the packing scatter cancels), interpolated piecewise
  linearly in the strength through (0, 0) and continued linearly past the largest strength run, up to
  ``upper`` (default twice that strength; extrudem.diagnose fits no further than its largest probe).
* **Fit.** The strength minimising χ² = Σ (residual/σ)² with the baseline plus the signature; pairs of
  effects are fitted with their signatures added.
* **Verdict.** A candidate is claimed when the likelihood-ratio test against the model without it
  (Δχ² ~ χ²(1) for one added parameter) gives p below ALPHA divided by the number of candidates
  (Bonferroni: no effect is invented by trying many). Candidates are ranked by the Bayesian information
  criterion BIC = χ² + k ln N (k added parameters), which charges for each. Claimed candidates whose BIC
  lies within 2 of the best (Kass & Raftery's "not worth more than a bare mention") cannot be told apart.
"""
import math
from dataclasses import dataclass, field
from itertools import combinations

import numpy as np
from scipy import optimize, stats

from . import experiments
from .presets import D_MAX_MM

ALPHA = 0.01          # family-wise false-claim rate
BIC_SEPARATION = 2.0  # BIC difference below which two candidates are not told apart
CHI2_95 = float(stats.chi2.ppf(0.95, 1))  # 3.841: Δχ² of a 95 % interval for one parameter


def continuous(name):
    """Is the observable ``name`` a continuous quantity a virtual test predicts (not a flag, not a model input)?"""
    return experiments.simulated(name) and not experiments.OBSERVABLES[name].flag


def usable(observations):
    """The observations a χ² can use: continuous quantities with a value (not flags or rheometer inputs)."""
    return [o for o in observations if continuous(o.experiment) and o.value == o.value]


def measurement_sigma(observations, tolerance=0.1):
    return np.array([o.uncertainty if (o.uncertainty == o.uncertainty and o.uncertainty > 0)
                     else tolerance * abs(o.value) for o in observations])


def group(o):
    """The run an observation comes from, as a label: experiment, mix and nozzle."""
    return f"{o.experiment} {o.mix}" + ("" if o.nozzle != o.nozzle else f" D{o.nozzle * 1e3:g}")


def seed_scatter(observations, predictions):
    """{group: relative seed scatter} from predictions at several packing seeds (a list of arrays): per
    observation the sample variance over the seeds over the squared mean, pooled over each run's observations."""
    P = np.asarray(predictions, float)
    mean = np.abs(P.mean(axis=0))
    rel = np.where(mean > 0, P.var(axis=0, ddof=1) / np.where(mean > 0, mean, 1) ** 2, 0.0)
    out = {}
    for g in sorted({group(o) for o in observations}):
        out[g] = float(math.sqrt(np.mean([r for o, r in zip(observations, rel) if group(o) == g])))
    return out


def scatter_sigma(observations, predicted, scatter):
    """Absolute seed scatter of each prediction, from ``seed_scatter``'s relative values."""
    return np.array([scatter.get(group(o), 0.0) * abs(p) for o, p in zip(observations, predicted)])


class Measured:
    """The measured side of a χ², as arrays: values and which are lower/upper bounds."""

    def __init__(self, observations):
        self.value = np.array([o.value for o in observations], float)
        self.lower = np.array([o.bound == "lower" for o in observations])
        self.upper = np.array([o.bound == "upper" for o in observations])

    def residuals(self, predicted):
        """As extrudem.compare.residual, vectorised: a bound that holds leaves no residual."""
        r = np.asarray(predicted, float) - self.value
        return np.where(self.lower, np.minimum(r, 0.0), np.where(self.upper, np.maximum(r, 0.0), r))


def _measured(observations):
    return observations if isinstance(observations, Measured) else Measured(observations)


def residuals(observations, predicted):
    return _measured(observations).residuals(predicted)


def chi2(observations, predicted, sigma):
    return float(np.sum((residuals(observations, predicted) / sigma) ** 2))


def errors(observations, predicted, sigma, k):
    """A model version's errors: χ², reduced χ² (k fitted parameters), mean relative error, failing count."""
    r = residuals(observations, predicted)
    c = float(np.sum((r / sigma) ** 2))
    return {"chi2": c, "reduced_chi2": c / max(len(r) - k, 1),
            "mean_relative_error": float(np.mean(np.abs(r) / np.abs([o.value for o in observations]))),
            "failing": int(np.sum(np.abs(r) > sigma))}


@dataclass
class Signature:
    """Predictions' response to one effect: strengths run (besides 0) and prediction minus baseline."""
    effect: str
    strengths: np.ndarray    # (m,), > 0
    deltas: np.ndarray       # (m, N)
    upper: float = None      # largest strength to fit (default: twice the largest run)

    def __post_init__(self):
        order = np.argsort(self.strengths)
        self.strengths = np.asarray(self.strengths, float)[order]
        self.deltas = np.asarray(self.deltas, float).reshape(len(self.strengths), -1)[order]

    @property
    def limit(self):
        return 2.0 * float(self.strengths[-1]) if self.upper is None else float(self.upper)

    def __call__(self, s):
        """Prediction change at strength s (piecewise linear, linear past the last point)."""
        x = np.concatenate([[0.0], self.strengths])
        y = np.vstack([np.zeros(self.deltas.shape[1]), self.deltas])
        k = int(np.clip(np.searchsorted(x, s) - 1, 0, len(x) - 2))
        w = (s - x[k]) / (x[k + 1] - x[k])
        return y[k] + w * (y[k + 1] - y[k])

    def with_point(self, s, delta):
        keep = np.abs(self.strengths - s) > 1e-9 * max(1.0, abs(s))
        return Signature(self.effect, np.append(self.strengths[keep], s), np.vstack([self.deltas[keep], delta]),
                         self.limit)


@dataclass
class Fit:
    effects: tuple           # names
    strengths: tuple         # fitted, same order
    chi2: float
    n: int
    baseline_chi2: float
    candidates: int = 1      # how many were tried (for the Bonferroni level)
    interval: tuple = ()     # one effect: the strengths with χ² within 1 of the best (a 68 % interval)
    interval95: tuple = ()   # one effect: within χ²₁'s 95 % quantile, 3.84, of the best (a 95 % interval)

    @property
    def k(self):
        return len(self.effects)

    @property
    def bic(self):
        return self.chi2 + self.k * math.log(self.n)

    @property
    def aic(self):
        return self.chi2 + 2 * self.k

    @property
    def delta_chi2(self):
        return self.baseline_chi2 - self.chi2

    def p_value(self, reference_chi2=None, dof=None):
        """Likelihood-ratio test against ``reference_chi2`` (default: the baseline), ``dof`` added parameters."""
        ref = self.baseline_chi2 if reference_chi2 is None else reference_chi2
        return float(stats.chi2.sf(max(ref - self.chi2, 0.0), dof or self.k))

    @property
    def reduced_chi2(self):
        return self.chi2 / max(self.n - self.k, 1)


def fit_one(observations, baseline, sigma, signature, candidates=1):
    """Best strength of one effect in [0, signature.limit]."""
    n, observations = len(observations.value if isinstance(observations, Measured) else observations), _measured(observations)
    def cost(s):
        return chi2(observations, baseline + signature(s), sigma)
    grid = np.linspace(0.0, signature.limit, 201)
    values = [cost(s) for s in grid]
    k = int(np.argmin(values))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    best = optimize.minimize_scalar(cost, bounds=(lo, hi), method="bounded", options={"xatol": 1e-6 * signature.limit})
    s, c = (best.x, best.fun) if best.fun < values[k] else (grid[k], values[k])
    values = np.asarray(values)
    return Fit((signature.effect,), (float(s),), float(c), n, cost(0.0), candidates,
               _interval(cost, grid, values, float(s), float(c) + 1.0),
               _interval(cost, grid, values, float(s), float(c) + CHI2_95))


def _interval(cost, grid, values, s, level):
    """The connected range of strengths around ``s`` with cost <= ``level``, its ends found by root-finding
    between grid points; an end at 0 or at the fit's limit means the data do not bound it there."""
    def edge(step):
        i = int(np.searchsorted(grid, s)) - (1 if step < 0 else 0)
        inside = s
        while 0 <= i < len(grid) and values[i] <= level:
            inside, i = grid[i], i + step
        if not 0 <= i < len(grid):
            return float(grid[0] if step < 0 else grid[-1])
        return float(optimize.brentq(lambda x: cost(x) - level, min(inside, grid[i]), max(inside, grid[i])))
    return edge(-1), edge(+1)


def fit_pair(observations, baseline, sigma, sig_a, sig_b, candidates=1, alone=None):
    """Best strengths of two effects together, their signatures added (first order). ``alone``: each effect's
    best strength by itself (fit_one), when the caller has them already."""
    n, observations = len(observations.value if isinstance(observations, Measured) else observations), _measured(observations)
    def cost(x):
        a = float(np.clip(x[0], 0, sig_a.limit))
        b = float(np.clip(x[1], 0, sig_b.limit))
        return chi2(observations, baseline + sig_a(a) + sig_b(b), sigma)
    ga, gb = np.linspace(0, sig_a.limit, 21), np.linspace(0, sig_b.limit, 21)
    values = np.array([[cost((a, b)) for b in gb] for a in ga])
    i, j = np.unravel_index(np.argmin(values), values.shape)
    # start also from each effect alone at its best, so that the pair never fits worse than either single
    a_alone, b_alone = alone or (fit_one(observations, baseline, sigma, sig).strengths[0] for sig in (sig_a, sig_b))
    starts = [(ga[i], gb[j]), (a_alone, 0.0), (0.0, b_alone)]
    x = min(starts, key=cost)
    for start in starts:
        best = optimize.minimize(cost, start, method="Nelder-Mead",
                                 options={"xatol": 1e-5 * max(sig_a.limit, sig_b.limit), "fatol": 1e-9})
        if best.fun < cost(x):
            x = np.clip(best.x, 0, [sig_a.limit, sig_b.limit])
    return Fit((sig_a.effect, sig_b.effect), (float(x[0]), float(x[1])), cost(x), n, cost((0, 0)), candidates)


@dataclass
class Ranking:
    singles: list                      # Fit, best BIC first
    pairs: list                        # Fit, best BIC first
    claimed: tuple = ()                # effect names claimed (0, 1 or 2)
    strengths: tuple = ()
    indistinct: list = field(default_factory=list)  # names that cannot be told apart from the claimed one(s)
    unseparated: str = ""              # one effect claimed: the best second effect, not significant on top of it
    verdict: str = ""


def interval_text(interval, limit):
    """A fitted strength's 68 % interval in words; an end at 0 or at the fitted range's limit is unbounded."""
    lo, hi = interval
    low = "0" if lo <= 0 else f"{lo:.3g}"
    if hi >= limit * (1 - 1e-9):
        return f"68 % interval {low} to at least {limit:.3g}, the end of the range fitted: not bounded above"
    return f"68 % interval {low} to {hi:.3g}"


def rank(observations, baseline, sigma, signatures, alpha=ALPHA):
    """Fit every candidate and every pair, decide what to claim, in plain words."""
    K = len(signatures)
    observations = _measured(observations)
    singles = sorted((fit_one(observations, baseline, sigma, s, K) for s in signatures), key=lambda f: f.bic)
    alone = {f.effects[0]: f.strengths[0] for f in singles}
    pairs = sorted((fit_pair(observations, baseline, sigma, a, b, K * (K - 1) // 2, (alone[a.effect], alone[b.effect]))
                    for a, b in combinations(signatures, 2)), key=lambda f: f.bic)
    out = Ranking(singles, pairs)
    if not singles:
        out.verdict = "No candidate effects in the catalogue."
        return out
    base_chi2, n = singles[0].baseline_chi2, singles[0].n
    best = singles[0]
    significant = [f for f in singles if f.p_value() < alpha / K]
    if best not in significant:
        out.verdict = (f"No candidate explains the residuals: the best, {best.effects[0]}, lowers χ² from "
                       f"{base_chi2:.1f} to {best.chi2:.1f} (p = {best.p_value():.2g}, needed < {alpha / K:.2g}).")
        return out
    out.claimed, out.strengths = best.effects, best.strengths
    out.indistinct = [f.effects[0] for f in significant[1:] if f.bic - best.bic < BIC_SEPARATION]
    limit = next(s.limit for s in signatures if s.effect == best.effects[0])
    out.verdict = (f"{best.effects[0]} at {best.strengths[0]:.3g} ({interval_text(best.interval, limit)}) "
                   f"explains the residuals best: χ² {base_chi2:.1f} → "
                   f"{best.chi2:.1f} for N = {n} (p = {best.p_value():.2g}).")
    if out.indistinct:
        out.verdict += (" It cannot be told apart on these data from " + ", ".join(out.indistinct)
                        + f" (BIC within {BIC_SEPARATION:g}).")
    if pairs:
        pair = pairs[0]
        p2 = pair.p_value(best.chi2, 1)
        with_best = [f for f in pairs if best.effects[0] in f.effects]
        if with_best and not (p2 < alpha / max(K - 1, 1) and pair.bic < best.bic):
            second = with_best[0]
            out.unseparated = next(e for e in second.effects if e != best.effects[0])
            out.verdict += (f" A second effect cannot be separated on these data: the best addition, "
                            f"{out.unseparated}, lowers χ² only to {second.chi2:.1f} (p = {second.p_value(best.chi2, 1):.2g}, "
                            f"needed < {alpha / max(K - 1, 1):.2g}).")
        if p2 < alpha / max(K - 1, 1) and pair.bic < best.bic:
            out.claimed, out.strengths = pair.effects, pair.strengths
            rivals = [f for f in pairs[1:] if f.bic - pair.bic < BIC_SEPARATION]
            out.indistinct = sorted({e for f in rivals for e in f.effects} - set(pair.effects))
            out.verdict = ("Two effects together explain the residuals: " + " and ".join(
                f"{e} at {s:.3g}" for e, s in zip(pair.effects, pair.strengths))
                + f": χ² {base_chi2:.1f} → {pair.chi2:.1f} (the second effect: p = {p2:.2g} over {best.effects[0]} alone).")
            if rivals:
                out.verdict += " Not separable on these data from: " + "; ".join(
                    " + ".join(f.effects) for f in rivals) + "."
    return out


# ----------------------------------------------------------------------------------- residual structure
@dataclass
class Finding:
    experiment: str
    covariate: str        # "offset", "time", "nozzle ratio", "fineness modulus"
    slope: float          # σ per unit of the covariate (offset: mean residual in σ)
    p_value: float
    n: int
    text: str


def _slope(x, z):
    x, z = np.asarray(x, float), np.asarray(z, float)
    sxx = float(np.sum((x - x.mean()) ** 2))
    if sxx == 0:
        return math.nan, math.nan
    b = float(np.sum((x - x.mean()) * (z - z.mean())) / sxx)
    return b, float(2 * stats.norm.sf(abs(b) * math.sqrt(sxx)))  # z is in units of its σ: known variance


def structure(observations, z, fineness, alpha=ALPHA):
    """Plain-words findings on the standardised residuals ``z`` (residual/σ): per experiment, an offset and
    trends against time, nozzle ratio and fineness modulus ({mix: FM}), each with its p-value."""
    z = np.asarray(z, float)
    found = []
    for e in sorted({o.experiment for o in observations}):
        idx = [i for i, o in enumerate(observations) if o.experiment == e]
        obs, ze = [observations[i] for i in idx], z[idx]
        name = e.replace("_", " ")
        mean = float(ze.mean())
        p = float(2 * stats.norm.sf(abs(mean) * math.sqrt(len(ze))))
        word = "over" if mean > 0 else "under"
        found.append(Finding(e, "offset", mean, p, len(ze),
                             f"the model {word}-predicts the {name} by {abs(mean):.1f} σ on average (p = {p:.2g})"
                             if p < alpha else f"the {name} residual has no significant offset (p = {p:.2g})"))
        covariates = {"time": [o.time for o in obs], "nozzle ratio": [o.nozzle * 1e3 / D_MAX_MM for o in obs],
                      "fineness modulus": [fineness.get(o.mix, math.nan) for o in obs]}
        for cov, x in covariates.items():
            x = np.asarray(x, float)
            ok = np.isfinite(x)
            if len(set(x[ok])) < 2:
                continue
            b, p = _slope(x[ok], ze[ok])
            if p < alpha:
                text = f"the {name} residual {'grows' if b > 0 else 'falls'} with {cov} ({b:+.2g} σ per unit, p = {p:.2g})"
                if cov == "time":
                    groups = {}
                    for o, zi in zip(obs, ze):
                        if o.time == o.time:  # rows without a time (a final slump) have no trend to join
                            groups.setdefault((o.mix, None if o.nozzle != o.nozzle else o.nozzle), []).append((o.time, zi))
                    signs = [np.sign(_slope(*zip(*g))[0]) for g in groups.values() if len(set(t for t, _ in g)) > 1]
                    same = sum(s == np.sign(b) for s in signs)
                    where = "nozzle" if any(o.nozzle == o.nozzle for o in obs) else "mix"
                    text += f" at every {where}" if same == len(signs) else f" at {same} of {len(signs)} {where}s"
            else:
                text = f"the {name} residual does not depend on the {cov} (p = {p:.2g})"
            found.append(Finding(e, cov, b, p, int(ok.sum()), text))
    return found
