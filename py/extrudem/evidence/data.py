"""Measurements as users write them by hand: one CSV row per observation, plus a mixes file.

``observations.csv`` columns: experiment, mix, nozzle_mm, time_s, value, unit, uncertainty, bound,
provenance, note. ``bound`` is empty (the value itself), ``lower`` (the quantity exceeds the value) or
``upper``. ``uncertainty`` is in the row's unit, empty when not stated. ``mixes.csv``: mix,
fineness_modulus, water_binder, sand_binder, max_aggregate_mm, provenance. Values are converted to SI.

Every row is checked before anything runs: each observable's unit and physical range
(extrudem.evidence.observables), a nozzle where the test has one and none where it has not, a time within the
test's duration, a finite uncertainty >= 0. UTF-8 text with or without a byte-order mark, LF or CRLF
line ends; blank lines (also rows of empty cells) are skipped. Two rows of the same observation (the same
experiment, mix, nozzle, time and bound) are an error naming both: repeats of one measurement go in as one
row, their mean with their spread as the uncertainty. Any fault raises DataError naming the file, the
row (its line number) and the column.
"""
import codecs
import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

from extrudem.experiments import OBSERVABLES
from extrudem.evidence.observables import MIX_RANGES, RHEOMETER

BUNDLED = Path(__file__).resolve().parents[3] / "data" / "paper"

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
    source: str = field(default="", compare=False)  # "<file>, row <line>" it was read from


def _number(text, where, column, optional=True):
    text = text.strip()
    if text == "":
        if optional:
            return math.nan
        raise DataError(f"{where}, column '{column}': a number is required")
    try:
        value = float(text)
    except ValueError:
        raise DataError(f"{where}, column '{column}': {text!r} is not a number") from None
    if not math.isfinite(value):
        raise DataError(f"{where}, column '{column}': {text!r} is not a finite number")
    return value


def _in_range(value, low, high, where, column, unit, why, open_low=False, open_high=False):
    """DataError unless ``value`` (in ``unit``) lies in [low, high] ("(" / ")" where open)."""
    above = value > low if open_low else value >= low
    below = value < high if open_high else value <= high
    if not (above and below):
        span = f"{'(' if open_low else '['}{low:g}, {high:g}{')' if open_high or math.isinf(high) else ']'}"
        raise DataError(f"{where}, column '{column}': {value:g} {unit} is outside {span} {unit} ({why})".replace("  ", " "))


def _text(path):
    """The file's text: UTF-8, with or without a byte-order mark; anything else is named."""
    raw = path.read_bytes()
    if raw.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        raise DataError(f"{path}: UTF-16 text; save it as UTF-8 (a spreadsheet's 'CSV UTF-8')")
    nul = raw.find(b"\0")
    if nul >= 0:
        raise DataError(f"{path}: not a text file (a NUL byte at byte {nul})")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = raw[:e.start].count(b"\n") + 1
        raise DataError(f"{path}, row {line}: not UTF-8 text (byte {e.start}: {raw[e.start:e.start + 1]!r}); "
                        f"save it as UTF-8 (a spreadsheet's 'CSV UTF-8')") from None


def _rows(path, columns):
    """(where, {column: cell}) of every non-blank row; ``where`` names the file and the row's line."""
    path = Path(path)
    try:
        reader = csv.reader(io.StringIO(_text(path), newline=""))
        header = next(reader, [])
        names = [h.strip() for h in header]
        doubled = sorted({n for n in names if n and names.count(n) > 1})
        if doubled:
            raise DataError(f"{path}, row 1: column(s) {', '.join(doubled)} appear twice")
        missing = [c for c in columns if c not in names]
        if missing:
            hint = next((f"; the header looks separated by {sep!r}, not ','" for sep in (";", "\t")
                         if len(header) == 1 and sep in header[0]), "")
            raise DataError(f"{path}: missing column(s) {', '.join(missing)} (expected: {', '.join(columns)}){hint}")
        for cells in reader:
            where = f"{path}, row {reader.line_num}"
            if not any(c.strip() for c in cells):
                continue
            if len(cells) > len(names) and any(c.strip() for c in cells[len(names):]):
                raise DataError(f"{where}: {len(cells)} cells, but the header names {len(names)} columns")
            cells = cells + [""] * (len(names) - len(cells))  # trailing empty cells a program left out
            yield where, dict(zip(names, cells))
    except csv.Error as e:
        raise DataError(f"{path}, row {reader.line_num}: not readable as CSV ({e})") from None


def load_observations(path, reference=False):
    """Observations of ``path`` (observations.csv, or reference_model.csv with ``reference``)."""
    columns = REFERENCE_COLUMNS if reference else COLUMNS
    out, first = [], {}
    for where, row in _rows(path, columns):
        o = _observation(where, row, reference)
        # a reference file may state a value and, in another row, a relative error of the same point
        key = (o.experiment, o.mix, round(o.nozzle, 9), round(o.time, 9), o.bound, math.isnan(o.value))
        key = tuple("" if isinstance(k, float) and math.isnan(k) else k for k in key)
        if key in first:
            raise DataError(f"{first[key]} and {where.rsplit(', ', 1)[1]}: the same observation twice ({o.experiment} "
                            f"of {o.mix}); repeats of one measurement go in one row, their mean as the value and "
                            f"their spread as the uncertainty")
        first[key] = where
        out.append(o)
    return out


def _observation(where, row, reference):
    experiment = row["experiment"].strip()
    if experiment not in OBSERVABLES:
        raise DataError(f"{where}, column 'experiment': {experiment!r} is not one of {', '.join(sorted(OBSERVABLES))}")
    spec = OBSERVABLES[experiment]
    unit = row["unit"].strip()
    if unit not in spec.units:
        raise DataError(f"{where}, column 'unit': {unit!r} is not a unit of {experiment} "
                        f"(allowed: {', '.join(spec.units)})")
    factor = spec.units[unit]
    bound = row["bound"].strip()
    if bound not in ("", "lower", "upper"):
        raise DataError(f"{where}, column 'bound': {bound!r} must be empty, 'lower' or 'upper'")
    if bound and spec.flag:
        raise DataError(f"{where}, column 'bound': {experiment} is 0 or 1, it has no bounds")
    if not row["mix"].strip():
        raise DataError(f"{where}, column 'mix': empty")
    if not row["provenance"].strip():
        raise DataError(f"{where}, column 'provenance': every value needs its source")
    value = _number(row["value"], where, "value", optional=reference)
    if spec.flag and not math.isnan(value) and not spec.holds(value):
        raise DataError(f"{where}, column 'value': {experiment} is 0 or 1, not {value:g}")
    if not math.isnan(value) and not spec.holds(value * factor):
        raise DataError(f"{where}, column 'value': {experiment} of {value:g} {unit} is outside "
                        f"{spec.allowed(factor)} {unit} ({spec.why})".replace("  ", " "))
    nozzle = _number(row["nozzle_mm"], where, "nozzle_mm")
    if spec.nozzle:
        if math.isnan(nozzle):
            raise DataError(f"{where}, column 'nozzle_mm': {experiment} needs the outlet diameter")
        _in_range(nozzle, spec.nozzle[0] * 1e3, spec.nozzle[1] * 1e3, where, "nozzle_mm", "mm",
                  f"outlets the {spec.test} scenario builds, narrower than its container", open_high=True)
    elif not math.isnan(nozzle):
        raise DataError(f"{where}, column 'nozzle_mm': {experiment} has no nozzle; leave it empty")
    time = _number(row["time_s"], where, "time_s")
    if spec.times is None and not math.isnan(time):
        raise DataError(f"{where}, column 'time_s': {experiment} is not timed; leave it empty")
    if not math.isnan(time):
        _in_range(time, *spec.times, where, "time_s", "s", f"the {spec.test} test's duration")
    if reference:
        uncertainty = math.nan
        rel = _number(row["relative_error"], where, "relative_error")
        if not math.isnan(rel):
            _in_range(rel, 0.0, math.inf, where, "relative_error", "", "a relative error is >= 0")
        if math.isnan(value) and math.isnan(rel):
            raise DataError(f"{where}: a reference row needs a value or a relative_error")
    else:
        rel = math.nan
        uncertainty = _number(row["uncertainty"], where, "uncertainty")
        if not math.isnan(uncertainty):
            _in_range(uncertainty, 0.0, math.inf, where, "uncertainty", unit, "an uncertainty is >= 0")
    return Observation(experiment, row["mix"].strip(), nozzle * 1e-3, time, value * factor, uncertainty * factor,
                       bound, row["provenance"].strip(), row["note"].strip(), rel, where)


def load_mixes(path):
    out, first = {}, {}
    for where, row in _rows(path, MIX_COLUMNS):
        name = row["mix"].strip()
        if not name:
            raise DataError(f"{where}, column 'mix': empty")
        if name in first:
            raise DataError(f"{first[name]} and {where.rsplit(', ', 1)[1]}: mix {name!r} twice")
        first[name] = where
        values = {}
        for column, (low, high, why) in MIX_RANGES.items():
            values[column] = _number(row[column], where, column, optional=False)
            _in_range(values[column], low, high, where, column, "", why, open_low=True, open_high=True)
        out[name] = values | {"provenance": row["provenance"].strip()}
    return out


def load_dataset(folder):
    """(observations, reference observations or [], mixes) of a dataset folder: observations.csv and
    mixes.csv, optionally reference_model.csv. Checks that every observation's mix is in mixes.csv, and that
    every mix has its three rheometer rows with a static yield stress no lower than the dynamic one."""
    folder = Path(folder)
    for name in ("observations.csv", "mixes.csv"):
        if not (folder / name).is_file():
            raise DataError(f"{folder}: no {name} (a dataset holds observations.csv and mixes.csv)")
    observations = load_observations(folder / "observations.csv")
    mixes = load_mixes(folder / "mixes.csv")
    for o in observations:
        if o.mix not in mixes:
            raise DataError(f"{o.source}, column 'mix': {o.mix!r} is not in mixes.csv ({', '.join(sorted(mixes))})")
    rheology = {(o.experiment, o.mix): o for o in observations if o.experiment in RHEOMETER}
    for mix in mixes:
        missing = [q for q in RHEOMETER if (q, mix) not in rheology]
        if missing:
            raise DataError(f"{folder / 'observations.csv'}: mix {mix} has no {', '.join(missing)} row (the model "
                            f"takes every mix's rheology from its rheometer rows)")
        static, dynamic = rheology["static_yield_stress", mix], rheology["dynamic_yield_stress", mix]
        if static.value < dynamic.value:
            raise DataError(f"{static.source}, column 'value': the static yield stress of {mix}, {static.value:g} Pa, "
                            f"is below its dynamic yield stress {dynamic.value:g} Pa ({dynamic.source.rsplit(', ', 1)[1]})")
    reference = folder / "reference_model.csv"
    return observations, load_observations(reference, reference=True) if reference.is_file() else [], mixes


def bundled():
    """The paper's measurements, its reference model values, and its mixes."""
    return (load_observations(BUNDLED / "observations.csv"),
            load_observations(BUNDLED / "reference_model.csv", reference=True),
            load_mixes(BUNDLED / "mixes.csv"))
