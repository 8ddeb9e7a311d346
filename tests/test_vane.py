"""The vane shear test, the third experiment type, added through the registry alone (extrudem.experiments.vane):
its geometry and torque-to-stress relation against their closed forms, its rows in the data format, and a
`test`-preset campaign (calibration + vane of M3) whose vane reading is held against the continuum's.

Cases chosen before the first M3 run, and why: M3, because the vane's first trials were made on M1 (so M3's
reading is unseen); the bound on the yield stress is a factor 2 either way of the rheometer's static yield
stress (a yield-stress fluid reads its own on a vane), wide because `test` is coarse-grained x2 (cores up to
9.5 mm beside a 40 mm vane) and a `test` force moves by 7-30 % with the packing alone.
"""
import math

import pytest

from extrudem.evidence import data
from extrudem import experiments
from extrudem.runs import pipeline, study
from extrudem.experiments import vane


def test_stress_factor_is_astm_d4648s():
    """T = tau pi D^3 / 2 (H / D + 1/3): ASTM D4648's form of the side and both ends at a uniform stress."""
    for d, h in ((0.040, 0.040), (0.020, 0.040), (0.050, 0.100), (0.0127, 0.0254)):
        assert vane.stress_factor(d, h) == pytest.approx(math.pi * d ** 3 / 2 * (h / d + 1 / 3), rel=1e-12)
    assert vane.stress_factor(0.04, 0.04) == pytest.approx(2 / 3 * math.pi * 0.04 ** 3, rel=1e-12)  # D = H


def test_the_blades_cut_the_spheres_they_touch():
    r = 0.003
    z = vane.VANE_BOTTOM + vane.VANE_HEIGHT / 2
    on_blade = (0.01, 0.0, z)                                 # centred on the first blade (along +x)
    beside = (0.01, 0.0031 + 0.0, z)                          # 3.1 mm beside it: the blade along +y is 10 mm off
    off = (0.015, 0.015, z)                                   # between two blades, 15 mm from both
    below = (0.01, 0.0, vane.VANE_BOTTOM - 0.0031)            # under the lower edge by more than r
    beyond = (vane.VANE_DIAMETER / 2 + 0.0031, 0.0, z)        # past the blade's tip by more than r
    at_tip = (vane.VANE_DIAMETER / 2 + 0.0029, 0.0, z)        # past the tip by less than r
    cut = vane.cut_by_blades([on_blade, beside, off, below, beyond, at_tip], [r] * 6)
    assert cut.tolist() == [True, False, False, False, False, True]


def _dataset(tmp_path, value="999.0", unit="Pa"):
    """M3's rheometer rows (the paper's Table 2) and one vane row: a constructed reading, not a measurement."""
    folder = tmp_path / "vane-data"
    folder.mkdir()
    lines = (data.BUNDLED / "observations.csv").read_text().splitlines(keepends=True)
    rows = lines[:1] + [r for r in lines[1:] if r.split(",")[:2] in ([q, "M3"] for q in data.RHEOMETER)]
    rows.append(f"vane_yield_stress,M3,,,{value},{unit},,,constructed: M3's static yield stress "
                f"(Sun et al. Table 2) read as a vane value,\n")
    (folder / "observations.csv").write_text("".join(rows))
    mixes = (data.BUNDLED / "mixes.csv").read_text().splitlines(keepends=True)
    (folder / "mixes.csv").write_text(mixes[0] + "".join(m for m in mixes if m.startswith("M3,")))
    return folder


def test_a_vane_row_loads_and_is_planned_through_the_registry(tmp_path):
    observations, _, _ = data.load_dataset(_dataset(tmp_path, "0.999", "kPa"))
    row = next(o for o in observations if o.experiment == "vane_yield_stress")
    assert row.value == pytest.approx(999.0) and experiments.of(row) is vane.EXPERIMENT
    model = study.Model("test", nozzles=())
    assert study.needed(observations, model) == {"vane": [("M3",)]}
    jobs = study.test_jobs(observations, model, tmp_path / "runs", tmp_path, planning=True)
    assert [j.script.rsplit("/", 1)[1] for j in jobs] == ["vane.py"] and jobs[0].result == "vane.json"
    predict = study.predictor(study.Results({"vane": {("M3",): {"vane_yield_stress_Pa": 812.0, "peak_reached": True}}}, {}))
    assert predict(row) == (812.0, "")


def test_a_negative_vane_reading_is_refused_naming_its_row(tmp_path):
    with pytest.raises(data.DataError, match=r"row 5, column 'value': vane_yield_stress of -3 Pa is outside \(0, inf\)"):
        data.load_dataset(_dataset(tmp_path, "-3"))


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    folder = _dataset(tmp_path_factory.mktemp("vane"))
    out = folder.parent / "compare"
    table, page = pipeline.compare(folder, study.Model("test", nozzles=()), out, workers=2)
    result = study.load(data.load_dataset(folder)[0], pipeline.with_inputs(study.Model("test", nozzles=()), folder),
                        out).of("vane")[("M3",)]
    return table, page, result


def test_the_vane_torque_is_the_blades_moment_and_the_report_shows_it(campaign):
    table, page, result = campaign
    # the moment from YADE's force container and the one summed from the blades' contacts agree
    assert result["torque_check_relative"] < 1e-4
    assert result["peak_torque_Nm"] > 0 and len(result["torque_Nm"]) >= 90
    assert (page.parent / "figures" / "vane.png").stat().st_size > 5000 and (page.parent / "vane.csv").is_file()
    row = table[table.experiment == "vane_yield_stress"].iloc[0]
    assert row.predicted == pytest.approx(result["vane_yield_stress_Pa"])


# Was xfail: the first run (seed 1, calibrated factor 9.14, 170 particles) read 407 Pa, 0.41 x M3's 999 Pa, with no
# peak before 0.8 rad; 0.449 x at 1bbc850. Passes since the calibration's cone is full (77fffdb; fresh clone of
# 3218c04): factor 22.7, 174 particles, 626 Pa = 0.63 x, the peak at 0.45 rad.
def test_the_vane_reads_the_rheometers_static_yield_stress_within_a_factor_2(campaign):
    _, _, result = campaign
    ratio = result["vane_yield_stress_Pa"] / 999.0  # M3's static yield stress, Sun et al. Table 2
    assert result["peak_reached"], result["peak_angle_rad"]
    assert 0.5 <= ratio <= 2.0, ratio
