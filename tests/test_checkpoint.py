"""A long run killed mid-way resumes from its last checkpoint on the rerun, and ends where a run that went
through ends, to the bit (extrudem.experiments.checkpoint): both went through the same saves and loads. At `test` a run
takes seconds, so the checkpoints are asked for (--checkpoint-every) every 0.3 simulated seconds: the packing,
the slump's lift and flow, the extrusion's stroke each hold several. The run is killed twice: while packing and
while testing."""
import json
import pickle
import subprocess
import time
from types import SimpleNamespace

import pytest

from extrudem.experiments import checkpoint
from extrudem import runtime
from extrudem.runs import status

SCENARIOS = {"slump": ("slump.py", "slump.json", ["--mix", "M3"]),
             "extrusion": ("extrude.py", "extrusion.json", ["--mix", "M3", "--nozzle", "35"])}


def _command(script, extra, out):
    return [str(a) for a in runtime.yade_command(
        "-j1", "-n", "-x", runtime.ROOT / "scenarios" / script, "--preset", "test", "--seed", 2, "--comp-factor", 13.7,
        "--checkpoint-every", 0.3, *extra, "--out", out)]


def _kill_after(command, log, stage):
    """Start ``command``; kill it once it has saved a checkpoint while in ``stage`` (packing or run)."""
    log.parent.mkdir(parents=True, exist_ok=True)
    with open(log, "w") as f:
        job = subprocess.Popen(command, stdout=f, stderr=subprocess.STDOUT)
    deadline = time.time() + 120
    while f"({stage}) to " not in log.read_text():
        assert job.poll() is None and time.time() < deadline, f"no checkpoint while in {stage}:\n{log.read_text()}"
        time.sleep(0.02)
    job.kill()
    job.wait()
    return log.read_text()


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_a_run_killed_while_packing_and_while_testing_resumes_and_ends_as_the_run_that_went_through(tmp_path, name):
    script, result, extra = SCENARIOS[name]
    through, broken = tmp_path / "through", tmp_path / "broken"
    subprocess.run(_command(script, extra, through), check=True, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    began = time.time()
    _kill_after(_command(script, extra, broken), tmp_path / "log1.txt", "packing")
    second = _kill_after(_command(script, extra, broken), tmp_path / "log2.txt", "run")
    elapsed = time.time() - began  # both killed processes' wall time, and a little more
    assert "checkpoint: resumed at t=" in second
    assert not (broken / result).exists()
    # the killed run's summary is its last save's, as the log printed it (`extrudem status` reads it)
    summary = json.loads((broken / checkpoint.SUMMARY).read_text())
    last_save = [line for line in second.splitlines() if line.startswith("checkpoint: saved at")][-1]
    assert summary["stage"] == "run" and f"step {summary['step']} (run)" in last_save
    assert f"t={summary['simulated_time_s']:.6g} s" in last_save and 0 < summary["wall_s"] < elapsed
    assert "checkpointed while testing" in status.describe(broken)
    last = subprocess.run(_command(script, extra, broken), check=True, capture_output=True, text=True)
    assert "checkpoint: resumed at t=" in last.stdout + last.stderr
    a, b = (json.loads((folder / result).read_text()) for folder in (through, broken))
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert a == b
    assert not list(broken.glob("checkpoint*"))  # removed with the result
    assert status.describe(broken).startswith(f"{broken}: finished ({result}")


def test_a_checkpoint_of_another_run_or_interval_is_refused(tmp_path):
    (tmp_path / checkpoint.STATE).write_bytes(pickle.dumps({"scene": "checkpoint-10.yade", "handle": None,
                                                            "job": "slump M1 seed 1", "every": 0.5}))
    with pytest.raises(ValueError, match="a checkpoint of another run"):
        checkpoint.Checkpoint(tmp_path, 0.5, job="slump M2 seed 1").resume(None)
    # resumed at another interval, the run would end as neither the one nor the other run that went through
    with pytest.raises(ValueError, match="checkpoints every 0.5 s, this run asks for every 0.3 s"):
        checkpoint.Checkpoint(tmp_path, 0.3, job="slump M1 seed 1").resume(None)


def test_a_run_resumed_by_other_code_says_so_in_its_result(tmp_path, O):
    """O.load of a real (empty) scene: what matters is the record of the code versions."""

    import yade
    O.materials.append(yade.FrictMat())
    O.save(str(tmp_path / "checkpoint-0.yade"))
    handle = SimpleNamespace(concrete=SimpleNamespace(material=SimpleNamespace(id=0)))  # what reattach() reads
    (tmp_path / checkpoint.STATE).write_bytes(pickle.dumps({"scene": "checkpoint-0.yade", "handle": handle, "job": "j",
                                                            "every": 0.5, "codes": ["aaa"]}))
    same = checkpoint.Checkpoint(tmp_path, 0.5, job="j", code="aaa")
    same.resume(O)
    assert same.provenance() == {}
    other = checkpoint.Checkpoint(tmp_path, 0.5, job="j", code="bbb")
    other.resume(O)
    assert other.provenance() == {"code_versions": ["aaa", "bbb"]}


@pytest.mark.parametrize("every", ["-2", "nan"])
def test_a_bad_interval_is_refused_before_anything_is_built(tmp_path, every):
    run = subprocess.run([str(a) for a in runtime.yade_command(
        "-j1", "-n", "-x", runtime.ROOT / "scenarios" / "slump.py", "--checkpoint-every", every, "--out", tmp_path / "o")],
        capture_output=True, text=True)
    assert run.returncode != 0
    assert f"checkpoint_every={every}: must be" in run.stdout + run.stderr
    assert not (tmp_path / "o").exists()


def test_status_reads_a_folder_as_finished_checkpointed_or_not_started(tmp_path):
    """extrudem.runs.status on folders made by hand: the result wins over a checkpoint left beside it; a summary
    gives its stage, time, step and age; an old checkpoint without one is still named resumable."""
    assert "not started" in status.describe(tmp_path / "none")
    assert "nothing saved yet" in status.describe(tmp_path)
    (tmp_path / checkpoint.STATE).write_bytes(b"")
    assert "before its summary" in status.describe(tmp_path)
    (tmp_path / checkpoint.SUMMARY).write_text(json.dumps(dict(
        job="j", stage="packing", simulated_time_s=1.25, step=4200, wall_s=5400.0, saved_unix_s=1000.0, every_s=0.5,
        state=dict(stage="rounds", round=3, t_begin=0.0, taken=2))))
    line = status.describe(tmp_path, now=1000.0 + 600)
    assert "while packing at t = 1.25 s, step 4200, 1.50 h of wall so far; saved 10.0 min ago" in line
    assert "round 3" in line and "taken" not in line
    (tmp_path / "slump.json").write_text(json.dumps({"wall_time_s": 90.0}))
    assert status.describe(tmp_path) == f"{tmp_path}: finished (slump.json, 1.5 min of wall)"
