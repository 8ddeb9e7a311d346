"""Where things are, and the environment that makes YADE load the extrudem plugin.

``tools/setup`` builds YADE once per machine (cached outside the checkout), builds our
plugin in this checkout's ``build/`` and writes ``build/env.sh``. This module runs it
and reads that file, so Python code can start YADE processes with our classes loaded.
"""
import hashlib
import os
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "build"
ENV_FILE = BUILD / "env.sh"
SETUP = ROOT / "tools" / "setup"
# Debian's interpreter: YADE was compiled against it, never a pyenv one on the PATH.
PYTHON = "/usr/bin/python3"
YADE_VERSION = "2025.2.0"


class SetupError(RuntimeError):
    """tools/setup failed; its own message went to stderr."""


def run_setup(quiet=False):
    """Run tools/setup (idempotent; seconds when nothing changed)."""
    out = subprocess.DEVNULL if quiet else None
    rc = subprocess.call([str(SETUP)], stdout=out)
    if rc != 0:
        raise SetupError(f"tools/setup failed with exit code {rc} (its message is above)")


def read_env_file(path=ENV_FILE):
    """The variables ``build/env.sh`` exports, as a dict (expanded by bash itself)."""
    if not Path(path).is_file():
        raise SetupError(f"{path} is missing: run tools/setup (or ./bin/extrudem setup) first")
    names = ("YADE_PREFIX", "EXTRUDEM_YADE_BIN", "EXTRUDEM_YADE_LIBDIR", "PYTHONPATH")
    script = f". '{path}' && " + " && ".join(f'printf "%s\\0" "${{{n}}}"' for n in names)
    values = subprocess.run(["bash", "-c", script], check=True, capture_output=True,
                            env={"PATH": "/usr/bin:/bin", "PYTHONPATH": os.environ.get("PYTHONPATH", "")}
                            ).stdout.decode().split("\0")
    return dict(zip(names, values))


def yade_environment(base=None):
    """A copy of ``base`` (default os.environ) with our YADE prefix and Python path set."""
    env = dict(os.environ if base is None else base)
    env.update(read_env_file())
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


def yade_command(*args):
    """argv that runs YADE with our plugin: Debian's python3 on YADE's own launcher."""
    return [PYTHON, read_env_file()["EXTRUDEM_YADE_BIN"], *map(str, args)]


def code_version():
    """What this checkout's runs are made by: a short SHA-256 of YADE's version and every source file of the plugin
    (``pkg/extrudem``), of ``py/extrudem`` and of ``scenarios``, by path and content (sources, not the built library,
    whose bytes differ between clones of one commit; every extrudem command rebuilds the plugin from them first).
    Computed anew at every call (a few ms): a long campaign sees an edit or a pull made while it runs."""
    h = hashlib.sha256(YADE_VERSION.encode())
    sources = [*(ROOT / "pkg" / "extrudem").rglob("*.[ch]pp"), *(ROOT / "py" / "extrudem").rglob("*.py"),
               *(ROOT / "scenarios").glob("*.py")]
    for f in sorted(sources):
        h.update(f.relative_to(ROOT).as_posix().encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:16]
