"""The ledger of model versions on a dataset: which effects at which strengths, and their errors.

One CSV row per version (``ledger.csv``), rewritten atomically; a version already in the ledger is
replaced where it stands, not repeated. ``plot`` draws the error against the versions in the order they were added, so
the fall of the error as effects join the model is one picture.
"""
import csv
import io
import time
from pathlib import Path

from extrudem.results import write_atomic

COLUMNS = ("version", "effects", "preset", "seed", "observations", "chi2", "reduced_chi2", "mean_relative_error",
           "failing", "sigma", "dataset", "added")


def read(path):
    path = Path(path)
    if not path.is_file():
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def record(path, version, effects, preset, seed, observations, chi2, reduced_chi2, mean_relative_error, failing,
           dataset, sigma="measurement and packing scatter"):
    """Add the row of ``version`` (its label), or replace it where it stands, and rewrite the ledger. ``sigma``
    says what the χ²'s uncertainties hold (``extrudem compare`` alone knows only the measurement's)."""
    rows = read(path)
    row = {"version": version, "effects": effects or "none", "preset": preset, "seed": seed,
                 "observations": observations, "chi2": f"{chi2:.6g}", "reduced_chi2": f"{reduced_chi2:.6g}",
                 "mean_relative_error": f"{mean_relative_error:.6g}", "failing": failing, "sigma": sigma, "dataset": str(dataset),
                 "added": time.strftime("%Y-%m-%d %H:%M:%S")}
    where = [i for i, r in enumerate(rows) if r["version"] == version]
    if where:
        rows[where[0]] = row
    else:
        rows.append(row)
    buf = io.StringIO()
    w = csv.DictWriter(buf, COLUMNS, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    write_atomic(path, buf.getvalue())
    return rows


def plot(path, png):
    """Reduced χ² and mean relative error per version, in ledger order."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = read(path)
    labels = [r["version"] for r in rows]
    fig, ax = plt.subplots(figsize=(max(4.5, 1.6 * len(rows)), 3.4))
    x = range(len(rows))
    ax.plot(x, [float(r["reduced_chi2"]) for r in rows], "o-", color="tab:blue", label="reduced χ²")
    ax.axhline(1.0, color="tab:blue", lw=0.6, ls=":")
    ax.set_yscale("log")
    ax.set_ylabel("reduced χ²", color="tab:blue")
    ax2 = ax.twinx()
    ax2.plot(x, [100 * float(r["mean_relative_error"]) for r in rows], "s--", color="tab:red", label="mean error")
    ax2.set_ylabel("mean relative error [%]", color="tab:red")
    ax2.set_ylim(bottom=0)
    ax.set_xticks(list(x), labels, fontsize=8)
    ax.set_title("error as effects are added", fontsize=9)
    fig.tight_layout()
    tmp = Path(png).with_name(f".{Path(png).name}.part.png")
    fig.savefig(tmp, dpi=90)
    plt.close(fig)
    tmp.replace(png)
    return png
