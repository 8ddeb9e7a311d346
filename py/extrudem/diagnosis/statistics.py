"""Where the model fails and which effect is missing: statistics only (arrays in, verdicts out).

Conventions (residual = model − measurement, SI):

* **The model is a random specimen** (extrudem.diagnosis.ensemble): predictions are the mean of an ensemble over
  packings; the residuals' covariance holds the measurement's uncertainty (σ_meas, stated, or the comparison's
  relative tolerance times the value), the measured specimen's packing scatter and our mean's (a correlated
  matrix estimated from the ensemble, its scale marginalised over its ν = P − 1 degrees of freedom), and the
  signature's own uncertainty.
* **Signature.** How the ensemble moves with an effect's strength: probes across the strength's physical range
  (either sign) on packings of the base ensemble (common random numbers), paired differences interpolated
  linearly in the strength through (0, 0); no strength outside the probed span is fitted.
* **The test along the fit's direction.** A covariance of few parameters estimated from P packings can
  under-weight the very contrast an effect makes (on YADE's `test` packings, a slump's early readings against its
  final one: bench/null_calibration.py). So the drop in deviance is divided by the *inflation* along the fit's
  direction — how much more the P packings themselves scatter along w = C⁻¹Δ than C says (a sandwich,
  extrudem.diagnosis.ensemble.Likelihood.direction_inflation) — and referred to F(k, ν) instead of χ²(k), ν the degrees of
  freedom that scatter is known to (Welch–Satterthwaite: P − 1 where the packings dominate, more where the
  measurement does). Without the ensemble's deviations both are the plain ones.
* **Fit.** The strength minimising the deviance −2 ln L; pairs of effects with their responses added; 68 / 95 %
  intervals where the deviance is within inflation × F(1, ν)'s 68 / 95 % quantile of its minimum (profile
  likelihood; 1 and 3.84 when the inflation is 1 and P is large). χ² (rᵀC⁻¹r at the estimated scatter) is
  reported beside it.
* **Calibrated intervals** (extrudem.diagnosis.coverage): on data of a design whose hidden strengths are known, the rise is
  multiplied by a split-conformal factor q ≥ 1 per level, so that the stated coverage is the measured one.
* **Verdict.** A candidate is claimed when the likelihood-ratio test against the model without it (the drop in
  deviance over the inflation, ~ F(1, ν) for one added parameter) gives p below ALPHA divided by the number of
  candidates (Bonferroni: no effect is invented by trying many). Candidates are ranked by the Bayesian information
  criterion BIC = deviance + k ln N (k added parameters), which charges for each. Claimed candidates whose BIC
  lies within 2 of the best (Kass & Raftery's "not worth more than a bare mention") cannot be told apart.
"""
import math
from dataclasses import dataclass, field
from itertools import combinations

import numpy as np
from scipy import optimize, stats

from extrudem import experiments
from extrudem.presets import D_MAX_MM

ALPHA = 0.01          # family-wise false-claim rate
BIC_SEPARATION = 2.0  # BIC difference below which two candidates are not told apart
ONE_SIGMA = math.erf(1 / math.sqrt(2))  # 0.6827: the coverage of a 68 % (one-sigma) interval


def group(o):
    """The run an observation comes from, as a label: the experiment (slump, extrusion, ...), mix and nozzle — a
    slump and its slump flow come from one run, a piston force and the extruded mass from another."""
    e = experiments.of(o)
    return f"{e.name if e else o.experiment} {o.mix}" + ("" if o.nozzle != o.nozzle else f" D{o.nozzle * 1e3:g}")


def quantity(o):
    """What an observation measures within its run, as a label: the observable (slump, slump flow, piston force,
    extruded mass), mix and nozzle. Each has its own common mode in the packing scatter (extrudem.diagnosis.ensemble): on
    YADE's packings a slump test's height readings move together and its spreads together, but height and spread
    hardly move together (their correlation is estimated, not assumed)."""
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


@dataclass
class Fit:
    effects: tuple           # names
    strengths: tuple         # fitted, same order
    deviance: float          # −2 ln L at the fit (extrudem.diagnosis.ensemble.Likelihood)
    n: int
    baseline_deviance: float
    chi2: float = math.nan   # rᵀC⁻¹r at the fit, at the estimated packing scatter
    baseline_chi2: float = math.nan
    candidates: int = 1      # how many were tried (for the Bonferroni level)
    interval: tuple = ()     # one effect: deviance within q × inflation × F(1, ν)'s 68 % quantile of the best (χ²₁: 1;
                             # q the interval calibration's factor, extrudem.diagnosis.coverage; 1 uncalibrated)
    interval95: tuple = ()   # one effect: the same at 95 % (χ²₁: 3.84)
    span: tuple = ()         # one effect: the strengths its response covers (the fit's range)
    inflation: float = 1.0   # the ensemble's own scatter along the fit's direction over the likelihood's
    reference_dof: float = math.inf  # degrees of freedom of that scatter (Welch–Satterthwaite): F, not χ²

    @property
    def k(self):
        return len(self.effects)

    @property
    def bic(self):
        return self.deviance + self.k * math.log(self.n)

    @property
    def aic(self):
        return self.deviance + 2 * self.k

    @property
    def delta_deviance(self):
        return self.baseline_deviance - self.deviance

    def p_value(self, reference_deviance=None, dof=None):
        """Likelihood-ratio test against ``reference_deviance`` (default: the base model), ``dof`` added parameters:
        the drop in deviance divided by the ``inflation`` along the fit's direction, referred to F(k, ν) with ν
        ``reference_dof`` (the degrees of freedom the variance along that direction is known to), or to χ²(k)."""
        ref = self.baseline_deviance if reference_deviance is None else reference_deviance
        k = dof or self.k
        drop = max(ref - self.deviance, 0.0) / max(self.inflation, 1e-300)
        if math.isfinite(self.reference_dof):
            return float(stats.f.sf(drop / k, k, self.reference_dof))
        return float(stats.chi2.sf(drop, k))

    @property
    def reduced_chi2(self):
        return self.chi2 / max(self.n - self.k, 1)


def _grid(response, points=201):
    return np.unique(np.concatenate([np.linspace(response.low, response.high, points), response.strengths, [0.0]]))


def _profile(likelihood, response):
    """(cost, grid, its values, the best strength, its deviance): the deviance along one effect's strength."""
    def cost(x):
        return likelihood.deviance(*response(x))
    grid = _grid(response)
    values = np.array([cost(x) for x in grid])
    k = int(np.argmin(values))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    best = optimize.minimize_scalar(cost, bounds=(lo, hi), method="bounded",
                                    options={"xatol": 1e-7 * (response.high - response.low)})
    x, c = (float(best.x), float(best.fun)) if best.fun < values[k] else (float(grid[k]), float(values[k]))
    return cost, grid, values, x, c


def fit_one(likelihood, response, candidates=1, calibration=None):
    """Best strength of one effect over the span its probes cover (extrudem.diagnosis.ensemble.Response); its intervals'
    deviance rise times ``calibration``'s factors (extrudem.diagnosis.coverage.IntervalCalibration; None: 1)."""
    cost, grid, values, x, c = _profile(likelihood, response)
    inflation, nu = likelihood.direction_inflation(*response(x))
    rise = [inflation * _level(q, nu) * (1.0 if calibration is None else calibration.factor(q))
            for q in (ONE_SIGMA, 0.95)]
    return Fit((response.effect,), (x,), c, likelihood.n, cost(0.0), likelihood.chi2(*response(x)),
               likelihood.chi2(np.zeros(likelihood.n)), candidates,
               _interval(cost, grid, values, x, c + rise[0]), _interval(cost, grid, values, x, c + rise[1]),
               (response.low, response.high), inflation, nu)


def coverage_scores(likelihood, response, truth):
    """(s68, s95): the least factors on the 68 and 95 % intervals' deviance rise (fit_one) whose intervals, the
    connected range around the best, hold ``truth``: the highest deviance between the best and the truth above
    the best's, over each uncalibrated rise; ∞ outside the probed span (extrudem.diagnosis.coverage)."""
    if not response.low <= truth <= response.high:
        return math.inf, math.inf
    cost, grid, values, x, c = _profile(likelihood, response)
    inflation, nu = likelihood.direction_inflation(*response(x))
    a, b = sorted((x, truth))
    between = values[(grid > a) & (grid < b)]
    peak = max([cost(truth)] + list(between)) - c
    return tuple(max(peak, 0.0) / (inflation * _level(q, nu)) for q in (ONE_SIGMA, 0.95))


def _level(coverage, nu):
    """The rise of the deviance that bounds a ``coverage`` interval of one parameter: χ²(1)'s quantile (1 and
    3.84 at 68 and 95 %), F(1, ν)'s where the variance along the fit is known to ν degrees of freedom."""
    return float(stats.f.ppf(coverage, 1, nu) if math.isfinite(nu) else stats.chi2.ppf(coverage, 1))


def _interval(cost, grid, values, s, level):
    """The connected range of strengths around ``s`` with cost <= ``level``, its ends found by root-finding
    between grid points; an end at the grid's end means the data do not bound it there."""
    def edge(step):
        i = int(np.searchsorted(grid, s)) - (1 if step < 0 else 0)
        inside = s
        while 0 <= i < len(grid) and values[i] <= level:
            inside, i = grid[i], i + step
        if not 0 <= i < len(grid):
            return float(grid[0] if step < 0 else grid[-1])
        if cost(inside) > level:  # s sat on the grid's steep side: no crossing to find
            return float(inside)
        return float(optimize.brentq(lambda x: cost(x) - level, min(inside, grid[i]), max(inside, grid[i])))
    return edge(-1), edge(+1)


def _together(a, b):
    """Two effects' (Δ, variance, scale) added, first order: each one's scale along its own signature counted as
    independent variance per observation (two rank-one terms would need a second Sherman–Morrison step)."""
    (da, va, sa, _), (db, vb, sb, _) = a, b
    return da + db, va + vb + sa * da ** 2 + sb * db ** 2


def fit_pair(likelihood, res_a, res_b, candidates=1, alone=None):
    """Best strengths of two effects together, their responses added (first order). ``alone``: each effect's
    best strength by itself (fit_one), when the caller has them already."""
    bounds = np.array([[res_a.low, res_a.high], [res_b.low, res_b.high]])

    def clip(x):
        return np.clip(np.asarray(x, float), bounds[:, 0], bounds[:, 1])

    def cost(x):
        a, b = clip(x)
        return likelihood.deviance(*_together(res_a(a), res_b(b)))
    ga, gb = np.linspace(*bounds[0], 11), np.linspace(*bounds[1], 11)  # a start for Nelder-Mead, not the answer
    values = np.array([[cost((a, b)) for b in gb] for a in ga])
    i, j = np.unravel_index(np.argmin(values), values.shape)
    a_alone, b_alone = alone or (fit_one(likelihood, r).strengths[0] for r in (res_a, res_b))
    starts = [(ga[i], gb[j]), (a_alone, 0.0), (0.0, b_alone)]
    x = clip(min(starts, key=cost))
    for start in starts:
        best = optimize.minimize(cost, start, method="Nelder-Mead",
                                 options={"xatol": 1e-6 * float(np.ptp(bounds)), "fatol": 1e-9})
        if best.fun < cost(x):
            x = clip(best.x)
    delta, extra = _together(res_a(x[0]), res_b(x[1]))
    inflation, nu = likelihood.direction_inflation(delta)
    return Fit((res_a.effect, res_b.effect), (float(x[0]), float(x[1])), cost(x), likelihood.n, cost((0.0, 0.0)),
               likelihood.chi2(delta, extra), likelihood.chi2(np.zeros(likelihood.n)), candidates,
               inflation=inflation, reference_dof=nu)


@dataclass
class Ranking:
    singles: list                      # Fit, best BIC first
    pairs: list                        # Fit, best BIC first
    claimed: tuple = ()                # effect names claimed (0, 1 or 2)
    strengths: tuple = ()
    indistinct: list = field(default_factory=list)  # names that cannot be told apart from the claimed one(s)
    unseparated: str = ""              # one effect claimed: the best second effect, not significant on top of it
    verdict: str = ""


def interval_text(interval, span, level="68 %"):
    """A fitted strength's interval in words; an end at the probed span's end is not bounded by the data there
    (an end at 0 of an effect that cannot be negative is: no effect at all is inside)."""
    (lo, hi), (low, high) = interval, span
    tol = 1e-9 * max(abs(low), abs(high), 1.0)
    open_low, open_high = low != 0 and lo <= low + tol, hi >= high - tol
    left = "0" if low == 0 and lo <= tol else f"{lo:.3g}"
    words = f"{level} interval {'at most ' if open_low else ''}{left} to {'at least ' if open_high else ''}{hi:.3g}"
    return words + (" (the end of the probed range: not bounded there)" if open_low or open_high else "")


def rank(likelihood, responses, alpha=ALPHA, calibration=None):
    """Fit every candidate and every pair, decide what to claim, in plain words; ``calibration``: the intervals'
    factors (fit_one)."""
    K = len(responses)
    singles = sorted((fit_one(likelihood, r, K, calibration) for r in responses), key=lambda f: f.bic)
    alone = {f.effects[0]: f.strengths[0] for f in singles}
    pairs = sorted((fit_pair(likelihood, a, b, K * (K - 1) // 2, (alone[a.effect], alone[b.effect]))
                    for a, b in combinations(responses, 2)), key=lambda f: f.bic)
    out = Ranking(singles, pairs)
    if not singles:
        out.verdict = "No candidate effects in the catalogue."
        return out
    best, n = singles[0], singles[0].n
    significant = [f for f in singles if f.p_value() < alpha / K]
    if best not in significant:
        out.verdict = (f"No candidate explains the residuals: the best, {best.effects[0]}, lowers the deviance by "
                       f"{best.delta_deviance:.1f} (χ² {best.baseline_chi2:.1f} → {best.chi2:.1f} for N = {n}; "
                       f"p = {best.p_value():.2g}, needed < {alpha / K:.2g}).")
        return out
    out.claimed, out.strengths = best.effects, best.strengths
    out.indistinct = [f.effects[0] for f in significant[1:] if f.bic - best.bic < BIC_SEPARATION]
    out.verdict = (f"{best.effects[0]} at {best.strengths[0]:.3g} ({interval_text(best.interval, best.span)}; "
                   f"{interval_text(best.interval95, best.span, '95 %')}) explains the residuals best: χ² "
                   f"{best.baseline_chi2:.1f} → {best.chi2:.1f} for N = {n}, deviance lower by "
                   f"{best.delta_deviance:.1f} (p = {best.p_value():.2g}).")
    if out.indistinct:
        out.verdict += (" It cannot be told apart on these data from " + ", ".join(out.indistinct)
                        + f" (BIC within {BIC_SEPARATION:g}).")
    if pairs:
        pair = pairs[0]
        p2 = pair.p_value(best.deviance, 1)
        with_best = [f for f in pairs if best.effects[0] in f.effects]
        level = alpha / max(K - 1, 1)
        if with_best and not (p2 < level and pair.bic < best.bic):
            second = with_best[0]
            out.unseparated = next(e for e in second.effects if e != best.effects[0])
            out.verdict += (f" A second effect cannot be separated on these data: the best addition, "
                            f"{out.unseparated}, lowers the deviance by only {best.deviance - second.deviance:.1f} "
                            f"(p = {second.p_value(best.deviance, 1):.2g}, needed < {level:.2g}).")
        if p2 < level and pair.bic < best.bic:
            # the best single effect first, the one its pair adds second (the verdict's "second effect")
            order = sorted(range(2), key=lambda i: pair.effects[i] != best.effects[0])
            out.claimed = tuple(pair.effects[i] for i in order)
            out.strengths = tuple(pair.strengths[i] for i in order)
            rivals = [f for f in pairs[1:] if f.bic - pair.bic < BIC_SEPARATION]
            out.indistinct = sorted({e for f in rivals for e in f.effects} - set(pair.effects))
            out.verdict = ("Two effects together explain the residuals: " + " and ".join(
                f"{e} at {s:.3g}" for e, s in zip(out.claimed, out.strengths))
                + f": χ² {pair.baseline_chi2:.1f} → {pair.chi2:.1f} (the second effect: p = {p2:.2g} over "
                f"{best.effects[0]} alone).")
            if rivals:
                out.verdict += " Not separable on these data from: " + "; ".join(
                    " + ".join(f.effects) for f in rivals) + "."
    return out


@dataclass
class Reach:
    """How weak an effect these data can still show (reach): the weakest strength on each side of 0 at which the
    data a specimen would give without noise are claimed; nan where no strength in the probed span is."""
    effect: str
    span: tuple           # the probed strengths (low, high)
    negative: float       # the weakest claimed strength below 0 (nan: none in the span)
    positive: float       # the same above 0
    level: float          # the p-value a claim needs: α over the number of candidates

    def text(self):
        sides = [f"from {x:.3g}" for x in (self.negative, self.positive) if x == x]
        low, high = self.span
        if not sides:
            return (f"{self.effect}: not claimed at any strength from {low:.3g} to {high:.3g} (its probed range): "
                    f"these data cannot show it")
        return f"{self.effect}: claimed {' and '.join(sides)} (probed {low:.3g} to {high:.3g})"


def reach(likelihood, responses, alpha=ALPHA, points=100):
    """[Reach] per candidate: the weakest strengths these data's design would claim. At strength x the data are
    taken to be our mean plus the effect's mean signature, ȳ + Δ(x), measured as the data are (same
    uncertainties, same bounds), and tested as rank() tests a fit — the drop in deviance from the base model to
    the truth, over the inflation along Δ, against F(1, ν) at α / K. In the linear Gaussian case that drop is the
    noncentrality λ(x) = ΔᵀC⁻¹Δ, the median of the likelihood-ratio statistic over noisy datasets at x, so at the
    reach about half of such datasets are claimed and more of them above it (the fit's drop is at least the
    truth's); a hidden effect weaker than its reach is missed by design, not by the method. Scanned on ``points``
    strengths per side, geometric from 1e-4 of the probed span's end to the end, the first crossing refined by
    root-finding."""
    K = len(responses)
    level = alpha / max(K, 1)
    out = []
    for r in responses:
        def log_p(x):
            at = r(x)
            lik = likelihood.expecting(likelihood.mean + at[0])
            inflation, nu = lik.direction_inflation(*at)
            f = Fit((r.effect,), (x,), lik.deviance(*at), lik.n, lik.deviance(*r(0.0)), inflation=inflation,
                    reference_dof=nu)
            return math.log(max(f.p_value(), 1e-300)) - math.log(level)
        found = []
        for end in (r.low, r.high):
            x = math.nan
            if end != 0:
                grid = end * np.geomspace(1e-4, 1.0, points)  # ranges span decades (wall slip to 1e4 Pa)
                previous = 0.0
                for g in grid:
                    if log_p(g) < 0:
                        x = float(optimize.brentq(log_p, previous, g, xtol=1e-9 * abs(end)))  # p = 1 at 0
                        break
                    previous = g
            found.append(x)
        out.append(Reach(r.effect, (r.low, r.high), found[0], found[1], level))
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
