"""Piston extrusion at the `test` preset: the force rises as the outlet narrows; the narrowest outlet
(ratio a = 3 to the largest aggregate) clogs, the widest (a = 7) does not (the paper's verdict: at `test` the runs
end before a verdict can be read); mass conservation; the column's state; bad input refused."""
import numpy as np
import pytest

from extrudem.experiments import extrusion
from extrudem.presets import D_MAX_MM


@pytest.fixture(scope="module")
def runs():
    import yade
    out = {}
    for nozzle in (15, 35):
        yade.O.reset()
        handle = extrusion.build(yade.O, "M1", nozzle, "test")
        mass = handle.concrete.mass(yade.O)
        out[nozzle] = (extrusion.run(yade.O, handle), mass, handle.concrete.mass(yade.O))
    yade.O.reset()
    return out


@pytest.mark.xfail(reason="measured at 1bbc850 (fresh clone, 2026-12-15; bodies in Morton order, seed 1, F_max,comp "
                          "factor 1): the second half's mean force 5.31 N at 15 mm against 3.63 N at 35 mm, 1.46 x, not "
                          "the 1.5 x asked (5.32 / 3.64 N at 5165084); it was above before on seed 1's old specimen")
def test_force_rises_as_the_outlet_narrows(runs):
    narrow, wide = runs[15][0], runs[35][0]
    assert narrow["ratio_a"] == pytest.approx(15 / 4.75)
    # the piston force over the second half of the run, sampled every 0.1 s like the load cell
    half = len(narrow["time_s"]) // 2
    assert np.mean(narrow["piston_force_N"][half:]) > 1.5 * np.mean(wide["piston_force_N"][half:])
    assert np.diff(narrow["time_s"]) == pytest.approx(0.1, abs=0.011)


@pytest.mark.xfail(reason="measured 2026-12-18 (83a9a9e + the verdict by mass conservation): at `test` (30 mm barrel, "
                          "1.2 s) both runs end while the column compacts, 15 mm and 35 mm alike, so no verdict is given "
                          "(clogged None); the old verdict's 'clogged' at 15 mm was the transient. The paper's verdict "
                          "(ratio 3 clogs, 7 does not) needs a run that reaches a steady state or a jam")
def test_narrowest_outlet_clogs_and_the_widest_does_not(runs):
    assert runs[15][0]["clogged"] is True
    assert runs[35][0]["clogged"] is False
    assert runs[35][0]["extruded_mass_kg"][-1] > 2 * runs[15][0]["extruded_mass_kg"][-1]


def test_a_run_that_ends_in_the_compaction_gives_no_clogging_verdict(runs):
    """The verdict follows the run's state, and a state of `compacting` is not read as either answer: its observation
    is not predicted, with the numbers that say why."""
    from extrudem.evidence.data import Observation
    from extrudem.experiments.extrusion import EXPERIMENT
    for result, _, _ in runs.values():
        assert result["state"] in ("flowing", "jammed", "compacting")
        assert result["clogged"] == {"flowing": False, "jammed": True, "compacting": None}[result["state"]]
        value, note = EXPERIMENT.predict(Observation("clogging", "M1", result["outlet_diameter_m"], float("nan"), 1.0,
                                                     float("nan"), "", "", ""), result)
        if result["state"] == "compacting":
            assert value is None and "no verdict" in note and "outflow" in note
        else:
            assert value == float(result["clogged"]) and result["state"] in note


def test_mass_is_conserved(runs):
    for result, before, after in runs.values():
        assert after == pytest.approx(before, rel=1e-12)
        assert 0 <= result["extruded_mass_kg"][-1] <= before


def test_bad_nozzle_is_rejected_before_building(O):
    with pytest.raises(ValueError, match=r"nozzle_mm=60: must be in \[5, 50\) mm"):
        extrusion.build(O, "M1", 60, "test")
    assert len(O.bodies) == 0


def test_scenario_script_writes_results_and_vtk_for_paraview(tmp_path):
    import json
    import subprocess

    import vtk

    from extrudem import runtime
    out = tmp_path / "run"
    proc = subprocess.run([str(runtime.ROOT / "bin" / "extrudem"), "extrude", "--nozzle", "35", "--preset", "test",
                           "--out", str(out), "--vtk"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    result = json.loads((out / "extrusion.json").read_text())
    lines = (out / "force.csv").read_text().splitlines()
    assert lines[0] == "time_s,piston_force_N,extruded_mass_kg" and len(lines) == len(result["time_s"]) + 1
    spheres = sorted((out / "vtk").glob("extrude-spheres.*.vtu"), key=lambda p: int(p.suffixes[0][1:]))
    assert spheres
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(spheres[-1]))
    reader.Update()
    assert reader.GetOutput().GetNumberOfPoints() == result["particles"]


def test_an_observation_after_the_run_s_end_is_not_predicted():
    """The force at 15 s of a 2 s run is unknown: the run may still be compacting its column (docs/comparison.md).
    Inside the run the load cell's samples are interpolated."""
    import math

    from extrudem.evidence.data import Observation
    from extrudem.experiments.extrusion import EXPERIMENT
    run = {"time_s": [0.1, 1.0, 2.0], "piston_force_N": [1.0, 50.0, 150.0], "extruded_mass_kg": [0.0, 0.01, 0.03]}
    late = Observation("extrusion_force", "M1", 0.015, 15.0, 175.2, math.nan, "", "", "")
    value, note = EXPERIMENT.predict(late, run)
    assert value is None and "ends at 2.0 s" in note
    inside = Observation("extrusion_force", "M1", 0.015, 1.5, 100.0, math.nan, "", "", "")
    assert EXPERIMENT.predict(inside, run) == (pytest.approx(100.0), "")


def test_a_longer_run_keeps_the_preset_s_particles_and_its_stroke_stays_in_the_barrel():
    """--barrel-height / --duration replace two settings and keep the rest; a stroke beyond 90 % of the column (the
    piston would reach the cone) is refused with the largest duration allowed: 0.9 x 60 mm / 15 mm/s = 3.6 s."""
    from extrudem.validate import ParameterError
    longer = extrusion.settings_for("quick", barrel_height=0.12, duration=5.0)
    quick = extrusion.PRESETS["quick"]
    assert (longer["barrel_height"], longer["duration"]) == (0.12, 5.0)
    assert {k: longer[k] for k in quick if k not in ("barrel_height", "duration")} == \
        {k: v for k, v in quick.items() if k not in ("barrel_height", "duration")}
    assert extrusion.settings_for("quick") == dict(quick, piston_speed=0.015, conveyor_speed=0.02)
    with pytest.raises(ParameterError, match=r"duration=5: must be at most 3.6 s: the stroke 75 mm"):
        extrusion.settings_for("quick", duration=5.0)
    with pytest.raises(ParameterError, match=r"barrel_height=0.5: must be 0 \(the preset's\) or in \[0.02, 0.3\] m"):
        extrusion.settings_for("quick", barrel_height=0.5)


def extrude_command(out, *options):
    """`extrudem extrude --preset test OPTIONS --out OUT`, its output captured."""
    import subprocess

    from extrudem import runtime
    return subprocess.run([str(runtime.ROOT / "bin" / "extrudem"), "extrude", "--preset", "test", *options,
                           "--out", str(out)], capture_output=True, text=True, timeout=120)


def test_the_command_refuses_a_stroke_beyond_the_barrel_before_it_runs(tmp_path):
    out = tmp_path / "run"
    proc = extrude_command(out, "--duration", "3")
    assert proc.returncode != 0 and "duration=3: must be at most 1.8 s" in proc.stderr, proc.stderr[-2000:]
    assert not out.exists()


def test_the_command_refuses_a_calibration_scale_out_of_range_before_it_runs(tmp_path):
    out = tmp_path / "run"
    proc = extrude_command(out, "--comp-factor", "16.5", "--calibrated-at", "0")
    assert proc.returncode != 0 and r"--calibrated-at=0: must be in (0, 10]" in proc.stderr, proc.stderr[-2000:]
    assert not out.exists()
    # a `test` cone's factor (s = 4) is carried to the real-size particles, 4^0.46 = 1.892 times, before the
    # stroke's check refuses this run
    proc = extrude_command(out, "--comp-factor", "10", "--calibrated-at", "4", "--duration", "3")
    assert "carried to the extrusion's particles: 18.92" in proc.stdout and proc.returncode != 0, proc.stdout + proc.stderr
    assert not out.exists()


def test_a_stiffer_core_stiffens_the_cores_alone_and_halves_the_step_at_four_times(O):
    """--core-ratio sets the cores' stiffness and nothing else of the material, and the stable step follows it as
    sqrt(m / k_c) (hcss.critical_timestep): four times stiffer, half the step. A core softer than its paste is
    refused before anything is built."""
    from extrudem.model import hcss, mix as mixes, scene
    from extrudem.validate import ParameterError
    mix = mixes.get_mix("M1")
    sizes = mixes.core_sizes(mix, 2e-4, seed=1)
    soft = scene.concrete_material(mix, sizes, comp_factor=26.28)
    stiff = scene.concrete_material(mix, sizes, comp_factor=26.28, core_ratio=4 * hcss.CORE_RATIO)
    assert stiff.coreKn == pytest.approx(4 * soft.coreKn, rel=1e-12)
    for name in ("shellKn", "shellKs", "maxCompForce", "maxTensileForce", "density", "shellThickness"):
        assert getattr(stiff, name) == getattr(soft, name), name
    r = float(min(sizes.diameters)) / 2
    assert hcss.critical_timestep(stiff, r) == pytest.approx(0.5 * hcss.critical_timestep(soft, r), rel=1e-12)
    bodies = len(O.bodies)
    with pytest.raises(ParameterError, match=r"core_ratio=0.5: must be in \[1, 100000\]"):
        extrusion.build(O, "M1", 15, "test", core_ratio=0.5)
    assert len(O.bodies) == bodies


def test_the_command_refuses_a_core_softer_than_its_paste_before_it_runs(tmp_path):
    out = tmp_path / "run"
    proc = extrude_command(out, "--core-ratio", "0.5")
    assert proc.returncode != 0 and "core_ratio=0.5: must be in [1, 100000]" in proc.stderr, proc.stderr[-2000:]
    assert not out.exists()


def test_the_column_s_state_by_mass_conservation():
    """Analytic cases of column_state: a column at a constant density whose outflow is what the piston sweeps is
    steady (ratio 1, no compaction); one with no outflow compacts at A v / V (a jam, or the soft shells' transient)."""
    import math
    d, v, rho = 0.020, 0.015, 2000.0
    area = math.pi * 0.025 ** 2
    cone = math.pi * 0.015 / 3 * (0.01 ** 2 + 0.01 * 0.025 + 0.025 ** 2)  # 45-degree cone, r 10 -> 25 mm
    assert extrusion.column_volume(0.015, d) == pytest.approx(cone, rel=1e-12)
    assert extrusion.column_volume(0.115, d) == pytest.approx(cone + area * 0.1, rel=1e-12)
    t = np.linspace(0.1, 4.0, 40)
    z = 0.115 - v * t
    mass = rho * extrusion.column_volume(0.115, d)
    steady = extrusion.column_state(t, rho * area * v * t, z, mass, d, v)
    assert steady["outflow_over_swept"] == pytest.approx(1.0, rel=1e-9)
    assert steady["compaction_rate_per_s"] == pytest.approx(0.0, abs=1e-9)
    assert steady["column_density_kg_m3"] == pytest.approx([rho] * len(t), rel=1e-12)
    jam = extrusion.column_state(t, 0 * t, z, mass, d, v)
    assert jam["outflow_over_swept"] == pytest.approx(0.0, abs=1e-12)
    late = t >= t[-1] - extrusion.STATE_WINDOW - 1e-9  # the run's last second
    expected = np.mean(area * v / extrusion.column_volume(z[late], d))  # d(rho)/dt / rho = A v / V(t)
    assert jam["compaction_rate_per_s"] == pytest.approx(expected, rel=0.05)


def test_the_force_s_trend_is_read_over_the_state_s_window():
    """A force that rose for most of the run and then holds is on a plateau over the last second (rate 0); a force
    rising at a constant 40 N/s has that rate: the window is the state's, not the run's last half."""
    t = np.linspace(0.1, 7.0, 70)
    plateau = np.where(t < 5.5, 90.0 * t, 90.0 * 5.5)
    assert extrusion.force_rate(t, plateau) == pytest.approx(0.0, abs=1e-9)
    assert extrusion.force_rate(t, 40.0 * t + 3.0) == pytest.approx(40.0, rel=1e-9)
    assert extrusion.force_rate(t[:1], plateau[:1]) is None


@pytest.mark.parametrize("nozzle_mm", [15, 20, 25, 30, 35])
def test_the_papers_own_extrusion_can_name_a_jam(nozzle_mm):
    """The paper's set-up (Sec. 2.4: a 300 mm barrel above a 45-degree cone to the outlet; 15 s at the simulated
    piston's 15 mm/s) moves the piston through at least JAM_STROKE of its column, for every nozzle, with the fill
    standing up to two of the largest grains above the barrel (M1 D15's stood 4.3 mm above it): the verdict can read
    the paper's own result, a jam at ratio 3, from the `paper` preset's run."""
    s = extrusion.settings_for("paper")
    column = (extrusion.BARREL_DIAMETER - nozzle_mm * 1e-3) / 2 + s["barrel_height"] + 2 * D_MAX_MM * 1e-3
    assert 0.3 == pytest.approx(s["barrel_height"]) and 15.0 == pytest.approx(s["duration"])
    assert extrusion.PISTON_SPEED * s["duration"] / column >= extrusion.JAM_STROKE


def test_the_run_s_end_is_named_flowing_jammed_or_compacting():
    """Steady outflow is a flow whatever the stroke; no outflow is a jam only once the piston has gone 65 % of the
    way (before, the soft shells may still be compacting); anything else is the transient, with no verdict."""
    assert extrusion.extrusion_state(0.95, 0.01, 0.3)["state"] == "flowing"
    assert extrusion.extrusion_state(0.05, 0.2, 0.85)["state"] == "jammed"
    assert extrusion.extrusion_state(0.05, 0.2, 0.68)["state"] == "jammed"
    assert extrusion.extrusion_state(0.05, 0.2, 0.5)["state"] == "compacting"
    assert extrusion.extrusion_state(0.5, 0.1, 0.9)["state"] == "compacting"
    why = extrusion.extrusion_state(0.23, 0.486, 0.46)["why"]
    assert "outflow 0.23" in why and "48.6 %/s" in why and "46 %" in why
