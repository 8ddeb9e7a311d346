"""Comparison rows and summaries on hand-made observations."""
import math

import pytest

from extrudem.evidence import compare, data


def obs(experiment, value, unit, mix="M1", nozzle="", uncertainty="", bound=""):
    return f"{experiment},{mix},{nozzle},,{value},{unit},{uncertainty},{bound},test,\n"


def load(tmp_path, *rows):
    path = tmp_path / "o.csv"
    path.write_text("experiment,mix,nozzle_mm,time_s,value,unit,uncertainty,bound,provenance,note\n" + "".join(rows))
    return data.load_observations(path)


def test_residuals_relative_errors_and_uncertainty(tmp_path):
    o = load(tmp_path, obs("slump", 140, "mm", uncertainty=10), obs("slump", 155, "mm", mix="M2"))
    predicted = {"M1": 0.163, "M2": 0.150}
    t = compare.compare(o, lambda ob: predicted[ob.mix])
    m1, m2 = t.iloc[0], t.iloc[1]
    assert m1.residual == pytest.approx(0.023)
    assert m1.relative_error == pytest.approx(0.023 / 0.140)  # the paper's 16 %, here against 140 mm
    assert round(m1.error_as_paper, 3) == 0.141  # as the paper states it, Sec. 4.2: |163 - 140| / 163 = 14.1 %
    assert m1.residual_over_uncertainty == pytest.approx(2.3)
    assert bool(m1.fails) is True               # 23 mm off with 10 mm uncertainty
    assert math.isnan(m2.residual_over_uncertainty)
    assert bool(m2.fails) is False              # 3.2 % off, below the 10 % tolerance
    s = compare.summary(t)
    assert s.iloc[0].observations == 2 and s.iloc[0].failing == 1


def test_bounds_are_met_or_measured_from_the_bound(tmp_path):
    o = load(tmp_path, obs("extrusion_force", 200, "N", nozzle=15, bound="lower"))
    assert compare.compare(o, lambda ob: 250.0).iloc[0].residual == 0
    assert compare.compare(o, lambda ob: 150.0).iloc[0].residual == pytest.approx(-50.0)


def test_missing_predictions_are_left_out_of_the_summary(tmp_path):
    o = load(tmp_path, obs("slump", 140, "mm"), obs("clogging", 1, "flag", nozzle=15))
    t = compare.compare(o, lambda ob: 0.0 if ob.experiment == "clogging" else None)
    assert t.iloc[1].residual == -1.0
    assert compare.summary(t).observations.sum() == 1


def test_a_slump_at_a_time_is_read_from_the_run_history():
    from extrudem.runs import study
    from extrudem.evidence.data import Observation
    run = {"slump_m": 0.15, "slump_flow_m": 0.30,
           "history": {"time_s": [0.0, 0.5, 1.0], "slump_m": [0.0, 0.04, 0.06], "slump_flow_m": [0.2, 0.21, 0.22]}}
    predict = study.predictor(study.Results({"slump": {("M3",): run}}, {}))
    at = lambda e, t: predict(Observation(e, "M3", math.nan, t, 0.1, math.nan, "", "", ""))
    assert at("slump", math.nan) == (0.15, "")
    assert at("slump", 0.75)[0] == pytest.approx(0.05)
    assert at("slump_flow", 0.25)[0] == pytest.approx(0.205)
    assert at("slump", 2.0)[0] is None
    old = study.predictor(study.Results({"slump": {("M3",): {"slump_m": 0.15}}}, {}))
    assert old(Observation("slump", "M3", math.nan, 0.5, 0.1, math.nan, "", "", ""))[0] is None


def test_a_spread_inside_the_cone_is_read_as_the_cones_base_as_the_measurement_is():
    """An instrument reads a slump flow no narrower than the cone's 200 mm base (extrudem.diagnosis.synth's data, a tape on
    the base plate): the model's particles still inside the cone, spanning 180 mm, are read the same way, so data
    and model differ by the specimen, not by the reading. A value inside the range is its own reading, and
    extrudem.diagnosis.synth asks for the model's own value (it adds its noise before its instrument reads it)."""
    from extrudem.runs import study
    from extrudem.evidence.data import Observation
    run = {"slump_m": 0.15, "slump_flow_m": 0.30,
           "history": {"time_s": [0.0, 0.5, 1.0], "slump_m": [0.0, 0.04, 0.06], "slump_flow_m": [0.18, 0.19, 0.22]}}
    results = study.Results({"slump": {("M3",): run}}, {})
    at = lambda predict, e, t: predict(Observation(e, "M3", math.nan, t, 0.1, math.nan, "", "", ""))
    read, own = study.predictor(results), study.predictor(results, read=False)
    value, note = at(read, "slump_flow", 0.5)
    assert value == 0.200 and "range's end" in note                 # the cone's base, CONE["bottom_diameter"]
    assert at(own, "slump_flow", 0.5)[0] == pytest.approx(0.19)
    assert at(read, "slump_flow", 1.0)[0] == pytest.approx(0.22)    # past the base: unchanged
    assert at(read, "slump_flow", math.nan) == (0.30, "")
    assert at(read, "slump", 0.5)[0] == pytest.approx(0.04)


def test_over_packings_compares_the_mean_and_carries_the_scatter(tmp_path):
    o = load(tmp_path, obs("slump", 140, "mm"), obs("clogging", 1, "flag", nozzle=15), obs("slump", 150, "mm", mix="M2"))
    by_seed = {1: {"M1": 0.150, "M2": None, "clog": 1.0}, 2: {"M1": 0.160, "M2": 0.150, "clog": 0.0},
               3: {"M1": 0.170, "M2": 0.154, "clog": 1.0}}

    def predictor(seed):
        values = by_seed[seed]
        return lambda ob: (values["clog"] if ob.experiment == "clogging" else values[ob.mix], "")
    t = compare.over_packings(o, {s: predictor(s) for s in by_seed})
    slump, clog, m2 = t.iloc[0], t.iloc[1], t.iloc[2]
    assert slump.predicted == pytest.approx(0.160) and slump.predicted_sd == pytest.approx(0.010)  # 150, 160, 170 mm
    assert (slump.predicted_min, slump.predicted_max, slump.packings) == (pytest.approx(0.150), pytest.approx(0.170), 3)
    assert slump.error_as_paper == pytest.approx(0.020 / 0.160)  # the mean's error, as the paper counts it
    assert slump.packings_failing == 2  # 150 mm is 7 % off (inside the 10 % tolerance), 160 and 170 mm are not
    assert list(t.columns[-3:]) == ["predicted_seed1", "predicted_seed2", "predicted_seed3"]
    assert clog.predicted == pytest.approx(2 / 3) and bool(clog.fails)  # one packing of three did not clog
    assert m2.packings == 2 and m2.predicted == pytest.approx(0.152)  # seed 1 has no value: the mean of two
    one = compare.over_packings(o, {1: predictor(1)})
    assert math.isnan(one.iloc[0].predicted_sd) and one.iloc[2].packings == 0 and math.isnan(one.iloc[2].predicted)
