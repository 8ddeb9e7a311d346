"""The model as a random specimen: predictions as an ensemble over packings, and the likelihood of a
measurement that is one more specimen (statistics only: arrays in, numbers out; never imports yade).

Conventions (SI; residual = model − measurement; N observations in use):

* **Ensemble.** The base model runs at P packing seeds: Y (P, N). Its mean ȳ estimates the model's
  expectation; the measured specimen is one more random arrangement, independent of ours.
* **Packing scatter** (:func:`estimate_scatter`). Run by run (one run, one specimen), the relative deviations
  (y − ȳ)/|ȳ| of the P packings give each quantity of the run (a slump's heights, its spreads, a piston's forces:
  ``extrudem.diagnosis.statistics.quantity``) a common mode (one specimen moves a quantity's readings together; loadings in
  units of each reading's own scatter, signs from the first principal component), the correlation of the run's
  common modes (estimated and shrunk toward 0), their covariance with ν = P − 1 degrees of freedom, and each
  observation's own variance; scales and own variances shrunk toward their level on a log scale. S = D R D,
  D = diag(|ȳ|), in the quantity's units; different runs are independent (the measured specimens of different
  tests are).
* **Signature** (:class:`Response`). Each probe (an effect at strength x_j) runs on a subset of the base's seeds
  (common random numbers): the paired differences y(x_j, p) − y(0, p) have mean Δ_j and a variance var_p across
  the packings: packings respond differently to an effect, and the measured specimen is one more packing, so it
  carries that interaction too. Run by run, mostly as a *scale*: a packing's paired difference is a_p Δ plus a rest
  orthogonal to Δ. The scale's relative variance var_a (less what the rest's noise puts along Δ) makes a rank-one
  term var_a Δ Δᵀ per run, each run's from P_j − 1 degrees of freedom, pooled over the runs toward their common
  level on a log scale (``_shrunk``, which gives the pooled degrees of freedom: with 2 probe packings one run's
  var_a alone barely knows the signature); the rest's variance, pooled over the run's
  observations, an independent one per observation. Both are counted (1 + 1/P_j) times: the measured specimen's own
  response about our mean, and our mean's error. Between probes Δ is interpolated linearly in x through (0, 0), its
  variance as the square of the interpolated standard deviation (neighbouring probes share packings, so their
  errors are positively correlated: this is the upper bound), var_a linearly. Strengths outside the probed span
  are not fitted.
* **Likelihood** (:class:`Likelihood`). r = ȳ + Δ(x) − measured; C(x) = diag(σ_meas² + v(x)) + (1 + 1/P) S
  + var_a Δ(x) Δ(x)ᵀ: the measured specimen's scatter and our mean's, block by block (one run, one specimen); the
  scale's term by Sherman–Morrison, var_a marginalised on its posterior (the pooled ν) like the common modes'. The scales of each
  run's common mode (ν = P − 1) and own variances (ν_own) are not known exactly: their posteriors are scaled
  inverse χ²(ν, 1), and the likelihood is marginalised over them on ``QUANTILE_NODES`` × ``OWN_NODES``
  equal-probability nodes, run by run (a t-like likelihood: few packings, heavier tails). The deviance −2 ln L
  is what fits minimise and likelihood-ratio tests compare; ``chi2`` is rᵀC⁻¹r at the estimated scales.
"""
import copy
import math
from dataclasses import dataclass

import numpy as np
from scipy import special, stats

from extrudem.evidence import misfit

QUANTILE_NODES = 48    # nodes of a run's common-mode scale (ν = P − 1: the heavy tail)
OWN_NODES = 16         # nodes of its own variances' scale (ν_own = (P − 1) × observations: nearly known)
SCALE_NODES = 16       # nodes of a signature's scale variance (ν = P_j − 1, the probe packings: poorly known)
REL_FLOOR = 1e-4       # relative scatter floor: an observation equal in every packing still has some


@dataclass
class RunScatter:
    """One run's packing scatter, relative: each quantity's common mode (``factor``: each observation's quantity,
    0..k−1; ``loading``: equal magnitudes 1/√n_q within a quantity, unit length per quantity), the common modes'
    covariance ``common`` (k, k; ν = P − 1 degrees of freedom) and each observation's own variance ``own``
    (ν_own)."""
    index: np.ndarray
    factor: np.ndarray
    loading: np.ndarray
    common: np.ndarray
    own: np.ndarray
    dof_own: float

    @property
    def loadings(self):
        """G (n, k): observation i loads ``loading[i]`` on its quantity's common mode."""
        G = np.zeros((len(self.index), len(self.common)))
        G[np.arange(len(self.index)), self.factor] = self.loading
        return G

    @property
    def relative(self):
        G = self.loadings
        return G @ self.common @ G.T + np.diag(self.own)


@dataclass
class Scatter:
    """Packing scatter of one prediction, run by run (:class:`RunScatter`), from P packings."""
    runs: list
    packings: int

    @property
    def dof(self):
        return self.packings - 1

    @property
    def relative(self):
        n = sum(len(r.index) for r in self.runs)
        R = np.zeros((n, n))
        for r in self.runs:
            R[np.ix_(r.index, r.index)] = r.relative
        return R

    def scale(self, values):
        """|values|, the scale that makes the relative scatter absolute; a value of 0 (a slump every packing reads
        as none, at its range's end) takes its quantity's largest in its run, or its run's, so that its floor
        variance (REL_FLOOR, relative) is not 0."""
        d = np.abs(np.asarray(values, float))
        out = d.copy()
        for r in self.runs:
            for q in range(len(r.common)):
                i = r.index[(r.factor == q) & (d[r.index] == 0)]
                if len(i):
                    out[i] = d[r.index[r.factor == q]].max() or d[r.index].max() or 1.0
        return out

    def absolute(self, values):
        d = self.scale(values)
        return self.relative * np.outer(d, d)


def _labels(values, n):
    return np.zeros(n, int) if values is None else np.unique(np.asarray(values), return_inverse=True)[1]


def shrunk_correlation(S):
    """The correlation matrix of the columns of S (P, k), shrunk toward the identity with Schäfer and Strimmer's
    intensity (Stat. Appl. Genet. Mol. Biol. 4 (2005) 32, target "D"): a correlation estimated from few packings
    is kept only as far as the packings support it. A column without variance is uncorrelated."""
    P, k = S.shape
    sd = S.std(axis=0, ddof=1)
    live = sd > 0
    R = np.eye(k)
    if k < 2 or live.sum() < 2:
        return R
    X = (S[:, live] - S[:, live].mean(axis=0)) / sd[live]
    W = X[:, :, None] * X[:, None, :]                       # (P, k', k')
    r = W.sum(axis=0) / (P - 1)
    var_r = P / (P - 1) ** 3 * ((W - W.mean(axis=0)) ** 2).sum(axis=0)
    off = ~np.eye(live.sum(), dtype=bool)
    lam = float(np.clip(var_r[off].sum() / max((r[off] ** 2).sum(), 1e-300), 0.0, 1.0))
    R[np.ix_(live, live)] = np.where(off, (1 - lam) * r, 1.0)
    return R


def _shrunk(v, dof):
    """Variances estimated with ``dof`` degrees of freedom each, shrunk toward their common level on a log scale,
    where an estimate's noise is the same at every magnitude (var ln s² = ψ′(ν/2)): a James–Stein intensity
    λ = n ψ′(ν/2) / Σ (ln s² − mean)², so that variances which truly differ (a slump's early reading scatters ten
    times more than its final one) keep their level and variances alike are pooled. The shrunk part's level is
    corrected for the log's bias (E ln s² = ln σ² + ψ(ν/2) − ln(ν/2)). Returns (shrunk variances, their degrees
    of freedom: ν (1 + λ (n − 1)), from ν each when nothing is pooled to nν when all are)."""
    v = np.asarray(v, float)
    if len(v) < 2:
        return v, float(dof)
    lv = np.log(v)
    spread = float(((lv - lv.mean()) ** 2).sum())
    lam = float(np.clip(len(v) * special.polygamma(1, dof / 2) / spread, 0.0, 1.0)) if spread > 0 else 1.0
    level = lv.mean() - (special.digamma(dof / 2) - math.log(dof / 2))
    return np.exp(lam * level + (1 - lam) * lv), dof * (1 + lam * (len(v) - 1))


def estimate_scatter(Y, groups=None, quantities=None):
    """:class:`Scatter` from the base ensemble Y (P packings, N observations), P >= 3, ``groups`` the run of each
    observation, ``quantities`` what it measures (default: a run measures one quantity). Per run, the relative
    deviations (y − ȳ)/|ȳ| give each quantity's common mode (one specimen moves a quantity's readings together: the
    signs of their first principal component and loadings of equal size, since an estimated shape would fit the
    few packings' noise), the common modes' correlation (shrunk toward 0, :func:`shrunk_correlation`), and the
    rest as each observation's own variance. Each reading's scale and the own variances are shrunk toward their
    common level on a log scale (:func:`_shrunk`) — few packings leave a single observation's variance poorly
    known, the pooled one well, and variances that truly differ keep their level. A quantity read once has its
    variance in its common mode. A reading every packing gives alike (the model read at its observable's range's
    end: a spread still inside the cone reads as the cone's base) has no scatter and loads no mode: it is left out
    of its quantity's (the likelihood holds it to the floor, :class:`Likelihood`)."""
    Y = np.asarray(Y, float)
    P, N = Y.shape
    if P < 3:
        raise ValueError(f"packing scatter needs at least 3 packings, got {P}")
    labels, kinds = _labels(groups, N), _labels(quantities, N)
    mean = Y.mean(axis=0)
    U = (Y - mean) / np.where(np.abs(mean) > 0, np.abs(mean), 1.0)
    dof = P - 1
    alike = ~(U.var(axis=0, ddof=1) > 0)   # read alike by every packing (at its range's end): no scatter, no mode
    runs = []
    for g in np.unique(labels):
        idx = np.flatnonzero(labels == g)
        factor = np.unique(kinds[idx], return_inverse=True)[1]
        k = int(factor.max()) + 1
        loading, scores, common = np.zeros(len(idx)), np.zeros((P, k)), np.zeros(k)
        psi = np.full(len(idx), 1.0)                  # own variances in units of each reading's variance
        scale = np.ones(len(idx))                     # each reading's packing sd (relative), shrunk
        nu = math.inf                                 # how well the run's own variances are known (the least)
        for q in range(k):
            cols = np.flatnonzero((factor == q) & ~alike[idx])
            if len(cols) == 0:
                continue
            Uq = U[:, idx[cols]]
            n = len(cols)
            if n > 1:  # in units of each reading's sd: a fast early reading and a settled final one load alike
                v, known = _shrunk(Uq.var(axis=0, ddof=1), dof)
                scale[cols], nu = np.sqrt(np.maximum(v, REL_FLOOR ** 2)), min(nu, known)
                Zq = Uq / scale[cols]
                _, _, Vt = np.linalg.svd(Zq, full_matrices=False)  # signs from the first principal component
                lq = np.where(Vt[0] >= 0, 1.0, -1.0) * np.sign(Vt[0].sum() or 1.0) / math.sqrt(n)
            else:
                Zq, lq = Uq, np.ones(1)
            loading[cols], scores[:, q] = lq, Zq @ lq
            E = Zq - np.outer(scores[:, q], lq)
            if n > 1:
                common[q] = max(float(scores[:, q].var(ddof=1)) - float(np.mean(E.var(axis=0, ddof=1))) / n, 0.0)
                psi[cols] = np.maximum((E ** 2).sum(axis=0) / dof / (1 - 1 / n), REL_FLOOR ** 2)
            else:
                common[q], psi[cols] = float(scores[:, q].var(ddof=1)), 0.0
        live = ~alike[idx]
        shared = live & (np.bincount(factor[live], minlength=k)[factor] > 1)  # an own part to shrink
        own = np.where(alike[idx], 0.0, REL_FLOOR ** 2)
        if shared.any():
            v, known = _shrunk(psi[shared], dof)
            own[shared], nu = np.maximum(v * scale[shared] ** 2, REL_FLOOR ** 2), min(nu, known)
        loading = loading * scale
        sd = np.sqrt(common)
        runs.append(RunScatter(idx, factor, loading, shrunk_correlation(scores) * np.outer(sd, sd), own,
                               nu if math.isfinite(nu) else float(dof)))
    return Scatter(runs, P)


@dataclass
class Response:
    """How the ensemble moves with one effect's strength: probe strengths (non-zero, either sign), the mean paired
    difference to the base at each (m, N), its variance as a prediction of one more specimen (m, N) across the
    signature, and the relative variance of the specimen's scale along it (m, N; one value per run: a run's
    packing scales the whole signature of that run; None: 0)."""
    effect: str
    strengths: np.ndarray
    deltas: np.ndarray
    variances: np.ndarray
    scales: np.ndarray = None
    scale_dof: float = None

    def __post_init__(self):
        order = np.argsort(self.strengths)
        self.strengths = np.asarray(self.strengths, float)[order]
        self.deltas = np.asarray(self.deltas, float).reshape(len(self.strengths), -1)[order]
        self.variances = np.asarray(self.variances, float).reshape(self.deltas.shape)[order]
        self.scales = (np.zeros(self.deltas.shape) if self.scales is None
                       else np.asarray(self.scales, float).reshape(self.deltas.shape)[order])
        if self.scale_dof is None:
            self.scale_dof = math.inf
        if np.any(self.strengths == 0):
            raise ValueError(f"{self.effect}: a probe at strength 0 is the base model itself")
        self._x = np.concatenate([self.strengths[self.strengths < 0], [0.0], self.strengths[self.strengths > 0]])
        zero = np.zeros((1, self.deltas.shape[1]))
        split = int(np.sum(self.strengths < 0))
        self._y = np.vstack([self.deltas[:split], zero, self.deltas[split:]])
        self._s = np.sqrt(np.vstack([self.variances[:split], zero, self.variances[split:]]))
        # a relative scale: at strength 0 it multiplies a zero signature, so the nearer probe's value stands there
        near = self.scales[split - 1 if split > 0 and (split == len(self.scales) or
                                                       -self.strengths[split - 1] < self.strengths[split]) else split]
        self._a = np.vstack([self.scales[:split], near[None, :], self.scales[split:]])

    @classmethod
    def from_runs(cls, effect, base_by_seed, probes, groups=None):
        """``base_by_seed`` {seed: (N,)}; ``probes`` {strength: {seed: (N,)}} on seeds of the base (CRN), at least
        two each. Run by run (``groups``), relative to the base's mean, each packing's paired difference u_p is split
        into its scale along the mean signature δ, a_p = u_p·δ / δ·δ (mean 1), and the rest, orthogonal to δ: the
        scales' variance (less the part the rest's noise puts along δ) is the run's ``scales`` (the runs' values pooled
        toward their common level on a log scale, :func:`_shrunk`, which also gives ``scale_dof``), the rest's variance
        pooled over the run's observations (n − 1 of its directions; n the readings that move: one every packing reads
        alike, at its range's end, adds none, and has none) its ``variances``. Both are counted
        (1 + 1/P_j) times: the measured specimen's own response and our mean's error (module doc). A run of one
        observation has only the scale, kept as its variance."""
        mean = np.abs(np.mean(list(base_by_seed.values()), axis=0))
        mean = np.where(mean > 0, mean, 1.0)
        labels = _labels(groups, len(mean))
        xs, ds, vs, sc, dofs = [], [], [], [], []
        for x, runs in sorted(probes.items()):
            if len(runs) < 2:
                raise ValueError(f"{effect} at {x:g}: a signature's uncertainty needs at least 2 packings, got {len(runs)}")
            diff = np.array([runs[s] - base_by_seed[s] for s in sorted(runs)], float)
            P = len(diff)
            rel = diff / mean
            across, along = np.zeros(len(mean)), np.zeros(len(mean))
            scaled = []                                   # runs whose signature has a direction to scale
            for g in np.unique(labels):
                idx = np.flatnonzero(labels == g)
                U = rel[:, idx]
                d = U.mean(axis=0)
                dd = float(d @ d)
                # a reading every packing gives alike with and without the effect (at its range's end) has no
                # response and no spread of it
                moved = np.any(U != 0, axis=0)
                if moved.sum() <= 1 or dd <= 0:
                    across[idx[moved]] = float(U[:, moved].var(axis=0, ddof=1).mean()) if moved.any() else 0.0
                    continue
                a = U @ d / dd
                rest = U - np.outer(a, d)
                pooled_rest = float((rest ** 2).sum()) / ((P - 1) * (int(moved.sum()) - 1))
                across[idx[moved]] = pooled_rest
                along[idx] = max(float(a.var(ddof=1)) - pooled_rest / dd, REL_FLOOR ** 2)
                scaled.append(idx)
            dof = P - 1.0
            if len(scaled) > 1:  # one scale variance per run from P - 1 degrees of freedom: pooled toward their level
                pooled, dof = _shrunk(np.array([along[idx[0]] for idx in scaled]), P - 1)
                for idx, v in zip(scaled, pooled):
                    along[idx] = v
            xs.append(x)
            ds.append(diff.mean(axis=0))
            # one more specimen's paired difference about our mean: its own interaction with the effect (the
            # packings respond differently) and our mean's error
            vs.append(across * mean ** 2 * (1.0 + 1.0 / P))
            sc.append(along * (1.0 + 1.0 / P))
            dofs.append(dof)
        return cls(effect, xs, ds, vs, sc, min(dofs))

    @property
    def low(self):
        return float(self._x[0])

    @property
    def high(self):
        return float(self._x[-1])

    def __call__(self, x):
        """(Δ, variance of Δ across the signature, relative variance of its scale, the degrees of freedom that
        variance is known to) at strength x, inside [low, high]: what Likelihood.deviance takes."""
        k = min(max(int(np.searchsorted(self._x, x)) - 1, 0), len(self._x) - 2)
        w = (x - self._x[k]) / (self._x[k + 1] - self._x[k])
        return (self._y[k] + w * (self._y[k + 1] - self._y[k]),
                ((1 - w) * self._s[k] + w * self._s[k + 1]) ** 2,
                (1 - w) * self._a[k] + w * self._a[k + 1], self.scale_dof)


def _solve(K, v):
    """(K⁻¹v, ln det K) for a stack of small systems K (..., k, k), v (..., k) whose determinants are positive
    (K = I + τΦA, similar to a positive definite matrix): written out for k = 1 and 2, the fits' inner loop."""
    k = K.shape[-1]
    if k == 1:
        return v / K[..., 0], np.log(K[..., 0, 0])
    if k == 2:
        a, b, c, d = K[..., 0, 0], K[..., 0, 1], K[..., 1, 0], K[..., 1, 1]
        det = a * d - b * c
        return np.stack([d * v[..., 0] - b * v[..., 1], a * v[..., 1] - c * v[..., 0]], axis=-1) / det[..., None], np.log(det)
    return np.linalg.solve(K, v[..., None])[..., 0], np.linalg.slogdet(K)[1]


class Likelihood:
    """The measured data against the ensemble: deviance and χ² of a predicted vector (module doc).

    ``measured``: an object with ``residuals(predicted)`` (extrudem.evidence.misfit.Measured: bounds that hold leave no
    residual); ``sigma_meas`` (N,); ``mean`` ȳ (N,); ``scatter``: :class:`Scatter`. Each run's specimen is its own:
    the covariance is block-diagonal by run, C = M + τ_c² G Φ Gᵀ with M diagonal (measurement, signature and the own
    variances at scale τ_o²), and in each run the common modes' scale τ_c² (ν = P − 1) and the own variances' scale
    τ_o² (ν_own) are marginalised on their own posteriors (``marginalise`` False: both at 1). Each observation loads
    one common mode, so GᵀM⁻¹G is diagonal and each run's Woodbury update is a k × k system (k: its quantities)."""

    def __init__(self, measured, sigma_meas, mean, scatter, nodes=QUANTILE_NODES, own_nodes=OWN_NODES, marginalise=True,
                 deviations=None):
        self.measured, self.mean, self.scatter = measured, np.asarray(mean, float), scatter
        self.marginalise = marginalise
        self.deviations = None if deviations is None else np.asarray(deviations, float)  # (P, N): y − ȳ per packing
        self.var_meas = np.asarray(sigma_meas, float) ** 2
        # a reading without packing scatter (every packing gives it alike, at its range's end) is known to the floor,
        # at its run's scale, and held fixed with the measurement's variance (not scaled with the packings')
        self.var_meas = self.var_meas + np.where(np.diag(scatter.relative) > 0, 0.0,
                                                 (REL_FLOOR * scatter.scale(self.mean)) ** 2)
        self.n = len(self.mean)
        self.inflate = 1.0 + 1.0 / scatter.packings      # the data's specimen and our mean's error
        q = (np.arange(nodes) + 0.5) / nodes
        qo = (np.arange(own_nodes) + 0.5) / own_nodes
        self.tau_common = scatter.dof / stats.chi2.ppf(q, scatter.dof) if marginalise else np.ones(1)
        # the runs side by side (observations in run order): one pass of array operations per evaluation
        self.order = np.concatenate([r.index for r in scatter.runs])
        sizes = [len(r.index) for r in scatter.runs]
        self.starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(int)
        self.sizes = np.array(sizes)
        scale = scatter.scale(self.mean)[self.order]
        self.g = np.concatenate([r.loading for r in scatter.runs]) * scale
        self.own = self.inflate * np.concatenate([r.own for r in scatter.runs]) * scale ** 2
        # the common modes: run r's quantity j is column j of a (runs, k) layout padded with zeros
        self.k = max(len(r.common) for r in scatter.runs)
        self.Phi = np.zeros((len(sizes), self.k, self.k))
        for i, r in enumerate(scatter.runs):
            self.Phi[i, :len(r.common), :len(r.common)] = self.inflate * r.common
        slot = np.concatenate([i * self.k + r.factor for i, r in enumerate(scatter.runs)])  # (N,) in run order
        self.modes = np.zeros((self.n, len(sizes) * self.k))
        self.modes[np.arange(self.n), slot] = 1.0
        tau_own = np.array([r.dof_own / stats.chi2.ppf(qo, r.dof_own) if marginalise else np.ones(1)
                            for r in scatter.runs]).T                       # (own nodes, runs)
        self.tau_own = np.repeat(tau_own, self.sizes, axis=1)               # (own nodes, N)

    def _per_mode(self, x):
        """Sums of x (..., N in run order) over each common mode: (..., runs, k)."""
        return (x @ self.modes).reshape(x.shape[:-1] + (len(self.sizes), self.k))

    def _residual(self, delta, extra, scale=None):
        r = self.measured.residuals(self.mean + delta)[self.order]
        d = (self.var_meas + (0.0 if extra is None else np.asarray(extra, float)))[self.order]
        u = None if scale is None or not np.any(scale) else \
            (np.sqrt(np.maximum(np.asarray(scale, float), 0.0)) * np.asarray(delta, float))[self.order]
        return r, d, u

    def _gaussian(self, r, M, tau, u=None, tau_scale=np.ones(1)):
        """−2 ln N per run: diagonal M (..., N), common modes at scales ``tau`` (c,), and the signature's scale
        along u (N,: a rank-one term τ_a u uᵀ per run, by Sherman–Morrison on top of the Woodbury) at the scales
        ``tau_scale`` (a,) → (c, ..., runs), or (a, c, ..., runs) with u."""
        rMr = np.add.reduceat(r * r / M, self.starts, axis=-1)
        logM = np.add.reduceat(np.log(M), self.starts, axis=-1)
        b = self._per_mode(self.g * r / M)                                  # (..., runs, k)
        A = self._per_mode(self.g * self.g / M)                             # (..., runs, k): GᵀM⁻¹G's diagonal
        tP = tau.reshape((-1,) + (1,) * (b.ndim - 2) + (1, 1, 1)) * self.Phi  # (c, ..., runs, k, k)
        K = np.eye(self.k) + tP * A[..., None, :]
        x, logdet = _solve(K, (tP @ b[..., None])[..., 0])
        quad = rMr - np.einsum("...i,...i->...", b, x)
        if u is not None:  # v1ᵀ C₀⁻¹ v2 = v1ᵀ M⁻¹ v2 − b1ᵀ K⁻¹ τΦ b2, with C₀ the covariance without the scale
            bu = self._per_mode(self.g * u / M)
            xu, _ = _solve(K, (tP @ bu[..., None])[..., 0])
            ur = np.add.reduceat(u * r / M, self.starts, axis=-1) - np.einsum("...i,...i->...", bu, x)
            uu = np.add.reduceat(u * u / M, self.starts, axis=-1) - np.einsum("...i,...i->...", bu, xu)
            ta = tau_scale.reshape((-1,) + (1,) * quad.ndim)
            quad, logdet = quad - ta * ur ** 2 / (1 + ta * uu), logdet + np.log1p(ta * uu)
        return quad + logM + logdet + self.sizes * math.log(2 * math.pi)

    def deviance(self, delta, extra=None, scale=None, scale_dof=math.inf):
        """−2 ln L of the prediction ȳ + ``delta`` with extra independent variance ``extra`` (N,) and a relative
        variance ``scale`` (N, one value per run) of the measured specimen's scale along ``delta``, known to
        ``scale_dof`` degrees of freedom and marginalised on its posterior as the common modes' (Response)."""
        r, d, u = self._residual(delta, extra, scale)
        M = d[None, :] + self.tau_own * self.own[None, :]                   # (own nodes, N): the diagonal part
        tau_scale = np.ones(1)
        if u is not None and math.isfinite(scale_dof) and self.marginalise:
            tau_scale = scale_dof / stats.chi2.ppf((np.arange(SCALE_NODES) + 0.5) / SCALE_NODES, scale_dof)
        logn = -0.5 * self._gaussian(r, M, self.tau_common, u, tau_scale)   # ([scale nodes,] common, own nodes, runs)
        # log of the mean over the nodes, per run (scipy's logsumexp costs 5x this here, in the fits' inner loop)
        nodes = tuple(range(logn.ndim - 1))
        top = logn.max(axis=nodes)
        log_mean = top + np.log(np.exp(logn - top).mean(axis=nodes))
        return float(np.sum(-2.0 * log_mean))

    def chi2(self, delta, extra=None, scale=None, scale_dof=math.inf):
        """rᵀ C⁻¹ r at the estimated scales (τ² = 1)."""
        r, d, u = self._residual(delta, extra, scale)
        M = d + self.own
        b, A = self._per_mode(self.g * r / M), self._per_mode(self.g * self.g / M)
        K = np.eye(self.k) + self.Phi * A[..., None, :]
        x, _ = _solve(K, (self.Phi @ b[..., None])[..., 0])
        quad = np.add.reduceat(r * r / M, self.starts) - np.einsum("...i,...i->...", b, x)
        if u is not None:
            bu = self._per_mode(self.g * u / M)
            xu, _ = _solve(K, (self.Phi @ bu[..., None])[..., 0])
            ur = np.add.reduceat(u * r / M, self.starts) - np.einsum("...i,...i->...", bu, x)
            uu = np.add.reduceat(u * u / M, self.starts) - np.einsum("...i,...i->...", bu, xu)
            quad = quad - ur ** 2 / (1 + uu)
        return float(np.sum(quad))

    def direction_inflation(self, delta, extra=None, scale=None, scale_dof=math.inf):
        """(inflation, ν): how much more the ensemble's own packings scatter along a candidate's direction than C
        says, and how well that is known. With w = C⁻¹Δ (C at τ² = 1): the ratio of wᵀVw, V the measurement's
        variance plus (1 + 1/P) the packings' sample covariance run by run (the sandwich: what the P deviations
        themselves show along w), to wᵀCw = ΔᵀC⁻¹Δ; ν by Welch–Satterthwaite, (a + b)² / (b² / (P − 1)) with a and b
        the measurement's and the packings' parts of wᵀVw: P − 1 where the packings dominate, more where the
        measurement does. A few-parameter C estimated from few packings under-weights some contrasts (a slump's
        early readings against its final one): along them the likelihood-ratio statistic is inflated by this
        factor. (1, ∞) without the ensemble's deviations. The specimen's scale along the signature (``scale``, known to
        ``scale_dof``: the probe packings') enters ν as a further term; ``extra`` is taken as known."""
        if self.deviations is None:
            return 1.0, math.inf
        delta = np.asarray(delta, float)
        C = np.diag(self.var_meas) + self.inflate * self.scatter.absolute(self.mean)
        w = np.linalg.solve(C, delta)
        naive = float(w @ delta)
        if naive <= 0:
            return 1.0, math.inf
        a = float(w @ (self.var_meas * w))
        b = sum(self.inflate * float((self.deviations[:, r.index] @ w[r.index]).var(ddof=1)) for r in self.scatter.runs)
        c = 0.0  # the signature's variance across it is pooled over a run's readings: taken as known, as the own variances
        if scale is not None:
            c += sum(float(np.asarray(scale, float)[r.index][0]) * float(w[r.index] @ delta[r.index]) ** 2
                     for r in self.scatter.runs)
        unknown = b ** 2 / self.scatter.dof + (c ** 2 / scale_dof if math.isfinite(scale_dof) else 0.0)
        nu = (a + b + c) ** 2 / unknown if unknown > 0 else math.inf
        return (a + b) / naive, nu

    def expecting(self, values):
        """This likelihood for other data: ``values`` (N,) measured as these are (each bound of theirs kept a
        bound), with the same uncertainties, ensemble and packing deviations."""
        out = copy.copy(self)
        out.measured = misfit.Measured.of(values, getattr(self.measured, "lower", None),
                                          getattr(self.measured, "upper", None))
        return out

    def sigma(self, extra=None):
        """Each observation's standard deviation at τ² = 1 (the diagonal of C)."""
        return np.sqrt(self.var_meas + (0.0 if extra is None else extra) + self.inflate * np.diag(self.scatter.absolute(self.mean)))


def packings_needed(sigma_meas, scatter, mean, target=0.5, most=12):
    """(P, w): how many packings the base ensemble needs for these data — enough that the total variance of a
    typical observation is known to ``target`` (relative, one standard deviation). With w the packing part of the
    total variance (median over the observations) and ν = P − 1 degrees of freedom, the total variance's relative
    uncertainty is w √(2/ν), so ν >= 2 (w / target)². Data much noisier than the packing scatter need few
    packings; data dominated by it need more. At least 3 (ν = 2), at most ``most``."""
    s2 = np.diag(scatter.absolute(mean))
    w = float(np.median(s2 / (np.asarray(sigma_meas, float) ** 2 + s2)))
    return int(np.clip(1 + math.ceil(2 * (w / target) ** 2), 3, most)), w
