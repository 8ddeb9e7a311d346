"""The campaign runner: parallel jobs, resumed reruns, failures reported, nothing half-written."""
import os
import time

from extrudem import campaign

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


def test_a_crashing_job_is_reported_and_leaves_no_result(tmp_path):
    crash = job(tmp_path, "crash", code="import sys; print('boom at step 7'); sys.exit(3)")
    good = job(tmp_path, "good", 0.1)
    outcomes = campaign.run([crash, good], env=dict(os.environ), progress=None)
    assert outcomes[0].status == "failed" and "exit 3" in outcomes[0].message and "boom at step 7" in outcomes[0].message
    assert not crash.done() and good.done()
    assert not list((tmp_path / "crash").glob("*.part"))
