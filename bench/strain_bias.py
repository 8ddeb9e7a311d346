"""The incompressibility's strain against the particles' size, under one uniform compression of real packings.

HcssIncompressibility takes a particle's volumetric strain from the spherical caps it loses to its contacts. Where two
spheres' caps are cut decides how a compression is shared among sizes: at the radical plane (the spheres' intersection
circle; the code until 2026-12-18) or at the plane dividing the centres' distance in the ratio of the radii (since).
A Voronoi cell would give every interior particle of a uniformly compressed packing the same strain, 3 e; the caps
give what this script measures. For each packing: the extrusion's barrel packing of ``extrusion.build`` (every
particle as packed), all particle positions scaled by 1 - e about the middle of the interior, the strain of each
interior particle (farther than 2.5 of the largest radius from the barrel's wall, its bottom and the top) computed
here from the pair geometry by both definitions, and the mean strain of the smallest third by core over the
largest third's, the scatter among interior particles (sd / mean), and the mean number of contacts of both thirds.

    bin/yade-extrudem -n -x bench/strain_bias.py --preset quick --seeds 1 2 3 --strains 0.005 0.01
"""
import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))


def caps(pos, r, plane):
    """Per particle: the caps' volume [m3] lost to its overlapping neighbours, and the number of those neighbours."""
    lost, contacts = np.zeros(len(r)), np.zeros(len(r), int)
    pairs = np.array(sorted(cKDTree(pos).query_pairs(2 * r.max())))
    i, j = pairs[:, 0], pairs[:, 1]
    d = np.linalg.norm(pos[i] - pos[j], axis=1)
    touching = r[i] + r[j] > d
    i, j, d = i[touching], j[touching], d[touching]
    r1, r2 = r[i], r[j]
    x1 = (d ** 2 + r1 ** 2 - r2 ** 2) / (2 * d) if plane == "radical" else d * r1 / (r1 + r2)
    c1, c2 = r1 - x1, r2 - (d - x1)
    cap = lambda c, rr: np.pi * c * c * (3 * rr - c) / 3  # noqa: E731
    np.add.at(lost, i, cap(c1, r1))
    np.add.at(lost, j, cap(c2, r2))
    np.add.at(contacts, i, 1)
    np.add.at(contacts, j, 1)
    return lost, contacts


def measure(pos, r, core, strains):
    margin = 2.5 * r.max()
    axis = np.hypot(pos[:, 0], pos[:, 1])
    inner = (axis < axis.max() - margin) & (pos[:, 2] > pos[:, 2].min() + margin) & (pos[:, 2] < pos[:, 2].max() - margin)
    small = inner & (core <= np.quantile(core[inner], 1 / 3))
    big = inner & (core >= np.quantile(core[inner], 2 / 3))
    middle = pos[inner].mean(axis=0)
    rows = []
    for plane in ("radical", "ratio"):
        lost0, _ = caps(pos, r, plane)
        volume = 4 / 3 * np.pi * r ** 3 - lost0
        for e in strains:
            lost, contacts = caps(middle + (1 - e) * (pos - middle), r, plane)
            strain = (lost - lost0) / volume
            rows.append(dict(plane=plane, e=e, interior=int(inner.sum()),
                             small_over_big=float(strain[small].mean() / strain[big].mean()),
                             scatter=float(strain[inner].std() / strain[inner].mean()),
                             contacts_small=float(contacts[small].mean()), contacts_big=float(contacts[big].mean())))
    return rows


def main(argv):
    parser = argparse.ArgumentParser(prog="strain_bias.py")
    parser.add_argument("--preset", default="quick")
    parser.add_argument("--mix", default="M1")
    parser.add_argument("--nozzle", type=int, default=15)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--strains", type=float, nargs="+", default=[0.005, 0.01])
    args = parser.parse_args(argv)
    from yade import O
    from extrudem.experiments import extrusion
    print("| packing | plane | e | interior | small / big strain | scatter | contacts small / big |")
    print("|---|---|---|---|---|---|---|")
    for seed in args.seeds:
        handle = extrusion.build(O, args.mix, args.nozzle, args.preset, seed=seed)
        ids = list(handle.concrete.ids)
        pos = np.array([O.bodies[i].state.pos for i in ids])
        r = np.array([O.bodies[i].shape.radius for i in ids])
        core = r - np.array([O.bodies[i].material.shellThickness for i in ids])
        for row in measure(pos, r, core, args.strains):
            print(f"| {seed} | {row['plane']} | {row['e']:g} | {row['interior']} | {row['small_over_big']:.3f} | "
                  f"{row['scatter']:.3f} | {row['contacts_small']:.1f} / {row['contacts_big']:.1f} |")


main(sys.argv[1:])
