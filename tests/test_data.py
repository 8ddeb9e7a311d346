"""The bundled measurements are the paper's; malformed datasets are rejected with row and column named."""
import pytest

from extrudem.evidence import data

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


# Each of these started a campaign before the rows were checked against their physical ranges (issue 19).
@pytest.mark.parametrize("body, message", [
    ("slump,M1,,,nan,mm,,,lab,\n", r"row 2, column 'value': 'nan' is not a finite number"),
    ("slump,M1,,,inf,mm,,,lab,\n", r"row 2, column 'value': 'inf' is not a finite number"),
    ("slump,M1,,,1e400,mm,,,lab,\n", r"row 2, column 'value': '1e400' is not a finite number"),
    ("slump,M1,,,-140,mm,,,lab,\n", r"row 2, column 'value': slump of -140 mm is outside \[0, 300\] mm"),
    ("slump,M1,,,400,mm,,,lab,\n", r"row 2, column 'value': slump of 400 mm is outside \[0, 300\] mm \(from nothing "
                                   r"to the cone's height\)"),
    ("slump,M1,,,1e300,mm,,,lab,\n", r"row 2, column 'value': slump of 1e\+300 mm is outside \[0, 300\] mm"),
    ("slump,M1,,,0.4,m,,,lab,\n", r"slump of 0.4 m is outside \[0, 0.3\] m"),
    ("slump_flow,M1,,,150,mm,,,lab,\n", r"row 2, column 'value': slump_flow of 150 mm is outside \[200, 2645.75\] mm"),
    ("slump,M1,,,140,mm,-5,,lab,\n", r"row 2, column 'uncertainty': -5 mm is outside \[0, inf\) mm"),
    ("slump,M1,,,140,mm,nan,,lab,\n", r"row 2, column 'uncertainty': 'nan' is not a finite number"),
    ("extrusion_force,M1,-20,15,100,N,,,lab,\n", r"row 2, column 'nozzle_mm': -20 mm is outside \[5, 50\) mm"),
    ("extrusion_force,M1,80,15,100,N,,,lab,\n", r"row 2, column 'nozzle_mm': 80 mm is outside \[5, 50\) mm"),
    ("extrusion_force,M1,50,15,100,N,,,lab,\n", r"column 'nozzle_mm': 50 mm is outside \[5, 50\) mm"),
    ("extrusion_force,M1,20,-5,100,N,,,lab,\n", r"row 2, column 'time_s': -5 s is outside \[0, 60\] s"),
    ("extrusion_force,M1,20,15,-3,N,,,lab,\n", r"row 2, column 'value': extrusion_force of -3 N is outside \[0, inf\) N"),
    ("extrusion_force,M1,,15,100,N,,,lab,\n", r"row 2, column 'nozzle_mm': extrusion_force needs the outlet diameter"),
    ("slump,M1,20,,140,mm,,,lab,\n", r"row 2, column 'nozzle_mm': slump has no nozzle; leave it empty"),
    ("static_yield_stress,M1,,30,1000,Pa,,,lab,\n", r"row 2, column 'time_s': static_yield_stress is not timed"),
    ("dynamic_yield_stress,M1,,,-5,Pa,,,lab,\n", r"row 2, column 'value': dynamic_yield_stress of -5 Pa is outside"),
    ("filament_width,M1,20,,0,mm,,,lab,\n", r"filament_width of 0 mm is outside \(0, 200\] mm"),
    ("clogging,M1,15,,1,flag,,lower,lab,\n", r"row 2, column 'bound': clogging is 0 or 1, it has no bounds"),
    ("slump,M1,,,140,mm,,,lab,,surplus\n", r"row 2: 11 cells, but the header names 10 columns"),
])
def test_out_of_range_rows_are_named_with_the_allowed_range(tmp_path, body, message):
    with pytest.raises(data.DataError, match=message):
        data.load_observations(write(tmp_path, HEADER + body))


def test_spreadsheet_files_load_bom_crlf_blank_rows_and_dropped_trailing_cells(tmp_path):
    rows = "slump,M1,,,140,mm,5,,lab,\r\n,,,,,,,,,\r\n\r\nextrusion_force,M1,20,15,100,N,,,lab\r\n"
    path = tmp_path / "observations.csv"
    path.write_bytes(b"\xef\xbb\xbf" + (HEADER.replace("\n", "\r\n") + rows).encode())
    obs = data.load_observations(path)
    assert [(o.experiment, o.value, o.note) for o in obs] == [("slump", 0.14, ""), ("extrusion_force", 100.0, "")]
    assert obs[1].source.endswith("row 5")  # the line a user finds in an editor, blank lines counted


@pytest.mark.parametrize("raw, message", [
    (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", r"observations.csv: not a text file \(a NUL byte at byte 8\)"),
    (b"\xff\xfee\x00x\x00", r"observations.csv: UTF-16 text; save it as UTF-8"),
    (HEADER.encode() + "slump,M1,,,140,mm,,,labor Müller,\n".encode("latin-1"),
     r"observations.csv, row 2: not UTF-8 text \(byte \d+: b'\\xfc'\)"),
    (HEADER.replace(",", ";").encode(), r"missing column\(s\) .*; the header looks separated by ';'"),
    ((HEADER.rstrip() + ",mix\n").encode(), r"row 1: column\(s\) mix appear twice"),
])
def test_files_that_are_no_csv_of_ours_are_named(tmp_path, raw, message):
    path = tmp_path / "observations.csv"
    path.write_bytes(raw)
    with pytest.raises(data.DataError, match=message):
        data.load_observations(path)


def test_a_duplicated_observation_names_both_rows(tmp_path):
    body = "slump,M1,,,140,mm,,,lab,\nslump_flow,M1,,,230,mm,,,lab,\nslump,M1,,,150,mm,,,lab,repeat\n"
    with pytest.raises(data.DataError, match=r"row 2 and row 4: the same observation twice \(slump of M1\)"):
        data.load_observations(write(tmp_path, HEADER + body))
    # the same quantity at another time or nozzle is another observation
    body = "extrusion_force,M1,20,5,100,N,,,lab,\nextrusion_force,M1,20,10,120,N,,,lab,\nextrusion_force,M1,25,5,90,N,,,lab,\n"
    assert len(data.load_observations(write(tmp_path, HEADER + body))) == 3


def test_dataset_checks_across_rows_and_files(tmp_path):
    import shutil
    shutil.copytree(data.BUNDLED, tmp_path / "d")
    obs = tmp_path / "d" / "observations.csv"
    text = obs.read_text()
    obs.write_text(text.replace("static_yield_stress,M2,,,1070.5", "static_yield_stress,M2,,,300"))
    with pytest.raises(data.DataError, match=r"observations.csv, row 7, column 'value': the static yield stress of M2, "
                                             r"300 Pa, is below its dynamic yield stress 319.8 Pa \(row 8\)"):
        data.load_dataset(tmp_path / "d")
    obs.write_text(text.replace("plastic_viscosity,M3,,,90.0,Pa s,,,Sun et al. Table 2,\n", ""))
    with pytest.raises(data.DataError, match=r"mix M3 has no plastic_viscosity row"):
        data.load_dataset(tmp_path / "d")
    obs.write_text(text)
    mixes = tmp_path / "d" / "mixes.csv"
    mixes.write_text(mixes.read_text() + "M1,3.0,0.35,1.25,4.75,again\n")
    with pytest.raises(data.DataError, match=r"mixes.csv, row 2 and row 5: mix 'M1' twice"):
        data.load_dataset(tmp_path / "d")
    mixes.write_text(MIX_HEADER + "M1,5.2,0.35,1.25,4.75,lab\n")
    with pytest.raises(data.DataError, match=r"mixes.csv, row 2, column 'fineness_modulus': 5.2 is outside \(1, 4.5\)"):
        data.load_dataset(tmp_path / "d")


MIX_HEADER = "mix,fineness_modulus,water_binder,sand_binder,max_aggregate_mm,provenance\n"


def test_a_constructed_dataset_reads_back_in_si(tmp_path):
    """A closed-form world's values go in SI, are written in each observable's usual unit (mm, N, g) and read back
    in SI: the unit mix-up that voided session 25's calibration bench (heights answered in mm against data read in m)
    cannot recur where the helper is used."""
    from extrudem.diagnosis import synth
    keys = [("slump", "M3", "", "0.5"), ("slump_flow", "M3", "", ""), ("extrusion_force", "M2", "30", "1.2"),
            ("extruded_mass", "M2", "30", "1.2")]
    values = [0.152, 0.3805, 41.5, 0.0803]
    folder = synth.write_dataset(tmp_path / "world", synth.constructed_rows(keys, values, 0.03, "constructed (test)"))
    observations = data.load_dataset(folder)[0]
    got = {(o.experiment, o.mix): o for o in observations if o.provenance == "constructed (test)"}
    for (experiment, mix, _, _), v in zip(keys, values):
        assert got[experiment, mix].value == pytest.approx(v, rel=1e-6)
        assert got[experiment, mix].uncertainty == pytest.approx(0.03 * v, rel=1e-5)
    lines = (folder / "observations.csv").read_text().splitlines()
    assert any(line.startswith("slump,M3,,0.5,152,mm,") for line in lines), lines
