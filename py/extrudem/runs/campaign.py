"""Run many simulations: each a YADE scenario script in its own process, on the local cores (a pool of
``workers`` processes) or on a Dask cluster (``scheduler``: its address; ``$EXTRUDEM_SCHEDULER`` by default),
one run per worker thread at one OpenMP thread. Dask's workers need this checkout, built, at the same path
and the run folders on a shared file system (docs/cluster.md).

A job is finished when its result file exists and was made with the job's own arguments (recorded in
``<out>/job.json`` when it starts; the folders it names, which move with the runs, aside): a folder left by
other arguments -- another calibrated factor, say -- is rerun, its stale result and checkpoint removed first.
Scenario scripts write results atomically (a crash leaves none), so a rerun skips what is done and redoes only
what is missing. Each job's output goes
to ``<out>/log.txt``. A job's process dies with the campaign (Linux's parent-death signal, through
util-linux's setpriv), so a killed campaign leaves no run writing on behind its back; while it runs, a
job holds ``<out>/.job.lock``, and another campaign reaching the same job waits for it, then skips it.
"""
import fcntl
import json
import os
import shutil
import subprocess
import sys
import time
import uuid
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from extrudem import runtime
from extrudem.results import write_atomic, write_json
from extrudem.validate import require


JOB_RECORD = "job.json"
CODE_RECORD = "code.txt"  # runtime.code_version() of the code that made the job's result
FOLDER_OPTIONS = ("--out", "--packings")  # a job's folders, which may move with its runs


@dataclass
class Job:
    name: str
    script: str            # path of a YADE script (scenarios/...)
    args: list             # its arguments; must include --out <folder>
    out: str               # result folder
    result: str            # file name of the result inside ``out``
    argv: list = field(default=None)  # the full command; default: YADE with our plugin on ``script``
    estimate: float = 60.0  # [s] of wall time at one thread, for the time left
    folders: tuple = FOLDER_OPTIONS  # options naming folders whose path is not part of what the result was made with

    def key(self):
        """What a result must have been made with to be this job's: its arguments, the folders aside."""
        return _masked(self.args, self.folders)

    def made_by(self):
        """The arguments recorded in the job's folder, the folders aside (None: no record). Masked again, so that a
        record written when an option still counted (a dataset's path, before its digest named the run folder)
        matches the job it was."""
        record = Path(self.out) / JOB_RECORD
        return _masked(json.loads(record.read_text()), self.folders) if record.is_file() else None

    def done(self):
        return (Path(self.out) / self.result).is_file() and self.made_by() == self.key()

    def made_with(self):
        """The code version recorded in the job's folder (None: no record, a run older than the record)."""
        record = Path(self.out) / CODE_RECORD
        return record.read_text().strip() if record.is_file() else None

    def stale(self, version=None):
        """Done, but made by other code than ``version`` (default: this checkout's; or before the code was
        recorded)."""
        return self.done() and self.made_with() != (version or runtime.code_version())


def _masked(args, folders):
    args = [str(a) for a in args]
    return [a if k == 0 or args[k - 1] not in folders else "<folder>" for k, a in enumerate(args)]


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


def run_job(job, env=None, timeout=None, rerun_stale=False):
    """Run one job unless it is done (``rerun_stale``: also when other code than this process's made it)."""
    def finished():
        return job.done() and not (rerun_stale and job.stale())
    if finished():
        return Outcome(job, "skipped", 0.0)
    Path(job.out).mkdir(parents=True, exist_ok=True)
    with open(Path(job.out) / ".job.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # another campaign running this job: wait for it
        if finished():
            return Outcome(job, "skipped", 0.0)
        (Path(job.out) / job.result).unlink(missing_ok=True)  # a stale result asked to be made again
        return _run_locked(job, env, timeout)


def _start(job):
    """Record the job's arguments and code version in its folder; a result or checkpoint made with other arguments
    is removed first (a checkpoint made by other code is resumed, and the result says so: extrudem.experiments.checkpoint)."""
    out = Path(job.out)
    if job.made_by() != job.key():
        for f in [out / job.result] + sorted(out.glob("checkpoint*")):  # extrudem.experiments.checkpoint's files
            f.unlink(missing_ok=True)
    write_json(out / JOB_RECORD, job.key())
    write_atomic(out / CODE_RECORD, runtime.code_version() + "\n")


def _run_locked(job, env, timeout):
    _start(job)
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


def run(jobs, workers=2, env=None, timeout=None, progress=print, scheduler=None, rerun_stale=None):
    """Run ``jobs``, ``workers`` processes at a time or on the Dask cluster at ``scheduler``; returns the
    outcomes in the jobs' order. ``progress`` gets a line per finished job; a terminal also shows a bar with
    the runs done, running and failed and the time left. A finished job is reused, also one made by other code
    than this checkout's (``Job.stale``: the plugin's, Python's or the scenarios' sources changed since), which
    ``progress`` is told of; with ``rerun_stale`` (default: $EXTRUDEM_RERUN_STALE = 1) those run again."""
    require("workers", workers, workers >= 1, ">= 1")
    names = [j.name for j in jobs]
    require("jobs", names, len(set(names)) == len(names), "uniquely named")
    if rerun_stale is None:
        rerun_stale = os.environ.get("EXTRUDEM_RERUN_STALE") == "1"
    version = runtime.code_version()
    stale = [j for j in jobs if j.stale(version)]
    if stale and progress:
        progress(f"[campaign] {len(stale)} finished run(s) were made by other code than this checkout's (the plugin's, "
                 f"Python's or the scenarios' sources have changed since, or the run predates the record), e.g. "
                 f"{stale[0].out}: " + ("running them again (--rerun-stale)" if rerun_stale else
                                        "reused as they are; --rerun-stale (or EXTRUDEM_RERUN_STALE=1) runs them again"))
    scheduler = scheduler or os.environ.get("EXTRUDEM_SCHEDULER") or None
    if scheduler:
        return _run_dask(jobs, scheduler, env, timeout, progress, rerun_stale)
    with ThreadPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(run_job, j, env, timeout, rerun_stale): k for k, j in enumerate(jobs)}
        return _collect(jobs, futures, as_completed(futures), workers, progress)


def _pinned(job, env, timeout, rerun_stale=False):
    """A Dask task: one YADE run at one OpenMP thread, in the worker's own environment unless given one (a stale
    result is judged by the worker's own checkout, the code that would make it again)."""
    env = dict(env if env is not None else runtime.yade_environment())
    env["OMP_NUM_THREADS"] = "1"
    return run_job(job, env, timeout, rerun_stale)


def _run_dask(jobs, address, env, timeout, progress, rerun_stale=False):
    from distributed import Client
    from distributed import as_completed as finished
    with Client(address, set_as_default=False) as client:
        slots = sum(client.nthreads().values())
        if progress:
            progress(f"[campaign] Dask scheduler {address}: {len(client.nthreads())} worker(s), {slots} run(s) at "
                     f"once; dashboard {_dashboard(client)}")
        tag = uuid.uuid4().hex[:8]  # a task of this campaign, not one of another campaign's with the same name
        futures = {client.submit(_pinned, j, env, timeout, rerun_stale, key=f"extrudem-{tag}-{k}", pure=False): k
                   for k, j in enumerate(jobs)}
        return _collect(jobs, futures, finished(list(futures), loop=client.loop), max(slots, 1), progress)


def _dashboard(client):
    """The dashboard's address if it answers: a scheduler without bokeh (Debian 12 has none) still names one,
    which answers 404."""
    import urllib.request
    try:
        with urllib.request.urlopen(client.dashboard_link, timeout=3) as page:
            return client.dashboard_link if page.status == 200 else "off"
    except Exception:  # no dashboard service, refused, 404
        return "off (the scheduler serves none: it needs bokeh)"


def _collect(jobs, futures, finishing, slots, progress):
    """Outcomes in the jobs' order, reporting each as it finishes."""
    outcomes = [None] * len(jobs)
    with _Bar(jobs, slots) as bar:
        for f in finishing:
            job = jobs[futures[f]]
            try:
                o = f.result()
            except Exception as e:  # the task itself broke (e.g. Dask gave up on a job that killed 3 workers)
                o = Outcome(job, "failed", 0.0, f"{job.name}: {type(e).__name__}: {e}")
            outcomes[futures[f]] = o
            bar.finished(o)
            if progress:
                progress(f"[campaign] {o.job.name}: {o.status} ({o.seconds:.0f} s)")
    return outcomes


class _Bar:
    """tqdm on a terminal's stderr: runs done / running / failed, and the time left from the jobs' estimates,
    corrected by how long the finished ones took against theirs."""

    def __init__(self, jobs, slots):
        from tqdm import tqdm
        self.slots, self.todo = slots, [j for j in jobs if not j.done()]
        self.left = {id(j): j.estimate for j in self.todo}
        self.spent = self.planned = 0.0
        self.counts = {"done": 0, "failed": 0, "skipped": len(jobs) - len(self.todo)}
        self.bar = tqdm(total=len(jobs), initial=self.counts["skipped"], unit="run", file=sys.stderr,
                        disable=None if sys.stderr.isatty() else True, bar_format="{l_bar}{bar}| {n}/{total} {postfix}")
        self._show()

    def finished(self, outcome):
        if outcome.status == "skipped" and id(outcome.job) not in self.left:
            return
        self.counts[outcome.status] += 1
        planned = self.left.pop(id(outcome.job), 0.0)
        if outcome.status == "done":
            self.spent, self.planned = self.spent + outcome.seconds, self.planned + planned
        self.bar.update(1)
        self._show()

    def time_left(self):
        pace = self.spent / self.planned if self.planned else 1.0
        return pace * sum(self.left.values()) / self.slots

    def _show(self):
        running = min(self.slots, len(self.left))
        self.bar.set_postfix_str(f"done {self.counts['done']}, running {running}, failed {self.counts['failed']}, "
                                 f"skipped {self.counts['skipped']}, about {self.time_left() / 60:.0f} min left")

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.bar.close()
