"""A model version's misfit on a dataset, as arrays: which observations a χ² can use, their measurement
uncertainty, the residuals (a bound that holds leaves none), χ² and the errors a ledger row records.

Residual = model − measurement, SI. Pure Python and numpy; the observables' kinds come from the experiments'
registry (declarations, no yade). The diagnosis (extrudem.diagnosis.statistics) and the ledger's one writer
(extrudem.runs.pipeline) both take their errors from here, so every ledger row follows one rule.
"""
import math

import numpy as np

from extrudem import experiments


def continuous(name):
    """Is the observable ``name`` a continuous quantity a virtual test predicts (not a flag, not a model input)?"""
    return experiments.simulated(name) and not experiments.OBSERVABLES[name].flag


def usable(observations):
    """The observations a χ² can use: continuous quantities with a value (not flags or rheometer inputs)."""
    return [o for o in observations if continuous(o.experiment) and o.value == o.value]


def measurement_sigma(observations, tolerance=0.1):
    return np.array([o.uncertainty if (o.uncertainty == o.uncertainty and o.uncertainty > 0)
                     else tolerance * abs(o.value) for o in observations])


class Measured:
    """The measured side of a χ², as arrays: values and which are lower/upper bounds."""

    def __init__(self, observations):
        self.value = np.array([o.value for o in observations], float)
        self.lower = np.array([o.bound == "lower" for o in observations])
        self.upper = np.array([o.bound == "upper" for o in observations])

    @classmethod
    def of(cls, value, lower=None, upper=None):
        """From arrays: ``value`` (N,), and which of them are lower / upper bounds (None: none)."""
        out = cls.__new__(cls)
        out.value = np.asarray(value, float)
        none = np.zeros(len(out.value), bool)
        out.lower = none if lower is None else np.asarray(lower, bool)
        out.upper = none if upper is None else np.asarray(upper, bool)
        return out

    def residuals(self, predicted):
        """As extrudem.evidence.compare.residual, vectorised: a bound that holds leaves no residual."""
        r = np.asarray(predicted, float) - self.value
        return np.where(self.lower, np.minimum(r, 0.0), np.where(self.upper, np.maximum(r, 0.0), r))


def _measured(observations):
    return observations if isinstance(observations, Measured) else Measured(observations)


def residuals(observations, predicted):
    return _measured(observations).residuals(predicted)


def chi2(observations, predicted, sigma):
    return float(np.sum((residuals(observations, predicted) / sigma) ** 2))


def _mean_relative(r, observations):
    """Mean |residual| / |measured| over the observations with a non-zero measured value (a slump that stands
    measures 0 mm: no relative error to give)."""
    measured = np.abs([o.value for o in observations])
    nonzero = measured > 0
    return float(np.mean(np.abs(r)[nonzero] / measured[nonzero])) if nonzero.any() else math.nan


def errors(observations, predicted, sigma, k):
    """A model version's errors: χ², reduced χ² (k fitted parameters), mean relative error, failing count."""
    r = residuals(observations, predicted)
    c = float(np.sum((r / sigma) ** 2))
    return {"chi2": c, "reduced_chi2": c / max(len(r) - k, 1),
            "mean_relative_error": _mean_relative(r, observations),
            "failing": int(np.sum(np.abs(r) > sigma))}
