"""How well does a signature interpolated between the default probes match the model run at the strength itself?

Each of the eight hidden cases of bench/hidden_campaign.py (effect, strength x) is run on the probe packings 1-3 at
x, beside the default probes there (the null bench's runs). Per case, against the measured mean paired difference
Δ(x) = mean over the probe packings of y(x, p) − y(0, p) (common random numbers, so the packing scatter mostly
cancels), two interpolations of the probes' Δ: linear in the strength x (``ensemble.Response`` as it is) and linear in
the probe grid's own coordinate u = asinh(x / scale) (``diagnose.Probe.coordinate``). Reported: each one's error in
units of the likelihood's σ of one observation (RMS over the observations), and the strength a noise-free fit finds
on data = ensemble mean + Δ(x) with the case's first hidden dataset's uncertainties (x itself if the interpolation
were exact). The likelihood and ensemble are those of the hidden dataset's rotation (bench/hidden_coverage.py).

    python3 bench/interpolation_check.py --out /tmp/null-calibration [--first-seed 325]

OUT: the folder of bench/null_calibration.py and bench/hidden_coverage.py (its runs and hidden data).
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from extrudem.diagnosis import diagnose, statistics, ensemble
from extrudem.model import effects  # noqa: E402
from extrudem.results import write_json  # noqa: E402
from hidden_campaign import HIDDEN  # noqa: E402
from null_calibration import PACKINGS, add_probe_seeds, ensembles, probe_tag  # noqa: E402


class Values:
    """Noise-free 'measurements': residual = prediction − values."""

    def __init__(self, values):
        self.values = values

    def residuals(self, predicted):
        return predicted - self.values


class InCoordinate:
    """A Response interpolated linearly in u(x) instead of x, on its own span: what statistics.fit_one takes."""

    def __init__(self, response, u):
        self.effect, self.low, self.high, self.strengths = response.effect, response.low, response.high, response.strengths
        self.u = u
        self.warped = ensemble.Response(response.effect, [u(x) for x in response.strengths], response.deltas,
                                        response.variances, response.scales, response.scale_dof)

    def __call__(self, x):
        return self.warped(self.u(x))


def arguments(description):
    """The options both signature benches share (this one and bench/residual_along_signature.py)."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--preset", default="test")
    ap.add_argument("--pool", type=int, default=40)
    ap.add_argument("--packings", type=int, default=PACKINGS)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", required=True)
    add_probe_seeds(ap)
    return ap


class Signatures:
    """The null bench's ensembles and runs under OUT, and a hidden dataset diagnosed (no refinement) beside the
    effect's signature at its true strength, measured on the probe packings (runs made if missing)."""

    def __init__(self, a, progress=print):
        self.root, self.preset = Path(a.out).resolve(), a.preset
        self.probe_seeds, self.tag = tuple(a.probe_seeds), probe_tag(a.probe_seeds)
        self.catalogue = diagnose.probes(effects.catalogue_via_yade())
        self.rotations = ensembles(a.pool, a.packings, 4, self.probe_seeds)
        self.done = diagnose.Runs(diagnose.YadeSimulator(self.root / "runs", a.workers, progress=progress))

    def diagnosed(self, label, rotation, folder):
        """The hidden dataset ``label`` diagnosed (no refinement) against rotation ``rotation``'s ensemble."""
        c = diagnose.Case(self.root / "hidden" / label, self.root / (folder + self.tag) / label, self.preset,
                          self.rotations[rotation % len(self.rotations)][1])
        diagnose._diagnose([c], self.done, self.probe_seeds, sorted(self.catalogue), self.catalogue, 0.1, 0, None)
        return c

    def case(self, label, rotation, name, x, folder):
        """(the diagnosed case, the measured mean paired difference at x on the probe packings)."""
        seeds, done = self.probe_seeds, self.done
        c = self.diagnosed(label, rotation, folder)
        spec = self.catalogue[name].spec(name, x)
        done([(c, c.model(s, spec)) for s in seeds])
        return c, np.mean([done.get(c, c.model(s, spec))[c.keep] - done.get(c, c.model(s))[c.keep] for s in seeds],
                          axis=0)


def main():
    ap = arguments(__doc__.split("\n\n")[0])
    ap.add_argument("--first-seed", type=int, default=325, help="the hidden data of bench/hidden_coverage.py")
    a = ap.parse_args()
    bench = Signatures(a)
    root, catalogue = bench.root, bench.catalogue
    rows = []
    for i, (name, x, _) in enumerate(HIDDEN):
        label = f"{name}={x:g}-{a.first_seed + 3 * i}"      # replicate 0 of case i: rotation i mod 4
        c, measured = bench.case(label, i, name, x, "interpolation")
        sigma = c.likelihood.sigma()
        lik = ensemble.Likelihood(Values(c.p0 + measured), c.sigma_meas, c.p0, c.scatter,
                                  deviations=c.likelihood.deviations)
        row = {"case": label, "effect": name, "strength": x, "probes": list(catalogue[name].strengths),
               "signature_size": float(np.sqrt(np.mean((measured / sigma) ** 2)))}
        for key, response in (("linear_in_x", c.responses[name]),
                              ("linear_in_u", InCoordinate(c.responses[name], catalogue[name].coordinate))):
            error = response(x)[0] - measured
            fit = statistics.fit_one(lik, response)
            row[key] = {"rms_error_over_sigma": float(np.sqrt(np.mean((error / sigma) ** 2))),
                        "fit": fit.strengths[0], "interval68": list(fit.interval)}
        rows.append(row)
        print(f"{label}: |Δ|/σ {row['signature_size']:.2f}; error/σ in x {row['linear_in_x']['rms_error_over_sigma']:.2f}"
              f" (fit {row['linear_in_x']['fit']:.3g}), in u {row['linear_in_u']['rms_error_over_sigma']:.2f} "
              f"(fit {row['linear_in_u']['fit']:.3g})", flush=True)
    better = sum(r["linear_in_u"]["rms_error_over_sigma"] < r["linear_in_x"]["rms_error_over_sigma"] for r in rows)
    print(f"linear in u closer in {better} of {len(rows)}")
    write_json(root / f"interpolation-check-from{a.first_seed}{bench.tag}.json", {"rows": rows, "u_closer": better})


if __name__ == "__main__":
    main()
