"""Our plugin is there however users start YADE: a script, the interactive shell, yade-batch, python3."""
import subprocess

from extrudem import runtime

BIN = runtime.ROOT / "bin"


def test_interactive_shell_has_our_classes(tmp_path):
    proc = subprocess.run([str(BIN / "yade-extrudem"), "-n"], input='print("W", HcssMat().shellThickness)\nexit()\n',
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert "W 0.0005" in proc.stdout, proc.stdout[-2000:] + proc.stderr[-2000:]


def test_batch_table_runs_every_job_with_our_plugin(tmp_path):
    (tmp_path / "params.table").write_text("description thickness\nthin 0.4e-3\nthick 0.6e-3\n")
    (tmp_path / "job.py").write_text(
        "from yade import utils\nimport yade\nutils.readParamsFromTable(thickness=0.5e-3)\n"
        "from yade.params import table\nprint('RESULT', yade.HcssMat(shellThickness=table.thickness).shellThickness)\n")
    proc = subprocess.run([str(BIN / "yade-extrudem-batch"), "params.table", "job.py"], capture_output=True, text=True,
                          timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-2000:]
    logs = "".join(p.read_text() for p in tmp_path.glob("job.py.*.log"))
    assert "RESULT 0.0004" in logs and "RESULT 0.0006" in logs


def test_debian_python3_imports_yade_with_our_classes():
    proc = subprocess.run([runtime.PYTHON, "-c", "import yade; print(yade.Law2_ScGeom_HcssPhys_HardCoreSoftShell().effects)"],
                          env=runtime.yade_environment(), capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and "[]" in proc.stdout, proc.stderr[-2000:]


def test_scenario_runs_from_a_batch_table_and_a_rerun_resumes(tmp_path):
    """yade-batch with our scenario script: parameters from the table, results written, reruns skip."""
    # YADE tables hold Python expressions: strings are quoted
    (tmp_path / "slump.table").write_text(f"description mix preset out\nm3 'M3' 'test' '{tmp_path}/m3'\n")
    script = tmp_path / "slump.py"  # a user's copy: yade-batch writes its logs beside the script
    script.write_text((runtime.ROOT / "scenarios" / "slump.py").read_text())
    proc = subprocess.run([str(BIN / "yade-extrudem-batch"), "slump.table", "slump.py"], capture_output=True, text=True,
                          timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-2000:]
    result = tmp_path / "m3" / "slump.json"
    assert result.is_file()
    import json
    assert json.loads(result.read_text())["mix"] == "M3"
    stamp = result.stat().st_mtime_ns
    again = subprocess.run(runtime.yade_command("-n", "-x", script, "--mix", "M3", "--out", tmp_path / "m3"),
                           env=runtime.yade_environment(), capture_output=True, text=True, timeout=600)
    assert again.returncode == 0 and "nothing to do" in again.stdout
    assert result.stat().st_mtime_ns == stamp


def test_the_test_command_runs_the_files_it_is_given_or_else_the_whole_suite():
    from extrudem import cli, runtime
    assert cli._test_targets([]) == [str(runtime.ROOT / "tests")]
    assert cli._test_targets(["-q", "-k", "drainage"]) == [str(runtime.ROOT / "tests")]
    assert cli._test_targets(["tests/test_drainage.py", "-q"]) == []
    assert cli._test_targets(["tests/test_drainage.py::test_below_the_yield_gradient_nothing_moves"]) == []
