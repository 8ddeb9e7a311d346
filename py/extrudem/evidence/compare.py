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


def over_packings(observations, predictions, tolerance=0.1):
    """The comparison of the mean over packings: ``predictions`` {packing seed: predict(observation)} (as
    ``compare`` takes one). The columns of ``compare`` for the mean prediction of each observation, plus its
    standard deviation over the packings (n - 1; NaN for one), its range, the number of packings that predict it,
    each packing's own value (``predicted_seed<N>``), and how many packings fail on their own. A clogging flag's
    mean is the share of packings that clogged, so the mean fails unless they all agree with the measurement."""
    import numpy as np
    seeds = sorted(predictions)
    per_seed = {s: compare(observations, predictions[s], tolerance) for s in seeds}
    values = np.array([per_seed[s].predicted.to_numpy(float) for s in seeds])  # (packings, observations)
    notes = [per_seed[seeds[0]].model_note[k] for k in range(len(observations))]
    counts = np.sum(~np.isnan(values), axis=0)
    means = [float(np.nanmean(values[:, k])) if counts[k] else None for k in range(len(observations))]
    mean_of = iter(zip(means, notes))
    table = compare(observations, lambda o: next(mean_of), tolerance)
    with np.errstate(invalid="ignore"):
        table["predicted_sd"] = [float(np.nanstd(values[:, k], ddof=1)) if counts[k] > 1 else math.nan
                                 for k in range(len(observations))]
    table["predicted_min"] = [float(np.nanmin(values[:, k])) if counts[k] else math.nan for k in range(len(observations))]
    table["predicted_max"] = [float(np.nanmax(values[:, k])) if counts[k] else math.nan for k in range(len(observations))]
    table["packings"] = counts
    table["packings_failing"] = sum(per_seed[s].fails.fillna(False).astype(int).to_numpy() for s in seeds)
    for s in seeds:
        table[f"predicted_seed{s}"] = per_seed[s].predicted.to_numpy(float)
    return table
