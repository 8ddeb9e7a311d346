"""Campaigns on a real Dask cluster on 127.0.0.1: Debian's `dask scheduler` and two `dask worker` processes
with one thread each. A `test`-preset campaign through them gives the local pool's results to the bit (one
OpenMP thread), and a worker killed with SIGKILL in the middle of a run costs that run a restart on the other
worker, nothing else."""
import json
import os
import signal
import subprocess
import time

import pytest

from extrudem.runs import campaign
from extrudem import runtime

PY = "/usr/bin/python3"


def _spawn(args, log, env):
    return subprocess.Popen(["dask", *args], stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)


@pytest.fixture
def cluster(tmp_path):
    """(scheduler address, [worker processes]); the workers import extrudem from this checkout."""
    env = dict(os.environ, PYTHONPATH=str(runtime.ROOT / "py"))  # each task finds YADE through build/env.sh
    info = tmp_path / "scheduler.json"
    log = open(tmp_path / "dask.log", "w")
    procs = [_spawn(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file", info],
                    log, env)]
    deadline = time.time() + 60
    while not info.is_file():
        assert time.time() < deadline, (tmp_path / "dask.log").read_text()
        time.sleep(0.2)
    for k in range(2):
        procs.append(_spawn(["worker", "--scheduler-file", info, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                             "--name", f"w{k}"], log, env))
    address = json.loads(info.read_text())["address"]
    from distributed import Client
    with Client(address, timeout=60) as client:
        client.wait_for_workers(2, timeout=60)
    yield address, procs[1:]
    for p in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
        p.wait()
    log.close()


COUNTED = ("import os, sys, time, pathlib; from extrudem import results; out = pathlib.Path(sys.argv[1]);"
           " open(out.parent / 'starts.log', 'a').write(out.name + ' ' + str(os.getpid()) + '\\n');"
           " time.sleep(float(sys.argv[2])); results.write_json(out / 'r.json', {'omp': os.environ['OMP_NUM_THREADS']})")


def _worker_of(pid):
    """The dask worker process whose job process is ``pid`` (setpriv execs, so the job's parent is the worker)."""
    return int(open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[1])


def test_a_killed_worker_costs_its_run_a_restart_elsewhere(tmp_path, cluster):
    address, workers = cluster
    jobs = [campaign.Job(n, "", [], str(tmp_path / n), "r.json", argv=[PY, "-c", COUNTED, tmp_path / n, s])
            for n, s in (("long", 6.0), ("short-1", 0.5), ("short-2", 0.5))]
    starts = tmp_path / "starts.log"

    def kill_the_long_runs_worker():
        deadline = time.time() + 60
        while not (starts.is_file() and "long" in starts.read_text()):
            assert time.time() < deadline
            time.sleep(0.05)
        pid = int(starts.read_text().split("long ")[1].split()[0])
        victim = _worker_of(pid)
        assert victim in [w.pid for w in workers]
        os.kill(victim, signal.SIGKILL)
        return victim

    import threading
    killed = []
    killer = threading.Thread(target=lambda: killed.append(kill_the_long_runs_worker()))
    killer.start()
    outcomes = campaign.run(jobs, scheduler=address, progress=None)
    killer.join()
    assert [o.status for o in outcomes] == ["done", "done", "done"]
    assert all(json.loads((tmp_path / n / "r.json").read_text()) == {"omp": "1"} for n in ("long", "short-1", "short-2"))
    names = sorted(line.split()[0] for line in starts.read_text().splitlines())
    assert names == ["long", "long", "short-1", "short-2"]  # the killed run once more, nothing else
    assert killed and killed[0] in [w.pid for w in workers if w.poll() is not None]


# numbers that are the machine's, not the model's
WALL = {"wall_time_s", "seconds"}


def _physics(path):
    def strip(x):
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if k not in WALL}
        return [strip(v) for v in x] if isinstance(x, list) else x
    return strip(json.loads(path.read_text()))


def _compare(dataset, out, *extra):
    return subprocess.Popen([str(runtime.ROOT / "bin" / "extrudem"), "compare", "--data", str(dataset), "--preset",
                             "test", "--out", str(out), "--extra-nozzles", "none", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _finish(proc):
    said = proc.communicate(timeout=900)[0]
    assert proc.returncode == 0, said
    return said


def _yade_runs_in(folder):
    """pids of the processes running a scenario with ``folder`` in its command line."""
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            cmdline = open(f"/proc/{pid}/cmdline", "rb").read().split(b"\0")
        except OSError:
            continue
        if any(a.endswith(b".py") and b"scenarios" in a for a in cmdline) and str(folder).encode() in b" ".join(cmdline):
            found.append(int(pid))
    return found


def test_a_campaign_on_dask_gives_the_local_pools_results_to_the_bit(tmp_path, cluster, m3_dataset):
    """The calibration's worker is killed mid-run: the calibration reruns on the other worker, and every number
    still equals the local pool's."""
    address, workers = cluster
    dask = _compare(m3_dataset, tmp_path / "dask", "--scheduler", address)
    deadline = time.time() + 300
    while not _yade_runs_in(tmp_path / "dask"):
        assert dask.poll() is None and time.time() < deadline, dask.stdout.read()
        time.sleep(0.1)
    time.sleep(2.0)  # well inside the calibration's ~20 s
    victim = _worker_of(_yade_runs_in(tmp_path / "dask")[0])
    assert victim in [w.pid for w in workers]
    os.kill(victim, signal.SIGKILL)
    said = _finish(dask)
    assert f"[campaign] Dask scheduler {address}: 2 worker(s), 2 run(s) at once" in said
    assert "[campaign] calibrate M3: done" in said and "[campaign] extrude M3 D35 base: done" in said
    assert sum(w.poll() is None for w in workers) == 1

    _finish(_compare(m3_dataset, tmp_path / "local"))
    results = sorted(p.relative_to(tmp_path / "local") for p in (tmp_path / "local").rglob("*.json")
                     if p.name != campaign.JOB_RECORD)  # each job's record of its arguments aside
    assert len(results) == 2  # the calibration and the extrusion
    for r in results:
        assert _physics(tmp_path / "dask" / r) == _physics(tmp_path / "local" / r), r
    assert (tmp_path / "dask" / "comparison.csv").read_text() == (tmp_path / "local" / "comparison.csv").read_text()
