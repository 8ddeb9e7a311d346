"""A long run killed mid-way resumes from its last checkpoint on the rerun, and ends where a run that went
through ends, to the bit (extrudem.checkpoint): both went through the same saves and loads. At `test` a run
takes seconds, so the checkpoints are asked for (--checkpoint-every) every few tenths of a simulated second:
the slump's lift and its flow, the extrusion's stroke each hold several."""
import json
import pickle
import subprocess
import time

import pytest

from extrudem import checkpoint, runtime

SCENARIOS = {"slump": ("slump.py", "slump.json", ["--mix", "M3"]),
             "extrusion": ("extrude.py", "extrusion.json", ["--mix", "M3", "--nozzle", "35"])}


def _command(script, extra, out, packings, every):
    return runtime.yade_command("-j1", "-n", "-x", runtime.ROOT / "scenarios" / script, "--preset", "test", "--seed", 2,
                                "--comp-factor", 13.7, "--packings", packings, "--checkpoint-every", every, *extra,
                                "--out", out)


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_a_run_killed_after_a_checkpoint_resumes_and_ends_as_the_run_that_went_through(tmp_path, name):
    script, result, extra = SCENARIOS[name]
    packings = tmp_path / "packings"
    through, broken = tmp_path / "through", tmp_path / "broken"
    subprocess.run([str(a) for a in _command(script, extra, through, packings, 0.3)], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    first = subprocess.Popen([str(a) for a in _command(script, extra, broken, packings, 0.3)],
                             stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    deadline = time.time() + 120
    while not (broken / checkpoint.STATE).is_file():
        assert first.poll() is None and time.time() < deadline, "no checkpoint was written"
        time.sleep(0.02)
    first.kill()
    first.wait()
    assert not (broken / result).exists()
    rerun = subprocess.run([str(a) for a in _command(script, extra, broken, packings, 0.3)], check=True,
                           capture_output=True, text=True)
    assert "checkpoint: resumed at t=" in rerun.stdout + rerun.stderr
    a, b = (json.loads((folder / result).read_text()) for folder in (through, broken))
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert a == b
    assert not list(broken.glob("checkpoint*"))  # removed with the result


def test_a_checkpoint_of_another_run_is_refused(tmp_path):
    (tmp_path / checkpoint.STATE).write_bytes(pickle.dumps({"scene": "checkpoint-10.yade", "handle": None,
                                                            "job": "slump M1 seed 1"}))
    with pytest.raises(ValueError, match="a checkpoint of another run"):
        checkpoint.Checkpoint(tmp_path, 0.5, job="slump M2 seed 1").resume(None)


@pytest.mark.parametrize("every", ["-2", "nan"])
def test_a_bad_interval_is_refused_before_anything_is_built(tmp_path, every):
    run = subprocess.run([str(a) for a in runtime.yade_command(
        "-j1", "-n", "-x", runtime.ROOT / "scenarios" / "slump.py", "--checkpoint-every", every, "--out", tmp_path / "o")],
        capture_output=True, text=True)
    assert run.returncode != 0
    assert f"checkpoint_every={every}: must be" in run.stdout + run.stderr
    assert not (tmp_path / "o").exists()
