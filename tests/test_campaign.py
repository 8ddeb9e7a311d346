"""The campaign runner: parallel jobs, resumed reruns, failures reported, nothing half-written."""
import json
import os
import time
from pathlib import Path

from extrudem.runs import campaign
from extrudem import runtime

PY = "/usr/bin/python3"
WRITE = ("import os, sys, time, pathlib; from extrudem import results; time.sleep(float(sys.argv[2]));"
         " results.write_json(pathlib.Path(sys.argv[1]) / 'r.json', {'pid': os.getpid()})")


def job(tmp_path, name, sleep=0.5, code=WRITE):
    out = tmp_path / name
    return campaign.Job(name, "", [], str(out), "r.json", argv=[PY, "-c", code, out, sleep])


def test_jobs_run_in_parallel_and_a_rerun_skips_them(tmp_path):
    jobs = [job(tmp_path, "a", 1.0), job(tmp_path, "b", 1.0)]
    t0 = time.time()
    first = campaign.run(jobs, workers=2, env=dict(os.environ), progress=None)
    assert [o.status for o in first] == ["done", "done"]
    assert time.time() - t0 < 1.9  # both at once
    again = campaign.run(jobs, workers=2, env=dict(os.environ), progress=None)
    assert [o.status for o in again] == ["skipped", "skipped"]


def test_a_folder_made_with_other_arguments_is_rerun_but_a_moved_one_is_not(tmp_path):
    def factor_job(factor, out):
        j = job(tmp_path, "extrude", 0.0)
        j.args = ["--comp-factor", factor, "--out", out, "--packings", out / "packings"]
        return j
    old = factor_job("16.5", tmp_path / "extrude")
    assert campaign.run([old], env=dict(os.environ), progress=None)[0].status == "done"
    (tmp_path / "extrude" / "checkpoint.pickle").write_text("a checkpoint of the old run")
    (tmp_path / "extrude" / "checkpoint-120.yade").write_text("its scene")
    new = factor_job("27.35", tmp_path / "extrude")
    assert not new.done()  # the result is the old factor's
    assert campaign.run([new], env=dict(os.environ), progress=None)[0].status == "done"
    assert not list((tmp_path / "extrude").glob("checkpoint*"))  # the old run's checkpoint went with it
    assert new.done() and not old.done()
    # the same arguments with the folders elsewhere (a campaign moved as a whole) are the same job
    assert factor_job("27.35", tmp_path / "moved").key() == new.key()


def test_a_result_without_its_arguments_is_not_taken_as_done(tmp_path):
    j = job(tmp_path, "legacy", 0.0)
    (tmp_path / "legacy").mkdir()
    (tmp_path / "legacy" / "r.json").write_text("{}")  # made before job.json, by whatever arguments
    assert not j.done()
    assert campaign.run([j], env=dict(os.environ), progress=None)[0].status == "done" and j.done()


def test_a_run_made_by_other_code_is_reused_and_said_so_and_run_again_when_asked(tmp_path):
    j = job(tmp_path, "old", 0.0)
    assert campaign.run([j], env=dict(os.environ), progress=None)[0].status == "done"
    assert j.made_with() == runtime.code_version() and not j.stale()
    (tmp_path / "old" / campaign.CODE_RECORD).write_text("0123456789abcdef\n")  # as if the sources changed since
    said = []
    assert campaign.run([j], env=dict(os.environ), progress=said.append)[0].status == "skipped"
    assert j.stale() and any("1 finished run(s) were made by other code" in line for line in said), said
    first = json.loads((tmp_path / "old" / "r.json").read_text())["pid"]
    assert campaign.run([j], env=dict(os.environ), progress=None, rerun_stale=True)[0].status == "done"
    assert not j.stale() and json.loads((tmp_path / "old" / "r.json").read_text())["pid"] != first


def test_the_code_version_follows_the_sources_and_nothing_else(tmp_path, monkeypatch):
    for f in ("pkg/extrudem/effects/A.cpp", "pkg/extrudem/A.hpp", "py/extrudem/b.py", "scenarios/c.py", "build/x.so"):
        (tmp_path / f).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / f).write_text(f)
    monkeypatch.setattr(runtime, "ROOT", tmp_path)

    v = runtime.code_version()
    (tmp_path / "build/x.so").write_text("rebuilt")  # the built library's bytes differ between clones
    assert runtime.code_version() == v
    for f in ("pkg/extrudem/effects/A.cpp", "pkg/extrudem/A.hpp", "py/extrudem/b.py", "scenarios/c.py"):
        (tmp_path / f).write_text(f + " changed")
        assert runtime.code_version() != v, f
        v = runtime.code_version()


def test_an_unfinished_run_of_other_code_keeps_its_checkpoint(tmp_path):
    """A killed run resumed after an edit or a pull goes on from its checkpoint (extrudem.experiments.checkpoint records that
    the result went through both codes); only other arguments clear it."""
    j = job(tmp_path, "killed", 0.0)
    assert campaign.run([j], env=dict(os.environ), progress=None)[0].status == "done"
    (tmp_path / "killed" / "r.json").unlink()  # as if killed before its result
    (tmp_path / "killed" / campaign.CODE_RECORD).write_text("0123456789abcdef\n")
    (tmp_path / "killed" / "checkpoint.pickle").write_text("the killed run's checkpoint")
    campaign._start(j)
    assert (tmp_path / "killed" / "checkpoint.pickle").is_file()
    assert j.made_with() == runtime.code_version()


def test_a_crashing_job_is_reported_and_leaves_no_result(tmp_path):
    crash = job(tmp_path, "crash", code="import sys; print('boom at step 7'); sys.exit(3)")
    good = job(tmp_path, "good", 0.1)
    outcomes = campaign.run([crash, good], env=dict(os.environ), progress=None)
    assert outcomes[0].status == "failed" and "exit 3" in outcomes[0].message and "boom at step 7" in outcomes[0].message
    assert not crash.done() and good.done()
    assert not list((tmp_path / "crash").glob("*.part"))


# A job that notes each start in a shared log, sleeps, then writes its result atomically.
COUNTED = ("import os, sys, time, pathlib; from extrudem import results; out = pathlib.Path(sys.argv[1]);"
           " open(out.parent / 'starts.log', 'a').write(out.name + ' ' + str(os.getpid()) + '\\n');"
           " time.sleep(float(sys.argv[2])); results.write_json(out / 'r.json', {'pid': os.getpid()})")
CAMPAIGN = ("import sys, os; sys.path.insert(0, {py!r}); from extrudem.runs import campaign;"
            " jobs = [campaign.Job(n, '', [], os.path.join({root!r}, n), 'r.json',"
            " argv=[{exe!r}, '-c', {code!r}, os.path.join({root!r}, n), s]) for n, s in {jobs!r}];"
            " campaign.run(jobs, workers=1, env=dict(os.environ), progress=print)")


def _campaign_process(tmp_path, jobs):
    import subprocess
    from extrudem import runtime
    code = CAMPAIGN.format(py=str(runtime.ROOT / "py"), root=str(tmp_path), exe=PY, code=COUNTED, jobs=jobs)
    return subprocess.Popen([PY, "-c", code], stdout=subprocess.PIPE, text=True)


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    status = open(f"/proc/{pid}/stat").read().split()[2]
    return status != "Z"


def test_a_killed_campaign_resumes_without_repeating_a_finished_run(tmp_path):
    import signal
    jobs = [("first", 0.2), ("second", 30.0), ("third", 0.2)]
    proc = _campaign_process(tmp_path, jobs)
    starts = tmp_path / "starts.log"
    deadline = time.time() + 30
    while not (starts.is_file() and "second" in starts.read_text()):
        assert time.time() < deadline and proc.poll() is None
        time.sleep(0.05)
    orphan = int(starts.read_text().split("second ")[1].split()[0])
    proc.send_signal(signal.SIGKILL)  # the campaign dies mid-run, as under `kill -9`
    proc.wait()
    time.sleep(0.5)
    assert not _alive(orphan)  # its running job died with it: nothing writes on behind the rerun's back
    assert (tmp_path / "first" / "r.json").is_file() and not (tmp_path / "second" / "r.json").exists()
    assert not list(tmp_path.rglob("*.part"))
    first = (tmp_path / "first" / "r.json").read_text()

    jobs = [("first", 0.2), ("second", 0.2), ("third", 0.2)]
    out = _campaign_process(tmp_path, jobs).communicate(timeout=60)[0]
    assert "first: skipped" in out and "second: done" in out and "third: done" in out
    assert (tmp_path / "first" / "r.json").read_text() == first  # kept, not rerun
    names = [line.split()[0] for line in starts.read_text().splitlines()]
    assert names == ["first", "second", "second", "third"]  # finished before the kill: 1, repeated after: 0


def test_two_campaigns_on_one_job_run_it_once(tmp_path):
    a = _campaign_process(tmp_path, [("shared", 1.5)])
    time.sleep(0.3)
    b = _campaign_process(tmp_path, [("shared", 1.5)])
    out_a, out_b = a.communicate(timeout=60)[0], b.communicate(timeout=60)[0]
    assert sorted([out_a.split(": ")[1].split()[0], out_b.split(": ")[1].split()[0]]) == ["done", "skipped"]
    assert len((tmp_path / "starts.log").read_text().splitlines()) == 1


def test_a_second_command_on_a_busy_folder_is_refused_naming_the_lock(tmp_path):
    import subprocess

    import pytest
    from extrudem import results, runtime
    holder = subprocess.Popen([PY, "-c", "import sys, time; sys.path.insert(0, sys.argv[1]); from extrudem import results;"
                               " cm = results.exclusive([sys.argv[2]], 'extrudem compare'); cm.__enter__();"
                               " print('held', flush=True); time.sleep(30)", str(runtime.ROOT / "py"), str(tmp_path)],
                              stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline().strip() == "held"
    with pytest.raises(results.FolderBusy, match=rf"{tmp_path} is in use by 'extrudem compare' \(pid {holder.pid}\) "
                                                 rf"\(lock {tmp_path}/.extrudem.lock\)"):
        with results.exclusive([tmp_path], "extrudem compare"):
            pass
    holder.kill()
    holder.wait()
    with results.exclusive([tmp_path, tmp_path / "."], "extrudem compare"):  # the kernel freed a killed holder's lock
        with results.exclusive([tmp_path], "extrudem compare"):  # and the same process may nest
            pass


def test_datasets_of_the_same_model_inputs_share_their_runs_whatever_their_folder(tmp_path):
    # a null bench diagnoses many datasets of one design (synth's: the same mixes and rheometer rows, so one digest
    # in the run folder); a run made for the first dataset's folder is the run of every other's. A record written
    # while the dataset's path still counted is the same job too. Without the digest the path tells the runs apart.
    import dataclasses

    from extrudem.evidence import data
    from extrudem.runs import study
    observations = data.load_dataset(data.BUNDLED)[0]
    model = study.Model("test", inputs="0123abcd")

    def calibration(m, dataset):
        return next(j for j in study.calibration_jobs(observations, m, tmp_path / "runs", dataset) if "M1" in j.name)
    first, other = calibration(model, tmp_path / "null-4"), calibration(model, tmp_path / "null-39")
    assert first.out == other.out and first.key() == other.key()
    Path(first.out).mkdir(parents=True)
    (Path(first.out) / "calibration.json").write_text("{}")
    (Path(first.out) / campaign.JOB_RECORD).write_text(json.dumps([str(a) for a in first.args[:-1]] + ["<folder>"]))
    assert other.done()  # the old record names null-4's path
    bare = dataclasses.replace(model, inputs="")
    assert calibration(bare, tmp_path / "null-4").key() != calibration(bare, tmp_path / "null-39").key()
