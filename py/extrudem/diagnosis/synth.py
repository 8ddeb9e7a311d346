"""``extrudem synth``: a measurement dataset made by the model with hidden effects, plus noise.

The dataset folder holds what a laboratory would hand over, in the standard format (extrudem.evidence.data):
``mixes.csv`` and ``observations.csv`` with the paper's rheometer rows (the model's inputs) and the
synthetic slump, slump flow, piston force and extruded mass of a fixed test design. Each synthetic value
is the model's prediction times (1 + noise·ε), ε standard normal, and states the uncertainty
noise·|value|; a noisy reading outside its observable's physical range (extrudem.evidence.observables: a spread
below the cone's base early in the lift, where the model's particles sit inside the cone) is read at the
range's end, as an instrument would, so the dataset always loads. Nothing in the folder names the effects, their strengths or the packing seed: the
provenance reads ``synthetic measurement`` and the runs live outside it. The answer key (effects,
strengths, noise, seed, noise-free values) is written to a separate file, by default beside the folder.
The test design is each experiment's (extrudem.experiments: its ``design(preset)``). With ``like`` (a dataset
folder, a user's measurements) the design is that dataset's instead: its usable observations (extrudem.evidence.misfit.usable)
and its mixes and rheometer rows, which are the model's inputs, so that a diagnosis of the synthetic data shares its
runs with the diagnosis of the measurements; each synthetic reading then gets the relative uncertainty its measured
one states, unless a noise is given.

The packing seed of the runs is ``seed``; a diagnosis at another seed then meets the packing scatter a
real specimen brings.
"""
import csv
import io
import json
import math
import shutil
import tempfile
from pathlib import Path

import numpy as np

from extrudem.evidence import data
from extrudem import experiments, presets, results
from extrudem.runs import study
from extrudem.experiments import OBSERVABLES
from extrudem.evidence.observables import RHEOMETER
from extrudem.results import write_atomic
from extrudem.validate import require

PROVENANCE = "synthetic measurement"


def design(preset):
    """Observation placeholders (value nan) of the preset's design: every experiment's, in the registry's order."""
    presets.check(preset)
    return [o for e in experiments.REGISTRY.values() for o in e.design(preset)]


def design_like(like):
    """The observations of the dataset folder ``like`` that a diagnosis uses (its design), each with its relative
    uncertainty (stated uncertainty / |value|, nan where none is stated)."""
    from extrudem.evidence.misfit import usable
    observations = usable(data.load_dataset(like)[0])
    require("like", str(like), bool(observations), "a dataset with at least one continuous measured observation")
    return observations, np.array([o.uncertainty / abs(o.value) if o.uncertainty > 0 and o.value else math.nan
                                   for o in observations])


def default_key_path(out):
    out = Path(out).resolve()
    return out.parent / f"{out.name}.answer.json"


def default_work(out):
    out = Path(out).resolve()
    return out.parent / f"{out.name}.runs"


def _csv(rows, columns):
    buf = io.StringIO()
    w = csv.DictWriter(buf, columns, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def noisy(values, noise, seed):
    """values·(1 + noise·ε) with ε from a seeded standard normal generator."""
    rng = np.random.default_rng(seed)
    return np.asarray(values, float) * (1.0 + noise * rng.standard_normal(len(values)))


def synth(effects_spec, noise, seed, out, preset="test", key=None, work=None, workers=2, progress=print, scheduler=None):
    """Run the model with ``effects_spec`` ({name: {attribute: value}}) on the design, write the dataset
    into ``out`` (atomically: a temporary folder renamed) and the answer key to ``key``. Returns (out, key)."""
    return synth_many([(effects_spec, out, key)], noise, seed, preset, work, workers, progress, scheduler)[0]


def synth_many(cases, noise, seed, preset="test", work=None, workers=2, progress=print, scheduler=None,
               dry_run=False, like=None):
    """Several datasets [(effects_spec, out, key or None)] of one design, their runs in one batch (``work``:
    default beside the first dataset); an item (effects_spec, out, key, seed, noise) has its own packing seed and
    noise. ``like``: a dataset folder whose design, mixes and rheometer rows the datasets take (the module doc);
    with it a noise of None is each reading's own stated relative uncertainty. Returns [(out, key)]; with
    ``dry_run`` runs and writes nothing and returns study.plan's list."""
    presets.check(preset)
    template = Path(like).resolve() if like else data.BUNDLED
    observations, stated = design_like(template) if like else (design(preset), None)
    unstated = [] if stated is None else [o.source for o, r in zip(observations, stated) if not 0 < r <= 0.5]
    jobs = []
    for spec, out, key, *own in cases:
        case_seed, case_noise = own if own else (seed, noise)
        if case_noise is None and stated is not None:
            require("noise", None, not unstated, f"a fraction in [0, 0.5], or stated uncertainties in (0, 50 %] of "
                    f"the values of {template} (not so at {', '.join(unstated[:3])})")
            case_noise = stated
        require("noise", case_noise, np.ndim(case_noise) == 1 or (
            isinstance(case_noise, (int, float)) and 0 <= case_noise <= 0.5), "in [0, 0.5] (a fraction)")
        require("seed", case_seed, isinstance(case_seed, int) and case_seed >= 1, "an integer >= 1")
        out = Path(out).resolve()
        key = Path(key).resolve() if key else default_key_path(out)
        jobs.append((spec, out, key, case_seed, case_noise))
    work = Path(work).resolve() if work else default_work(jobs[0][1])
    for spec, out, key, _, _ in jobs:
        require("key", str(key), out not in key.parents, f"outside the dataset folder {out}")
        require("work", str(work), out not in work.parents and work != out, f"outside the dataset folder {out}")
    from extrudem.model.mix import inputs_digest
    inputs = inputs_digest(template)  # the template's mixes and rheology: the runs diagnose makes of our datasets
    models = [study.Model(preset, case_seed, spec, nozzles=(), inputs=inputs) for spec, _, _, case_seed, _ in jobs]
    if dry_run:
        return study.plan([(observations, m, template) for m in models], work)
    with results.exclusive([work], "extrudem synth"):
        study.run_many(observations, models, work, template, workers=workers, progress=progress,
                       scheduler=scheduler)
        return [_write(observations, model, out, key, work, case_noise, case_seed, template)
                for model, (_, out, key, case_seed, case_noise) in zip(models, jobs)]


def _write(observations, model, out, key, work, noise, seed, template=data.BUNDLED):
    predict = study.predictor(study.load(observations, model, work), read=False)  # its instrument reads below
    clean = []
    for o in observations:
        value, note = predict(o)
        if value is None:
            raise RuntimeError(f"synth: the model gave no {o.experiment} for {o.mix} ({note})")
        clean.append(value)
    measured = [OBSERVABLES[o.experiment].read(float(v)) for o, v in zip(observations, noisy(clean, noise, seed))]

    rows = []
    for o, v, relative in zip(observations, measured, np.broadcast_to(noise, len(observations))):
        unit, decimals = OBSERVABLES[o.experiment].written
        factor = 1.0 / OBSERVABLES[o.experiment].units[unit]
        rows.append({"experiment": o.experiment, "mix": o.mix,
                     "nozzle_mm": "" if math.isnan(o.nozzle) else f"{o.nozzle * 1e3:g}",
                     "time_s": "" if math.isnan(o.time) else f"{o.time:g}",
                     "value": f"{v * factor:.{decimals}f}", "unit": unit,
                     "uncertainty": f"{abs(v) * relative * factor:.{decimals + 1}f}", "bound": "",
                     "provenance": PROVENANCE, "note": ""})
    write_dataset(out, rows, template)
    answer = {"effects": model.effects, "noise": noise if np.ndim(noise) == 0 else [float(r) for r in noise], "seed": seed, "preset": model.preset, "dataset": str(out),
              "runs": str(work), "noise_free": [
                  {"experiment": o.experiment, "mix": o.mix, "nozzle_m": None if math.isnan(o.nozzle) else o.nozzle,
                   "time_s": None if math.isnan(o.time) else o.time, "value_SI": v} for o, v in zip(observations, clean)]}
    write_atomic(key, json.dumps(answer, indent=2, sort_keys=True) + "\n")
    return out, key


def write_dataset(out, rows, template=data.BUNDLED):
    """The dataset folder ``out`` (replaced atomically): ``rows`` (dicts of extrudem.evidence.data.COLUMNS) after the
    template's (by default the paper's) rheometer rows, the model's inputs, and its mixes; it must load
    (extrudem.evidence.data.load_dataset)."""
    out, template = Path(out), Path(template)
    with open(template / "observations.csv", newline="") as f:
        paper = [{k: r.get(k, "") for k in data.COLUMNS} for r in csv.DictReader(f) if r["experiment"] in RHEOMETER]
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}."))
    try:
        (tmp / "observations.csv").write_text(_csv(paper + list(rows), data.COLUMNS))
        shutil.copy(template / "mixes.csv", tmp / "mixes.csv")
        data.load_dataset(tmp)  # what we hand over must load
        if out.exists():
            shutil.rmtree(out)
        tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out


def constructed_rows(keys, values, noise, provenance):
    """Rows of a constructed dataset (a closed-form world's, no YADE): ``keys`` (experiment, mix, nozzle_mm,
    time_s) as written in observations.csv, ``values`` in SI, each written in its observable's usual unit to 6
    significant digits with the uncertainty noise·|value|. The unit conversion is here so that a world that
    predicts in SI and the data a user writes in mm meet as extrudem.evidence.data reads them."""
    rows = []
    for (experiment, mix, nozzle, time_s), v in zip(keys, values):
        unit = OBSERVABLES[experiment].written[0]
        v = float(v) / OBSERVABLES[experiment].units[unit]
        rows.append({"experiment": experiment, "mix": mix, "nozzle_mm": nozzle, "time_s": time_s, "value": f"{v:.6g}",
                     "unit": unit, "uncertainty": f"{noise * abs(v):.6g}", "bound": "", "provenance": provenance,
                     "note": ""})
    return rows
