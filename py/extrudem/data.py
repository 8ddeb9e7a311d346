"""Measurements as users write them by hand: one CSV row per observation, plus a mixes file.

``observations.csv`` columns: experiment, mix, nozzle_mm, time_s, value, unit, uncertainty, bound,
provenance, note. ``bound`` is empty (the value itself), ``lower`` (the quantity exceeds the value) or
``upper``. ``uncertainty`` is in the row's unit, empty when not stated. ``mixes.csv``: mix,
fineness_modulus, water_binder, sand_binder, max_aggregate_mm, provenance. Values are converted to SI.
A malformed file raises DataError naming the file, the row (line number) and the column.
"""
import csv
import math
from dataclasses import dataclass
from pathlib import Path

BUNDLED = Path(__file__).resolve().parents[2] / "data" / "paper"

# experiment -> {unit: factor to SI}
UNITS = {
    "slump": {"mm": 1e-3, "m": 1.0},
    "slump_flow": {"mm": 1e-3, "m": 1.0},
    "filament_width": {"mm": 1e-3, "m": 1.0},
    "extrusion_force": {"N": 1.0, "kN": 1e3},
    "extruded_mass": {"kg": 1.0, "g": 1e-3},
    "clogging": {"flag": 1.0},
    "static_yield_stress": {"Pa": 1.0, "kPa": 1e3},
    "dynamic_yield_stress": {"Pa": 1.0, "kPa": 1e3},
    "plastic_viscosity": {"Pa s": 1.0, "Pa·s": 1.0},
}
COLUMNS = ("experiment", "mix", "nozzle_mm", "time_s", "value", "unit", "uncertainty", "bound", "provenance", "note")
REFERENCE_COLUMNS = ("experiment", "mix", "nozzle_mm", "time_s", "value", "unit", "relative_error", "bound",
                     "provenance", "note")
MIX_COLUMNS = ("mix", "fineness_modulus", "water_binder", "sand_binder", "max_aggregate_mm", "provenance")


class DataError(ValueError):
    """A malformed measurement file: names the file, row and column."""


@dataclass(frozen=True)
class Observation:
    experiment: str
    mix: str
    nozzle: float        # outlet diameter [m], nan when not applicable
    time: float          # [s], nan when not applicable
    value: float         # SI (nan: only a relative error is stated, reference model files)
    uncertainty: float   # SI, nan when not stated
    bound: str           # "", "lower", "upper"
    provenance: str
    note: str
    relative_error: float = math.nan  # reference model files only


def _number(text, where, column, optional=True):
    text = text.strip()
    if text == "":
        if optional:
            return math.nan
        raise DataError(f"{where}, column '{column}': a number is required")
    try:
        return float(text)
    except ValueError:
        raise DataError(f"{where}, column '{column}': {text!r} is not a number") from None


def _rows(path, columns):
    path = Path(path)
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in columns if c not in (reader.fieldnames or [])]
        if missing:
            raise DataError(f"{path}: missing column(s) {', '.join(missing)} (expected: {', '.join(columns)})")
        for line, row in enumerate(reader, start=2):
            yield f"{path}, row {line}", row


def load_observations(path, reference=False):
    """Observations of ``path`` (observations.csv, or reference_model.csv with ``reference``)."""
    columns = REFERENCE_COLUMNS if reference else COLUMNS
    out = []
    for where, row in _rows(path, columns):
        experiment = row["experiment"].strip()
        if experiment not in UNITS:
            raise DataError(f"{where}, column 'experiment': {experiment!r} is not one of {', '.join(sorted(UNITS))}")
        unit = row["unit"].strip()
        if unit not in UNITS[experiment]:
            raise DataError(f"{where}, column 'unit': {unit!r} is not a unit of {experiment} "
                            f"(allowed: {', '.join(UNITS[experiment])})")
        factor = UNITS[experiment][unit]
        bound = row["bound"].strip()
        if bound not in ("", "lower", "upper"):
            raise DataError(f"{where}, column 'bound': {bound!r} must be empty, 'lower' or 'upper'")
        if not row["mix"].strip():
            raise DataError(f"{where}, column 'mix': empty")
        if not row["provenance"].strip():
            raise DataError(f"{where}, column 'provenance': every value needs its source")
        value = _number(row["value"], where, "value", optional=reference)
        if experiment == "clogging" and not math.isnan(value) and value not in (0.0, 1.0):
            raise DataError(f"{where}, column 'value': clogging is 0 or 1, not {value:g}")
        rel = _number(row["relative_error"], where, "relative_error") if reference else math.nan
        if reference and math.isnan(value) and math.isnan(rel):
            raise DataError(f"{where}: a reference row needs a value or a relative_error")
        out.append(Observation(
            experiment, row["mix"].strip(), _number(row["nozzle_mm"], where, "nozzle_mm") * 1e-3,
            _number(row["time_s"], where, "time_s"), value * factor,
            math.nan if reference else _number(row["uncertainty"], where, "uncertainty") * factor,
            bound, row["provenance"].strip(), row["note"].strip(), rel))
    return out


def load_mixes(path):
    out = {}
    for where, row in _rows(path, MIX_COLUMNS):
        out[row["mix"].strip()] = {c: _number(row[c], where, c, optional=False)
                                   for c in MIX_COLUMNS[1:-1]} | {"provenance": row["provenance"].strip()}
    return out


def load_dataset(folder):
    """(observations, reference observations or [], mixes) of a dataset folder: observations.csv and
    mixes.csv, optionally reference_model.csv. Checks that every observation's mix is in mixes.csv."""
    folder = Path(folder)
    for name in ("observations.csv", "mixes.csv"):
        if not (folder / name).is_file():
            raise DataError(f"{folder}: no {name} (a dataset holds observations.csv and mixes.csv)")
    observations = load_observations(folder / "observations.csv")
    mixes = load_mixes(folder / "mixes.csv")
    for k, o in enumerate(observations):
        if o.mix not in mixes:
            raise DataError(f"{folder / 'observations.csv'}, row {k + 2}, column 'mix': "
                            f"{o.mix!r} is not in mixes.csv ({', '.join(sorted(mixes))})")
    reference = folder / "reference_model.csv"
    return observations, load_observations(reference, reference=True) if reference.is_file() else [], mixes


def bundled():
    """The paper's measurements, its reference model values, and its mixes."""
    return (load_observations(BUNDLED / "observations.csv"),
            load_observations(BUNDLED / "reference_model.csv", reference=True),
            load_mixes(BUNDLED / "mixes.csv"))
