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
