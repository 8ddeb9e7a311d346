"""What the exploratory scripts share: the null bench's runs under OUT as interpolation_check.Signatures reads them,
and the hidden datasets of bench/hidden_coverage.py (blocks 301, 325, 349) diagnosed without refinement.

Exploratory (session 29): these scripts were written after the probe-draw rule's runs to read them, not as rules;
their figures are in docs/diagnosis.md, "Other probe packings, measured"."""
import sys
import types
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "py"))
sys.path.insert(0, str(ROOT / "bench"))
from hidden_coverage import hidden_datasets  # noqa: E402
from interpolation_check import Signatures  # noqa: E402

BLOCKS = (301, 325, 349)


def signatures(out, probe_seeds, packings=8):
    """The runs and ensembles of the null bench's OUT with these probe packings (nothing is run that exists)."""
    return Signatures(types.SimpleNamespace(out=out, preset="test", pool=40, packings=packings, workers=2,
                                            probe_seeds=list(probe_seeds)), progress=None)


def seeds_argument(text):
    return [int(s) for s in text.split(",")]


def hidden_labels(blocks=BLOCKS):
    """(label, effect, strength, data seed, rotation) of every hidden dataset of bench/hidden_coverage.py's blocks."""
    for first in blocks:
        for label, name, x, _, seed, rotation in hidden_datasets(first, 3):
            yield label, name, x, seed, rotation


def hidden_cases(bench, blocks=BLOCKS):
    """The same with each case diagnosed (no refinement) against its rotation's ensemble as bench/hidden_coverage.py
    does: (label, effect, strength, data seed, rotation, case)."""
    for label, name, x, seed, rotation in hidden_labels(blocks):
        yield label, name, x, seed, rotation, bench.diagnosed(label, rotation, "explore")


def coverage_report(rows, keys):
    """rows: [(strength, {key: Fit})]; prints each key's 68 / 95 % coverage."""
    for key in keys:
        k68 = sum(f[key].interval[0] <= x <= f[key].interval[1] for x, f in rows)
        k95 = sum(f[key].interval95[0] <= x <= f[key].interval95[1] for x, f in rows)
        print(f"{key}: in 68 % {k68} of {len(rows)}, in 95 % {k95}")
