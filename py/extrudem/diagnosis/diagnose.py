"""``extrudem diagnose``: where the model fails, which catalogue effect is missing, and the comparison
rerun with it (the statistics are in extrudem.diagnosis.statistics and extrudem.diagnosis.ensemble).

The diagnosis asks a *simulator* for predictions: a callable taking [(case, model version)] and returning,
for each, the predictions (an array over the case's observations in use, nan where a run gives none). The
default, :class:`YadeSimulator`, runs the campaigns (extrudem.runs.study) under ``<runs>/runs``; a test can hand
in any function of the model version, and so test the diagnosis without YADE. The candidates come as a
catalogue {name: effects.Candidate} (name, strength attribute, default, physical range): by default the
plugin's classes, read through a YADE subprocess.

The model is a random specimen, and so are the data: the data's packing is never one of ours. Runs (``runs``
defaults to ``out``), shared by every dataset diagnosed with the same ``runs`` folder:

1. the base model at packing seeds 1, 2, ... (``seeds``; by default first ``FIRST_PACKINGS``, then as many as
   the data's uncertainty asks for, extrudem.diagnosis.ensemble.packings_needed, at most ``most_packings``);
2. every catalogue effect at ``probe_points`` strengths across its physical range (``probe_strengths``: evenly
   in asinh(x / default), linear near 0 and logarithmic far from it, either sign where the range has it), each on
   the ``probe_seeds`` packings of the base (common random numbers): the signature and its own uncertainty;
3. ``refine`` rounds: for the best candidate still in the running (p < 0.05), probes at the grid point nearest
   its fitted strength and at its two neighbours, on the probe grid refined to half its spacing in round 1, a
   quarter in round 2, ... (so that datasets whose fits lie close share these runs): the response is known
   where the data point, its curvature too; a claimed pair is run together once.

The intervals are calibrated (extrudem.diagnosis.coverage) when an interval calibration of the data's design and preset is
given or bundled (``data/interval-calibration/<preset>.json``); otherwise they are the likelihood's own, and the
summary says which.

Then the comparison reports of the base and of the model with the claimed effects, the ledger of the two
versions with their error plot, and ``diagnosis.html`` / ``diagnosis.json``.
"""
import html
import math
import shlex
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import stats

from extrudem.diagnosis import coverage, ensemble, statistics
from extrudem.evidence import ledger, misfit
from extrudem.model import effects, mix
from extrudem.runs import pipeline, study
from extrudem import results
from extrudem.results import write_json
from extrudem.validate import require

FIRST_PACKINGS = 4        # base packings before the data's uncertainty decides how many more
PROBE_SEEDS = (1, 2, 3)   # packings every probe runs on (common random numbers with the base)
PROBE_POINTS = 4          # probes per effect across its physical range
CONTENDER_P = 0.05        # refinement: candidates with a likelihood-ratio p below this ...
CONTENDERS = 1            # ... the best of them
SAME_PROBE = 0.02         # a new probe closer than this (in asinh units) to an old one is not run


@dataclass
class Probe:
    """How an effect is probed: its strength attribute, the strengths of its probes, its physical range and the
    scale of its asinh coordinate (the class default)."""
    attribute: str
    strengths: tuple
    low: float
    high: float
    scale: float
    origin: float = 0.0   # the probe grid in u: origin + k step
    step: float = 1.0

    def spec(self, name, value):
        return {name: {self.attribute: value}}

    def coordinate(self, x):
        return math.asinh(x / self.scale)

    def refined(self, x, level):
        """The strengths that bracket x on the probe grid refined ``level`` times (spacing step / 2^level): the
        grid point nearest x and its two neighbours, inside the range and not 0 (the base). On a shared grid,
        datasets whose fits lie close share these runs."""
        q = self.step / 2 ** level
        k = round((self.coordinate(x) - self.origin) / q)
        lo, hi = self.coordinate(self.low), self.coordinate(self.high)
        us = [self.origin + j * q for j in (k - 1, k, k + 1)]
        return sorted({_round(self.scale * math.sinh(u)) for u in us if lo - 1e-9 <= u <= hi + 1e-9 and abs(u) > q / 2})


def _round(x):
    return float(f"{x:.3g}")


def next_command(summary, data_dir, preset, out, best=False):
    """The command that adopts a diagnosis's claim, the third of the README's walk-through: the comparison with the
    claimed effects at their fitted strengths, on the diagnosis's runs, its version added to the diagnosis's ledger.
    Without a claim None, or with ``best`` the same for the best single candidate (by BIC) at its fitted strength,
    for a user who wants to see it anyway."""
    if summary["claimed"]:
        names, strengths = summary["claimed"], summary["strengths"]
    elif best and summary["candidates"]:
        names, strengths = summary["candidates"][0]["effects"], summary["candidates"][0]["strengths"]
    else:
        return None
    out = Path(out)
    chosen = [a for e, x in zip(names, strengths) for a in ("--effect", f"{e}={_round(x):g}")]
    return shlex.join(["./bin/extrudem", "compare", "--data", str(data_dir), "--preset", preset, *chosen,
                       "--out", str(out.parent / ("with-" + "-".join(names))), "--extra-nozzles", "none",
                       "--runs", str(out), "--ledger", str(out / "ledger.csv")])


def _grid(candidate, points):
    """(scale, origin, step, [u]) of a candidate's probe grid in u = asinh(x / scale), 0 (the base) left out."""
    scale = abs(candidate.default) or (candidate.high - candidate.low) / 10
    ul, uh = math.asinh(candidate.low / scale), math.asinh(candidate.high / scale)
    if ul >= 0:    # from the range's lower end (0: the base itself) up
        h = (uh - ul) / (points if ul == 0 else points - 1)
        us = [ul + k * h for k in range(0 if ul > 0 else 1, points + (0 if ul > 0 else 1))]
        return scale, ul, h, us
    if uh <= 0:    # a range of negative strengths: the mirror image
        h = (uh - ul) / (points if uh == 0 else points - 1)
        return scale, uh, h, [uh - k * h for k in range(0 if uh < 0 else 1, points + (0 if uh < 0 else 1))]
    h = (uh - ul) / points  # both signs: an even grid over [ul, uh], the node near 0 dropped
    return scale, ul, h, [u for u in (ul + k * h for k in range(points + 1)) if abs(u) > h / 2]


def probe_strengths(candidate, points=PROBE_POINTS):
    """``points`` strengths across the candidate's physical range [low, high], evenly spaced in
    u = asinh(x / default) (linear for |x| below the default, logarithmic above), 0 (the base) left out."""
    scale, _, _, us = _grid(candidate, points)
    return tuple(sorted({_round(min(max(scale * math.sinh(u), candidate.low), candidate.high)) for u in us}))


def probes(catalogue, points=PROBE_POINTS):
    """{effect: Probe} of a catalogue {name: effects.Candidate}."""
    out = {}
    for name, c in catalogue.items():
        scale, origin, step, _ = _grid(c, points)
        out[name] = Probe(c.attribute, probe_strengths(c, points), c.low, c.high, scale, origin, step)
    return out


def _predict(used, model, runs):
    p = study.predictor(study.load(used, model, runs))
    return np.array([np.nan if v is None else v for v in (p(o)[0] for o in used)], float)


class YadeSimulator:
    """The model run in YADE: one campaign per batch (extrudem.runs.study.run_sets) under ``runs``, on ``workers``
    local processes or the Dask cluster at ``scheduler``; predictions read from the finished runs."""

    def __init__(self, runs, workers=2, scheduler=None, progress=print):
        self.runs, self.workers, self.scheduler, self.progress = Path(runs), workers, scheduler, progress

    def __call__(self, pairs):
        study.run_sets([(c.observations, m, c.data_dir) for c, m in pairs], self.runs, self.workers, self.progress,
                       self.scheduler)
        return [_predict(c.used, m, self.runs) for c, m in pairs]

    def plan(self, pairs):
        return study.plan([(c.observations, m, c.data_dir) for c, m in pairs], self.runs)


class Case:
    """One dataset under diagnosis: its data, the ensemble's runs, the statistics."""

    def __init__(self, data_dir, out, preset, seeds):
        self.data_dir, self.out = Path(data_dir).resolve(), Path(out).resolve()
        self.observations, self.reference, self.mixes = pipeline.load(self.data_dir)
        self.inputs = mix.inputs_digest(self.data_dir)
        self.used = misfit.usable(self.observations)   # what the simulator predicts (fixed)
        self.preset, self.seeds = preset, list(seeds)
        self.probes = {}                                  # {effect: {strength: None}} probed so far
        self.confirmed = None
        self.calibration, self.calibration_note = None, "uncalibrated: no interval calibration given"

    def model(self, seed=None, spec=None):
        return study.Model(self.preset, self.seeds[0] if seed is None else seed, spec or {}, nozzles=(),
                           inputs=self.inputs)


class Runs:
    """Predictions of every (case, model version) asked for so far; a batch runs only what is missing."""

    def __init__(self, simulate):
        self.simulate, self.store = simulate, {}

    @staticmethod
    def key(case, model):
        return id(case), model.seed, model.effects_text

    def __call__(self, pairs):
        todo = list({self.key(c, m): (c, m) for c, m in pairs if self.key(c, m) not in self.store}.values())
        if todo:
            for (c, m), p in zip(todo, self.simulate(todo)):
                self.store[self.key(c, m)] = np.asarray(p, float)
        return len(todo)

    def get(self, case, model):
        return self.store[self.key(case, model)]


def diagnose(data_dir, preset, out, **options):
    """Diagnose ``data_dir`` at ``preset``; returns the summary dict also written to ``out``/diagnosis.json."""
    summaries = diagnose_many([(data_dir, out)], preset, **options)
    return summaries if options.get("dry_run") else summaries[0]


BUNDLED_CALIBRATIONS = Path(__file__).resolve().parents[3] / "data" / "interval-calibration"


def design_key(o):
    """An observation as an interval calibration's design names it: pipeline.observation_key as text."""
    return "|".join("" if v is None else f"{v:g}" if isinstance(v, float) else str(v) for v in pipeline.observation_key(o))


def interval_calibration(given, preset):
    """(IntervalCalibration or None, where it came from): ``given`` a path, "default" (the bundled file of the
    preset, if there is one), or None or "none" (uncalibrated)."""
    if given is None or given == "none":
        return None, "uncalibrated (none asked for)"
    path = BUNDLED_CALIBRATIONS / f"{preset}.json" if given == "default" else Path(given)
    if given == "default" and not path.is_file():
        return None, f"uncalibrated: no interval calibration bundled for preset {preset!r}"
    require("interval_calibration", str(path), path.is_file(), "an existing file (extrudem.diagnosis.coverage's JSON)")
    return coverage.IntervalCalibration.read(path), str(path)


def _calibrate(c, calibration, where):
    """The case's intervals calibrated by ``calibration`` if it was made on the case's design and preset."""
    if calibration is None:
        c.calibration, c.calibration_note = None, where
        return
    why = calibration.applies_to([design_key(o) for o in c.used], c.preset)
    c.calibration = None if why else calibration
    c.calibration_note = (f"uncalibrated: {where} was {why}" if why else
                          f"calibrated on {calibration.datasets} hidden datasets ({where}): factors "
                          f"{calibration.q68:.3g} (68 %) and {calibration.q95:.3g} (95 %) on the deviance rise")


def diagnose_many(cases, preset, seeds=None, probe_seeds=PROBE_SEEDS, probe_points=PROBE_POINTS, most_packings=10,
                  workers=2, progress=print, tolerance=0.1, refine=2, candidates=None, runs=None, scheduler=None,
                  dry_run=False, simulator=None, catalogue=None, reports=True, intervals="default", truths=None):
    """Diagnose several datasets [(data_dir, out)], their runs batched together (and shared where the datasets
    share the model's inputs). Runs go under ``runs`` (default: the first ``out``). ``seeds``: the base ensemble's
    packing seeds (default: 1 to FIRST_PACKINGS, then as many as the data need, at most ``most_packings``);
    ``probe_seeds`` must be among them. ``simulator``: see the module doc (default YadeSimulator);
    ``catalogue``: {name: effects.Candidate} (default: the plugin's); ``reports``: the comparison report of
    each version (needs the YADE simulator's runs); ``intervals``: an interval calibration's path, "default" (the
    bundled one of the preset, applied to data of its design) or None / "none" (the likelihood's own); ``truths``:
    for hidden data of known strength, [(effect, strength)] per case, whose summaries then hold the coverage scores
    of that effect's fit (statistics.coverage_scores, None for ∞: an interval calibration's input). Returns the
    summaries."""
    t0 = time.time()
    fixed = seeds is not None
    seeds = list(seeds) if fixed else list(range(1, max(FIRST_PACKINGS, max(probe_seeds)) + 1))
    require("seeds", seeds, len(seeds) >= 3, "at least 3 base packings (the packing scatter needs them)")
    require("probe_seeds", list(probe_seeds), len(probe_seeds) >= 2 and set(probe_seeds) <= set(seeds),
            f"at least 2, among the base seeds {seeds}")
    cases = [Case(d, o, preset, seeds) for d, o in cases]
    require("truths", truths, truths is None or len(truths) == len(cases), "one (effect, strength) per dataset")
    for c in cases:
        c.packing_rule = len(seeds) if fixed else f"{len(seeds)}, then as the data ask, at most {most_packings}"
    calibration, where = interval_calibration(intervals, preset)
    for c in cases:
        _calibrate(c, calibration, where)
    runs = cases[0].out if runs is None else Path(runs).resolve()
    simulator = simulator or YadeSimulator(runs, workers, scheduler, progress)
    catalogue = probes(catalogue if catalogue is not None else effects.catalogue_via_yade(), probe_points)
    names = sorted(candidates or catalogue)
    if dry_run:  # the first batch: what follows depends on what it finds
        return simulator.plan(_first_batch(cases, probe_seeds, names, catalogue))
    with results.exclusive([runs] + [c.out for c in cases], "extrudem diagnose"):
        done = Runs(simulator)
        _diagnose(cases, done, probe_seeds, names, catalogue, tolerance, refine, None if fixed else most_packings)
        where = (workers, scheduler) if reports else None
        summaries = [_finish(c, catalogue, runs, where, progress, tolerance, time.time() - t0, len(done.store))
                     for c in cases]
        for c, s, (effect, x) in zip(cases, summaries, truths or ()):
            s["coverage_scores"] = [None if math.isinf(v) else float(v)
                                    for v in statistics.coverage_scores(c.likelihood, c.responses[effect], x)]
        return summaries


def _first_batch(cases, probe_seeds, names, catalogue):
    """[(case, model)]: the base model at every packing seed, and every candidate's probes on the probe seeds."""
    return [(c, m) for c in cases for m in [c.model(x) for x in c.seeds] +
            [c.model(s, catalogue[n].spec(n, x)) for n in names for x in catalogue[n].strengths for s in probe_seeds]]


def _statistics(c, done, probe_seeds, names, catalogue, tolerance):
    """The case's ensemble, likelihood, responses and ranking from the runs so far."""
    base = {s: done.get(c, c.model(s)) for s in c.seeds}
    probed = {n: {x: {s: done.get(c, c.model(s, catalogue[n].spec(n, x))) for s in probe_seeds}
                  for x in c.probes[n]} for n in names}
    every = list(base.values()) + [p for n in probed.values() for x in n.values() for p in x.values()]
    c.keep = np.all(np.isfinite(every), axis=0)
    c.obs = [o for o, k in zip(c.used, c.keep) if k]
    base = {s: p[c.keep] for s, p in base.items()}
    Y = np.array([base[s] for s in c.seeds])
    c.p0 = Y.mean(axis=0)
    groups = [statistics.group(o) for o in c.obs]
    c.scatter = ensemble.estimate_scatter(Y, groups, [statistics.quantity(o) for o in c.obs])
    c.groups_scatter = statistics.seed_scatter(c.obs, list(Y))
    c.sigma_meas = misfit.measurement_sigma(c.obs, tolerance)
    c.likelihood = ensemble.Likelihood(misfit.Measured(c.obs), c.sigma_meas, c.p0, c.scatter, deviations=Y - c.p0)
    c.sigma = c.likelihood.sigma()
    c.r0 = misfit.residuals(c.obs, c.p0)
    c.findings = statistics.structure(c.obs, c.r0 / c.sigma, {m: x.fineness_modulus for m, x in c.mixes.items()})
    c.responses = {n: ensemble.Response.from_runs(n, base, {x: {s: p[c.keep] for s, p in by_seed.items()}
                                                            for x, by_seed in probed[n].items()}, groups)
                   for n in names}
    c.ranking = statistics.rank(c.likelihood, [c.responses[n] for n in names], calibration=c.calibration)


def _diagnose(cases, done, probe_seeds, names, catalogue, tolerance, refine, most_packings):
    for c in cases:
        c.probes = {n: dict.fromkeys(catalogue[n].strengths) for n in names}
        c.probe_seeds = tuple(probe_seeds)
        c.refine = refine
    done(_first_batch(cases, probe_seeds, names, catalogue))
    for c in cases:
        _statistics(c, done, probe_seeds, names, catalogue, tolerance)
    if most_packings:  # as many base packings as the data's uncertainty asks for (one more batch)
        for c in cases:
            c.packings_needed, c.packing_share = ensemble.packings_needed(c.sigma_meas, c.scatter, c.p0,
                                                                          most=most_packings)
            c.seeds = list(range(1, max(len(c.seeds), c.packings_needed) + 1))
        if done([(c, c.model(s)) for c in cases for s in c.seeds]):
            for c in cases:
                _statistics(c, done, probe_seeds, names, catalogue, tolerance)
    for level in range(1, refine + 1):  # probes where the data point, on a grid halved each round
        asked = []
        for c in cases:
            for f in [f for f in c.ranking.singles if f.p_value() < CONTENDER_P][:CONTENDERS]:
                n = f.effects[0]
                u = catalogue[n].coordinate
                for x in catalogue[n].refined(f.strengths[0], level):
                    if all(abs(u(x) - u(y)) > SAME_PROBE for y in c.probes[n]):
                        c.probes[n][x] = None
                        asked += [(c, c.model(s, catalogue[n].spec(n, x))) for s in probe_seeds]
        if not done(asked):
            break
        for c in {id(c): c for c, _ in asked}.values():
            _statistics(c, done, probe_seeds, names, catalogue, tolerance)
    for c in cases:
        r = c.ranking
        if len(r.claimed) == 2:  # the pair run together, on the probe packings: its own prediction for the ledger
            spec = {e: {catalogue[e].attribute: _round(x)} for e, x in zip(r.claimed, r.strengths)}
            done([(c, c.model(s, spec)) for s in probe_seeds])
            diff = np.mean([done.get(c, c.model(s, spec))[c.keep] - done.get(c, c.model(s))[c.keep]
                            for s in probe_seeds], axis=0)
            c.confirmed = (c.model(spec=spec), c.p0 + diff)
        elif r.claimed:
            e, x = r.claimed[0], r.strengths[0]
            c.confirmed = (c.model(spec={e: {catalogue[e].attribute: _round(x)}}), c.p0 + c.responses[e](x)[0])
    return cases


def settings(c):
    """The diagnosis's settings an interval calibration records and compares (coverage.IntervalCalibration.unlike)."""
    return {"refine": c.refine, "packings": c.packing_rule, "probe_seeds": list(c.probe_seeds)}


def _finish(c, catalogue, runs, where, progress, tolerance, seconds, run_count):
    """Ledger, comparison reports, diagnosis.html and diagnosis.json of one case."""
    r = c.ranking
    versions = [("base", c.model(), c.p0)]
    if c.confirmed:
        versions.append(("+ " + " + ".join(r.claimed), *c.confirmed))
    ledger_path = c.out / "ledger.csv"
    c.out.mkdir(parents=True, exist_ok=True)

    def predictor(p):
        at = {id(o): v for o, v in zip(c.obs, p)}
        return lambda o: (at[id(o)], "")
    sigma = {pipeline.observation_key(o): float(s) for o, s in zip(c.obs, c.sigma)}
    errors = [pipeline.record_version(ledger_path, c.obs, predictor(p), m, c.data_dir, tolerance, sigma, label)
              for label, m, p in versions]
    reports = {}
    for label, m, _ in ([] if where is None else versions):  # each a page of one packing (the first seed)
        folder = c.out / ("compare-base" if label == "base" else "compare-" + m.tag)
        pipeline.compare(c.data_dir, m, folder, workers=where[0], progress=progress, tolerance=tolerance, runs=runs,
                         scheduler=where[1])
        reports[label] = str(folder / "report.html")
    if c.calibration is not None:
        unlike = c.calibration.unlike(settings(c))
        if unlike:
            c.calibration_note += f" (calibrated with other settings: {unlike}; its coverage here is not measured)"
    fit = (r.pairs[0] if len(r.claimed) == 2 else next(f for f in r.singles if f.effects == r.claimed)) \
        if r.claimed else None
    n, k = len(c.obs), len(r.claimed)
    reach = statistics.reach(c.likelihood, list(c.responses.values()))
    summary = {
        "dataset": str(c.data_dir), "preset": c.preset, "seeds": list(c.seeds),
        "probe_seeds": list(c.probe_seeds), "settings": settings(c),
        "packings_needed": getattr(c, "packings_needed", None), "packing_share": getattr(c, "packing_share", None),
        "observations": n, "seed_scatter": c.groups_scatter,
        "sigma": [[list(k), s] for k, s in sigma.items()],
        "common_scatter": {statistics.quantity(c.obs[run.index[list(run.factor).index(q)]]):  # relative, rms over readings
                           math.sqrt(float(np.mean(run.loading[run.factor == q] ** 2)) * run.common[q, q])
                           for run in c.scatter.runs for q in range(len(run.common))},
        "failing": [_row(o, p, s) for o, p, res, s in zip(c.obs, c.p0, c.r0, c.sigma) if abs(res) > s],
        "findings": [f.__dict__ for f in c.findings],
        "candidates": [_fit_row(f) for f in r.singles], "pairs": [_fit_row(f) for f in r.pairs],
        "claimed": list(r.claimed), "strengths": [_round(x) for x in r.strengths],
        "strength_attributes": [catalogue[e].attribute for e in r.claimed], "indistinct": r.indistinct,
        "unseparated": r.unseparated, "verdict": r.verdict, "intervals": c.calibration_note,
        "probes": {e: sorted(x) for e, x in c.probes.items()},
        "reach": [{"effect": f.effect, "negative": None if f.negative != f.negative else f.negative,
                   "positive": None if f.positive != f.positive else f.positive, "span": list(f.span),
                   "text": f.text()} for f in reach],
        "chi2_before": r.singles[0].baseline_chi2 if r.singles else None,
        "chi2_after": fit.chi2 if fit else None,
        "chi2_band_95": [float(stats.chi2.ppf(0.025, n - k)), float(stats.chi2.ppf(0.975, n - k))],
        "versions": [{"version": label, "effects": m.effects_text, **err} for (label, m, _), err in zip(versions, errors)],
        "reports": reports, "runs": run_count, "seconds": round(seconds, 1)}
    _page(c.out, summary, ledger_path)
    write_json(c.out / "diagnosis.json", summary)
    return summary


def _row(o, p, s):
    return {"experiment": o.experiment, "mix": o.mix, "nozzle_mm": None if math.isnan(o.nozzle) else round(o.nozzle * 1e3, 1),
            "time_s": None if math.isnan(o.time) else o.time, "measured": o.value, "predicted": float(p),
            "sigma": float(s)}


def _fit_row(f):
    return {"effects": list(f.effects), "strengths": list(f.strengths), "interval": list(f.interval),
            "interval95": list(f.interval95), "span": list(f.span), "deviance": f.deviance,
            "delta_deviance": f.delta_deviance, "chi2": f.chi2, "p_value": f.p_value(), "bic": f.bic, "aic": f.aic,
            "reduced_chi2": f.reduced_chi2, "inflation": f.inflation,
            "reference_dof": f.reference_dof if math.isfinite(f.reference_dof) else None}


PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>extrudem: diagnosis</title>
<script>window.__errors = []; window.addEventListener("error", e => window.__errors.push(String(e.message || e)));</script>
<style>body{{font-family:sans-serif;margin:1.5em;max-width:1100px}} table{{border-collapse:collapse;font-size:12px}}
td,th{{border:1px solid #bbb;padding:2px 6px}} .verdict{{font-size:15px;background:#eef;padding:.6em}}
img{{max-width:100%;border:1px solid #ddd}}</style></head>
<body data-status="loading">
<h1>extrudem: which effect is missing?</h1>
<p class="verdict">{verdict}</p><p id="status"></p>
<h2>Where the model fails</h2><p>{n} observations with uncertainties (measurement ⊕ packing scatter
{scatter}); residual = model − measurement. {nfail} fail beyond their uncertainty:</p>{failing}
<h2>Structure of the residuals</h2><ul>{findings}</ul>
<p>Piston speed: the measurement format holds no piston speed, so every extrusion is compared at the model's
one speed and no trend with speed is tested.</p>
<h2>Candidates</h2><p>One effect each, fitted on its response (probes on the base's packings, their paired
differences and their uncertainty); ranked by BIC = deviance + k ln N.
Claimed only when the likelihood-ratio p-value is below {alpha}/number of candidates.</p>{candidates}
<p>Intervals: {intervals}.</p>
<h2>What these data can show</h2><p>Per candidate, the weakest strength these data would claim: the data a
specimen of the model's mean with that effect would give, at these uncertainties, without noise (about half of real
datasets at that strength are claimed, more above it). An effect weaker than this is missed by the design of the
measurements, not by the fit: more or other measurements are what lowers it.</p><ul>{reach}</ul>
<h2>Pairs</h2>{pairs}
<h2>Probes and ledger</h2><p>Base packings {seeds}; every probe on packings {probe_seeds}.</p>{probes}<img src="ledger.png" alt="error against model version">{versions}
<p>Comparison reports: {reports}</p><p>{seconds} s.</p>
<script>window.addEventListener("load", () => {{
  const broken = [...document.images].filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.getAttribute("src"));
  const status = window.__errors.length ? "script-error: " + window.__errors.join("; ")
               : broken.length ? "missing-plot: " + broken.join(", ") : "ok";
  document.body.dataset.status = status;
  document.getElementById("status").textContent = status === "ok" ? "" : "This page is broken: " + status;
}});</script></body></html>
"""


def _table(rows, columns):
    if not rows:
        return "<p>none</p>"

    def cell(v):
        if isinstance(v, float):
            return f"{v:.4g}"
        if isinstance(v, list):
            return ", ".join(cell(x) for x in v)
        return html.escape(str(v))
    head = "".join(f"<th>{c}</th>" for c in columns)
    body = "".join("<tr>" + "".join(f"<td>{cell(r.get(c))}</td>" for c in columns) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _page(out, s, ledger_path):
    tmp = Path(tempfile.mkdtemp(dir=out, prefix=".diagnosis-"))
    try:
        ledger.plot(ledger_path, tmp / "ledger.png")
        fit_cols = ["effects", "strengths", "interval", "interval95", "span", "delta_deviance", "chi2", "p_value", "bic"]
        page = PAGE.format(
            verdict=html.escape(s["verdict"]), n=s["observations"], nfail=len(s["failing"]),
            scatter=", ".join(f"{k} {v:.1%}" for k, v in s["seed_scatter"].items()),
            failing=_table(s["failing"], ["experiment", "mix", "nozzle_mm", "time_s", "measured", "predicted", "sigma"]),
            findings="".join(f"<li>{html.escape(f['text'][0].upper() + f['text'][1:])}.</li>" for f in s["findings"]),
            alpha=statistics.ALPHA, intervals=html.escape(s["intervals"]),
            reach="".join(f"<li>{html.escape(f['text'])}</li>" for f in s["reach"]), candidates=_table(s["candidates"], fit_cols), pairs=_table(s["pairs"], fit_cols),
            seeds=", ".join(map(str, s["seeds"])), probe_seeds=", ".join(map(str, s["probe_seeds"])),
            probes=_table([{"effect": e, "strengths": x} for e, x in s["probes"].items()], ["effect", "strengths"]),
            versions=_table(s["versions"], ["version", "effects", "chi2", "reduced_chi2", "mean_relative_error", "failing"]),
            reports=" · ".join(f'<a href="{html.escape(str(Path(p).relative_to(out)))}">{html.escape(k)}</a>'
                               for k, p in s["reports"].items()), seconds=s["seconds"])
        (tmp / "diagnosis.html").write_text(page)
        for item in sorted(tmp.iterdir(), key=lambda p: p.name == "diagnosis.html"):
            item.replace(out / item.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out / "diagnosis.html"
