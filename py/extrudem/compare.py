"""Model against measurements: one row per observation, then summaries (plain Python, pandas).

For every observation: the prediction, the measurement, the residual (prediction - measurement),
the relative error |residual| / |measurement|, the error as the paper states its own, |residual| / |prediction|
(its M1 slump: |163 - 140| / 163 = 14.1 %), and the residual over the uncertainty (NaN when the
uncertainty is not stated). A bound ("lower": the quantity exceeds the value; "upper": it stays below)
is met with residual 0, else the residual is the distance to the bound. Clogging is a 0/1 flag: the
residual is the difference of the flags. ``fails`` marks |residual| > uncertainty, or, where the
uncertainty is not stated, a relative error above ``tolerance``.
"""
import math

import pandas as pd

KEY = ("experiment", "mix", "nozzle", "time")


def key(o):
    """The condition an observation applies to: (experiment, mix, nozzle [m] rounded to 0.1 mm, time [s])."""
    nozzle = None if math.isnan(o.nozzle) else round(o.nozzle, 4)
    time = None if math.isnan(o.time) else round(o.time, 3)
    return (o.experiment, o.mix, nozzle, time)


def residual(prediction, o):
    if o.bound == "lower":
        return min(0.0, prediction - o.value)
    if o.bound == "upper":
        return max(0.0, prediction - o.value)
    return prediction - o.value


def compare(observations, predict, tolerance=0.1):
    """DataFrame of the comparison; ``predict(observation)`` returns the model's value (SI) or None, or
    a (value, note) pair."""
    rows = []
    for o in observations:
        p = predict(o)
        p, note = p if isinstance(p, tuple) else (p, "")
        r = math.nan if p is None else residual(p, o)
        rel = abs(r) / abs(o.value) if o.value != 0 else abs(r)  # a 0 flag (clogging): the absolute error
        of_prediction = math.nan if p is None else (abs(r) / abs(p) if p != 0 else abs(r))
        z = r / o.uncertainty if (o.uncertainty == o.uncertainty and o.uncertainty > 0) else math.nan
        fails = (abs(r) > o.uncertainty) if z == z else (rel > tolerance)
        rows.append(dict(zip(KEY, key(o)), bound=o.bound, measured=o.value, predicted=math.nan if p is None else p,
                         residual=r, relative_error=rel, error_as_paper=of_prediction, residual_over_uncertainty=z,
                         fails=bool(fails) if r == r else None, provenance=o.provenance, uncertainty=o.uncertainty,
                         model_note=note))
    return pd.DataFrame(rows)


def summary(table, by="experiment"):
    """Per ``by`` (experiment, mix, nozzle): count, failures, mean and max relative error."""
    done = table.dropna(subset=["residual"])
    return done.groupby(by).agg(observations=("residual", "size"), failing=("fails", "sum"),
                                mean_relative_error=("relative_error", "mean"),
                                max_relative_error=("relative_error", "max")).reset_index()
