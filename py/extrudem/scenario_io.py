"""Output helpers of the scenario scripts: resumable results, CSV, VTK for ParaView."""
import csv
import io
from pathlib import Path

from .results import write_atomic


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
