"""The model as a random specimen: predictions as an ensemble over packings, and the likelihood of a
measurement that is one more specimen (statistics only: arrays in, numbers out; never imports yade).

Conventions (SI; residual = model − measurement; N observations in use):

* **Ensemble.** The base model runs at P packing seeds: Y (P, N). Its mean ȳ estimates the model's
  expectation; the measured specimen is one more random arrangement, independent of ours.
* **Packing scatter** (:func:`estimate_scatter`). Run by run (one run, one specimen), the relative deviations
  (y − ȳ)/|ȳ| of the P packings give a common mode (the specimen moves all of the run's observations together:
  signs from their first principal component, loadings of equal size; ν = P − 1 degrees of freedom) and each
  observation's own variance (shrunk toward the run's mean). S = D R D, D = diag(|ȳ|), in the quantity's units;
  different runs are independent (the measured specimens of different tests are).
* **Signature** (:class:`Response`). Each probe (an effect at strength x_j) runs on a subset of the base's seeds
  (common random numbers): the paired differences y(x_j, p) − y(0, p) have mean Δ_j and a variance of that mean
  v_j = var_p / P_j (their own uncertainty; var_p pooled over the run's observations, relative to the base).
  Between probes Δ is interpolated linearly in x through (0, 0), its variance as the square of the interpolated
  standard deviation (neighbouring probes share packings, so their errors are positively correlated: this is the
  upper bound). Strengths outside the probed span are not fitted.
* **Likelihood** (:class:`Likelihood`). r = ȳ + Δ(x) − measured; C(x) = diag(σ_meas² + v(x)) + (1 + 1/P) S:
  the measured specimen's scatter and our mean's, block by block (one run, one specimen). The scales of each
  run's common mode (ν = P − 1) and own variances (ν_own) are not known exactly: their posteriors are scaled
  inverse χ²(ν, 1), and the likelihood is marginalised over them on ``QUANTILE_NODES`` × ``OWN_NODES``
  equal-probability nodes, run by run (a t-like likelihood: few packings, heavier tails). The deviance −2 ln L
  is what fits minimise and likelihood-ratio tests compare; ``chi2`` is rᵀC⁻¹r at the estimated scales.
"""
import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

QUANTILE_NODES = 48    # nodes of a run's common-mode scale (ν = P − 1: the heavy tail)
OWN_NODES = 16         # nodes of its own variances' scale (ν_own = (P − 1) × observations: nearly known)
REL_FLOOR = 1e-4       # relative scatter floor: an observation equal in every packing still has some


@dataclass
class RunScatter:
    """One run's packing scatter, relative: a common mode (loading ``loading``, unit length; variance
    ``common``, ν = P − 1 degrees of freedom) and each observation's own variance ``own`` (ν_own)."""
    index: np.ndarray
    loading: np.ndarray
    common: float
    own: np.ndarray
    dof_own: float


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
            R[np.ix_(r.index, r.index)] = r.common * np.outer(r.loading, r.loading) + np.diag(r.own)
        return R

    def absolute(self, values):
        d = np.abs(np.asarray(values, float))
        return self.relative * np.outer(d, d)


def estimate_scatter(Y, groups=None):
    """:class:`Scatter` from the base ensemble Y (P packings, N observations), P >= 3, ``groups`` the run of each
    observation. Per run, the relative deviations (y − ȳ)/|ȳ| give the common mode (one specimen moves all of a
    run's observations: the signs of their first principal component — a taller slump is a narrower flow — and
    loadings of equal size) and the rest as each observation's own variance, shrunk toward the run's mean own variance
    with the Opgen-Rhein–Strimmer intensity (BMC Bioinformatics 8 (2007) S3) — few packings leave a single
    observation's variance poorly known, the run's pooled one well."""
    Y = np.asarray(Y, float)
    P, N = Y.shape
    if P < 3:
        raise ValueError(f"packing scatter needs at least 3 packings, got {P}")
    labels = np.zeros(N, int) if groups is None else np.unique(np.asarray(groups), return_inverse=True)[1]
    mean = Y.mean(axis=0)
    U = (Y - mean) / np.where(np.abs(mean) > 0, np.abs(mean), 1.0)
    runs = []
    for g in np.unique(labels):
        idx = np.flatnonzero(labels == g)
        Ug = U[:, idx]
        if len(idx) > 1:  # the loading's signs from the first principal component, its magnitudes equal: an
            _, _, Vt = np.linalg.svd(Ug, full_matrices=False)  # estimated shape would fit the few packings' noise
            loading = np.where(Vt[0] >= 0, 1.0, -1.0) * np.sign(Vt[0].sum() or 1.0) / math.sqrt(len(idx))
        else:
            loading = np.ones(1)
        scores = Ug @ loading
        E = Ug - np.outer(scores, loading)
        common = max(float(scores.var(ddof=1)) - float(np.mean(E.var(axis=0, ddof=1))) / len(idx), 0.0) \
            if len(idx) > 1 else 0.0
        dof = P - 1
        psi = np.maximum((E ** 2).sum(axis=0) / dof / (1 - 1 / len(idx) if len(idx) > 1 else 1), REL_FLOOR ** 2)
        target = float(psi.mean())
        spread = float(((psi - target) ** 2).sum())
        lam = float(np.clip((2 * psi ** 2 / dof).sum() / spread, 0.0, 1.0)) if spread > 0 else 1.0
        own = lam * target + (1 - lam) * psi
        runs.append(RunScatter(idx, loading, common, own, dof * len(idx)))
    return Scatter(runs, P)


@dataclass
class Response:
    """How the ensemble moves with one effect's strength: probe strengths (non-zero, either sign), the mean paired
    difference to the base at each (m, N) and the variance of that mean (m, N)."""
    effect: str
    strengths: np.ndarray
    deltas: np.ndarray
    variances: np.ndarray

    def __post_init__(self):
        order = np.argsort(self.strengths)
        self.strengths = np.asarray(self.strengths, float)[order]
        self.deltas = np.asarray(self.deltas, float).reshape(len(self.strengths), -1)[order]
        self.variances = np.asarray(self.variances, float).reshape(self.deltas.shape)[order]
        if np.any(self.strengths == 0):
            raise ValueError(f"{self.effect}: a probe at strength 0 is the base model itself")
        self._x = np.concatenate([self.strengths[self.strengths < 0], [0.0], self.strengths[self.strengths > 0]])
        zero = np.zeros((1, self.deltas.shape[1]))
        split = int(np.sum(self.strengths < 0))
        self._y = np.vstack([self.deltas[:split], zero, self.deltas[split:]])
        self._s = np.sqrt(np.vstack([self.variances[:split], zero, self.variances[split:]]))

    @classmethod
    def from_runs(cls, effect, base_by_seed, probes, groups=None):
        """``base_by_seed`` {seed: (N,)}; ``probes`` {strength: {seed: (N,)}} on seeds of the base (CRN), at least
        two each. The variance of a mean paired difference is pooled over the observations of one run (``groups``),
        relative to the base's mean: a few packings give each observation a poorly known variance of its own."""
        mean = np.abs(np.mean(list(base_by_seed.values()), axis=0))
        mean = np.where(mean > 0, mean, 1.0)
        labels = np.zeros(len(mean), int) if groups is None else np.unique(np.asarray(groups), return_inverse=True)[1]
        xs, ds, vs = [], [], []
        for x, runs in sorted(probes.items()):
            if len(runs) < 2:
                raise ValueError(f"{effect} at {x:g}: a signature's uncertainty needs at least 2 packings, got {len(runs)}")
            diff = np.array([runs[s] - base_by_seed[s] for s in sorted(runs)], float)
            rel = diff.var(axis=0, ddof=1) / mean ** 2
            pooled = np.array([rel[labels == g].mean() for g in labels])
            xs.append(x)
            ds.append(diff.mean(axis=0))
            vs.append(pooled * mean ** 2 / len(diff))
        return cls(effect, xs, ds, vs)

    @property
    def low(self):
        return float(self._x[0])

    @property
    def high(self):
        return float(self._x[-1])

    def __call__(self, x):
        """(Δ, variance of Δ) at strength x, inside [low, high]."""
        k = min(max(int(np.searchsorted(self._x, x)) - 1, 0), len(self._x) - 2)
        w = (x - self._x[k]) / (self._x[k + 1] - self._x[k])
        return (self._y[k] + w * (self._y[k + 1] - self._y[k]),
                ((1 - w) * self._s[k] + w * self._s[k + 1]) ** 2)


class Likelihood:
    """The measured data against the ensemble: deviance and χ² of a predicted vector (module doc).

    ``measured``: an object with ``residuals(predicted)`` (extrudem.diagnosis.Measured: bounds that hold leave no
    residual); ``sigma_meas`` (N,); ``mean`` ȳ (N,); ``scatter``: :class:`Scatter`. Each run's specimen is its own:
    the covariance is block-diagonal by run, and in each run the common mode's scale τ_c² (ν = P − 1) and the own
    variances' scale τ_o² (ν_own) are marginalised on their own posteriors (``marginalise`` False: both at 1)."""

    def __init__(self, measured, sigma_meas, mean, scatter, nodes=QUANTILE_NODES, own_nodes=OWN_NODES, marginalise=True):
        self.measured, self.mean, self.scatter = measured, np.asarray(mean, float), scatter
        self.var_meas = np.asarray(sigma_meas, float) ** 2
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
        scale = np.abs(self.mean[self.order])
        self.g = np.concatenate([r.loading for r in scatter.runs]) * scale
        self.own = self.inflate * np.concatenate([r.own for r in scatter.runs]) * scale ** 2
        self.common = self.inflate * np.array([r.common for r in scatter.runs])
        tau_own = np.array([r.dof_own / stats.chi2.ppf(qo, r.dof_own) if marginalise else np.ones(1)
                            for r in scatter.runs]).T                       # (own nodes, runs)
        self.tau_own = np.repeat(tau_own, self.sizes, axis=1)               # (own nodes, N)

    def _sums(self, delta, extra):
        r = self.measured.residuals(self.mean + delta)[self.order]
        d = (self.var_meas + (0.0 if extra is None else np.asarray(extra, float)))[self.order]
        M = d[None, :] + self.tau_own * self.own[None, :]                   # (own nodes, N): the diagonal part

        def per_run(x):
            return np.add.reduceat(x, self.starts, axis=-1)
        return per_run(r * r / M), per_run(self.g * r / M), per_run(self.g * self.g / M), per_run(np.log(M))

    def deviance(self, delta, extra=None):
        """−2 ln L of the prediction ȳ + ``delta`` with extra independent variance ``extra`` (N,)."""
        rMr, gMr, gMg, logM = self._sums(delta, extra)                      # (own nodes, runs)
        c = self.tau_common[:, None, None] * self.common[None, None, :]     # (common nodes, 1, runs)
        denom = 1.0 + c * gMg[None]                                         # (common, own, runs)
        logn = -0.5 * (rMr[None] - c * gMr[None] ** 2 / denom + logM[None] + np.log(denom)
                       + self.sizes * math.log(2 * math.pi))
        # log of the mean over the nodes, per run (scipy's logsumexp costs 5x this here, in the fits' inner loop)
        top = logn.max(axis=(0, 1))
        log_mean = top + np.log(np.exp(logn - top).mean(axis=(0, 1)))
        return float(np.sum(-2.0 * log_mean))

    def chi2(self, delta, extra=None):
        """rᵀ C⁻¹ r at the estimated scales (τ² = 1)."""
        r = self.measured.residuals(self.mean + delta)[self.order]
        d = (self.var_meas + (0.0 if extra is None else np.asarray(extra, float)))[self.order]
        M = d + self.own

        def per_run(x):
            return np.add.reduceat(x, self.starts)
        gMr, gMg = per_run(self.g * r / M), per_run(self.g * self.g / M)
        return float(np.sum(per_run(r * r / M) - self.common * gMr ** 2 / (1 + self.common * gMg)))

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
