"""The packing cache (scenario_io.packed): runs that differ only in their effects share one packing, and a run
from the cache is the run without it."""
import argparse
import json
import subprocess

import pytest

from extrudem import runtime
from extrudem.experiments import scenario_io


def args(**kw):
    base = dict(mix="M3", preset="test", seed=1, out="a", vtk=0, data="", comp_factor=10.0, effects="",
                packings="p", data_dir=None, effect_spec={})
    return argparse.Namespace(**dict(base, **kw))


def test_the_key_follows_what_shapes_the_packing_and_nothing_else():
    key = scenario_io.packing_key("slump", args())
    assert scenario_io.packing_key("slump", args(out="b", effects="rolling-resistance=0.1", vtk=1)) == key
    for change in (dict(comp_factor=10.5), dict(seed=2), dict(mix="M2"), dict(preset="quick")):
        assert scenario_io.packing_key("slump", args(**change)) != key, change
    assert scenario_io.packing_key("extrude", args()) != key


def slump(tmp_path, name, *extra):
    out = tmp_path / name
    proc = subprocess.run(runtime.yade_command("-n", "-x", runtime.ROOT / "scenarios" / "slump.py", "--mix", "M3",
                                               "--preset", "test", "--comp-factor", "10", "--out", out, *extra),
                          env=runtime.yade_environment(), capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads((out / "slump.json").read_text()), proc.stdout


def test_a_run_from_the_cache_is_the_run_without_it(tmp_path):
    cache = tmp_path / "packings"
    plain, _ = slump(tmp_path, "plain")
    first, log1 = slump(tmp_path, "first", "--packings", cache)
    again, log2 = slump(tmp_path, "again", "--packings", cache)
    assert "packing: saved" in log1 and "packing: loaded" in log2
    assert len(list(cache.glob("slump-*.yade.gz"))) == 1
    for key in ("slump_m", "slump_flow_m", "mass_after_kg", "particles", "pfc_porosity"):
        assert first[key] == again[key], key  # both continue from the file
        assert first[key] == pytest.approx(plain[key], rel=1e-9), key  # save/load loses nothing
