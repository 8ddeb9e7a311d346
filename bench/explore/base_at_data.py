"""The base model (no effect, no noise) on the hidden data's packings, to split their residual into base and response.

    python3 bench/explore/base_at_data.py OUT FIRST LAST
"""
import sys
from pathlib import Path

from common import ROOT
from extrudem.diagnosis import synth

root = Path(sys.argv[1])
first, last = int(sys.argv[2]), int(sys.argv[3])
print(f"the base model of {ROOT} on packings {first}-{last}, its runs under {root / 'runs'}")
synth.synth_many([({}, root / "base-at-data" / f"base-{s}", root / "base-at-data" / "keys" / f"base-{s}.json", s, 0.0)
                  for s in range(first, last + 1)], 0.0, 1, "test", work=root / "runs", workers=2)
