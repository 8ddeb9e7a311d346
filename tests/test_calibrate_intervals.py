"""extrudem calibrate-intervals without YADE: a calibration made on hidden datasets like a user's, in the closed-form
world of tests/test_diagnose_simulator.py (its fake model, simulator and catalogue; hidden datasets made by that
model on their own packings, 2 % noise as the user's dataset states).

Chosen before the first run, with the reasons:
- the user's dataset: alpha 1.6 on packing 11 (the simulator test's hidden case), so the design is its eight rows;
- the catalogue: the simulator test's two effects with the range [0, 3] instead of [0, 10] (found at the first run,
  before any result: at alpha 10 the fake model's slump is 368 mm, beyond the cone's 300, which no dataset may hold);
- calibration on 20 datasets from packing 2001 (19 is the fewest that state a 95 % factor; each diagnosis here costs
  about 1 s), judged on 20 others from 3001 (a seed the calibration never drew), also through ``judge``;
- refine 0 (the world's responses are linear, so refinement adds nothing but time);
- expected: in this world the likelihood is about right (independent 3 % packing scatter, estimated from 4
  packings and carried by its Student-t), so each factor is at most 2 (a score taken on the wrong effect's fit
  would be ∞ or far above it); the judged datasets' truths inside the calibrated intervals at least as often as
  the lower end of a binomial's 95 % range at 68.27 % and 95 % (the conformal guarantee: coverage >= c).
"""
import json

import pytest
from scipy import stats

from extrudem.diagnosis import calibrate_intervals as ci, coverage, diagnose
from extrudem.model.effects import Candidate
from extrudem.validate import ParameterError
from test_diagnose_simulator import simulator, write_dataset

CATALOGUE = {n: Candidate(n, c, "k", 1.0, 0.0, 3.0) for n, c in (("alpha", "HcssAlpha"), ("beta", "HcssBeta"))}

SETTINGS = {"refine": 0}


def fake_synthesize(items, like, preset, runs, workers, scheduler, progress):
    return [(write_dataset(out, spec, seed=seed, noise=0.02 if noise is None else noise), key)
            for spec, out, key, seed, noise in items]


def calibrated(root, first_seed, **options):
    return ci.calibrate_intervals(root / "mine", "test", root / f"cal-{first_seed}", datasets=20, first_seed=first_seed,
                                  catalogue=CATALOGUE, synthesize=fake_synthesize, simulator=simulator([]),
                                  progress=None, **SETTINGS, **options)


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    root = tmp_path_factory.mktemp("calibrate")
    write_dataset(root / "mine", {"alpha": {"k": 1.6}})
    first = calibrated(root, 2001)
    return root, first, calibrated(root, 3001, judge=root / "cal-2001" / "interval-calibration.json")


def test_the_hidden_strengths_take_each_effect_in_turn_across_its_range():
    hidden = ci.hidden_strengths(CATALOGUE, 40, 2001)
    assert [e for e, _ in hidden[:4]] == ["alpha", "beta", "alpha", "beta"]
    xs = [x for _, x in hidden]
    assert all(0 <= x <= 3 for x in xs)
    # uniform in asinh(x) over [0, asinh 3]: the share below the default 1 is asinh(1) / asinh(3) = 0.485
    below = sum(x < 1 for x in xs) / len(xs)
    assert abs(below - 0.4847) < 3 * (0.4847 * 0.5153 / 40) ** 0.5, below


def test_the_factors_are_about_one_where_the_likelihood_is_about_right(world):
    root, cal, _ = world
    assert cal.datasets == 20
    table = json.loads((root / "cal-2001" / "calibration-datasets.json").read_text())
    assert len(table["rows"]) == 20 and all(isinstance(r["in68_uncalibrated"], bool) for r in table["rows"])
    assert all(r["dataset"].startswith("hidden-") and r["effect"] not in r["dataset"] for r in table["rows"])
    assert 1 <= cal.q68 <= 2 and 1 <= cal.q95 <= 2, (cal.q68, cal.q95)


def test_calibrated_intervals_hold_fresh_truths_at_least_as_often_as_they_say(world):
    root, cal, fresh = world
    n = fresh.datasets
    held68 = sum(s <= cal.q68 for s in fresh.scores68)
    held95 = sum(s <= cal.q95 for s in fresh.scores95)
    assert held68 >= stats.binom.ppf(0.025, n, coverage.LEVELS[0]), held68
    assert held95 >= stats.binom.ppf(0.025, n, coverage.LEVELS[1]), held95
    # the judgement `--judge` writes: the first calibration's factors on the fresh scores, not the fresh factors
    judged = json.loads((root / "cal-3001" / "calibration-datasets.json").read_text())["judgement"]
    assert (judged["q68"], judged["q95"], judged["datasets"]) == (cal.q68, cal.q95, n)
    assert (judged["held68"], judged["held95"]) == (held68, held95)
    assert judged["range68"] == [int(k) for k in stats.binom.interval(0.95, n, coverage.LEVELS[0])]


def test_a_judgement_on_the_calibrations_own_packings_or_of_another_preset_is_refused_before_any_run(world):
    root, _, _ = world
    path = root / "cal-2001" / "interval-calibration.json"
    for preset, first_seed, why in (("test", 2011, "first_seed=2011.*packings 2011-2020 are in both"),
                                    ("quick", 4001, "judge=.*calibrated at preset 'test', not 'quick'")):
        with pytest.raises(ParameterError, match=why):
            ci.calibrate_intervals(root / "mine", preset, root / "refused", datasets=20, first_seed=first_seed,
                                   catalogue=CATALOGUE, synthesize=None, simulator=None, judge=path)
    assert not (root / "refused").exists()


def test_the_calibration_applies_to_the_users_diagnosis_and_names_other_settings(world, tmp_path):
    root, _, _ = world
    path = root / "cal-2001" / "interval-calibration.json"
    same, = diagnose.diagnose_many([(root / "mine", tmp_path / "same")], "test", simulator=simulator([]),
                                   catalogue=CATALOGUE, reports=False, intervals=str(path), **SETTINGS)
    assert same["intervals"].startswith("calibrated on 20 hidden datasets"), same["intervals"]
    assert "other settings" not in same["intervals"]
    other, = diagnose.diagnose_many([(root / "mine", tmp_path / "other")], "test", simulator=simulator([]),
                                    catalogue=CATALOGUE, reports=False, intervals=str(path), refine=1)
    assert "other settings: refine 0 here 1" in other["intervals"], other["intervals"]


def test_too_few_datasets_or_a_packing_the_diagnosis_uses_is_refused_before_any_run(tmp_path):
    write_dataset(tmp_path / "mine", {})
    for bad in ({"datasets": 10}, {"first_seed": 5}):
        with pytest.raises(ParameterError, match=next(iter(bad))):
            ci.calibrate_intervals(tmp_path / "mine", "test", tmp_path / "out", catalogue=CATALOGUE,
                                   synthesize=None, simulator=None, **bad)
    assert not (tmp_path / "out").exists()
