"""Helpers of the scenario scripts: parameters, resumable results, CSV, VTK for ParaView, the packing cache."""
import csv
import fcntl
import hashlib
import io
import os
import pickle
from pathlib import Path

from extrudem.results import write_atomic


# dataset folder ('' = bundled), F_max,comp factor, effects, packing cache folder ('' = none)
COMMON = dict(data="", comp_factor=1.0, effects="", packings="")
# arguments that do not change a packing (the dataset enters through its model inputs' digest; the checkpoint
# interval does: a checkpoint's reload reorders the interactions, so a packing saved as it went differs in its bits)
NOT_PACKING = ("out", "vtk", "effects", "effect_spec", "packings", "data", "data_dir")


def arguments(prog, defaults, argv):
    """A scenario's parameters: YADE batch table (``readParamsFromTable``) first, command line over it.
    Every key of ``defaults`` and COMMON is an option ``--key-name``; strings in tables are quoted."""
    import argparse

    from yade import utils
    defaults = dict(defaults, **COMMON)
    utils.readParamsFromTable(noTableOk=True, **defaults)
    from yade.params import table
    parser = argparse.ArgumentParser(prog=prog)
    for key, value in defaults.items():
        parser.add_argument(f"--{key.replace('_', '-')}", dest=key, type=type(value), default=getattr(table, key))
    args = parser.parse_args(argv)
    args.data_dir = args.data or None
    from extrudem.model import effects
    args.effect_spec = effects.parse(args.effects)  # checked before anything is built
    return args


def finished(folder, name):
    """A result already written (atomically) by an earlier run: a rerun skips it."""
    return (Path(folder) / name).is_file()


def write_csv(path, header, rows):
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(header)
    for row in rows:
        w.writerow([f"{float(v):.9g}" for v in row])
    write_atomic(path, buf.getvalue())


def add_vtk(omega, folder, name, every=2000):
    """YADE's VTKRecorder (spheres, facets, contact forces) into FOLDER/vtk/ for ParaView."""
    import yade
    Path(folder, "vtk").mkdir(parents=True, exist_ok=True)
    omega.engines = omega.engines + [yade.VTKRecorder(fileName=f"{folder}/vtk/{name}-", iterPeriod=every,
                                                      recorders=["spheres", "facets", "intr"])]


def code_digest():
    """What a packing is made by: the sources (runtime.code_version) and the plugin library as built."""
    from extrudem import runtime
    h = hashlib.sha256(runtime.code_version().encode())
    lib = Path(os.environ.get("EXTRUDEM_YADE_LIBDIR", "")) / "extrudem" / "libextrudem.so"
    if lib.is_file():
        st = lib.stat()
        h.update(f"{st.st_size} {st.st_mtime_ns}".encode())
    return h.hexdigest()[:12]


def packing_key(script, args):
    """File stem of a packing in the cache: the script, every argument that shapes the scene before the run
    (not the effects: they are switched on after packing), the dataset's model inputs and the code."""
    from extrudem.evidence.data import BUNDLED
    from extrudem.model.mix import inputs_digest
    shaping = sorted((k, str(v)) for k, v in vars(args).items() if k not in NOT_PACKING)
    inputs = inputs_digest(args.data_dir or BUNDLED)
    text = repr((script, shaping, inputs, code_digest()))
    return f"{script}-{hashlib.sha256(text.encode()).hexdigest()[:16]}"


def job_identity(args):
    """A run's arguments as text, its result folder and checkpoint interval aside: what a checkpoint belongs to."""
    return repr(sorted((k, v) for k, v in vars(args).items() if k not in ("out", "checkpoint_every", "effect_spec")))


def checkpoints(args, preset_every):
    """The run's extrudem.experiments.checkpoint.Checkpoint in ``args.out``; ``args.checkpoint_every`` resolved first (-1: the
    preset's ``preset_every``), so that the packing's key holds the interval used."""
    from extrudem.experiments import checkpoint
    args.checkpoint_every = checkpoint.interval(args.checkpoint_every, preset_every)
    return checkpoint.Checkpoint(args.out, args.checkpoint_every, job_identity(args), code_digest())


def resumed_or_packed(omega, script, args, saves, build):
    """The scene and handle to run: the checkpoint's when it was saved during the test, else the packing —
    ``build(resumed)`` going on from a checkpoint saved while packing (``resumed``: its handle, or None), through
    the packing cache (``packed``); then YADE's VTK recorder if ``args.vtk`` (a resumed test has it already)."""
    handle = saves.resume(omega)
    if handle is not None and handle.concrete.packing["stage"] == "done":
        return handle
    handle = packed(omega, script, args, lambda resumed=handle: build(resumed))
    if args.vtk:
        add_vtk(omega, args.out, script)
    return handle


def in_body_order(omega, handle):
    """The scene saved and loaded again in memory with its interactions sorted by their bodies' ids (YADE's
    ``serializeSorted``): the loaded scene holds interactions, geometries and physics in the bodies' order,
    which packing.morton_order made spatial. What the packing cache does on its way; returns the handle."""
    omega.interactions.serializeSorted = True
    omega.saveTmp("packed")
    omega.loadTmp("packed")
    return reattach(omega, handle)


def save_sorted(omega, path):
    """YADE's O.save of the scene to ``path`` (its suffix picks the format), the interactions sorted by their bodies'
    ids, atomically: through ``.<pid>-<name>`` in the same folder, synced, then renamed."""
    path = Path(path)
    tmp = path.with_name(f".{os.getpid()}-{path.name}")
    omega.interactions.serializeSorted = True
    omega.save(str(tmp))
    with open(tmp, "rb") as f:
        os.fsync(f.fileno())
    os.replace(tmp, path)


def reattach(omega, handle):
    """Point the handle's material at the loaded scene's own (a loaded scene holds new objects); returns it."""
    handle.concrete.material = omega.materials[handle.concrete.material.id]
    return handle


def packed(omega, script, args, build):
    """The scene and handle ``build()`` makes, taken from the packing cache ``args.packings`` when it holds
    them (YADE's O.save / O.load, the handle pickled beside). Runs that differ only in their effects then
    start from one packing and skip the settling. One process builds a key while the others wait on its lock
    file; every run, the first included, continues from the file, so all start identically; files are
    written atomically (a crash leaves none half-written). The interactions are saved sorted by their bodies'
    ids, so that the loaded scene holds them (and their geometry and physics) in the bodies' (Morton) order; without
    a cache the scene goes through the same save and load in memory, so a run is the same with or without it."""
    if not args.packings:
        return in_body_order(omega, build())
    folder = Path(args.packings)
    folder.mkdir(parents=True, exist_ok=True)
    stem = folder / packing_key(script, args)
    scene, meta = stem.with_suffix(".yade.gz"), stem.with_suffix(".handle")
    with open(stem.with_suffix(".lock"), "w") as lock:  # one builder per key; the others wait, then load
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (scene.is_file() and meta.is_file()):
            handle = build()
            save_sorted(omega, scene)
            write_atomic(meta, pickle.dumps(handle))
            print(f"packing: saved {scene}")
        else:
            print(f"packing: loaded {scene}")
    omega.load(str(scene))
    return reattach(omega, pickle.loads(meta.read_bytes()))
