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

from extrudem import experiments


def pyplot():
    """matplotlib's pyplot on the Agg backend (no display)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    pyplot().close(fig)


def sections(table, observations, reference, results, mixes, model):
    """Every experiment's report sections (experiments.Section), in the registry's order."""
    out = []
    for name, e in experiments.REGISTRY.items():
        ctx = experiments.ReportContext(table, observations, reference, results.of(name), mixes, model)
        if ctx.results or any(experiments.of(o) is e for o in observations):
            out += e.report(ctx)
    return out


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
{sections}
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


def write(out, table, observations, reference, results, mixes, model_text, model=None, extra_sections=""):
    """Write report.html, figures/, comparison.csv, summary.csv and each experiment's tables (CSV) into ``out``.
    ``results``: study.Results; ``model``: the study.Model the runs are of (its options, e.g. the piston speed)."""
    from extrudem.evidence.compare import summary
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=out, prefix=".report-"))
    try:
        (tmp / "figures").mkdir()
        parts = []
        for k, section in enumerate(sections(table, observations, reference, results, mixes, model)):
            html_part = f"<h2>{section.title}</h2>"
            if section.figure is not None:
                name = section.figure_file or f"figure{k}.png"
                section.figure(tmp / "figures" / name)
                html_part += f'<img src="figures/{name}" alt="{html.escape(section.title)}">'
            if section.table is not None:
                html_part += _table_html(section.table)
                if section.csv:
                    section.table.to_csv(tmp / f"{section.csv}.csv", index=False)
            parts.append(html_part)
        summ = summary(table)
        for name, df in (("comparison", table), ("summary", summ)):
            df.to_csv(tmp / f"{name}.csv", index=False)
        done = table.dropna(subset=["residual"])
        failing = done[done.fails == True]  # noqa: E712 (pandas column)
        glance = (f"{len(done)} of {len(table)} observations predicted; <b>{len(failing)} fail</b> "
                  f"(beyond their uncertainty, or above the relative tolerance where none is stated). "
                  + " ".join(f"{r.experiment}: {int(r.failing)}/{int(r.observations)} failing, mean relative error "
                             f"{r.mean_relative_error:.0%}." for r in summ.itertuples()))
        page = PAGE.format(glance=glance, sections="\n".join(parts),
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
