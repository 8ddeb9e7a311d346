"""``extrudem compare``: a dataset against a model version, from the data to the report.

The dataset is read and checked first (a malformed file stops everything before any run or output),
then the runs (extrudem.runs.study), the comparison (extrudem.evidence.compare) and the report (extrudem.evidence.report).
"""
import dataclasses
import time
from pathlib import Path

from extrudem.evidence import compare as comparison, data, report
from extrudem.experiments import calibration
from extrudem import experiments, results
from extrudem.model import mix
from extrudem.runs import study


def load(data_dir):
    """(observations, reference, mixes) of a dataset, with the model's mixes built from it."""
    observations, reference, mix_rows = data.load_dataset(data_dir)
    return observations, reference, mix.mixes_from(observations, mix_rows)


def compare(data_dir, model, out, workers=2, progress=print, tolerance=0.1, runs=None, ledger_path=None,
            scheduler=None, dry_run=False, seeds=None):
    """Run what ``data_dir`` needs for ``model`` (a study.Model), compare, write the report into
    ``out``. Runs go under ``runs`` (default ``out``), on ``workers`` local processes or the Dask cluster at
    ``scheduler``. ``seeds``: the model on each of these packings instead of its own seed, all runs in one batch;
    the comparison is then of the mean over the packings, with their scatter (compare.over_packings), and the
    report's run figures are of the first packing. With ``ledger_path`` the version joins that ledger
    (χ² over the continuous observations with the measurement's uncertainty, or ``tolerance`` × value).
    Returns (comparison DataFrame, path of report.html). Refuses (results.FolderBusy) while another command
    writes into ``out`` or ``runs``. ``dry_run``: nothing runs or is written; returns study.plan's list."""
    observations, reference, mixes = load(data_dir)
    if model.nozzle_spheres:  # the dataset's own nozzles too: refused before any run, not after the calibrations
        from extrudem.experiments import extrusion
        for key in study.needed(observations, model).get("extrusion", []):
            extrusion.check_nozzle_spheres(model.nozzle_spheres, key[1] * 1e-3)
    runs = out if runs is None else runs
    models = [with_inputs(dataclasses.replace(model, seed=s) if seeds else model, data_dir)
              for s in (seeds or [model.seed])]
    if dry_run:
        return study.plan([(observations, m, Path(data_dir).resolve()) for m in models], runs)
    with results.exclusive([out, runs], "extrudem compare"):
        return _compare(observations, reference, mixes, Path(data_dir).resolve(), models, out, workers, progress,
                        tolerance, runs, ledger_path, scheduler)


def _compare(observations, reference, mixes, data_dir, models, out, workers, progress, tolerance, runs, ledger_path,
             scheduler):
    t0 = time.time()
    study.run_many(observations, models, runs, data_dir, workers=workers, progress=progress, scheduler=scheduler)
    finished = [study.load(observations, m, runs) for m in models]
    if len(models) == 1:
        predict = study.predictor(finished[0])
        table = comparison.compare(observations, predict, tolerance)
    else:
        table = comparison.over_packings(observations, {m.seed: study.predictor(f) for m, f in zip(models, finished)},
                                         tolerance)
        mean = {id(o): v for o, v in zip(observations, table.predicted)}

        def predict(o):  # the ledger's: the mean over the packings
            return (None if mean[id(o)] != mean[id(o)] else float(mean[id(o)])), ""
    seconds = time.time() - t0
    model = models[0]
    factors = "; ".join(f"seed {m.seed}: " + ", ".join(f"{mix} {c['comp_factor']:.3g} (F_max,comp {c['max_comp_force_N']:.3g} N)"
                                                       for mix, c in sorted(f.calibration.items()))
                        for m, f in zip(models, finished))
    packings = (f"packing seed {model.seed}" if len(models) == 1 else
                f"the mean over packing seeds {', '.join(str(m.seed) for m in models)} (figures of runs: seed {model.seed})")
    text = (f"preset {model.preset}, {packings}, effects: {model.effects_text or 'none'}; "
            f"piston {model.piston_speed} m/s, conveyor {model.conveyor_speed} m/s, nozzle {model.nozzle_text}; "
            f"calibrated F_max,comp factor "
            f"per mix: {factors}, at the slump's particle size (a test with other particle sizes takes it by the "
            f"coarse-graining rule k (s_cal / s)^{calibration.FACTOR_SCALE_EXPONENT:g}: the extrusion's real sizes "
            f"{extrusion_carry(model.preset):.2f} times it); runs and comparison took {seconds:.0f} s (finished runs reused).")
    page = report.write(out, table, observations, reference, finished[0], mixes, text, model)
    if ledger_path:
        record_version(ledger_path, observations, predict, model, data_dir, tolerance)
    return table, page


def extrusion_carry(preset):
    """The factor the coarse-graining rule multiplies the slump's calibrated factor by for the extrusion's particles."""
    slump, extrusion = experiments.REGISTRY["slump"], experiments.REGISTRY["extrusion"]
    return calibration.factor_at_scale(1.0, slump.particle_scale(preset), extrusion.particle_scale(preset))


def with_inputs(model, data_dir):
    """``model`` naming the dataset's model inputs: its run folders are then shared only where that is valid."""
    return model if model.inputs else dataclasses.replace(model, inputs=mix.inputs_digest(data_dir))


def observation_key(o):
    """An observation's name in a diagnosis.json's ``sigma`` list: (experiment, mix, nozzle [mm], time [s])."""
    import math
    return (o.experiment, o.mix, None if math.isnan(o.nozzle) else round(o.nozzle * 1e3, 3),
            None if math.isnan(o.time) else o.time)


def record_version(ledger_path, observations, predict, model, data_dir, tolerance=0.1, sigma=None, label=None):
    """Put ``model``'s errors on the dataset into the ledger (the one writer of ledger rows). ``predict``:
    observation -> (value or None, note). The uncertainty, the same for every version of the ledger: ``sigma``
    {observation key: σ} as a diagnosis states it (measurement and the base ensemble's packing scatter, absolute),
    by default the one of a diagnosis.json beside the ledger; without one, the measurement's alone. Returns the
    row's errors (extrudem.evidence.misfit.errors)."""
    import json
    import numpy as np
    from extrudem.evidence import ledger, misfit
    predicted = [(o, predict(o)[0]) for o in misfit.usable(observations)]
    used = [o for o, v in predicted if v is not None]
    p = np.array([v for _, v in predicted if v is not None], float)
    beside = Path(ledger_path).parent / "diagnosis.json"
    if sigma is None and beside.is_file():
        sigma = {tuple(k): s for k, s in json.loads(beside.read_text()).get("sigma", [])}
    if sigma and all(observation_key(o) in sigma for o in used):
        s = np.array([sigma[observation_key(o)] for o in used], float)
        rule = "measurement and packing scatter (the diagnosis's base ensemble)"
    else:
        s, rule = misfit.measurement_sigma(used, tolerance), "measurement only"
    err = misfit.errors(used, p, s, len(model.effects))
    nozzle = f" (nozzle {model.nozzle_text})" if model.nozzle_spheres else ""
    label = label or ("base" if not model.effects else "+ " + model.effects_text) + nozzle
    ledger.record(ledger_path, label, model.effects_text, model.preset, model.seed, len(used), err["chi2"],
                  err["reduced_chi2"], err["mean_relative_error"], err["failing"], data_dir, sigma=rule)
    return err
