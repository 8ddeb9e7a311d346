# The force-separation curve of the hard-core/soft-shell law, as YADE computes it (YADE script).
#
#   bin/yade-extrudem -n -x docs/plot_contact_law.py docs/force-separation.png
#
# Two particles (cores 2 mm, shells 0.5 mm, extrudem.model.lawtester.material()) are driven through
# compression into the cores, unloading into tension, reloading, and separation to rupture.
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

from extrudem.model import lawtester as lt

out = sys.argv[1] if len(sys.argv) > 1 else "docs/force-separation.png"
m = lt.material()
driver, ids = lt.pair_scene(m, m)
legs = [((-1, 0, 0), 0.05e-3 + 0.7e-3, "loading: shells, then cores"),
        ((1, 0, 0), 0.4e-3, "unloading into tension yield"),
        ((-1, 0, 0), 0.1e-3, "reloading"),
        ((1, 0, 0), 0.3e-3 + 1.6e-3, "yield, hardening, softening, rupture")]
fig, ax = plt.subplots(figsize=(7, 4.2), dpi=110)
for direction, distance, label in legs:
    start = len(driver.rows)
    driver.leg(direction, distance)
    rows = [r for r in driver.rows[start:] if r["real"]]
    ax.plot([-1e3 * r["overlap"] for r in rows], [1e3 * r["normal_force"] for r in rows], label=label)
ax.axhline(0, color="k", lw=0.5)
ax.axvline(0, color="k", lw=0.5)
ax.set_xlabel("gap between the shells s = -h [mm]  (negative: shells overlap)")
ax.set_ylabel("normal force [mN]  (compression +)")
ax.set_title("Law2_ScGeom_HcssPhys_HardCoreSoftShell, two particles in YADE")
ax.set_ylim(-15, 40)
ax.legend(fontsize=8, loc="upper right")
fig.tight_layout()
fig.savefig(out)
print(f"wrote {out}")
