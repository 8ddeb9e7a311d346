"""Where a run stands, read from its folder alone (``extrudem status``): finished (its result file), under way or
stopped (its last checkpoint's summary, extrudem.experiments.checkpoint.SUMMARY), or nothing saved yet. A `paper`
run takes hours and resumes across sessions; this tells which of a campaign's folders to rerun and how far each
got, without YADE and without loading a scene."""
import json
import math
import time
from pathlib import Path

from extrudem.experiments import REGISTRY
from extrudem.experiments.checkpoint import STATE, SUMMARY

CALIBRATION_RESULT = "calibration.json"  # scenarios/calibrate.py's; the registry holds the tests' own


def result_files():
    return (CALIBRATION_RESULT, *sorted({e.result_file for e in REGISTRY.values()}))


def describe(folder, now=None):
    """One line on the run in ``folder``; ``now`` [unix s] for the age of its last save (default: the clock)."""
    folder = Path(folder)
    if not folder.is_dir():
        return f"{folder}: no such folder (not started)"
    for name in result_files():
        path = folder / name
        if path.is_file():
            wall = json.loads(path.read_text()).get("wall_time_s", math.nan)
            spent = f", {_hours(wall)} of wall" if math.isfinite(wall) else ""
            return f"{folder}: finished ({name}{spent})"
    summary = folder / SUMMARY
    if summary.is_file():
        s = json.loads(summary.read_text())
        age = (time.time() if now is None else now) - s["saved_unix_s"]
        state = ", ".join(f"{k} {_text(v)}" for k, v in sorted(s["state"].items()) if k not in ("taken", "wall_s"))
        return (f"{folder}: checkpointed while {'packing' if s['stage'] == 'packing' else 'testing'} at "
                f"t = {s['simulated_time_s']:.4g} s, step {s['step']}, {_hours(s['wall_s'])} of wall so far; "
                f"saved {_hours(age)} ago; rerun the same command to resume" + (f" ({state})" if state else ""))
    if (folder / STATE).is_file():
        return f"{folder}: a checkpoint from before its summary was written; rerun the same command to resume it"
    return f"{folder}: nothing saved yet (a run under way saves its first checkpoint after one interval)"


def _hours(seconds):
    return f"{seconds / 3600:.2f} h" if seconds >= 3600 else f"{seconds / 60:.1f} min" if seconds >= 60 \
        else f"{seconds:.0f} s"


def _text(value):
    return f"{value:.4g}" if isinstance(value, float) else str(value)
