"""Slump calibration: Eq. (5) against hand-worked values, the yield height, the band peaks."""
import math

import numpy as np
import pytest

from extrudem.experiments import calibration


def test_eq5_at_the_base_and_the_top_by_hand():
    # base: r_z = 0.1, (H - Z) = 0.3: tau = 2200*9.81/6 * 0.3/0.01 * (0.01 + 0.005 + 0.0025)
    assert calibration.cone_stress(0.0, 2200.0) == pytest.approx(2200 * 9.81 / 6 * 30 * 0.0175)  # 1888.4 Pa
    assert calibration.cone_stress(0.0, 2200.0) == pytest.approx(1888.425)
    assert calibration.cone_stress(0.3, 2200.0) == 0.0
    # mid-height: r_z = 0.075: 2200*9.81/6 * 0.15/0.005625 * (0.005625 + 0.00375 + 0.0025)
    assert calibration.cone_stress(0.15, 2200.0) == pytest.approx(2200 * 9.81 / 6 * (0.15 / 0.005625) * 0.011875)


def test_eq5_is_the_weight_above_over_the_area_halved():
    z, rho = 0.08, 2300.0
    r_z = 0.1 - 0.05 * z / 0.3
    weight = rho * 9.81 * math.pi * (0.3 - z) / 3 * (r_z ** 2 + r_z * 0.05 + 0.05 ** 2)
    assert calibration.cone_stress(z, rho) == pytest.approx(weight / (math.pi * r_z ** 2) / 2)


def test_yield_height_solves_eq5():
    z = calibration.yield_height(338.8, 2218.8)  # M1's dynamic yield stress, our density
    assert 0 < z < 0.3
    assert calibration.cone_stress(z, 2218.8) == pytest.approx(338.8, rel=1e-9)
    assert calibration.yield_height(5000.0, 2218.8) == 0.0  # stiffer than the base stress: no slump
    # a higher yield stress is reached lower in the cone
    assert calibration.yield_height(600.0, 2218.8) < z


def test_band_peaks_take_the_mean_of_the_largest_forces_per_10_mm():
    heights = np.array([0.001, 0.002, 0.009, 0.011, 0.012, 0.025])
    forces = np.array([1.0, 3.0, 2.0, 10.0, 20.0, 7.0])
    bands = calibration.band_peak_forces(heights, forces, band=0.01, top=2)
    assert [round(c, 4) for c, _ in bands] == [0.005, 0.015, 0.025]
    assert [f for _, f in bands] == [2.5, 15.0, 7.0]
    assert calibration.calibrated_force(heights, forces, 0.013, top=2) == 15.0


def test_calibrate_runs_the_four_steps_with_a_simulation_callback():
    from extrudem.model import mix
    m = mix.get_mix("M1")
    rng = np.random.default_rng(0)
    h = rng.uniform(0, 0.3, 5000)
    f = 0.1 * (0.3 - h) + rng.uniform(0, 0.001, 5000)  # forces growing with depth
    result = calibration.calibrate(m, lambda mix_: (h, f))
    z = result["yield_height_m"]
    assert result["stress_at_yield_height_Pa"] == pytest.approx(m.rheology.dynamic_yield_stress)
    band = np.floor(z / 0.01)
    top10 = np.sort(f[np.floor(h / 0.01) == band])[::-1][:10]
    assert result["max_comp_force_N"] == pytest.approx(top10.mean())
    # the band's population: 5000 heights uniform over 300 mm, so about 167 in a 10 mm band
    assert result["band_contacts"] == int(np.sum(np.floor(h / 0.01) == band))
    assert 120 < result["band_contacts"] < 215


def _yade(script, *args):
    import subprocess

    from extrudem import runtime
    done = subprocess.run(runtime.yade_command("-n", "-x", runtime.ROOT / "scenarios" / script, *map(str, args)),
                          env=runtime.yade_environment(), capture_output=True, text=True)
    assert done.returncode == 0, done.stdout[-800:] + done.stderr[-800:]


@pytest.fixture(scope="module")
def calibrated_m1(tmp_path_factory):
    """M1 at `test`: seed 1 through `extrudem slump`, which calibrates (into s/calibration) and then runs the slump
    test; seeds 2 and 3 calibrated only. Returns (the slump's result, the three calibration folders)."""
    import subprocess
    import sys

    from extrudem import runtime
    from extrudem.results import read_json
    tmp_path = tmp_path_factory.mktemp("calibrated")
    done = subprocess.run([sys.executable, "-m", "extrudem", "slump", "--mix", "M1", "--preset", "test", "--out",
                           tmp_path / "s"], capture_output=True, text=True, cwd=runtime.ROOT)
    assert done.returncode == 0, done.stdout[-800:] + done.stderr[-800:]
    folders = [tmp_path / "s" / "calibration", tmp_path / "c2", tmp_path / "c3"]  # seeds 1, 2, 3
    for seed, folder in zip((2, 3), folders[1:]):
        _yade("calibrate.py", "--mix", "M1", "--preset", "test", "--seed", seed, "--out", folder)
    return read_json(tmp_path / "s" / "slump.json"), folders


def error_as_paper(simulated, measured):
    """The paper's relative error, |sim - exp| / sim (Sec. 4.2: M1's slump |163 - 140| / 163 = 14.1 %)."""
    return abs(simulated - measured) / simulated


def test_calibrated_force_is_stable_across_packing_seeds_and_the_slump_meets_table_2(calibrated_m1):
    from extrudem.results import read_json
    s, folders = calibrated_m1
    forces = []
    for folder in folders:
        c = read_json(folder / "calibration.json")
        assert c["stress_at_yield_height_Pa"] == pytest.approx(338.8, rel=1e-6)  # Eq. 5 met at Z_y
        forces.append(c["max_comp_force_N"])
    median = sorted(forces)[1]
    # stated tolerance: every seed within 25 % of the median (a coarse x4 packing, ~450 particles)
    assert all(abs(f / median - 1) <= 0.25 for f in forces), forces
    assert s["comp_factor"] == read_json(folders[0] / "calibration.json")["comp_factor"]
    # Table 2, M1: slump 140 mm. Tolerance of the coarse test preset: 25 % (the paper's own model: 14.1 %)
    assert s["slump_m"] == pytest.approx(0.140, rel=0.25)
    # Table 2's slump flow, 230 mm, is narrower than a yield-stress fluid's spread on a frictionless plate even
    # at the static yield stress (261 mm, whose slump would be 39 mm, not 140): the real plate held the base,
    # the paper's walls (friction 0.05) do not. The model's spread must lie between the continuum's at the
    # static and at the dynamic yield stress (Schowalter & Christensen; extrudem.evidence.continuum)
    from extrudem.evidence import continuum
    from extrudem.model import mix
    m = mix.get_mix("M1")
    narrowest = continuum.slump(m.rheology.static_yield_stress, m.density)[1]
    widest = continuum.slump(m.rheology.dynamic_yield_stress, m.density)[1]
    assert narrowest <= s["slump_flow_m"] <= widest, (narrowest, s["slump_flow_m"], widest)


def test_the_slump_is_table_2_s_within_the_paper_s_own_error(calibrated_m1):
    """Table 2, M1: slump 140 mm; the paper's model is 14.1 % off (its convention, Sec. 4.2). Chosen before the run:
    the same band for ours, at `test` (a coarse x4 packing: a hint, not the paper's resolution)."""
    s, _ = calibrated_m1
    assert error_as_paper(s["slump_m"], 0.140) <= 0.141, s["slump_m"]


@pytest.mark.xfail(strict=True, reason="measured at 77fffdb (test, seed 1, factor 13.69): slump flow 369 mm, 37.7 % "
                   "off as the paper counts (|369 - 230| / 369; the paper's model 3.4 %); issue 15: the spread is ours")
def test_the_slump_flow_is_table_2_s_within_the_paper_s_own_error(calibrated_m1):
    """Table 2, M1: slump flow 230 mm; the paper's model is 3.4 % off (238 mm)."""
    s, _ = calibrated_m1
    assert error_as_paper(s["slump_flow_m"], 0.230) <= 0.034, s["slump_flow_m"]


def test_the_factor_is_carried_to_the_particles_size_by_the_coarse_graining_rule():
    """k (s_cal / s)^0.46: unchanged at the calibration's own size, larger at finer sizes, and carrying it in two
    steps (4 -> 2 -> 1) is carrying it in one; a size outside (0, 10] is refused by name."""
    from extrudem.validate import ParameterError
    assert calibration.factor_at_scale(16.5, 3.0, 3.0) == pytest.approx(16.5, rel=1e-12)
    assert calibration.factor_at_scale(16.5, 3.0, 1.0) == pytest.approx(16.5 * 3 ** 0.46, rel=1e-12)
    two_steps = calibration.factor_at_scale(calibration.factor_at_scale(14.0, 4.0, 2.0), 2.0, 1.0)
    assert two_steps == pytest.approx(calibration.factor_at_scale(14.0, 4.0, 1.0), rel=1e-12)
    with pytest.raises(ParameterError, match=r"particles_at=0: must be in \(0, 10\]"):
        calibration.factor_at_scale(16.5, 3.0, 0.0)
    with pytest.raises(ParameterError, match=r"factor=-1: must be > 0"):
        calibration.factor_at_scale(-1.0, 3.0, 1.0)


def test_a_campaign_gives_each_test_the_factor_of_its_own_particle_size(tmp_path):
    """The `quick` slump runs the cone of its calibration (s = 3): the calibrated factor as it is; the extrusion runs
    real-size particles: the factor carried to s = 1. A calibration written before it recorded its scale is read at
    its preset's."""
    import json

    from extrudem.evidence import data
    from extrudem.runs import study
    observations = data.load_dataset(data.BUNDLED)[0]
    model = study.Model("quick")
    for recorded in ({"scale": 3.0}, {}):
        folder = model.folder(tmp_path) / "calibration-M1"
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "calibration.json").write_text(json.dumps({"comp_factor": 10.0, "preset": "quick", **recorded}))
        jobs = [j for j in study.test_jobs(observations, model, tmp_path, tmp_path) if " M1 " in f" {j.name} "]
        factors = {j.script.rsplit("/", 1)[1]: float(j.args[j.args.index("--comp-factor") + 1]) for j in jobs}
        assert factors["slump.py"] == pytest.approx(10.0, rel=1e-12)
        assert factors["extrude.py"] == pytest.approx(10.0 * 3 ** 0.46, rel=1e-12)
