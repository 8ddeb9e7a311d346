"""The bundled measurements are the paper's; malformed datasets are rejected with row and column named."""
import pytest

from extrudem import data

# Table 2 of Sun et al., typed from the paper's text: static, dynamic yield stress [Pa],
# plastic viscosity [Pa s], slump [mm], slump flow [mm].
TABLE_2 = {"M1": (1118.7, 338.8, 139.0, 140, 230), "M2": (1070.5, 319.8, 93.7, 155, 270),
           "M3": (999.0, 290.4, 90.0, 160, 275)}


def test_every_table_2_value_is_bundled_with_its_provenance():
    observations, reference, mixes = data.bundled()
    index = {(o.experiment, o.mix): o for o in observations if o.provenance.endswith("Table 2")}
    for mix, (tau_s, tau_d, mu, slump, flow) in TABLE_2.items():
        assert index["static_yield_stress", mix].value == tau_s
        assert index["dynamic_yield_stress", mix].value == tau_d
        assert index["plastic_viscosity", mix].value == mu
        assert index["slump", mix].value == pytest.approx(slump * 1e-3)
        assert index["slump_flow", mix].value == pytest.approx(flow * 1e-3)
    assert len(index) == 15
    assert {m: v["fineness_modulus"] for m, v in mixes.items()} == {"M1": 3.3, "M2": 2.9, "M3": 2.5}
    assert all(o.provenance.startswith("Sun et al.") for o in observations + reference)


def test_papers_own_simulated_values_are_a_separate_set():
    observations, reference, _ = data.bundled()
    forces = {(o.mix, round(o.nozzle * 1e3)): o.value for o in reference if o.experiment == "extrusion_force"
              and o.value == o.value}
    assert forces == {("M1", 35): 17.4, ("M1", 15): 175.2}  # Sec. 4.4, at 15 s
    m1 = next(o for o in reference if o.experiment == "slump" and o.mix == "M1")
    assert (m1.value, m1.relative_error) == (pytest.approx(0.163), 0.141)  # Sec. 4.2
    assert not any(o.experiment == "extrusion_force" and o.value == 175.2 for o in observations)


def write(tmp_path, text):
    path = tmp_path / "observations.csv"
    path.write_text(text)
    return path


HEADER = "experiment,mix,nozzle_mm,time_s,value,unit,uncertainty,bound,provenance,note\n"


@pytest.mark.parametrize("body, message", [
    ("slump,M1,,,14O,mm,,,lab book,\n", r"row 2, column 'value': '14O' is not a number"),
    ("slump,M1,,,140,inch,,,lab book,\n", r"row 2, column 'unit': 'inch' is not a unit of slump"),
    ("slump,M1,,,140,mm,,,lab book,\nspread,M1,,,1,mm,,,lab,\n", r"row 3, column 'experiment': 'spread'"),
    ("slump,M1,,,140,mm,5,,,\n", r"row 2, column 'provenance'"),
    ("clogging,M1,15,,2,flag,,,lab,\n", r"row 2, column 'value': clogging is 0 or 1"),
])
def test_malformed_rows_are_named(tmp_path, body, message):
    with pytest.raises(data.DataError, match=message):
        data.load_observations(write(tmp_path, HEADER + body))


def test_missing_column_is_named(tmp_path):
    path = write(tmp_path, "experiment,mix,value,unit\nslump,M1,140,mm\n")
    with pytest.raises(data.DataError, match=r"missing column\(s\) nozzle_mm, time_s, uncertainty, bound, provenance"):
        data.load_observations(path)


def test_units_are_converted_to_si(tmp_path):
    obs = data.load_observations(write(tmp_path, HEADER + "extrusion_force,M1,20,15,0.2,kN,0.01,,lab,\n"))
    assert (obs[0].value, obs[0].uncertainty, obs[0].nozzle, obs[0].time) == (200.0, 10.0, 0.02, 15.0)
