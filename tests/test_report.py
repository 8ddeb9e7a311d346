"""The main job at the test preset: the paper's data against the model, the report rendered in
headless Chromium (a broken page must be caught), a rerun that redoes nothing, bad data refused."""
import csv
import shutil
import subprocess
from pathlib import Path

import pytest

from extrudem.evidence import data, report
from extrudem.model import mix
from extrudem.runs import pipeline, study
from extrudem import runtime

FIGURES = ["figures/slump.png", "figures/force.png", "figures/width.png", "figures/clogging.png"]


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare")
    table, page = pipeline.compare(data.BUNDLED, study.Model("test"), out, workers=2)
    return out, table, page


def test_every_observation_has_a_prediction_and_the_report_renders(paper):
    out, table, page = paper
    observations = data.load_observations(data.BUNDLED / "observations.csv")
    rheology = {"static_yield_stress", "dynamic_yield_stress", "plastic_viscosity"}
    wanted = [o for o in observations if o.experiment not in rheology]
    assert len(table) == len(observations)
    predicted = table[~table.experiment.isin(rheology)]
    # every observation is predicted, or says why not: a short filament has no width, and a run that ends while its
    # column still compacts gives no clogging verdict (experiments/extrusion.py; at `test` every run does)
    missing = predicted[predicted.predicted.isna()]
    assert set(missing.experiment) <= {"filament_width", "clogging"}, missing
    assert missing.model_note.str.len().gt(0).all(), missing
    assert (missing.experiment == "filament_width").sum() <= 3
    assert len(predicted) == len(wanted)
    with open(out / "comparison.csv") as f:
        assert len(list(csv.DictReader(f))) == len(observations)
    for name in FIGURES:
        assert (out / name).stat().st_size > 5000
    assert report.chromium_check(page) == "ok"
    assert not list(out.glob(".report-*"))  # no temporary folder left


def test_a_broken_page_is_caught(paper, tmp_path):
    out, _, _ = paper
    broken = tmp_path / "missing"
    shutil.copytree(out, broken, ignore=shutil.ignore_patterns("runs"))
    (broken / "figures" / "force.png").unlink()
    assert report.chromium_check(broken / "report.html") == "missing-plot: figures/force.png"
    page = (out / "report.html").read_text().replace("</body>", "<script>undefinedFunction();</script></body>")
    scripted = tmp_path / "script"
    shutil.copytree(out, scripted, ignore=shutil.ignore_patterns("runs"))
    (scripted / "report.html").write_text(page)
    assert report.chromium_check(scripted / "report.html").startswith("script-error: ")


def test_a_rerun_redoes_nothing(paper):
    out, _, _ = paper
    observations = data.load_observations(data.BUNDLED / "observations.csv")
    model = study.Model("test", inputs=mix.inputs_digest(data.BUNDLED))  # as compare names its runs
    outcomes = study.run(observations, model, out, data.BUNDLED, progress=None)
    assert outcomes and all(o.status == "skipped" for o in outcomes)


@pytest.mark.parametrize("edit, message", [
    (lambda rows: [{k: v for k, v in r.items() if k != "unit"} for r in rows], "missing column(s) unit"),
    (lambda rows: [dict(r, unit="furlong") if i == 3 else r for i, r in enumerate(rows)], "row 5, column 'unit'"),
    (lambda rows: [dict(r, value="14O") if i == 3 else r for i, r in enumerate(rows)], "row 5, column 'value': '14O'"),
])
def test_a_malformed_dataset_is_refused_and_leaves_no_report(tmp_path, edit, message):
    folder = tmp_path / "data"
    shutil.copytree(data.BUNDLED, folder)
    with open(folder / "observations.csv") as f:
        rows = list(csv.DictReader(f))
    rows = edit(rows)
    with open(folder / "observations.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    out = tmp_path / "report"
    done = subprocess.run([str(runtime.ROOT / "bin" / "extrudem"), "compare", "--data", str(folder), "--preset", "test",
                           "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 2
    assert message in done.stderr
    assert not Path(out).exists()
