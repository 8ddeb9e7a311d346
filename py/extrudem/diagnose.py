"""``extrudem diagnose``: where the model fails, which catalogue effect is missing, and the comparison
rerun with it (the statistics are in extrudem.diagnosis).

Runs, all under ``<runs>/runs`` (``runs`` defaults to ``out``) and shared by every dataset diagnosed with
the same ``runs`` folder:

1. the baseline at the packing seed, and at a second seed for the packing scatter;
2. one signature run per catalogue effect, at its class's default strength, on the baseline's packing;
3. confirmation: the claimed effect(s) at the fitted strength(s), on the same packing. For one effect
   the confirmed run joins its signature and the fit is redone, up to ``refine`` times, until the
   strength moves by less than 5 %.

Then the comparison reports of the baseline and of the model with the claimed effects, the ledger of
the two versions with their error plot, and ``diagnosis.html`` / ``diagnosis.json``.
"""
import html
import math
import re
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from . import diagnosis, effects, ledger, pipeline, study
from .results import write_json

REFINE_TOLERANCE = 0.05


def probes():
    """{effect: (strength attribute, the class's default strength, largest strength to fit)}: the fit goes to
    twice the default, or to the upper end of the range the attribute's docstring states ("in [a, b]")."""
    import yade
    out = {}
    for name, (cls, attr, doc) in effects.catalogue().items():
        default = float(getattr(getattr(yade, cls)(), attr))
        stated = re.search(r"in \[\s*([-+0-9.e]+)\s*,\s*([-+0-9.e]+)\s*\]", doc)
        out[name] = (attr, default, min(2 * default, float(stated.group(2))) if stated else 2 * default)
    return out


def _round(x):
    return float(f"{x:.3g}")


def _predict(used, model, runs):
    p = study.predictor(study.load(used, model, runs))
    return np.array([np.nan if v is None else v for v in (p(o)[0] for o in used)], float)


def diagnose(data_dir, preset, out, seed=1, scatter_seed=3, workers=2, progress=print, tolerance=0.1, refine=2,
             candidates=None, runs=None):
    """Diagnose ``data_dir`` at ``preset``; returns the summary dict also written to diagnosis.json. Runs go
    under ``runs`` (default ``out``): datasets of the same design diagnosed with one ``runs`` share them."""
    t0 = time.time()
    out = Path(out).resolve()
    runs = out if runs is None else Path(runs).resolve()
    out.mkdir(parents=True, exist_ok=True)
    data_dir = Path(data_dir).resolve()
    observations, reference, mixes = pipeline.load(data_dir)
    used = diagnosis.usable(observations)
    catalogue = probes()
    names = sorted(candidates or catalogue)
    base = study.Model(preset, seed, {}, nozzles=())
    other = study.Model(preset, scatter_seed, {}, nozzles=())
    probe = {n: study.Model(preset, seed, {n: {catalogue[n][0]: catalogue[n][1]}}, nozzles=()) for n in names}
    study.run_many(observations, [base, other, *probe.values()], runs, data_dir, workers, progress)

    p0, p1 = _predict(used, base, runs), _predict(used, other, runs)
    keep = np.isfinite(p0) & np.isfinite(p1)
    used = [o for o, k in zip(used, keep) if k]
    p0, p1 = p0[keep], p1[keep]
    scatter = diagnosis.seed_scatter(used, p0, p1)
    s_meas = diagnosis.measurement_sigma(used, tolerance)
    s_seed = np.array([scatter[o.experiment] * abs(p) for o, p in zip(used, p0)])
    sigma = np.sqrt(s_meas ** 2 + 2 * s_seed ** 2)
    r0 = diagnosis.residuals(used, p0)
    fineness = {m: x.fineness_modulus for m, x in mixes.items()}
    findings = diagnosis.structure(used, r0 / sigma, fineness)
    signatures = {n: diagnosis.Signature(n, [catalogue[n][1]], [_predict(used, probe[n], runs)[keep] - p0],
                                         catalogue[n][2]) for n in names}
    ranking = diagnosis.rank(used, p0, sigma, list(signatures.values()))

    confirmed = None
    history = []
    if ranking.claimed:
        strengths = [_round(s) for s in ranking.strengths]
        for step in range(refine + 1):
            spec = {e: {catalogue[e][0]: s} for e, s in zip(ranking.claimed, strengths)}
            model = study.Model(preset, seed, spec, nozzles=())
            study.run(observations, model, runs, data_dir, workers, progress)
            p = _predict(used, model, runs)[keep]
            history.append({"strengths": list(strengths), "chi2": diagnosis.chi2(used, p, sigma)})
            confirmed = (model, p)
            if len(ranking.claimed) > 1 or step == refine:
                break
            e = ranking.claimed[0]
            signatures[e] = signatures[e].with_point(strengths[0], p - p0)
            new = _round(diagnosis.fit_one(used, p0, sigma, signatures[e]).strengths[0])
            if abs(new - strengths[0]) <= REFINE_TOLERANCE * max(abs(strengths[0]), 1e-12):
                break
            strengths = [new]

    versions = [("base", base, p0)] + ([("+ " + " + ".join(ranking.claimed), *confirmed)] if confirmed else [])
    errors = [_errors(used, p, sigma, len(m.effects)) for _, m, p in versions]
    ledger_path = out / "ledger.csv"
    for (label, m, _), err in zip(versions, errors):
        ledger.record(ledger_path, label, m.effects_text, preset, seed, len(used), err["chi2"], err["reduced_chi2"],
                      err["mean_relative_error"], err["failing"], data_dir)
    reports = {}
    for label, m, _ in versions:
        folder = out / ("compare-base" if label == "base" else "compare-" + m.tag)
        pipeline.compare(data_dir, m, folder, workers=workers, progress=progress, tolerance=tolerance, runs=runs)
        reports[label] = str(folder / "report.html")

    summary = {
        "dataset": str(data_dir), "preset": preset, "seed": seed, "scatter_seed": scatter_seed,
        "observations": len(used), "seed_scatter": scatter,
        "failing": [_row(o, p, s) for o, p, r, s in zip(used, p0, r0, sigma) if abs(r) > s],
        "findings": [f.__dict__ for f in findings],
        "candidates": [_fit_row(f) for f in ranking.singles], "pairs": [_fit_row(f) for f in ranking.pairs],
        "claimed": list(ranking.claimed), "strengths": history[-1]["strengths"] if history else [],
        "strength_attributes": [catalogue[e][0] for e in ranking.claimed], "indistinct": ranking.indistinct,
        "verdict": ranking.verdict, "confirmations": history,
        "versions": [{"version": label, "effects": m.effects_text, **err} for (label, m, _), err in zip(versions, errors)],
        "reports": reports, "seconds": round(time.time() - t0, 1)}
    _page(out, summary, ledger_path)
    write_json(out / "diagnosis.json", summary)
    return summary


def _errors(used, predicted, sigma, k):
    r = diagnosis.residuals(used, predicted)
    rel = np.abs(r) / np.abs([o.value for o in used])
    c = float(np.sum((r / sigma) ** 2))
    return {"chi2": c, "reduced_chi2": c / max(len(used) - k, 1), "mean_relative_error": float(np.mean(rel)),
            "failing": int(np.sum(np.abs(r) > sigma))}


def _row(o, p, s):
    return {"experiment": o.experiment, "mix": o.mix, "nozzle_mm": None if math.isnan(o.nozzle) else round(o.nozzle * 1e3, 1),
            "time_s": None if math.isnan(o.time) else o.time, "measured": o.value, "predicted": float(p),
            "sigma": float(s)}


def _fit_row(f):
    return {"effects": list(f.effects), "strengths": list(f.strengths), "chi2": f.chi2, "delta_chi2": f.delta_chi2,
            "p_value": f.p_value(), "bic": f.bic, "aic": f.aic, "reduced_chi2": f.reduced_chi2}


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
        fit_cols = ["effects", "strengths", "chi2", "delta_chi2", "p_value", "bic", "reduced_chi2"]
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
