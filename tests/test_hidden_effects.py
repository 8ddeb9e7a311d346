"""Data with a hidden effect, at the `test` preset: synth hides it, diagnose must name it.

One campaign serves every test. The datasets with hidden effects are made on the diagnosis's own packing
(seed 1) with 2 % noise: at `test`, ~300-500 particles, the packing alone moves the piston force by 10-40 %
and the slump by up to 90 % (seeds 1-4), more than most effects at plausible strengths, so identification
is tested where the packing is shared, while the uncertainty still counts the packing scatter the
diagnosis estimates (seeds 3 and 4). The null dataset is made on another packing (seed 2): the packing
scatter alone must not make the diagnosis claim an effect. The diagnoses share one runs folder, so the
baseline, the scatter runs and the signature runs are made once.
"""
import json
import re

import pytest

from extrudem import diagnose, effects, synth

NOISE = 0.02
# hidden strengths: inside the fitted range (up to twice the class default), away from the default itself
HIDDEN = {"rolling-resistance": 0.07, "wall-slip": 400.0, "herschel-bulkley": 0.8, "thixotropy": 3.0}
PAIR = {"rolling-resistance": 0.07, "herschel-bulkley": 0.8}


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    root = tmp_path_factory.mktemp("hidden")
    runs = root / "runs"
    cases = {"pair": PAIR, **{name: {name: v} for name, v in HIDDEN.items()}}
    specs = [effects.parse(",".join(f"{n}={v}" for n, v in spec.items())) for spec in cases.values()]
    made = synth.synth_many([(spec, root / case, None) for spec, case in zip(specs, cases)], NOISE, 1, "test",
                            work=runs, progress=None)
    made.append(synth.synth({}, NOISE, 2, root / "null", preset="test", work=runs, progress=None))
    names = [*cases, "null"]
    out = {case: {"data": folder, "key": json.loads(key.read_text())} for case, (folder, key) in zip(names, made)}
    found = diagnose.diagnose_many([(out[c]["data"], root / f"{c}-diagnosis") for c in names], "test", runs=runs,
                                   refine=0, progress=None)
    for case, d in zip(names, found):
        out[case]["diagnosis"] = d
    return out


def test_the_dataset_does_not_reveal_the_hidden_effect(campaign):
    c = campaign["rolling-resistance"]
    files = sorted(c["data"].iterdir())
    assert [f.name for f in files] == ["mixes.csv", "observations.csv"]
    text = "".join(f.read_text() for f in files).lower()
    for word in list(effects.catalogue()) + ["rolling", "coefficient", "effect", "seed", "hidden", "answer"]:
        assert word not in text, word
    assert c["key"]["effects"] == {"rolling-resistance": {"coefficient": 0.07}}


@pytest.mark.parametrize("name", sorted(HIDDEN))
def test_a_hidden_effect_is_found_and_the_error_falls_to_the_noise(campaign, name):
    d = campaign[name]["diagnosis"]
    assert d["claimed"] and d["claimed"][0] == name, d["verdict"]
    assert d["strengths"][0] == pytest.approx(HIDDEN[name], rel=0.25), d["verdict"]
    before, after = d["versions"][0], d["versions"][-1]
    assert after["reduced_chi2"] <= 2.0, d["versions"]
    assert after["chi2"] < before["chi2"]


def test_no_effect_is_claimed_in_a_null_dataset(campaign):
    d = campaign["null"]["diagnosis"]
    assert d["claimed"] == [], d["verdict"]
    assert d["verdict"].startswith("No candidate explains the residuals")


def test_two_hidden_effects_are_found_or_declared_inseparable(campaign):
    d = campaign["pair"]["diagnosis"]
    found = set(d["claimed"])
    if found != set(PAIR):
        assert set(PAIR) <= found | set(d["indistinct"]), d["verdict"]
        assert re.search(r"cannot be told apart|Not separable", d["verdict"]), d["verdict"]


def test_the_diagnosis_page_renders_with_its_ledger(campaign):
    from pathlib import Path
    from extrudem import ledger, report
    d = campaign["rolling-resistance"]["diagnosis"]
    out = Path(d["reports"]["base"]).parents[1]
    assert report.chromium_check(out / "diagnosis.html") == "ok"
    rows = ledger.read(out / "ledger.csv")
    assert [r["version"] for r in rows] == ["base", "+ rolling-resistance"]
    assert float(rows[1]["chi2"]) < float(rows[0]["chi2"])
    for page in d["reports"].values():
        assert Path(page).is_file()
