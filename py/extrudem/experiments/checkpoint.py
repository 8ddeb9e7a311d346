"""A long run resumes where it stopped: the scene and the run's own progress are saved every ``every_s``
simulated seconds into its result folder, and a rerun of the same job continues from the last save.

YADE's ``O.save`` holds the scene (bodies, interactions with their history, engines, time and step); the run's
handle (ids, settings, the samples so far, and ``handle.progress``, the loop's state) is pickled beside it. A
checkpoint is taken at a chunk boundary once the simulated time has passed the next multiple of ``every_s``
since the test began, and the run always continues from the file it has just written (``O.load``). So a run
that was killed and resumed is the same, to the bit, as one that ran through: both went through the same saves
and loads. The interactions are saved sorted by their bodies' ids (YADE's ``serializeSorted``, as the packing
cache saves them), which renews their memory order as the material flows.

Each experiment's preset table says how often (``checkpoint_every``): off (0) at `test` and `quick`, whose runs
take seconds to minutes (a rerun redoes such a job), on at `paper`, whose runs take hours. The packing is
checkpointed too (``scene.fill`` keeps its place in ``concrete.packing``). A rerun must ask for the interval the
checkpoint was made with: another one would end as neither run, and is refused.

Files: ``OUT/checkpoint-<step>.yade`` (the scene, YADE's binary format), ``OUT/checkpoint.pickle`` (written
atomically after it, naming the scene file it goes with: a crash while saving leaves the previous checkpoint
whole) and ``OUT/checkpoint.json`` (the save's stage, simulated time, step and wall time so far, and the loop's
scalar state: what ``extrudem status`` reads, without YADE). All are removed once the run's result is written.
"""
import json
import math
import pickle
import time
from pathlib import Path

from extrudem.results import write_atomic
from extrudem.experiments.scenario_io import reattach, save_sorted
from extrudem.validate import require

STATE = "checkpoint.pickle"
SUMMARY = "checkpoint.json"


def interval(value, preset_value):
    """The checkpoint interval [s of simulated time]: ``value`` if given (>= 0), else the preset's (-1)."""
    require("checkpoint_every", value, value == -1 or (math.isfinite(value) and value >= 0),
            "-1 (the preset's), 0 (off) or a positive number of simulated seconds")
    return preset_value if value == -1 else float(value)


class Checkpoint:
    """Checkpoints of one run into ``folder`` every ``every_s`` simulated seconds (0: never). ``job``: what the run
    is (its arguments, as text); a checkpoint of another job in the same folder is refused, not resumed."""

    def __init__(self, folder, every_s, job="", code=""):
        require("checkpoint_every", every_s, math.isfinite(every_s) and every_s >= 0, ">= 0 s of simulated time (0: off)")
        self.folder, self.every, self.job, self.code = Path(folder), float(every_s), job, code
        self.started = time.time()
        self.codes = [code]  # the code versions the run went through: more than one if resumed by other code

    def resume(self, omega):
        """The handle an earlier run of this job saved, its scene loaded into ``omega``; None when none was saved."""
        state = self.folder / STATE
        if not state.is_file():
            return None
        saved = pickle.loads(state.read_bytes())
        if saved["job"] != self.job:
            raise ValueError(f"{state}: a checkpoint of another run ({saved['job']}), not of this one ({self.job}); "
                             "remove it or choose another --out")
        if saved["every"] != self.every:
            raise ValueError(f"{state}: checkpoints every {saved['every']:g} s, this run asks for every {self.every:g} s; "
                             f"rerun with --checkpoint-every {saved['every']:g}, or remove the checkpoint to start again")
        self.codes = saved.get("codes", [saved.get("code", "")])
        if self.codes[-1] != self.code:
            self.codes.append(self.code)
            print(f"checkpoint: WARNING: {state} was saved by other code ({', '.join(self.codes[:-1])}) than this "
                  f"({self.code}): the result will say it ran on both (code_versions)", flush=True)
        omega.load(str(self.folder / saved["scene"]))
        handle = saved["handle"]
        reattach(omega, handle)
        print(f"checkpoint: resumed at t={omega.time:.6g} s, step {omega.iter}, from {self.folder / saved['scene']}",
              flush=True)
        return handle

    def begin(self, omega, handle):
        """Start the run's progress record (``handle.progress``; the caller adds its own state to it) unless a
        resumed run has one; True if it started."""
        if handle.progress is not None:
            if handle.progress.get("finished"):
                raise RuntimeError("this scene's test has run already: build a new scene for another run "
                                   "(the test moved its particles and walls)")
            self.started = time.time() - handle.progress["wall_s"]
            return False
        handle.progress = dict(t_begin=omega.time, taken=0, wall_s=0.0)
        self.started = time.time()
        return True

    def wall_time(self):
        """Wall seconds of the run so far, the earlier processes' included [s]."""
        return time.time() - self.started

    def finish(self, handle):
        """The run's end: its handle cannot run again (begin refuses); returns the wall time [s]."""
        handle.progress["finished"] = True
        return self.wall_time()

    def keep(self, omega, handle, progress=None):
        """At a chunk boundary: when the next checkpoint time has passed, save the scene and the handle, then
        continue from the saved file. ``progress``: the record whose ``t_begin`` and ``taken`` keep the schedule
        (default ``handle.progress``, the run's; the packing's is ``handle.concrete.packing``). The handle stays
        the same object."""
        p = handle.progress if progress is None else progress
        if self.every <= 0 or omega.time < p["t_begin"] + (p["taken"] + 1) * self.every:
            return
        p["taken"] = int((omega.time - p["t_begin"]) // self.every)
        if handle.progress is not None:  # the test's record keeps the wall time (a packing's is not reported)
            handle.progress["wall_s"] = self.wall_time()
        saving = time.time()
        self.folder.mkdir(parents=True, exist_ok=True)
        name = f"checkpoint-{omega.iter}.yade"
        save_sorted(omega, self.folder / name)
        write_atomic(self.folder / STATE, pickle.dumps({"scene": name, "handle": handle, "job": self.job, "every": self.every,
                                                       "codes": self.codes}))
        for old in self._scenes():
            if old.name != name:  # the previous scene, and any half-written one of a process killed while saving
                old.unlink(missing_ok=True)
        stage = "run" if p is handle.progress else "packing"
        write_atomic(self.folder / SUMMARY, json.dumps(dict(
            job=self.job, stage=stage, simulated_time_s=omega.time, step=omega.iter, wall_s=self.wall_time(),
            saved_unix_s=time.time(), every_s=self.every,
            state={k: v for k, v in p.items() if isinstance(v, (bool, int, float, str))}), indent=1) + "\n")
        omega.load(str(self.folder / name))
        reattach(omega, handle)
        print(f"checkpoint: saved at t={omega.time:.6g} s, step {omega.iter} ({stage}) to {self.folder / name} "
              f"and loaded again in {time.time() - saving:.1f} s", flush=True)

    def provenance(self):
        """For the result: the code versions, when a resumed run went through more than one ({} otherwise)."""
        return {"code_versions": self.codes} if len(self.codes) > 1 else {}

    def clear(self):
        """Remove the checkpoint files (the run's result is written)."""
        for f in [self.folder / STATE, self.folder / SUMMARY, *self._scenes()]:
            f.unlink(missing_ok=True)

    def _scenes(self):
        """The scene files in the folder, with the half-written ones (scenario_io.save_sorted's temporary names)."""
        return [*self.folder.glob("checkpoint-*.yade"), *self.folder.glob(".*-checkpoint-*.yade")]
