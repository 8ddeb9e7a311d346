"""pytest set-up: tests run under Debian's python3 with YADE's prefix and our plugin.

``./bin/extrudem test`` sets the environment (from build/env.sh, written by tools/setup);
running pytest by hand needs ``. build/env.sh`` first.
"""
import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# One OpenMP thread unless asked otherwise: DEM runs are chaotic, and a fixed summation order
# makes every in-process YADE run repeatable (tests/test_threads.py covers 1 vs 2 threads).
os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(ROOT / "py"))

if not os.environ.get("YADE_PREFIX"):
    pytest.exit("YADE_PREFIX is not set: run the tests with ./bin/extrudem test "
                "(or '. build/env.sh' before pytest)", returncode=2)


@pytest.fixture
def O():
    """YADE's Omega, reset before and after the test."""
    import yade
    yade.O.reset()
    yield yade.O
    yade.O.reset()


@pytest.fixture
def m3_dataset(tmp_path):
    """A dataset of the paper's M3 with one extrusion force (35 mm outlet, at 1 s): a `test`-preset campaign of
    one calibration and one extrusion, for the tests of how campaigns run (not of what they find)."""
    from extrudem.evidence import data
    folder = tmp_path / "m3-data"
    folder.mkdir()
    lines = (data.BUNDLED / "observations.csv").read_text().splitlines(keepends=True)
    rows = lines[:1] + [r for r in lines[1:] if r.split(",")[:2] in ([q, "M3"] for q in data.RHEOMETER)]
    rows.append("extrusion_force,M3,35,1.0,10,N,1,,made up for a campaign test,\n")
    (folder / "observations.csv").write_text("".join(rows))
    mixes = (data.BUNDLED / "mixes.csv").read_text().splitlines(keepends=True)
    (folder / "mixes.csv").write_text(mixes[0] + "".join(m for m in mixes if m.startswith("M3,")))
    data.load_dataset(folder)
    return folder


# Wall time of each long test module alone [s] (`./bin/extrudem test -p no:xdist --durations=0`, session 14's
# machine; the next longest: test_report 466, test_diagnosis 268, under 120 the rest). Under
# pytest-xdist (`EXTRUDEM_TEST_PARALLEL=1 extrudem test`: a module per process on every core) the longest modules start first, so that
# no long one starts last while the other cores are idle (longest processing time first).
MODULE_SECONDS = {"test_hidden_effects.py": 1851}


def pytest_collection_modifyitems(session, config, items):
    weight = {item: MODULE_SECONDS.get(item.path.name, 0) for item in items}
    items.sort(key=lambda item: -weight[item])  # stable: a module's own order is kept
