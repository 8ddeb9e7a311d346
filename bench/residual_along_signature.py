"""Is the likelihood's covariance right along an effect's signature, on YADE's hidden data?

For every hidden dataset of bench/hidden_coverage.py (the eight cases × 3 on packings FIRST..), with the effect's
signature at the hidden strength measured on the probe packings (bench/interpolation_check.py's runs), the residual
r = data − (ensemble mean + Δ(x)) should have, along the direction w = C⁻¹Δ that the strength's fit reads, the
variance wᵀCw that the likelihood gives it (C at the estimated scales, with the signature's own variance at x): then
z = wᵀr / √(wᵀCw) is a standard normal draw, and the fit's 68 % interval holds the truth about 68 % of the time. A
variance of z above 1 is the width the intervals lack (√var z). Reported per case and over all.

    python3 bench/residual_along_signature.py --out /tmp/null-calibration --first-seed 325 [--first-seed 349 ...]
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from extrudem.evidence import misfit
from extrudem.results import write_json  # noqa: E402
from hidden_campaign import HIDDEN  # noqa: E402
from interpolation_check import Signatures, arguments  # noqa: E402


def _slope(response, x):
    """dΔ/dx of a piecewise-linear response at x: its segment's slope (the right one at a probe)."""
    grid = response._x
    k = min(max(int(np.searchsorted(grid, x, side="right")) - 1, 0), len(grid) - 2)
    return (response._y[k + 1] - response._y[k]) / (grid[k + 1] - grid[k])


def covariance_at(c, name, x, delta):
    """The likelihood's C at the estimated scales with the signature's own variance at x and the specimen's scale
    along ``delta`` (the signature at x), run by run."""
    _, variance, scale, _ = c.responses[name](x)
    lik = c.likelihood
    C = np.diag(lik.var_meas + variance) + lik.inflate * lik.scatter.absolute(lik.mean)
    for r in lik.scatter.runs:
        C[np.ix_(r.index, r.index)] += scale[r.index][0] * np.outer(delta[r.index], delta[r.index])
    return C


def main():
    ap = arguments(__doc__.split("\n\n")[0])
    ap.add_argument("--replicates", type=int, default=3)
    ap.add_argument("--first-seed", type=int, action="append", required=True)
    a = ap.parse_args()
    bench = Signatures(a, progress=None)
    rows = []
    for first in a.first_seed:
        for i, (name, x, _) in enumerate(HIDDEN):
            for j in range(a.replicates):
                label = f"{name}={x:g}-{first + a.replicates * i + j}"
                c, delta = bench.case(label, i + j, name, x, "along")
                C = covariance_at(c, name, x, delta)
                residual = misfit.Measured(c.obs).residuals(c.p0 + delta)
                w = np.linalg.solve(C, delta)
                z = float(w @ residual) / float(np.sqrt(w @ delta))
                # the direction a fit moves along: the interpolated response's slope at x (its segment's)
                t = _slope(c.responses[name], x)
                v = np.linalg.solve(C, t)
                z_t = float(v @ residual) / float(np.sqrt(v @ t))
                rows.append({"case": label, "effect": name, "strength": x, "z": z, "z_tangent": z_t,
                             "signature_over_sigma": float(np.sqrt(delta @ w))})
                print(f"{label}: z {z:+.2f}, along the slope {z_t:+.2f} (signature {rows[-1]['signature_over_sigma']:.2f}"
                      " in its own σ)", flush=True)
    z = np.array([r["z"] for r in rows])
    zt = np.array([r["z_tangent"] for r in rows])
    summary = {"rows": rows, "var_z": float(z.var(ddof=0) + z.mean() ** 2), "mean_z": float(z.mean()),
               "inside_1": float(np.mean(np.abs(z) <= 1)), "inside_2": float(np.mean(np.abs(z) <= 1.96)),
               "mean_z_tangent": float(zt.mean()), "mean_z2_tangent": float(np.mean(zt ** 2)),
               "inside_1_tangent": float(np.mean(np.abs(zt) <= 1))}
    for e in sorted({r["effect"] for r in rows}):
        ze = np.array([r["z"] for r in rows if r["effect"] == e])
        te = np.array([r["z_tangent"] for r in rows if r["effect"] == e])
        summary[e] = {"n": len(ze), "mean_z": float(ze.mean()), "mean_z2": float(np.mean(ze ** 2)),
                      "mean_z_tangent": float(te.mean()), "mean_z2_tangent": float(np.mean(te ** 2))}
        print(f"{e}: n {len(ze)}, mean z {ze.mean():+.2f}, mean z² {np.mean(ze ** 2):.2f}; along the slope "
              f"{te.mean():+.2f}, {np.mean(te ** 2):.2f}")
    print(f"all {len(z)}: mean z {z.mean():+.2f}, mean z² {summary['var_z']:.2f}, |z| <= 1 in {summary['inside_1']:.0%}, "
          f"<= 1.96 in {summary['inside_2']:.0%}; along the slope: mean {zt.mean():+.2f}, mean z² "
          f"{summary['mean_z2_tangent']:.2f}, |z| <= 1 in {summary['inside_1_tangent']:.0%}")
    write_json(bench.root / f"residual-along-signature-{'-'.join(map(str, a.first_seed))}{bench.tag}.json", summary)


if __name__ == "__main__":
    main()
