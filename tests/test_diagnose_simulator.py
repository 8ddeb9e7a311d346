"""extrudem diagnose without YADE: the orchestration (probes, signatures, fit, confirmation, ledger) run on a
simulator handed in, a closed-form model of the predictions, and a catalogue as data.

The fake model, fixed before the first run: every prediction is a base value times (1 + a seeded 3 %
packing scatter) times (1 + response), the response linear in each effect's strength with its own pattern
(``alpha`` moves the slumps, ``beta`` the forces); the data are that model on packing seed 11, which the
diagnosis never uses (its base packings 1-4, probes on 1-3), with 2 % noise. Hidden: alpha at 1.6 (inside its
range [0, 10]), and a null dataset; and beta at 4 on seed 12, beyond the old default bracket (1 and 2) but inside
its range. Success: top-1 right and the hidden strength inside the fit's 68 % interval (stricter than issue 14's
95 %; beta: 68 %, an xfail, and 95 %); the null set: no claim.
"""
import math
import shlex

import numpy as np
import pytest

from extrudem.diagnosis import diagnose, synth
from extrudem.evidence import ledger
from extrudem.model.effects import Candidate

CATALOGUE = {"alpha": Candidate("alpha", "HcssAlpha", "k", 1.0, 0.0, 10.0),
             "beta": Candidate("beta", "HcssBeta", "k", 1.0, 0.0, 10.0)}
ROWS = [("slump", "M3", "", "", 150.0, "mm"), ("slump_flow", "M3", "", "", 380.0, "mm"),
        ("slump", "M2", "", "", 170.0, "mm"), ("slump_flow", "M2", "", "", 360.0, "mm"),
        ("extrusion_force", "M3", "25", "0.4", 20.0, "N"), ("extrusion_force", "M3", "25", "0.8", 35.0, "N"),
        ("extrusion_force", "M3", "25", "1.2", 50.0, "N"), ("extrusion_force", "M2", "30", "1.2", 40.0, "N")]
RESPONSE = {"alpha": np.array([0.10, 0.05, 0.12, 0.06, 0.0, 0.0, 0.0, 0.0]),
            "beta": np.array([0.0, 0.0, 0.0, 0.0, 0.08, 0.08, 0.08, 0.08])}


def model_values(seed, spec):
    """The fake model's predictions (SI) for ROWS at packing ``seed`` with effects ``spec``."""
    base = np.array([r[4] * (1e-3 if r[5] == "mm" else 1.0) for r in ROWS])
    packing = 1 + 0.03 * np.random.default_rng(seed).standard_normal(len(ROWS))
    response = sum(RESPONSE[n] * attrs["k"] for n, attrs in spec.items()) if spec else 0.0
    return base * packing * (1 + response)


def write_dataset(folder, spec, seed=11, noise=0.02):
    values = model_values(seed, spec) * (1 + noise * np.random.default_rng(100 + seed).standard_normal(len(ROWS)))
    return synth.write_dataset(folder, synth.constructed_rows([r[:4] for r in ROWS], values, noise,
                                                              "constructed (fake model)"))


def simulator(calls):
    def simulate(pairs):
        calls.append(len(pairs))
        out = []
        for case, model in pairs:
            index = {(e, mix, nozzle or "", t or ""): k for k, (e, mix, nozzle, t, _, _) in enumerate(ROWS)}
            values = model_values(model.seed, model.effects)
            out.append(np.array([values[index[o.experiment, o.mix, "" if math.isnan(o.nozzle) else f"{o.nozzle * 1e3:g}",
                                              "" if math.isnan(o.time) else f"{o.time:g}"]] for o in case.used]))
        return out
    return simulate


@pytest.fixture(scope="module")
def diagnosed(tmp_path_factory):
    root = tmp_path_factory.mktemp("fake")
    hidden = write_dataset(root / "hidden", {"alpha": {"k": 1.6}})
    null = write_dataset(root / "null", {})
    calls = []
    found = diagnose.diagnose_many([(hidden, root / "hidden-d"), (null, root / "null-d")], "test",
                                   simulator=simulator(calls), catalogue=CATALOGUE, reports=False, refine=2)
    return found, calls, root


def test_the_hidden_effect_is_found_with_its_strength_inside_the_interval(diagnosed):
    (hidden, _), calls, _ = diagnosed
    assert hidden["claimed"] == ["alpha"], hidden["verdict"]
    low, high = next(c["interval"] for c in hidden["candidates"] if c["effects"] == ["alpha"])
    assert low <= 1.6 <= high, (low, high, hidden["strengths"])
    # the first batch, for both datasets: 4 base packings, and 4 probes of each of 2 effects on 3 packings
    assert calls[0] == 2 * (4 + 2 * 4 * 3)


def test_the_null_dataset_gets_no_claim(diagnosed):
    (_, null), _, _ = diagnosed
    assert null["claimed"] == [], null["verdict"]


def test_every_ledger_row_has_one_uncertainty_rule(diagnosed):
    _, _, root = diagnosed
    rows = ledger.read(root / "hidden-d" / "ledger.csv")
    assert [r["version"] for r in rows] == ["base", "+ alpha"]
    assert len({r["sigma"] for r in rows}) == 1 and "packing scatter" in rows[0]["sigma"]
    assert float(rows[1]["chi2"]) < float(rows[0]["chi2"])


def _beta_at_4(tmp_path):
    hidden = write_dataset(tmp_path / "beta", {"beta": {"k": 4.0}}, seed=12)
    found, = diagnose.diagnose_many([(hidden, tmp_path / "d")], "test", simulator=simulator([]), catalogue=CATALOGUE,
                                    reports=False)
    return found, next(c for c in found["candidates"] if c["effects"] == ["beta"])


@pytest.mark.xfail(strict=True, reason="measured at a7430bb: beta hidden at 4 is fitted at 3.57, 68 % interval 3.31 to "
                   "3.83 (95 %: 3.04 to 4.07); before the probes spanned the range it was fitted at 2.0, the last probe")
def test_a_strength_beyond_the_default_bracket_is_found(tmp_path):
    """beta hidden at 4, beyond the old probes (the default 1 and twice it): inside its 68 % interval, as this
    test asked before the probes spanned the range [0, 10]."""
    found, fit = _beta_at_4(tmp_path)
    low, high = fit["interval"]
    assert found["claimed"] == ["beta"] and low <= 4.0 <= high, (found["strengths"], low, high)


def test_a_strength_beyond_the_default_bracket_is_inside_its_95_interval(tmp_path):
    """The same case against issue 14's criterion (the 95 % interval), and the probes past it."""
    found, fit = _beta_at_4(tmp_path)
    low, high = fit["interval95"]
    assert found["claimed"] == ["beta"] and low <= 4.0 <= high, (found["strengths"], low, high)
    assert any(x > 4.0 for x in found["probes"]["beta"]) and found["seeds"][0] == 1


def test_the_probes_span_each_physical_range_in_asinh_steps():
    """Strengths evenly spaced in asinh(x / default) over [low, high], 0 (the base) left out, either sign."""
    from extrudem.model.effects import Candidate as C
    assert diagnose.probe_strengths(C("w", "W", "s", 250.0, 0.0, 1e4), 4) == (332.0, 1100.0, 3340.0, 1e4)
    hb = diagnose.probe_strengths(C("h", "H", "n", 0.6, -0.7, 1.0), 4)
    assert hb[0] == -0.7 and hb[-1] == 1.0 and sum(x < 0 for x in hb) >= 1 and 0.0 not in hb
    import math
    u = [math.asinh(x / 250.0) for x in (0.0, 332.0, 1100.0, 3340.0, 1e4)]
    assert max(u[i + 1] - u[i] for i in range(4)) - min(u[i + 1] - u[i] for i in range(4)) < 0.01


def test_the_command_that_adopts_the_claim_parses_and_carries_its_strength(diagnosed):
    """What `extrudem diagnose` prints after a claim: the README's third command, with the strength it reported."""
    from extrudem import cli
    (hidden, null), _, root = diagnosed
    assert diagnose.next_command(null, root / "null", "test", root / "null-d") is None
    tried = shlex.split(diagnose.next_command(null, root / "null", "test", root / "null-d", best=True))
    best = null["candidates"][0]
    name, value = tried[tried.index("--effect") + 1].split("=")
    assert name == best["effects"][0] and float(value) == pytest.approx(best["strengths"][0], rel=5e-3)
    command = shlex.split(diagnose.next_command(hidden, root / "hidden", "test", root / "hidden-d"))
    assert command[:2] == ["./bin/extrudem", "compare"]
    args = cli.build_parser().parse_args(command[1:])
    assert args.command == "compare" and args.preset == "test" and args.data == str(root / "hidden")
    name, value = args.effect[0].split("=")
    assert name == "alpha" and float(value) == pytest.approx(hidden["strengths"][0], rel=1e-12)
    assert args.runs == str(root / "hidden-d") and args.ledger == str(root / "hidden-d" / "ledger.csv")


def test_an_interval_calibration_of_the_data_design_widens_the_intervals_and_another_is_not_applied(diagnosed, tmp_path):
    """diagnose applies an interval calibration (extrudem.diagnosis.coverage) made on the data's design and preset: the same
    fit, its 68 % interval wider on both sides; one made at another preset is not applied and the summary says why;
    a file that is not a calibration stops before any run, naming the file."""
    from extrudem.evidence import misfit
    from extrudem.diagnosis import coverage
    from extrudem.runs import pipeline
    from extrudem.validate import ParameterError
    (plain, _), _, root = diagnosed
    keys = [diagnose.design_key(o) for o in misfit.usable(pipeline.load(root / "hidden")[0])]
    runs, calls = [], []
    for preset, name in (("test", "same"), ("quick", "other")):
        path = tmp_path / f"{name}.json"
        path.write_text(coverage.IntervalCalibration(q68=4.0, q95=2.0, datasets=30, preset=preset, design=keys).to_json())
        found, = diagnose.diagnose_many([(root / "hidden", tmp_path / name)], "test", simulator=simulator(calls),
                                        catalogue=CATALOGUE, reports=False, refine=2, intervals=path)
        runs.append(found)
    same, other = runs
    fit = {s: next(c for c in d["candidates"] if c["effects"] == ["alpha"]) for s, d in (("plain", plain),
                                                                                          ("same", same), ("other", other))}
    assert fit["same"]["strengths"] == pytest.approx(fit["plain"]["strengths"])
    assert fit["same"]["interval"][0] < fit["plain"]["interval"][0] and fit["same"]["interval"][1] > fit["plain"]["interval"][1]
    assert same["intervals"].startswith("calibrated on 30 hidden datasets")
    assert fit["other"]["interval"] == pytest.approx(fit["plain"]["interval"])
    assert plain["intervals"].startswith("uncalibrated")   # the bundled calibration is of another design
    assert "uncalibrated" in other["intervals"] and "preset 'quick', not 'test'" in other["intervals"]
    bad = tmp_path / "bad.json"
    bad.write_text('{"q68": 2}')
    calls.clear()
    with pytest.raises(ParameterError, match="bad.json: keys"):
        diagnose.diagnose_many([(root / "hidden", tmp_path / "bad")], "test", simulator=simulator(calls),
                               catalogue=CATALOGUE, reports=False, intervals=bad)
    assert calls == []


def test_the_summary_and_page_say_how_weak_an_effect_the_data_can_show(diagnosed):
    """Wiring only (statistics.reach is tested on its own in test_diagnosis.py): every candidate has its reach,
    inside its probed span or said to be out of it, in diagnosis.json and on the page."""
    (hidden, null), _, root = diagnosed
    for s in (hidden, null):
        assert [r["effect"] for r in s["reach"]] == list(CATALOGUE)
        for r in s["reach"]:
            assert r["negative"] is None  # both ranges start at 0
            assert (r["positive"] is None and "cannot show it" in r["text"]) or 0 < r["positive"] <= r["span"][1]
    page = (root / "null-d" / "diagnosis.html").read_text()
    assert "What these data can show" in page and null["reach"][0]["text"] in page
