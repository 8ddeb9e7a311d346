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


def user_dataset(folder, rows):
    """A user's dataset: the paper's mixes and rheometer rows, then ``rows`` (observations.csv lines)."""
    folder.mkdir()
    paper = runtime.ROOT / "data" / "paper"
    (folder / "mixes.csv").write_text((paper / "mixes.csv").read_text())
    lines = (paper / "observations.csv").read_text().splitlines()
    head, rheometer = lines[0], [r for r in lines[1:] if r.split(",")[0] not in ("slump", "slump_flow", "extrusion_force",
                                                                                 "extruded_mass", "clogging", "filament_width")]
    (folder / "observations.csv").write_text("\n".join([head, *rheometer, *rows]) + "\n")
    return folder


def test_synth_like_refuses_readings_without_a_stated_uncertainty_and_writes_nothing(tmp_path):
    mine = user_dataset(tmp_path / "mine", ["slump,M3,,,160,mm,8,,my lab,", "slump_flow,M3,,,275,mm,,,my lab,"])
    done = extrudem("synth", "--like", mine, "--preset", "test", "--out", tmp_path / "data")
    assert done.returncode == 2, done.stderr
    assert "noise=None" in done.stderr and "stated uncertainties" in done.stderr, done.stderr
    assert not (tmp_path / "data").exists() and not (tmp_path / "data.runs").exists()


@pytest.mark.parametrize("args, message", [
    (["--datasets", "10"], "10: must be an integer >= 19"),
    (["--first-seed", "3"], "3: must be an integer >= 11"),
    (["--judge", "no-such-calibration.json"], "interval calibration no-such-calibration.json: not readable"),
])
def test_calibrate_intervals_refuses_bad_input_and_writes_nothing(tmp_path, args, message):
    mine = user_dataset(tmp_path / "mine", ["slump,M3,,,160,mm,8,,my lab,"])
    done = extrudem("calibrate-intervals", "--data", mine, "--preset", "test", "--out", tmp_path / "cal", *args)
    assert done.returncode == 2, done.stderr
    assert message in done.stderr, done.stderr
    assert not (tmp_path / "cal").exists()


def test_synth_like_takes_the_users_design_mixes_and_stated_uncertainties(tmp_path):
    """One slump run of M3 at `test` (chosen: the cheapest run that gives two observables): the synthetic dataset
    has the user's observations and rheometer rows, and each reading the relative uncertainty its measurement
    states (5 % and 3 %), with noise of that size about the model's noise-free value."""
    import json

    from extrudem.evidence import data, misfit
    from extrudem.diagnosis import diagnose
    mine = user_dataset(tmp_path / "mine", ["slump,M3,,,160,mm,8,,my lab,", "slump_flow,M3,,,275,mm,8.25,,my lab,"])
    done = subprocess.run([str(runtime.ROOT / "bin" / "extrudem"), "synth", "--like", str(mine), "--preset", "test",
                           "--out", str(tmp_path / "data")], capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr
    made, _, _ = data.load_dataset(tmp_path / "data")
    theirs, _, _ = data.load_dataset(mine)
    key = lambda obs: sorted(diagnose.design_key(o) for o in misfit.usable(obs))  # noqa: E731
    assert key(made) == key(theirs)
    rheometer = lambda obs: sorted((o.experiment, o.mix, o.value) for o in obs if not misfit.continuous(o.experiment))  # noqa: E731
    assert rheometer(made) == rheometer(theirs)
    assert (tmp_path / "data" / "mixes.csv").read_text() == (mine / "mixes.csv").read_text()
    answer = json.loads((tmp_path / "data.answer.json").read_text())
    clean = {r["experiment"]: r["value_SI"] for r in answer["noise_free"]}
    for o in misfit.usable(made):
        relative = {"slump": 0.05, "slump_flow": 0.03}[o.experiment]
        assert o.uncertainty / o.value == pytest.approx(relative, rel=0.02)
        assert abs(o.value / clean[o.experiment] - 1) < 4 * relative
