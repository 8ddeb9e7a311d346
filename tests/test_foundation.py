"""The foundation: YADE 2025.2.0 built from source, our plugin loaded, set-up errors explained."""
import json
import os
import subprocess
from pathlib import Path

import pytest

from extrudem import runtime

OUR_CLASSES = {
    "Material": ["HcssMat"],
    "IPhys": ["HcssPhys"],
    "IPhysFunctor": ["Ip2_HcssMat_HcssMat_HcssPhys", "Ip2_FrictMat_HcssMat_HcssPhys"],
    "LawFunctor": ["Law2_ScGeom_HcssPhys_HardCoreSoftShell"],
    "HcssEffect": ["HcssHerschelBulkley", "HcssRollingResistance", "HcssThixotropy", "HcssWallSlip"],
}


def test_yade_is_2025_2_0_built_for_debian_python():
    import yade
    assert yade.config.version == "2025.2.0"
    assert "VTK" in yade.config.features and "OPENMP" in yade.config.features
    assert "GUI" not in yade.config.features


def test_our_classes_are_registered_with_yade():
    import yade
    for base, names in OUR_CLASSES.items():
        children = yade.system.childClasses(base)
        for name in names:
            assert name in children, f"{name} is not a registered {base}"
    # the plugin came from this checkout's build, not from somewhere else
    libdir = Path(os.environ["EXTRUDEM_YADE_LIBDIR"])
    plugin = (libdir / "extrudem" / "libextrudem.so").resolve()
    assert plugin == (runtime.BUILD / "plugin" / "libextrudem.so").resolve()


def test_bad_parameter_is_rejected_with_name_value_and_range():
    import yade
    with pytest.raises(ValueError, match=r"HcssMat.shellThickness=-0.001: must be > 0"):
        yade.HcssMat(shellThickness=-1e-3)
    m = yade.HcssMat()
    with pytest.raises(ValueError, match=r"HcssMat.contactAngle=3: must be in \[0, pi/2\]"):
        m.contactAngle = 3.0


def test_launcher_runs_a_settling_box_to_static_equilibrium(tmp_path):
    """README command 1 in small: particles of ours settle; the walls carry their weight."""
    out = tmp_path / "demo"
    proc = subprocess.run([str(runtime.ROOT / "bin" / "extrudem"), "demo", "--out", str(out), "--particles", "60"],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    result = json.loads((out / "result.json").read_text())
    assert result["particles"] == 60
    assert result["contacts"] > 30
    # Statics: sum of the walls' vertical reactions equals the total weight at rest.
    assert result["equilibrium_ratio"] == pytest.approx(1.0, abs=0.02)


def test_yade_own_test_suite_passes():
    proc = subprocess.run(runtime.yade_command("--test"), env=runtime.yade_environment(),
                          capture_output=True, text=True, timeout=1800)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]


def test_yade_own_check_suite_passes():
    proc = subprocess.run(runtime.yade_command("--check"), env=runtime.yade_environment(),
                          capture_output=True, text=True, timeout=1800)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]


def _setup(tmp_path, **env):
    return subprocess.run([str(runtime.SETUP)], capture_output=True, text=True, timeout=600,
                          env={**os.environ, "EXTRUDEM_CACHE": str(tmp_path / "cache"), **env})


def test_setup_rejects_a_tarball_with_a_wrong_checksum(tmp_path):
    bad = tmp_path / "yade_2025.2.0.orig.tar.bz2"
    bad.write_bytes(b"not YADE")
    proc = _setup(tmp_path, EXTRUDEM_YADE_SOURCE=str(bad))
    assert proc.returncode != 0
    assert "checksum mismatch" in proc.stderr and "42702372" in proc.stderr
    assert "EXTRUDEM_YADE_SOURCE" in proc.stderr  # says what to do


def test_setup_reports_a_missing_tarball(tmp_path):
    proc = _setup(tmp_path, EXTRUDEM_YADE_SOURCE=str(tmp_path / "nowhere.tar.bz2"))
    assert proc.returncode != 0
    assert "nowhere.tar.bz2: no such file or folder" in proc.stderr


def test_setup_reports_a_missing_system_package(tmp_path):
    listing = tmp_path / "packages.txt"
    listing.write_text("python3\nextrudem-no-such-package\n")
    proc = _setup(tmp_path, EXTRUDEM_PACKAGES_FILE=str(listing), EXTRUDEM_NO_INSTALL="1")
    assert proc.returncode != 0
    assert "missing Debian packages: extrudem-no-such-package" in proc.stderr
    assert "apt-get install extrudem-no-such-package" in proc.stderr
    assert not (tmp_path / "cache").exists()  # stopped before doing anything else


def test_extrudem_help_lists_the_commands():
    proc = subprocess.run([str(runtime.ROOT / "bin" / "extrudem"), "--help"], capture_output=True, text=True)
    assert proc.returncode == 0
    for command in ("setup", "yade", "demo", "test"):
        assert command in proc.stdout
