# The README's table of issue 15 from an `extrudem compare --seeds ...` report: every observation of the paper's
# data with the paper's model, ours (mean ± standard deviation over the packings, each packing's value for a
# clogging flag) and the measurement, and both errors, the paper's way |sim - exp| / sim and against the
# measurement (plain Python 3 with pandas).
#
#   python3 docs/paper_table.py results/paper-quick    # the folder holding comparison.csv
import math
import sys
from pathlib import Path

import pandas as pd

SCALE = {"slump": (1e3, "mm"), "slump_flow": (1e3, "mm"), "filament_width": (1e3, "mm"), "extrusion_force": (1, "N"),
         "clogging": (1, "")}

table = pd.read_csv(Path(sys.argv[1]) / "comparison.csv")
reference = pd.read_csv(Path(__file__).resolve().parent.parent / "data" / "paper" / "reference_model.csv")
seeds = [c for c in table.columns if c.startswith("predicted_seed")]
print(f"| observation | paper model | us `quick` ({len(seeds)} packings) | measured | ours: \\|sim − exp\\| / sim "
      "(paper's way) | ours: / exp |")
print("|---|---|---|---|---|---|")
for _, r in table.iterrows():
    if r.experiment not in SCALE:
        continue
    k, unit = SCALE[r.experiment]
    nozzle = "" if math.isnan(r.nozzle) else f" D{1e3 * r.nozzle:.0f}"
    bound = {"lower": "> ", "upper": "< "}.get(r.bound if isinstance(r.bound, str) else "", "")
    same_nozzle = reference.nozzle_mm.isna() if math.isnan(r.nozzle) else reference.nozzle_mm == round(1e3 * r.nozzle)
    ref = reference[(reference.experiment == r.experiment) & (reference.mix == r.mix) & same_nozzle
                    & reference.time_s.isna()]
    paper = ""
    if len(ref):
        v, e, b = ref.iloc[0].value, ref.iloc[0].relative_error, ref.iloc[0].bound
        if r.experiment == "clogging":
            paper = "clogged" if v else "not clogged"
        else:
            paper = (f"{v:g} {unit}" if v == v else "") + (f" ({'< ' if b == 'upper' else ''}{e:.1%})" if e == e else "")
    if r.experiment == "clogging":
        ours = ("clogged in " + f"{sum(bool(r[c]) for c in seeds if r[c] == r[c])} of {int(r.packings)}" if r.packings
                else "no verdict (the runs end while the column compacts)")
        measured = "clogged" if r.measured else "not clogged"
        errors = f"{int(r.packings_failing)} of {int(r.packings)} wrong", ""
    else:
        ours = f"{k * r.predicted:.0f} ± {k * r.predicted_sd:.0f} {unit}" if r.predicted == r.predicted else "not predicted"
        measured = f"{bound}{k * r.measured:g} {unit}"
        errors = (f"{r.error_as_paper:.1%}", f"{r.relative_error:.1%}") if r.predicted == r.predicted else ("", "")
    print(f"| {r.experiment.replace('_', ' ')} {r.mix}{nozzle} | {paper} | {ours} | {measured} | {errors[0]} | {errors[1]} |")
