"""The comparison report: an HTML page with plots, the failing observations highlighted, our errors
beside the paper's model's, the continuum estimates; the same numbers as CSV.

Everything is written into a temporary folder first and moved into ``out`` at the end, the page last,
so a crash leaves no partial report. The page checks itself when it loads (every plot decoded, no
script error) and writes the verdict into ``<body data-status=...>``, which the headless-Chromium test
reads.
"""
import html
import math
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from . import continuum

D_MAX_MM = 4.75


def errors_beside_paper(table, reference, mixes):
    """Slump and slump flow per mix: measured, ours, the paper's model, the continuum estimate [mm]."""
    rows = []
    ref = {(o.experiment, o.mix): o for o in reference}
    final = table.time.isna()  # the paper's slump values are the final ones; timed rows are in the tables
    for _, r in table[table.experiment.isin(["slump", "slump_flow"]) & final].iterrows():
        m = mixes[r.mix]
        cont = continuum.slump(m.rheology.dynamic_yield_stress, m.density)[0 if r.experiment == "slump" else 1]
        o = ref.get((r.experiment, r.mix))
        rows.append({"experiment": r.experiment, "mix": r.mix, "measured_mm": 1e3 * r.measured,
                     "ours_mm": 1e3 * r.predicted, "our_relative_error": r.relative_error,
                     "paper_model_mm": 1e3 * o.value if o is not None and o.value == o.value else math.nan,
                     "paper_model_relative_error": o.relative_error if o is not None else math.nan,
                     "continuum_mm": 1e3 * cont,
                     "continuum_relative_error": abs(cont - r.measured) / r.measured})
    return pd.DataFrame(rows)


def extrusion_beside_continuum(results, mixes, piston_speed):
    rows = []
    for (mix, d), r in sorted(results.extrusion.items()):
        m = mixes[mix]
        rows.append({"mix": mix, "nozzle_mm": d, "ratio": d / D_MAX_MM, "dem_final_force_N": r["piston_force_N"][-1],
                     "dem_max_force_N": max(r["piston_force_N"]), "clogged": r["clogged"],
                     "benbow_bridgwater_N": continuum.extrusion_force(m.rheology.dynamic_yield_stress,
                                                                      m.rheology.plastic_viscosity, d * 1e-3,
                                                                      piston_speed=piston_speed),
                     "filament_mean_width_mm": None if r["filament_mean_width_m"] is None
                     else 1e3 * r["filament_mean_width_m"]})
    return pd.DataFrame(rows)


def _figures(folder, table, observations, reference, results, mixes):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = sorted(mixes)
    # slump and slump flow per mix
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
    ref = {(o.experiment, o.mix): o.value for o in reference}
    for ax, exp in zip(axes, ("slump", "slump_flow")):
        x = np.arange(len(names))
        sub = table[(table.experiment == exp) & table.time.isna()].set_index("mix")
        series = [("measured", [sub.measured.get(m, np.nan) for m in names], "k"),
                  ("extrudem DEM", [sub.predicted.get(m, np.nan) for m in names], "tab:blue"),
                  ("paper's DEM", [ref.get((exp, m), np.nan) for m in names], "tab:orange"),
                  ("continuum (Eq. 5)", [continuum.slump(mixes[m].rheology.dynamic_yield_stress, mixes[m].density)
                                         [0 if exp == "slump" else 1] for m in names], "tab:gray")]
        for k, (label, values, colour) in enumerate(series):
            ax.bar(x + 0.2 * (k - 1.5), 1e3 * np.asarray(values, float), 0.2, label=label, color=colour)
        ax.set_xticks(x, names)
        ax.set_ylabel(f"{exp.replace('_', ' ')} [mm]")
    axes[0].legend(fontsize=7)
    _save(fig, folder / "slump.png")
    # force against time per nozzle, one panel per mix
    fig, axes = plt.subplots(1, len(names), figsize=(4 * len(names), 3.4), squeeze=False)
    for ax, m in zip(axes[0], names):
        for (mix, d), r in sorted(results.extrusion.items()):
            if mix == m:
                ax.plot(r["time_s"], r["piston_force_N"], label=f"D{d} (ratio {d / D_MAX_MM:.1f})")
        for o in observations:
            if o.experiment == "extrusion_force" and o.mix == m:
                t = o.time if o.time == o.time else 0.0
                ax.plot([t], [o.value], "k^" if o.bound == "lower" else "ko", ms=7)
        for o in reference:
            if o.experiment == "extrusion_force" and o.mix == m and o.value == o.value:
                ax.plot([o.time], [o.value], "s", color="tab:orange", ms=6)
        ax.set_title(m)
        ax.set_xlabel("time [s]")
        ax.set_yscale("symlog", linthresh=1.0)
    axes[0][0].set_ylabel("piston force [N]")
    axes[0][0].set_title(f"{names[0]}  (black: measured, orange: paper's DEM)", fontsize=9)
    axes[0][0].legend(fontsize=7)
    _save(fig, folder / "force.png")
    # filament width against nozzle ratio
    fig, ax = plt.subplots(figsize=(5, 3.4))
    for m in names:
        pts = sorted((d / D_MAX_MM, r["filament_mean_width_m"]) for (mix, d), r in results.extrusion.items()
                     if mix == m and r["filament_mean_width_m"] is not None)
        if pts:
            ax.plot(*zip(*[(a, 1e3 * w) for a, w in pts]), "o-", label=f"{m} DEM")
    for o in observations:
        if o.experiment == "filament_width":
            ax.plot([o.nozzle * 1e3 / D_MAX_MM], [o.value * 1e3], "k^" if o.bound == "lower" else "kx", ms=8)
    ax.set_xlabel("nozzle ratio D / d_max")
    ax.set_ylabel("filament width [mm]  (kx: measured)")
    ax.legend(fontsize=7)
    _save(fig, folder / "width.png")
    # clogging map: ratio x fineness modulus
    fig, ax = plt.subplots(figsize=(5, 3.4))
    for (mix, d), r in results.extrusion.items():
        fm = mixes[mix].fineness_modulus
        ax.scatter([d / D_MAX_MM], [fm], s=160, c="tab:red" if r["clogged"] else "tab:green", alpha=0.6)
    for o in observations:
        if o.experiment == "clogging":
            ax.scatter([o.nozzle * 1e3 / D_MAX_MM], [mixes[o.mix].fineness_modulus], s=40, marker="x" if o.value else "+",
                       c="k")
    ax.set_xlabel("nozzle ratio D / d_max")
    ax.set_ylabel("fineness modulus")
    ax.set_title("DEM: red clogged, green flowing; measured: x clogged, + flowing", fontsize=8)
    _save(fig, folder / "clogging.png")


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    import matplotlib.pyplot as plt
    plt.close(fig)


def _table_html(df, fail_column=None):
    if df.empty:
        return "<p>none</p>"
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in df.columns)
    body = []
    for _, row in df.iterrows():
        cls = ' class="fail"' if fail_column and row.get(fail_column) is True else ""
        cells = "".join(f"<td>{_fmt(v)}</td>" for v in row.values)
        body.append(f"<tr{cls}>{cells}</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _fmt(v):
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.4g}"
    return html.escape(str(v))


PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>extrudem: model against measurements</title>
<script>window.__errors = []; window.addEventListener("error", e => window.__errors.push(String(e.message || e)));</script>
<style>body{{font-family:sans-serif;margin:1.5em;max-width:1300px}} table{{border-collapse:collapse;font-size:12px;margin:.5em 0}}
td,th{{border:1px solid #bbb;padding:2px 6px}} tr.fail{{background:#fdd}} .glance{{font-size:15px;background:#eef;padding:.6em}}
img{{max-width:100%;border:1px solid #ddd;margin:.3em 0}}</style></head>
<body data-status="loading">
<h1>extrudem: model against measurements</h1>
<p class="glance">{glance}</p>
<p id="status">checking the page...</p>
<h2>Slump and slump flow</h2><img src="figures/slump.png" alt="slump per mix">
{slump_table}
<h2>Extrusion force</h2><img src="figures/force.png" alt="force against time">
<h2>Filament width</h2><img src="figures/width.png" alt="width against nozzle ratio">
<h2>Clogging</h2><img src="figures/clogging.png" alt="clogging map">
<h2>Extrusion: DEM beside Benbow&ndash;Bridgwater</h2>{extrusion_table}
<h2>Failing observations</h2>{failing}
<h2>Every observation</h2><label><input type="checkbox" id="only"> only the failing ones</label>
<div id="all">{every}</div>
<h2>Model</h2><p>{model}</p>
<script>
document.getElementById("only").addEventListener("change", e => {{
  for (const tr of document.querySelectorAll("#all tbody tr"))
    tr.style.display = e.target.checked && !tr.classList.contains("fail") ? "none" : "";
}});
window.addEventListener("load", () => {{
  const broken = [...document.images].filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.getAttribute("src"));
  const status = window.__errors.length ? "script-error: " + window.__errors.join("; ")
               : broken.length ? "missing-plot: " + broken.join(", ") : "ok";
  document.body.dataset.status = status;
  document.getElementById("status").textContent = status === "ok" ? "" : "This page is broken: " + status;
}});
</script>
</body></html>
"""


def write(out, table, observations, reference, results, mixes, model_text, piston_speed=0.015, extra_sections=""):
    """Write report.html, figures/, comparison.csv, summary.csv, errors_vs_paper.csv, extrusion.csv into ``out``."""
    from .compare import summary
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=out, prefix=".report-"))
    try:
        (tmp / "figures").mkdir()
        _figures(tmp / "figures", table, observations, reference, results, mixes)
        paper = errors_beside_paper(table, reference, mixes)
        ext = extrusion_beside_continuum(results, mixes, piston_speed)
        summ = summary(table)
        for name, df in (("comparison", table), ("summary", summ), ("errors_vs_paper", paper), ("extrusion", ext)):
            df.to_csv(tmp / f"{name}.csv", index=False)
        done = table.dropna(subset=["residual"])
        failing = done[done.fails == True]  # noqa: E712 (pandas column)
        glance = (f"{len(done)} of {len(table)} observations predicted; <b>{len(failing)} fail</b> "
                  f"(beyond their uncertainty, or above the relative tolerance where none is stated). "
                  + " ".join(f"{r.experiment}: {int(r.failing)}/{int(r.observations)} failing, mean relative error "
                             f"{r.mean_relative_error:.0%}." for r in summ.itertuples()))
        page = PAGE.format(glance=glance, slump_table=_table_html(paper), extrusion_table=_table_html(ext),
                           failing=_table_html(failing, "fails"), every=_table_html(table, "fails"),
                           model=html.escape(model_text) + extra_sections)
        (tmp / "report.html").write_text(page)
        final = out / "figures"
        if final.exists():
            shutil.rmtree(final)
        for item in sorted(tmp.iterdir(), key=lambda p: p.name == "report.html"):
            item.replace(out / item.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out / "report.html"


def chromium_check(page, screenshot=None, timeout=60):
    """Render ``page`` in headless Chromium; returns the page's own verdict (body data-status)."""
    import re
    import subprocess
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--virtual-time-budget=5000"]
    with tempfile.TemporaryDirectory() as profile:
        base = ["/usr/bin/chromium", *flags, f"--user-data-dir={profile}"]
        dom = subprocess.run(base + ["--dump-dom", Path(page).resolve().as_uri()], capture_output=True, text=True,
                             timeout=timeout).stdout
        if screenshot:
            subprocess.run(base + ["--window-size=1100,1400", f"--screenshot={Path(screenshot).resolve()}",
                                   Path(page).resolve().as_uri()], capture_output=True, timeout=timeout)
    found = re.search(r'<body[^>]*data-status="([^"]*)"', dom)
    return html.unescape(found.group(1)) if found else "no page rendered"
