"""Run many simulations on the local cores: each a YADE scenario script in its own process.

A job is finished when its result file exists; scenario scripts write results atomically (a crash
leaves none), so a rerun skips what is done and redoes only what is missing. Each job's output goes
to ``<out>/log.txt``. A job's process dies with the campaign (Linux's parent-death signal, through
util-linux's setpriv), so a killed campaign leaves no run writing on behind its back; while it runs, a
job holds ``<out>/.job.lock``, and another campaign reaching the same job waits for it, then skips it.
"""
import fcntl
import shutil
import subprocess
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from . import runtime
from .validate import require


@dataclass
class Job:
    name: str
    script: str            # path of a YADE script (scenarios/...)
    args: list             # its arguments; must include --out <folder>
    out: str               # result folder
    result: str            # file name of the result inside ``out``
    argv: list = field(default=None)  # the full command; default: YADE with our plugin on ``script``

    def done(self):
        return (Path(self.out) / self.result).is_file()


@dataclass
class Outcome:
    job: Job
    status: str            # "done", "skipped" or "failed"
    seconds: float
    message: str = ""


class CampaignError(RuntimeError):
    """Some jobs failed (the others ran): ``failed`` holds their outcomes."""

    def __init__(self, failed, note=""):
        self.failed = failed
        super().__init__(f"{len(failed)} run(s) failed{note}:\n" + "\n".join(o.message for o in failed))


# the job's process gets SIGKILL when the thread that started it dies (a killed campaign)
DIE_WITH_CAMPAIGN = ["setpriv", "--pdeathsig", "KILL", "--"] if shutil.which("setpriv") else []


def run_job(job, env=None, timeout=None):
    if job.done():
        return Outcome(job, "skipped", 0.0)
    Path(job.out).mkdir(parents=True, exist_ok=True)
    with open(Path(job.out) / ".job.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # another campaign running this job: wait for it
        if job.done():
            return Outcome(job, "skipped", 0.0)
        return _run_locked(job, env, timeout)


def _run_locked(job, env, timeout):
    argv = DIE_WITH_CAMPAIGN + list(job.argv or runtime.yade_command("-n", "-x", job.script, *job.args))
    t0 = time.time()
    with open(Path(job.out) / "log.txt", "w") as log:
        try:
            rc = subprocess.call([str(a) for a in argv], stdout=log, stderr=subprocess.STDOUT,
                                 env=env if env is not None else runtime.yade_environment(), timeout=timeout)
        except subprocess.TimeoutExpired:
            rc = "timeout"
    seconds = time.time() - t0
    if rc == 0 and job.done():
        return Outcome(job, "done", seconds)
    tail = (Path(job.out) / "log.txt").read_text()[-600:]
    return Outcome(job, "failed", seconds, f"{job.name}: exit {rc}, no {job.result}; end of {job.out}/log.txt:\n{tail}")


def run(jobs, workers=2, env=None, timeout=None, progress=print):
    """Run ``jobs`` with ``workers`` processes at a time; returns the outcomes in the jobs' order."""
    require("workers", workers, workers >= 1, ">= 1")
    names = [j.name for j in jobs]
    require("jobs", names, len(set(names)) == len(names), "uniquely named")
    with ThreadPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(run_job, j, env, timeout) for j in jobs]
        outcomes = []
        for f in futures:
            o = f.result()
            if progress:
                progress(f"[campaign] {o.job.name}: {o.status} ({o.seconds:.0f} s)")
            outcomes.append(o)
    return outcomes
