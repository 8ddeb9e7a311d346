"""``extrudem calibrate-intervals``: the diagnosis's 68 / 95 % intervals calibrated on hidden datasets of the user's
own design (extrudem.diagnosis.coverage), so that a diagnosis of their measurements states intervals whose coverage is
measured. The bundled calibration (data/interval-calibration/) holds only for the test design; a user's dataset has
its own observations, mixes and uncertainties, so it needs its own.

The calibration set, fixed before any run: ``datasets`` synthetic datasets like the user's (extrudem.diagnosis.synth with
``like``: their observations, mixes and rheometer rows; each reading with its own stated relative uncertainty
unless ``noise`` is given). Dataset i lies on packing ``first_seed`` + i, beyond every packing a diagnosis uses, and
hides the catalogue's effects in turn (by name), each at a strength drawn uniformly in the probes' coordinate
u = asinh(x / default) over its physical range (extrudem.diagnosis.diagnose.probe_strengths; a generator seeded with
``first_seed``): a strength anywhere in the range, linear near 0 and logarithmic far out, as the probes assume.
Each dataset is diagnosed as ``extrudem diagnose`` would with the same settings and scored on its hidden effect's
fit (diagnosis.coverage_scores); the factors are the scores' conformal quantiles. "Datasets like these" is then
what the coverage is measured over: effects of the catalogue, strengths across their ranges, the user's design and
noise. An effect outside the catalogue, or a specimen unlike the model's packings, is not in it.

Written to ``out``: ``interval-calibration.json`` (what ``diagnose --interval-calibration`` reads),
``calibration-datasets.json`` (each dataset's effect, strength, packing, scores and claims), the datasets under
``out/data`` and their answer keys under ``out/keys``. Runs go under ``runs`` (default ``out``); pass a diagnosis's
runs folder to share its base and probe runs. A rerun resumes from the runs.
"""
import math
from pathlib import Path

import numpy as np

from extrudem.diagnosis import coverage, diagnose, synth
from extrudem.results import write_atomic, write_json
from extrudem.validate import require

FIRST_SEED = 2001   # above every packing a diagnosis uses (at most diagnose's most_packings) and synth's default 1001
DATASETS = 40       # ⌈(n + 1) 0.95⌉ <= n needs n >= 19; 40 gives each of 5 effects 8


def hidden_strengths(catalogue, datasets, first_seed):
    """[(effect, strength)]: the catalogue's effects in turn (by name), each strength uniform in the probes' u over
    the range (diagnose.Probe.coordinate)."""
    rng = np.random.default_rng(first_seed)
    probes = diagnose.probes(catalogue)
    names = sorted(catalogue)
    out = []
    for i in range(datasets):
        p = probes[names[i % len(names)]]
        u = rng.uniform(p.coordinate(p.low), p.coordinate(p.high))
        out.append((names[i % len(names)], diagnose._round(min(max(p.scale * math.sinh(u), p.low), p.high))))
    return out


def hidden_items(catalogue, out, datasets, first_seed, noise):
    """(hidden [(effect, strength)], labels, synth items [(effects_spec, data folder, key, packing, noise)]); the
    labels do not tell the effect (the keys do)."""
    hidden = hidden_strengths(catalogue, datasets, first_seed)
    labels = [f"hidden-{first_seed + i}" for i in range(datasets)]
    items = [({e: {catalogue[e].attribute: x}}, out / "data" / label, out / "keys" / f"{label}.json", first_seed + i,
              noise) for i, ((e, x), label) in enumerate(zip(hidden, labels))]
    return hidden, labels, items


def synthesize_in_yade(items, like, preset, runs, workers, scheduler, progress):
    """The hidden datasets [(effects_spec, out, key, seed, noise)] made like ``like`` by the model in YADE."""
    return synth.synth_many(items, None, 1, preset, work=runs, workers=workers, progress=progress,
                            scheduler=scheduler, like=like)


def calibrate_intervals(like, preset, out, datasets=DATASETS, first_seed=FIRST_SEED, noise=None, runs=None,
                        catalogue=None, workers=2, scheduler=None, progress=print, synthesize=synthesize_in_yade,
                        dry_run=False, judge=None, **diagnosis):
    """Calibrate the intervals for data like ``like`` (module doc); ``diagnosis``: extrudem.diagnosis.diagnose.diagnose_many's
    settings (seeds, probe_seeds, probe_points, refine, most_packings, tolerance, simulator); ``synthesize``: how
    the hidden datasets are made (default: synth in YADE; a test hands in a closed-form world). Returns the
    coverage.IntervalCalibration, also written to ``out``/interval-calibration.json; with ``dry_run`` runs and
    writes nothing and returns study.plan's list of the hidden datasets' runs. ``judge``: the path of an earlier
    interval-calibration.json of this design and preset, judged on these datasets (which must lie on other packings):
    how often its factors hold their truths (IntervalCalibration.held), written to calibration-datasets.json."""
    require("datasets", datasets, isinstance(datasets, int) and datasets >= 19,
            "an integer >= 19 (fewer cannot state a 95 % factor: the ⌈(n + 1) 0.95⌉-th score must exist)")
    most = diagnosis.get("most_packings", 10)
    seeds = diagnosis.get("seeds")
    used = max(list(seeds or []) + [most])
    require("first_seed", first_seed, isinstance(first_seed, int) and first_seed > used,
            f"an integer above the diagnosis's packings 1..{used}")
    template = synth.design_like(like)[0]  # a dataset that cannot be a template stops here, before any run
    design = sorted(diagnose.design_key(o) for o in template)
    packings = range(first_seed, first_seed + datasets)
    judged = None if judge is None else coverage.IntervalCalibration.read(judge)
    if judged is not None:
        require("judge", str(judge), not judged.applies_to(design, preset),
                f"a calibration of this design and preset ({judged.applies_to(design, preset)})")
        shared = sorted(set(judged.packings) & set(packings))
        require("first_seed", first_seed, not shared,
                f"such that the datasets lie on packings other than those {judge} was calibrated on (packings "
                f"{shared[0]}-{shared[-1]} are in both)" if shared else "")
    out = Path(out).resolve()
    runs = out if runs is None else Path(runs).resolve()
    if catalogue is None:
        from extrudem.model import effects
        catalogue = effects.catalogue_via_yade()
    hidden, labels, items = hidden_items(catalogue, out, datasets, first_seed, noise)
    if dry_run:
        return synth.synth_many(items, None, 1, preset, work=runs, dry_run=True, like=like)
    made = synthesize(items, like, preset, runs, workers, scheduler, progress)
    found = diagnose.diagnose_many([(d, out / "diagnoses" / label) for (d, _), label in zip(made, labels)], preset,
                                   runs=runs, workers=workers, scheduler=scheduler, progress=progress, reports=False,
                                   catalogue=catalogue, intervals=None, truths=hidden, **diagnosis)
    inf = (lambda v: math.inf if v is None else v)
    scores = [[inf(v) for v in s["coverage_scores"]] for s in found]
    settings = found[0]["settings"]
    source = (f"extrudem calibrate-intervals: {datasets} datasets like {Path(like).resolve()} (packings "
              f"{packings[0]}-{packings[-1]}, noise {'as stated' if noise is None else noise}), the "
              f"catalogue's effects in turn at strengths uniform in asinh(x / default) over their ranges")
    calibration = coverage.IntervalCalibration.from_scores([s[0] for s in scores], [s[1] for s in scores], preset,
                                                           design, source, settings,
                                                           packings=packings)
    rows = [{"dataset": label, "effect": e, "strength": x, "packing": first_seed + i,
             "scores": s["coverage_scores"], "claimed": s["claimed"], "strengths": s["strengths"],
             "in68_uncalibrated": bool(inf(s["coverage_scores"][0]) <= 1),
             "in95_uncalibrated": bool(inf(s["coverage_scores"][1]) <= 1)}
            for i, ((e, x), label, s) in enumerate(zip(hidden, labels, found))]
    finite = (lambda q: None if math.isinf(q) else q)
    table = {"preset": preset, "like": str(Path(like).resolve()), "rows": rows, "q68": finite(calibration.q68),
             "q95": finite(calibration.q95), "settings": settings}
    if judged is not None:
        table["judgement"] = judged.held(calibration.scores68, calibration.scores95) | {
            "q68": finite(judged.q68), "q95": finite(judged.q95), "source": judged.source,
            "settings_differ": judged.unlike(settings)}
    write_json(out / "calibration-datasets.json", table)
    write_atomic(out / "interval-calibration.json", calibration.to_json())
    return calibration
