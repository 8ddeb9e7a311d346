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
