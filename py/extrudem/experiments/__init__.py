"""The virtual tests, one module each, and the registry the rest of extrudem iterates over.

An experiment module of this package defines ``EXPERIMENT``, an instance of an :class:`Experiment` subclass;
the package finds the modules itself, so a new test type is one module here, its scenario script, its test
and a row in docs/experiments.md — data, study, synth, diagnosis and report take it from the registry.

Pure Python at import: the YADE side of each module (its ``build`` and ``run``) imports yade inside.
"""
import importlib
import math
import pkgutil
from dataclasses import dataclass

import numpy as np

from extrudem import presets
from extrudem.evidence.observables import RHEOMETER_OBSERVABLES


class Experiment:
    """What the pipeline needs of a test type. A subclass sets the class attributes and the methods below;
    a run is named by its key, a tuple whose first item is the mix (every run uses its mix's calibration).

    * ``name``: the test (the observables' ``test``, the run folders' prefix);
    * ``observables``: its extrudem.evidence.observables.Observable records (units, ranges, nozzle, times);
    * ``presets``: {preset: settings of its scenario}: exactly extrudem.presets.NAMES;
    * ``estimate_s``: {preset: wall time of one run at one thread [s]} (progress bars, --dry-run);
    * ``script``: its scenario in scenarios/; ``result_file``: the JSON that script writes.
    """
    name = ""
    observables = ()
    presets = {}
    estimate_s = {}
    script = ""
    result_file = ""

    def runs(self, observations, model):
        """The run keys the observations of this test need (and the model's extra runs, if any)."""
        return {self.key(o) for o in observations if o.experiment in self.observable_names}

    def key(self, observation):
        return (observation.mix,)

    def folder(self, key):
        """The run's folder name (and job name), unique among all experiments' runs."""
        return f"{self.name}-{'-'.join(str(k) for k in key)}"

    def arguments(self, key, model):
        """The scenario's arguments beyond those every run takes (mix, preset, seed, data, F_max,comp, out)."""
        return []

    def particle_scale(self, preset):
        """The coarse-graining factor of this test's particles at ``preset`` (1: real sizes), as its presets say."""
        return float(self.presets[presets.check(preset)]["scale"])

    def predict(self, observation, result):
        """(value in SI or None, note) of ``observation`` from its run's result (the JSON, a dict)."""
        raise NotImplementedError

    def continuum(self, name, mix, time=math.nan, nozzle=math.nan):
        """The continuum (closed-form) estimate of the observable ``name`` for ``mix`` (mix.Mix) at ``time`` [s]
        and ``nozzle`` [m] (nan: none), SI; nan where there is none."""
        return math.nan

    def design(self, preset):
        """Synthetic test design (extrudem.diagnosis.synth): observation placeholders (value nan) at ``preset``."""
        return []

    def report(self, context):
        """Sections of the comparison report: [Section]. ``context``: a ReportContext."""
        return []

    @property
    def observable_names(self):
        return tuple(o.name for o in self.observables)


def value_at(t, series, when):
    """``series`` (sampled at times ``t`` [s]) at ``when`` by linear interpolation; past the last sample, the last."""
    return float(np.interp(when, np.asarray(t, float), np.asarray(series, float)))


@dataclass
class Section:
    """One part of the report: a title, a figure (a function of the output path, or None) saved as
    figures/``figure_file``, and a table (a pandas DataFrame, or None) written as ``<csv>.csv`` when ``csv``
    is given."""
    title: str
    figure: object = None
    figure_file: str = ""
    table: object = None
    csv: str = ""


@dataclass
class ReportContext:
    """What an experiment's report sections may use: the comparison table, the observations and the paper
    model's values, this experiment's results {key: result}, the mixes {name: mix.Mix}, the model version."""
    table: object
    observations: list
    reference: list
    results: dict
    mixes: dict
    model: object


def _discover():
    found = {}
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{__name__}.{info.name}")
        experiment = getattr(module, "EXPERIMENT", None)
        if experiment is None:
            continue
        _check(experiment, module.__name__, found)
        found[experiment.name] = experiment
    # the paper's two tests first (the report's order), then the others by name
    first = [n for n in ("slump", "extrusion") if n in found]
    return {n: found[n] for n in first + sorted(set(found) - set(first))}


def _check(e, where, found):
    """A malformed experiment is a programming error: named at import, before anything runs."""
    problems = []
    if not e.name or e.name in found:
        problems.append(f"name {e.name!r} empty or taken")
    if set(e.presets) != set(presets.NAMES) or set(e.estimate_s) != set(presets.NAMES):
        problems.append(f"presets and estimate_s must hold exactly {presets.NAMES}")
    if not e.observables or any(o.test != e.name for o in e.observables):
        problems.append("every observable's test must be the experiment's name")
    if not e.script or not e.result_file:
        problems.append("script and result_file are required")
    if problems:
        raise TypeError(f"{where}: " + "; ".join(problems))


REGISTRY = _discover()
OBSERVABLES = {o.name: o for o in RHEOMETER_OBSERVABLES + tuple(o for e in REGISTRY.values() for o in e.observables)}
if len(OBSERVABLES) != len(RHEOMETER_OBSERVABLES) + sum(len(e.observables) for e in REGISTRY.values()):
    raise TypeError("extrudem.experiments: two observables share a name")
_BY_OBSERVABLE = {o: e for e in REGISTRY.values() for o in e.observable_names}


def of(observation_or_name):
    """The experiment an observation (or an observable's name) belongs to; None for a model input
    (a rheometer row)."""
    name = getattr(observation_or_name, "experiment", observation_or_name)
    return _BY_OBSERVABLE.get(name)


def simulated(name):
    """Is the observable ``name`` one that a virtual test predicts (not a model input)?"""
    return name in _BY_OBSERVABLE
