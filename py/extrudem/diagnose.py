"""``extrudem diagnose``: where the model fails, which catalogue effect is missing, and the comparison
rerun with it (the statistics are in extrudem.diagnosis).

The diagnosis asks a *simulator* for predictions: a callable taking [(case, model version)] and returning,
for each, the predictions (an array over the case's observations in use, nan where a run gives none). The
default, :class:`YadeSimulator`, runs the campaigns (extrudem.study) under ``<runs>/runs``; a test can hand
in any function of the model version, and so test the diagnosis without YADE. The candidates come as a
catalogue {name: effects.Candidate} (name, strength attribute, default, physical range): by default the
plugin's classes, read through a YADE subprocess.

Runs (``runs`` defaults to ``out``), shared by every dataset diagnosed with the same ``runs`` folder:

1. the baseline at the packing seed, and at two more seeds for the packing scatter;
2. two signature runs per catalogue effect on the baseline's packing, at its class's default strength and at
   twice it (or the upper end of its physical range, if lower); the fit spans up to the larger;
3. confirmation: the claimed effect(s) at the fitted strength(s), on the same packing. For one effect
   the confirmed run joins its signature and the fit is redone, up to ``refine`` times, until the
   strength moves by less than 5 %.

Then the comparison reports of the baseline and of the model with the claimed effects, the ledger of
the two versions with their error plot, and ``diagnosis.html`` / ``diagnosis.json``.
"""
import html
import math
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import diagnosis, effects, ledger, mix, pipeline, results, study
from .results import write_json

REFINE_TOLERANCE = 0.05


@dataclass
class Probe:
    """How an effect is probed: its strength attribute, the strengths of its signature runs, and the largest
    strength fitted. Responses are far from linear at `test` (rolling resistance and thixotropy saturate;
    Herschel-Bulkley moves the M3 slump by 0 % at n-1 = 0.3 and by -42 % at 0.45-1.0), so two runs bracket
    the range fitted and the signature is interpolated there, not extrapolated (measured: wall-slip 400 Pa
    fitted at 411 Pa from runs at 250 and 500 Pa, at 295 Pa from runs at 125 and 250 Pa)."""
    attribute: str
    strengths: tuple
    limit: float
    high: float = math.inf  # the strength's physical range ends here: no probe beyond it

    def spec(self, name, value):
        return {name: {self.attribute: value}}


def probes(catalogue):
    """{effect: Probe} of a catalogue {name: effects.Candidate}: runs at the class's default strength and at
    twice it, or at the upper end of its physical range when that is lower; the fit up to the larger."""
    out = {}
    for name, c in catalogue.items():
        upper = min(2 * c.default, c.high)
        out[name] = Probe(c.attribute, (c.default, upper) if upper > c.default else (c.default,), max(upper, c.default),
                          c.high)
    return out


def _round(x):
    return float(f"{x:.3g}")


def _predict(used, model, runs):
    p = study.predictor(study.load(used, model, runs))
    return np.array([np.nan if v is None else v for v in (p(o)[0] for o in used)], float)


class YadeSimulator:
    """The model run in YADE: one campaign per batch (extrudem.study.run_sets) under ``runs``, on ``workers``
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
    """One dataset under diagnosis: its data, the statistics, the confirmation so far."""

    def __init__(self, data_dir, out, preset, seed):
        self.data_dir, self.out = Path(data_dir).resolve(), Path(out).resolve()
        self.observations, self.reference, self.mixes = pipeline.load(self.data_dir)
        self.inputs = mix.inputs_digest(self.data_dir)
        self.used = diagnosis.usable(self.observations)
        self.preset, self.seed = preset, seed
        self.history, self.confirmed, self.pending = [], None, None

    def model(self, seed=None, spec=None):
        return study.Model(self.preset, self.seed if seed is None else seed, spec or {}, nozzles=(), inputs=self.inputs)



def diagnose(data_dir, preset, out, **options):
    """Diagnose ``data_dir`` at ``preset``; returns the summary dict also written to ``out``/diagnosis.json."""
    summaries = diagnose_many([(data_dir, out)], preset, **options)
    return summaries if options.get("dry_run") else summaries[0]


def diagnose_many(cases, preset, seed=1, scatter_seeds=(3, 4), workers=2, progress=print, tolerance=0.1, refine=2,
                  candidates=None, runs=None, scheduler=None, dry_run=False, simulator=None, catalogue=None,
                  reports=True, extend=0):
    """Diagnose several datasets [(data_dir, out)], their runs batched together (and shared where the datasets
    share the model's inputs). Runs go under ``runs`` (default: the first ``out``). ``simulator``: see the
    module doc (default YadeSimulator); ``catalogue``: {name: effects.Candidate} (default: the plugin's);
    ``reports``: the comparison report of each version (needs the YADE simulator's runs); ``extend``: rounds of
    probes past the largest one, for every candidate whose fit sits at its signature's end, each at twice that
    end (at most the range's end) — 0 keeps the two probes (the default until it is measured on YADE's held-out
    cases, issue 14). Returns the summaries."""
    t0 = time.time()
    cases = [Case(d, o, preset, seed) for d, o in cases]
    runs = cases[0].out if runs is None else Path(runs).resolve()
    simulator = simulator or YadeSimulator(runs, workers, scheduler, progress)
    catalogue = probes(catalogue if catalogue is not None else effects.catalogue_via_yade())
    if dry_run:  # the first batch: what follows depends on what it finds
        return simulator.plan(_first_batch(cases, scatter_seeds, candidates, catalogue))
    with results.exclusive([runs] + [c.out for c in cases], "extrudem diagnose"):
        found = _diagnose(cases, simulator, seed, scatter_seeds, refine, candidates, catalogue, tolerance, extend)
        where = (workers, scheduler) if reports else None
        return [_finish(c, catalogue, runs, scatter_seeds, where, progress, tolerance, time.time() - t0)
                for c in found]


def _first_batch(cases, scatter_seeds, candidates, catalogue):
    """[(case, model)]: the base model at every packing seed, and every candidate's probes."""
    probed = [(n, x) for n in sorted(candidates or catalogue) for x in catalogue[n].strengths]
    return [(c, m) for c in cases for m in [c.model()] + [c.model(x) for x in scatter_seeds] +
            [c.model(spec=catalogue[n].spec(n, x)) for n, x in probed]]


def _diagnose(cases, simulate, seed, scatter_seeds, refine, candidates, catalogue, tolerance, extend=0):
    """The statistics of every case on the simulator's predictions; returns the cases, fitted and confirmed."""
    names = sorted(candidates or catalogue)
    first = _first_batch(cases, scatter_seeds, candidates, catalogue)
    predicted = {(id(c), m.seed, m.effects_text): p for (c, m), p in zip(first, simulate(first))}

    def prediction(c, m):
        return predicted[id(c), m.seed, m.effects_text]
    for c in cases:
        c.out.mkdir(parents=True, exist_ok=True)
        seeds = [prediction(c, c.model(x)) for x in [seed, *scatter_seeds]]
        c.keep = np.all(np.isfinite(seeds), axis=0)
        c.used = [o for o, k in zip(c.used, c.keep) if k]
        seeds = [p[c.keep] for p in seeds]
        c.p0 = seeds[0]
        c.scatter = diagnosis.seed_scatter(c.used, seeds)
        s_seed = diagnosis.scatter_sigma(c.used, c.p0, c.scatter)
        c.sigma = np.sqrt(diagnosis.measurement_sigma(c.used, tolerance) ** 2 + 2 * s_seed ** 2)
        c.r0 = diagnosis.residuals(c.used, c.p0)
        c.findings = diagnosis.structure(c.used, c.r0 / c.sigma, {m: x.fineness_modulus for m, x in c.mixes.items()})
        c.signatures = {n: diagnosis.Signature(n, list(catalogue[n].strengths), [
            prediction(c, c.model(spec=catalogue[n].spec(n, x)))[c.keep] - c.p0 for x in catalogue[n].strengths],
            catalogue[n].limit) for n in names}
        c.ranking = diagnosis.rank(c.used, c.p0, c.sigma, list(c.signatures.values()))
    _extend(cases, simulate, catalogue, extend)
    for c in cases:
        if c.ranking.claimed:
            c.pending = [_round(x) for x in c.ranking.strengths]

    # confirmation rounds: every pending case's run in one batch, then each refits
    for step in range(refine + 1):
        todo = [c for c in cases if c.pending]
        if not todo:
            break
        pairs = [(c, c.model(spec={e: {catalogue[e].attribute: x} for e, x in zip(c.ranking.claimed, c.pending)}))
                 for c in todo]
        for (c, model), p in zip(pairs, simulate(pairs)):  # predicted over c.used as it now stands
            c.history.append({"strengths": list(c.pending), "chi2": diagnosis.chi2(c.used, p, c.sigma)})
            c.confirmed, done = (model, p), c.pending
            c.pending = None
            if len(c.ranking.claimed) == 1 and step < refine:
                e = c.ranking.claimed[0]
                c.signatures[e] = c.signatures[e].with_point(done[0], p - c.p0)
                new = _round(diagnosis.fit_one(c.used, c.p0, c.sigma, c.signatures[e]).strengths[0])
                if abs(new - done[0]) > REFINE_TOLERANCE * max(abs(done[0]), 1e-12):
                    c.pending = [new]
    return cases


def _extend(cases, simulate, catalogue, rounds):
    """Probes past the signatures' ends (diagnose_many's ``extend``): one batch per round, then each case reranks."""
    for _ in range(rounds):
        pairs, where = [], []
        for c in cases:
            for f in c.ranking.singles:
                name = f.effects[0]
                sig, end = c.signatures[name], catalogue[name].high
                if f.strengths[0] >= 0.99 * sig.limit and sig.limit < end:
                    x = _round(min(2 * sig.limit, end))
                    pairs.append((c, c.model(spec=catalogue[name].spec(name, x))))
                    where.append((c, name, x))
        if not pairs:
            return
        for (c, name, x), p in zip(where, simulate(pairs)):
            sig = c.signatures[name]
            c.signatures[name] = diagnosis.Signature(name, np.append(sig.strengths, x), np.vstack([sig.deltas, p - c.p0]), x)
        for c in {id(c): c for c, _, _ in where}.values():
            c.ranking = diagnosis.rank(c.used, c.p0, c.sigma, list(c.signatures.values()))


def _finish(c, catalogue, runs, scatter_seeds, where, progress, tolerance, seconds):
    """Ledger, comparison reports, diagnosis.html and diagnosis.json of one case."""
    versions = [("base", c.model(), c.p0)]
    if c.confirmed:
        versions.append(("+ " + " + ".join(c.ranking.claimed), *c.confirmed))
    ledger_path = c.out / "ledger.csv"

    def predictor(p):
        at = {id(o): v for o, v in zip(c.used, p)}
        return lambda o: (at[id(o)], "")
    errors = [pipeline.record_version(ledger_path, c.used, predictor(p), m, c.data_dir, tolerance, c.scatter, label)
              for label, m, p in versions]
    reports = {}
    for label, m, _ in ([] if where is None else versions):
        folder = c.out / ("compare-base" if label == "base" else "compare-" + m.tag)
        pipeline.compare(c.data_dir, m, folder, workers=where[0], progress=progress, tolerance=tolerance, runs=runs,
                         scheduler=where[1])
        reports[label] = str(folder / "report.html")
    r = c.ranking
    verdict = r.verdict
    final = c.history[-1]["strengths"] if c.history else []
    if final and list(final) != [_round(x) for x in r.strengths]:
        verdict += " Refined on its confirmation runs: " + ", ".join(
            f"{e} at {x:.3g}" for e, x in zip(r.claimed, final)) + "."
    summary = {
        "dataset": str(c.data_dir), "preset": c.preset, "seed": c.seed, "scatter_seeds": list(scatter_seeds),
        "observations": len(c.used), "seed_scatter": c.scatter,
        "failing": [_row(o, p, s) for o, p, res, s in zip(c.used, c.p0, c.r0, c.sigma) if abs(res) > s],
        "findings": [f.__dict__ for f in c.findings],
        "candidates": [_fit_row(f) for f in r.singles], "pairs": [_fit_row(f) for f in r.pairs],
        "claimed": list(r.claimed), "strengths": final,
        "strength_attributes": [catalogue[e].attribute for e in r.claimed], "indistinct": r.indistinct,
        "unseparated": r.unseparated,
        "verdict": verdict, "confirmations": c.history,
        "versions": [{"version": label, "effects": m.effects_text, **err} for (label, m, _), err in zip(versions, errors)],
        "reports": reports, "seconds": round(seconds, 1)}
    _page(c.out, summary, ledger_path)
    write_json(c.out / "diagnosis.json", summary)
    return summary


def _row(o, p, s):
    return {"experiment": o.experiment, "mix": o.mix, "nozzle_mm": None if math.isnan(o.nozzle) else round(o.nozzle * 1e3, 1),
            "time_s": None if math.isnan(o.time) else o.time, "measured": o.value, "predicted": float(p),
            "sigma": float(s)}


def _fit_row(f):
    return {"effects": list(f.effects), "strengths": list(f.strengths), "interval": list(f.interval), "interval95": list(f.interval95),
            "chi2": f.chi2, "delta_chi2": f.delta_chi2, "p_value": f.p_value(), "bic": f.bic, "aic": f.aic,
            "reduced_chi2": f.reduced_chi2}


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
<h2>Candidates</h2><p>One effect each, fitted on its signature (runs on the baseline's packing); ranked by BIC.
Claimed only when the likelihood-ratio p-value is below {alpha}/number of candidates.</p>{candidates}
<h2>Pairs</h2>{pairs}
<h2>Confirmation and ledger</h2>{confirmations}<img src="ledger.png" alt="error against model version">{versions}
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
        fit_cols = ["effects", "strengths", "interval", "interval95", "chi2", "delta_chi2", "p_value", "bic", "reduced_chi2"]
        page = PAGE.format(
            verdict=html.escape(s["verdict"]), n=s["observations"], nfail=len(s["failing"]),
            scatter=", ".join(f"{k} {v:.1%}" for k, v in s["seed_scatter"].items()),
            failing=_table(s["failing"], ["experiment", "mix", "nozzle_mm", "time_s", "measured", "predicted", "sigma"]),
            findings="".join(f"<li>{html.escape(f['text'][0].upper() + f['text'][1:])}.</li>" for f in s["findings"]),
            alpha=diagnosis.ALPHA, candidates=_table(s["candidates"], fit_cols), pairs=_table(s["pairs"], fit_cols),
            confirmations=_table(s["confirmations"], ["strengths", "chi2"]),
            versions=_table(s["versions"], ["version", "effects", "chi2", "reduced_chi2", "mean_relative_error", "failing"]),
            reports=" · ".join(f'<a href="{html.escape(str(Path(p).relative_to(out)))}">{html.escape(k)}</a>'
                               for k, p in s["reports"].items()), seconds=s["seconds"])
        (tmp / "diagnosis.html").write_text(page)
        for item in sorted(tmp.iterdir(), key=lambda p: p.name == "diagnosis.html"):
            item.replace(out / item.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out / "diagnosis.html"
