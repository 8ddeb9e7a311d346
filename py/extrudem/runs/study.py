"""A dataset against the model: the runs it needs, run in parallel and resumably, and a prediction for
every observation.

A model version is a resolution preset, a packing seed and a set of effects (extrudem.model.effects). For
each mix of the dataset the paper's calibration runs first (scenarios/calibrate.py: F_max,comp as a
factor over its starting value); then every experiment of the registry (extrudem.experiments) runs
what its observations need (the slump: one test per mix; the extrusion: one per mix and nozzle), all
with the calibrated factor. Runs go to ``<out>/runs/<preset>-seed<N>/<effects or base>/<run>/``; a
finished run is never redone, so model versions that differ only in their effects share the
calibration, and a rerun resumes. Each experiment says how its result predicts an observation.
"""
import re
from dataclasses import dataclass, field
from pathlib import Path

from extrudem.experiments import calibration
from extrudem.runs import campaign
from extrudem import experiments, presets, runtime
from extrudem.results import read_json
from extrudem.validate import require


@dataclass
class Model:
    """A model version: preset, packing seed, effects {name: {attribute: value}}."""
    preset: str = "quick"
    seed: int = 1
    effects: dict = field(default_factory=dict)
    piston_speed: float = presets.PISTON_SPEED      # [m/s] the extrusion's
    conveyor_speed: float = presets.CONVEYOR_SPEED  # [m/s]
    nozzles: tuple = (15, 20, 25, 30, 35)  # [mm] extruded for every mix besides the dataset's own
    nozzle_spheres: float = 0.0     # [m] the nozzle's cone made of spheres of this diameter; 0: of facets (extrusion.build)
    inputs: str = ""                # a digest of the dataset's model inputs (mixes, rheology), in the run folder

    def __post_init__(self):
        presets.check(self.preset)
        require("seed", self.seed, isinstance(self.seed, int) and self.seed >= 1, "an integer >= 1")

    @property
    def effects_text(self):
        from extrudem.model import effects
        return effects.text(self.effects)

    @property
    def tag(self):
        tag = re.sub(r"[^A-Za-z0-9.=_-]+", "_", self.effects_text) or "base"
        return tag + (f"-nozzle-spheres={1e3 * self.nozzle_spheres:g}mm" if self.nozzle_spheres else "")

    @property
    def nozzle_text(self):
        """The nozzle's wall in words, for reports and ledgers."""
        return f"of {1e3 * self.nozzle_spheres:g} mm spheres" if self.nozzle_spheres else "of facets"

    def folder(self, out):
        return Path(out) / "runs" / (f"{self.preset}-seed{self.seed}" + (f"-{self.inputs}" if self.inputs else ""))


def needed(observations, model):
    """{experiment name: sorted run keys} the observations need (experiments.Experiment.runs)."""
    out = {}
    for name, e in experiments.REGISTRY.items():
        keys = e.runs(observations, model)
        if keys:
            out[name] = sorted(keys)
    return out


def _mixes(runs):
    """The mixes of ``needed``'s runs (a key's first item): each needs its calibration."""
    return sorted({key[0] for keys in runs.values() for key in keys})


def _script(name):
    return str(runtime.ROOT / "scenarios" / name)


def _common(model, mix, data_dir):
    return ["--mix", mix, "--preset", model.preset, "--seed", model.seed, "--data", str(data_dir)]


def _folders(model):
    """The job options whose path is no part of the result: with ``model.inputs`` the run folder names the digest
    of all a run reads from its dataset, so datasets of the same mixes and rheometer rows (synth's, a null bench's)
    share the runs whatever their folder; without it the dataset's path still tells them apart."""
    return campaign.FOLDER_OPTIONS + (("--data",) if model.inputs else ())


# Wall time of one calibration at one thread on the project's 2-core machine [s] (as the experiments'
# estimate_s): the time left in progress bars and --dry-run.
CALIBRATION_ESTIMATE_S = {"test": 10, "quick": 20, "paper": 7200}


def calibration_jobs(observations, model, out, data_dir):
    root = model.folder(out)
    return [campaign.Job(f"calibrate {mix}", _script("calibrate.py"),
                         _common(model, mix, data_dir) + ["--out", root / f"calibration-{mix}"],
                         str(root / f"calibration-{mix}"), "calibration.json",
                         estimate=CALIBRATION_ESTIMATE_S[model.preset], folders=_folders(model))
            for mix in _mixes(needed(observations, model))]


def comp_factor(model, out, mix, experiment=None):
    """The mix's calibrated factor; with ``experiment``, carried to that experiment's particle size by the
    coarse-graining rule (calibration.factor_at_scale): the `quick` cone is calibrated at s = 3, its extrusions
    run real-size particles."""
    c = read_json(model.folder(out) / f"calibration-{mix}" / "calibration.json")
    if experiment is None:
        return c["comp_factor"]
    # calibrations written before they recorded their scale ran at their preset's
    calibrated_at = c.get("scale") or experiments.REGISTRY["slump"].particle_scale(c["preset"])
    return calibration.factor_at_scale(c["comp_factor"], calibrated_at, experiment.particle_scale(model.preset))


def calibrated(model, out, mix):
    return (model.folder(out) / f"calibration-{mix}" / "calibration.json").is_file()


def test_jobs(observations, model, out, data_dir, planning=False):
    """Every experiment's runs of the mixes whose calibration is finished (``planning``: of every mix, the
    factor of an unfinished calibration written "<calibrated>")."""
    runs = needed(observations, model)

    def factor(mix, e):
        return comp_factor(model, out, mix, e) if calibrated(model, out, mix) else "<calibrated>"
    root = model.folder(out) / model.tag
    extra = (["--effects", model.effects_text] if model.effects else []) + ["--packings", model.folder(out) / "packings"]
    jobs = []
    for name, keys in runs.items():
        e = experiments.REGISTRY[name]
        for key in keys:
            if not planning and not calibrated(model, out, key[0]):
                continue
            folder = root / e.folder(key)
            jobs.append(campaign.Job(f"{e.folder(key).replace('-', ' ')} {model.tag}", _script(e.script),
                                     _common(model, key[0], data_dir) + e.arguments(key, model)
                                     + ["--comp-factor", factor(key[0], e), "--out", folder] + extra,
                                     str(folder), e.result_file, estimate=e.estimate_s[model.preset],
                                     folders=_folders(model)))
    return jobs


def plan(sets, out):
    """What ``run_sets(sets, out)`` would run, without running anything: [(job, state)], state "done", "to run"
    or "after its calibration"."""
    calibrations = _distinct([j for obs, m, d in sets for j in calibration_jobs(obs, m, out, d)])
    tests = _distinct([j for obs, m, d in sets for j in test_jobs(obs, m, out, d, planning=True)])
    return [(j, "done" if j.done() else "after its calibration" if "<calibrated>" in j.args else "to run")
            for j in calibrations + tests]


def _distinct(jobs):
    """One job per result folder; where versions at several seeds share run names, the seed joins the name."""
    jobs = list({j.out: j for j in jobs}.values())
    if len({j.name for j in jobs}) < len(jobs):
        for j in jobs:
            j.name += f" ({next(part for part in Path(j.out).parts if '-seed' in part)})"
    return jobs


def run(observations, model, out, data_dir, workers=2, progress=print, scheduler=None):
    """Calibrations, then the tests; returns the outcomes. Raises campaign.CampaignError naming failed runs."""
    return run_many(observations, [model], out, data_dir, workers, progress, scheduler)


def run_many(observations, models, out, data_dir, workers=2, progress=print, scheduler=None):
    """As ``run`` for several model versions at once: their calibrations (shared by versions with the same
    preset and seed), then all their tests in one batch, so the cores stay busy."""
    return run_sets([(observations, m, data_dir) for m in models], out, workers, progress, scheduler)


def run_sets(sets, out, workers=2, progress=print, scheduler=None):
    """``run_many`` for [(observations, model, data_dir)]: several datasets' runs in one batch. Runs of the
    same folder are made once, so the datasets must share the model's inputs (``Model.inputs`` tells).
    A failed run stops nothing else: the tests of the mixes whose calibration finished all run, then
    campaign.CampaignError names every failure. ``scheduler``: a Dask scheduler's address (campaign.run)."""
    calibrations = campaign.run(_distinct([j for obs, m, d in sets for j in calibration_jobs(obs, m, out, d)]),
                                workers=workers, progress=progress, scheduler=scheduler)
    tests = campaign.run(_distinct([j for obs, m, d in sets for j in test_jobs(obs, m, out, d)]),
                         workers=workers, progress=progress, scheduler=scheduler)
    failed = [o for o in calibrations + tests if o.status == "failed"]
    if failed:
        uncalibrated = len(failed) - sum(o.status == "failed" for o in tests)
        raise campaign.CampaignError(failed, f"; the tests of the {uncalibrated} uncalibrated mix(es) did not start"
                                     if uncalibrated else "")
    return calibrations + tests


@dataclass
class Results:
    """The finished runs of one model version, read from disk: {experiment name: {run key: result}} and
    {mix: calibration.json}."""
    runs: dict
    calibration: dict

    def of(self, name):
        return self.runs.get(name, {})


def load(observations, model, out):
    root = model.folder(out)
    wanted = needed(observations, model)
    runs = {name: {key: read_json(root / model.tag / e.folder(key) / e.result_file) for key in keys}
            for name, keys in wanted.items() for e in [experiments.REGISTRY[name]]}
    return Results(runs, {m: read_json(root / f"calibration-{m}" / "calibration.json") for m in _mixes(wanted)})


def predictor(results, read=True):
    """predict(observation) -> (value SI or None, note) for extrudem.evidence.compare: the model's value as the observable is
    read (``Observable.read``: at its range's end outside it, as the measurement is), or its own value (``read``
    False: what extrudem.diagnosis.synth adds its noise to before its instrument reads it)."""
    def predict(o):
        e = experiments.of(o)
        if e is None:
            return None, "a model input (rheometer)"
        r = results.of(e.name).get(e.key(o))
        if r is None:
            return None, "no run"
        value, note = e.predict(o, r)
        if read and value is not None:
            reading = experiments.OBSERVABLES[o.experiment].read(value)
            if reading != value:
                note = "; ".join(filter(None, [note, f"read at its range's end ({value:.4g} outside)"]))
            value = reading
        return value, note
    return predict
