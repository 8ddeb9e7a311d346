"""Output helpers of the scenario scripts: resumable results, CSV, VTK for ParaView."""
import csv
import io
from pathlib import Path

from .results import write_atomic


COMMON = dict(data="", comp_factor=1.0, effects="")  # dataset folder ('' = bundled), F_max,comp factor, effects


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
    from . import effects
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
