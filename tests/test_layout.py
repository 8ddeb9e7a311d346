"""The package's folders are the pipeline's stages, and imports point down it (docs/architecture.md):
model ← experiments ← runs ← diagnosis, with evidence beside them, imported by all and importing none of model,
experiments' modules or runs. Read from the sources (every import, at module level or inside a function), so a
new arrow up the pipeline fails here with the module and the line that made it."""
import ast
import importlib
import importlib.util
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "py" / "extrudem"
SHARED = {"presets", "validate", "results", "runtime"}
STAGES = ("model", "experiments", "runs", "evidence", "diagnosis")
# what each stage may import besides itself and the shared modules
MAY = {"model": {"evidence"},
       "experiments": {"model", "evidence"},
       "runs": {"model", "experiments", "evidence"},
       "evidence": set(),               # besides the experiments' registry, which every stage may read
       "diagnosis": {"model", "experiments", "runs", "evidence"},
       "shared": set()}
PURE = {"diagnosis.statistics", "diagnosis.ensemble", "diagnosis.coverage"}  # statistics on arrays only


def modules():
    for f in sorted(PKG.rglob("*.py")):
        rel = f.relative_to(PKG).with_suffix("").parts
        if rel[-1] in ("__init__", "__main__") and len(rel) == 1:
            continue
        yield ".".join(p for p in rel if p != "__init__"), f


def stage(name):
    """The stage of a module inside extrudem: a stage folder's name, 'shared', or 'registry' for the experiments'
    package itself (its registry, as distinct from the experiment modules)."""
    head = name.split(".")[0]
    if name == "experiments":
        return "registry"
    if head in STAGES:
        return head
    return "shared" if head in SHARED else head


def imports(path):
    """[(line, module inside extrudem, or 'yade')] of every import in the file."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            if node.level:
                raise AssertionError(f"{path}:{node.lineno}: a relative import; the package imports absolutely")
            if node.module == "extrudem":
                out += [(node.lineno, a.name) for a in node.names]
            elif node.module.startswith("extrudem."):
                base = node.module[len("extrudem."):]
                out += [(node.lineno, f"{base}.{a.name}" if base in STAGES and (PKG / base / f"{a.name}.py").is_file()
                         else base) for a in node.names]
            elif node.module.split(".")[0] == "yade":
                out.append((node.lineno, "yade"))
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "yade":
                    out.append((node.lineno, "yade"))
                elif a.name.startswith("extrudem."):
                    out.append((node.lineno, a.name[len("extrudem."):]))
    return out


def violations(name, found):
    """The imports ``found`` ([(line, target)], as imports() gives) of the module ``name`` that go against the
    pipeline: [(line, target)]."""
    mine = stage(name)
    allowed = MAY["experiments" if mine == "registry" else mine]
    bad = []
    for line, target in found:
        if target == "yade":
            # the YADE side lives in the model and the experiments (inside functions: test_no_yade_at_import);
            # the diagnosis reaches it only through its simulator, i.e. through runs
            if mine not in ("model", "experiments", "registry"):
                bad.append((line, target))
            continue
        theirs = stage(target)
        if target == "cli":
            bad.append((line, target))
        elif theirs in (mine, "shared") or {mine, theirs} == {"registry", "experiments"}:
            continue
        elif theirs == "registry" and mine != "shared":
            continue   # the registry is declarations: every stage may read it
        elif name in PURE and theirs != "evidence":
            bad.append((line, target))
        elif theirs not in allowed:
            bad.append((line, target))
    return bad


@pytest.mark.parametrize("name,path", [pytest.param(m, f, id=m) for m, f in modules() if m != "cli"])
def test_imports_point_down_the_pipeline(name, path):
    assert stage(name) in MAY or stage(name) == "registry", f"{name}: in no stage folder and not shared"
    bad = violations(name, imports(path))
    assert not bad, f"{path.relative_to(PKG.parents[1])}: imports against the pipeline (line, module): {bad}"


def test_every_module_sits_in_a_stage_or_is_shared():
    loose = sorted(f.name for f in PKG.glob("*.py"))
    assert set(loose) == {f"{m}.py" for m in SHARED} | {"__init__.py", "__main__.py", "cli.py"}, loose


def test_the_check_sees_an_arrow_up_the_pipeline(tmp_path):
    """The check itself: an evidence module importing a runs module inside a function, a pure statistics module
    importing the model, and the model importing the diagnosis are caught with their lines; the model reading
    evidence and the diagnosis's orchestration reading runs are not."""
    f = tmp_path / "x.py"
    f.write_text("import math\n\ndef f():\n    from extrudem.runs import study\n    return study\n")
    assert imports(f) == [(4, "runs.study")]
    assert violations("evidence.data", imports(f)) == [(4, "runs.study")]
    assert violations("diagnosis.diagnose", imports(f)) == []
    assert violations("diagnosis.statistics", [(7, "model.mix")]) == [(7, "model.mix")]
    assert violations("model.mix", [(3, "diagnosis.synth"), (4, "evidence.data")]) == [(3, "diagnosis.synth")]
    assert violations("evidence.report", [(2, "experiments"), (9, "yade")]) == [(9, "yade")]


def test_no_yade_at_import():
    """Every module imports in plain Python (the `extrudem` command runs without YADE): yade is imported inside the
    functions that build or run a scene, never at a module's top, except by the interactive law tester."""
    top = {}
    for name, path in modules():
        tree = ast.parse(path.read_text())
        for node in tree.body:
            for sub in ast.walk(node) if isinstance(node, (ast.If, ast.Try)) else [node]:
                if isinstance(sub, ast.Import) and any(a.name.split(".")[0] == "yade" for a in sub.names) or \
                        isinstance(sub, ast.ImportFrom) and (sub.module or "").split(".")[0] == "yade":
                    top.setdefault(name, []).append(sub.lineno)
    assert set(top) <= {"model.lawtester"}, top


def test_every_import_of_the_package_names_something_that_exists():
    """Every ``from extrudem... import name`` in the package, the tests, the scenarios and the benches names a module
    or an attribute that is there: imports inside functions run only when the function does, and a name moved
    between modules would otherwise fail at that moment, in a user's run (the modules import without YADE)."""
    root = PKG.parents[1]
    missing = []
    for path in sorted([*PKG.rglob("*.py"), *(root / "tests").glob("*.py"), *(root / "scenarios").glob("*.py"),
                        *(root / "bench").rglob("*.py")]):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "extrudem":
                module = importlib.import_module(node.module)
                for a in node.names:
                    if not hasattr(module, a.name) and importlib.util.find_spec(f"{node.module}.{a.name}") is None:
                        missing.append(f"{path.relative_to(root)}:{node.lineno}: {node.module}.{a.name}")
    assert not missing, missing
