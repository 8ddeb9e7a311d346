"""``extrudem synth`` and ``extrudem diagnose`` refuse bad input before anything runs or is written."""
import subprocess

import pytest

from extrudem import runtime


def extrudem(*args):
    return subprocess.run([str(runtime.ROOT / "bin" / "extrudem"), *map(str, args)], capture_output=True, text=True,
                          timeout=120)


@pytest.mark.parametrize("args, message", [
    (["--effect", "stickiness=2"], "effect='stickiness': must be one of"),
    (["--effect", "wall-slip=-5"], "HcssWallSlip.yieldStress=-5: must be in [0, 10000] [Pa]"),
    (["--effect", "thixotropy.restBefore=5000"], "HcssThixotropy.restBefore=5000: must be in [0, 3600]"),
    (["--noise", "0.9"], "noise=0.9: must be in [0, 0.5]"),
    (["--seed", "0"], "seed=0: must be an integer >= 1"),
])
def test_synth_refuses_bad_input_and_writes_nothing(tmp_path, args, message):
    out = tmp_path / "data"
    done = extrudem("synth", "--preset", "test", "--out", out, *args)
    assert done.returncode == 2, done.stderr
    assert message in done.stderr
    assert not out.exists() and not (tmp_path / "data.runs").exists()


def test_diagnose_refuses_a_missing_dataset(tmp_path):
    done = extrudem("diagnose", "--data", tmp_path / "nowhere", "--preset", "test", "--out", tmp_path / "d")
    assert done.returncode == 2
    assert "no observations.csv" in done.stderr
    assert not (tmp_path / "d").exists()
