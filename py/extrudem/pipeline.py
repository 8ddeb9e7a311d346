"""``extrudem compare``: a dataset against a model version, from the data to the report.

The dataset is read and checked first (a malformed file stops everything before any run or output),
then the runs (extrudem.study), the comparison (extrudem.compare) and the report (extrudem.report).
"""
import time
from pathlib import Path

from . import compare as comparison
from . import data, mix, report, study


def load(data_dir):
    """(observations, reference, mixes) of a dataset, with the model's mixes built from it."""
    observations, reference, mix_rows = data.load_dataset(data_dir)
    return observations, reference, mix.mixes_from(observations, mix_rows)


def compare(data_dir, model, out, workers=2, progress=print, tolerance=0.1, runs=None):
    """Run what ``data_dir`` needs for ``model`` (a study.Model), compare, write the report into
    ``out``. Runs go under ``runs`` (default ``out``). Returns (comparison DataFrame, path of report.html)."""
    observations, reference, mixes = load(data_dir)
    data_dir = Path(data_dir).resolve()
    runs = out if runs is None else runs
    t0 = time.time()
    study.run(observations, model, runs, data_dir, workers=workers, progress=progress)
    results = study.load(observations, model, runs)
    table = comparison.compare(observations, study.predictor(results), tolerance)
    seconds = time.time() - t0
    factors = ", ".join(f"{m} {c['comp_factor']:.3g} (F_max,comp {c['max_comp_force_N']:.3g} N)"
                        for m, c in sorted(results.calibration.items()))
    text = (f"preset {model.preset}, packing seed {model.seed}, effects: {model.effects_text or 'none'}; "
            f"piston {model.piston_speed} m/s, conveyor {model.conveyor_speed} m/s; calibrated F_max,comp factor "
            f"per mix: {factors}; runs and comparison took {seconds:.0f} s (finished runs reused).")
    page = report.write(out, table, observations, reference, results, mixes, text, model.piston_speed)
    return table, page
