"""Data with a hidden effect, at the `test` preset, on packings the diagnosis never uses: synth hides it,
diagnose must name it.

A measured specimen is never one of the model's packings, so every dataset here is made on a packing seed that
the diagnosis does not run (the data: 101-103 and 201-203; the diagnosis: 1-8). The cases, fixed before the
first run (2026-12-15), strengths from the physics and not from the probes:

* wall slip 1500 Pa, 3 % noise, packing 101: an interface yield stress far above the paste's (the class default,
  250 Pa) and outside the old default probe bracket (250-500 Pa);
* Herschel-Bulkley n - 1 = -0.4, 3 % noise, packing 102: shear thinning, n = 0.6, the usual cement paste;
* thixotropy 5 Pa/s, 3 % noise, packing 103: a printable mix's structuration rate (several Pa/s);
* three null sets, packings 201-203, noise 2, 3 and 4 %.

The diagnosis runs a reduced version of its defaults so that the campaign fits the suite: the base packings the
data ask for, at most eight (default: ten), three probes per effect across its physical range on two packings
(default: four on three), no refinement round (default: two; since session 17, for the suite's time: refinement made
about 45 of the module's 190 runs, and it is tested on the fake model of tests/test_diagnose_simulator.py), and
uncalibrated intervals (the bundled interval calibration was measured with three probe packings and four probes:
its coverage at these settings is not; extrudem.diagnosis.coverage is tested in tests/test_diagnosis.py). The
full defaults on eight hidden cases and five null sets: ``bench/hidden_campaign.py`` (docs/diagnosis.md).

Success, as issue 14 states it: the hidden effect ranked first and claimed, its strength inside the fit's 95 %
interval, and χ² after the fit inside the 95 % band of χ²(N − 1); a null set: no claim. A case that fails stays
here as ``xfail`` with its measured result.
"""
import json
from pathlib import Path

import pytest

from extrudem.diagnosis import diagnose, synth
from extrudem.model import effects
from extrudem.evidence import ledger, report

HIDDEN = {"wall-slip": (1500.0, 0.03, 101), "herschel-bulkley": (-0.4, 0.03, 102), "thixotropy": (5.0, 0.03, 103)}
NULLS = {"null-201": (0.02, 201), "null-202": (0.03, 202), "null-203": (0.04, 203)}
SETTINGS = dict(probe_seeds=(1, 2), probe_points=3, refine=0, most_packings=8, intervals=None)


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    root = tmp_path_factory.mktemp("hidden")
    runs = root / "runs"
    catalogue = effects.catalogue()
    cases = [(name, {name: {catalogue[name].attribute: x}}, seed, noise) for name, (x, noise, seed) in HIDDEN.items()]
    cases += [(name, {}, seed, noise) for name, (noise, seed) in NULLS.items()]
    made = synth.synth_many([(spec, root / name, None, seed, noise) for name, spec, seed, noise in cases], 0.0, 1,
                            "test", work=runs, progress=None)
    found = diagnose.diagnose_many([(folder, root / f"{name}-diagnosis") for (name, *_), (folder, _) in zip(cases, made)],
                                   "test", runs=runs, progress=None, catalogue=catalogue, **SETTINGS)
    return {name: {"data": folder, "key": json.loads(key.read_text()), "diagnosis": d}
            for (name, *_), (folder, key), d in zip(cases, made, found)}


def test_the_dataset_does_not_reveal_the_hidden_effect(campaign):
    c = campaign["wall-slip"]
    files = sorted(c["data"].iterdir())
    assert [f.name for f in files] == ["mixes.csv", "observations.csv"]
    text = "".join(f.read_text() for f in files).lower()
    for word in list(effects.catalogue()) + ["wall", "slip", "yieldstress", "effect", "seed", "hidden", "answer"]:
        assert word not in text, word
    assert c["key"]["effects"] == {"wall-slip": {"yieldStress": HIDDEN["wall-slip"][0]}}
    assert c["key"]["seed"] == 101 and 101 not in campaign["wall-slip"]["diagnosis"]["seeds"]


# Measured from a fresh clone (2026-12-15, commit 1bbc850, bodies in Morton order; 8 base packings, the rule's cap
# here). At 426f2fb (the old memory order) thixotropy failed too: fitted at 5.84, 95 % interval 5.11-7.57, chi2 503.8 ->
# 6.2; at 1bbc850 it passes by a hair (5.90, 95 % 4.97-8.74, chi2 447.7 -> 8.9): the verdict on a case this close
# moves with the packings' last bits, and the intervals' coverage on YADE is still issue 14's open point.
# Session 14 (17d4231 + the machine-independent specimen, measured on an AVX2 machine, which every machine now
# reproduces: earlier figures came from AVX-512 machines, whose numpy power made other specimens; see
# tests/test_mix_packing.py): wall slip 1500 -> 1620 (95 % 1060-2200; chi2 207.1 -> 7.9), passing; thixotropy 5 at
# 7.34 (95 % 5.71-10.0), failing. Session 15 (4d5217a: the cone full to its top, the slump read from its rim, so
# other specimens; measured on the suite's own runs of a fresh clone of 3218c04, whose report step the fix of
# 4d5217a then let finish): wall slip 1500 -> 1990 (95 % 1310-4190; chi2 269.2 -> 24.3) and thixotropy 5 -> 5.13
# (95 % 4.47-5.82; chi2 621.2 -> 8.9) pass; Herschel-Bulkley fails as below.
# Session 16 (the scatter per quantity and the test along the fit's direction, extrudem.diagnosis.ensemble / diagnosis; the
# suite's runs of session 15 re-diagnosed, refinement runs added where the new fits asked): wall slip 1500 -> 3520
# (95 % 1370-5839; chi2 353.0 -> 20.7) and thixotropy 5 -> 5.36 (95 % 4.55-6.25; chi2 940.1 -> 6.8) pass;
# Herschel-Bulkley fails as below; the three null sets get no claim (best p 0.12, 0.50, 0.77).
# Session 17 (the signature's variance counts the measured specimen's own response, (1 + 1/P_j) var_p; the suite's runs
# re-diagnosed): with one refinement round wall slip 1500 -> 3290 (95 % 1205-5908; chi2 353.0 -> 14.2) passes and
# thixotropy 5 -> 5.12 (95 % 4.11-6.41, chi2 3.88); then without refinement (the setting since): wall slip 1500 -> 1980
# (95 % 1146-6911; chi2 353.0 -> 17.0) passes; thixotropy is claimed at 5.06 (95 % 4.28-6.01) but its chi2 after falls
# below the band, as below; Herschel-Bulkley fails as below; the null sets get no claim (best p 0.12, 0.51, 0.76).
# Session 19 (change B with the runs' scale variances pooled, adopted by the rule written before the fresh data seeds
# 65-100: docs/diagnosis.md; the suite's runs of session 15 re-diagnosed in session 18): wall slip 1500 -> 2000 (95 %
# 838-7104; chi2 353.0 -> 16.2) and thixotropy 5 -> 4.62 (95 % 2.73-22.46; chi2 940.1 -> 6.63, inside the band) pass;
# Herschel-Bulkley fails as below; the null sets get no claim (best p 0.17, 0.52, 0.74).
# Session 20 (the extrusions at the real sizes' factor, carried from the `test` cone by k 4^0.46 = 1.89 times:
# calibration.factor_at_scale; a fresh clone of 4ea7704): the right effect is the best candidate in all three
# cases and its strength inside its 95 % interval, but two are no longer claimed: thixotropy 5 -> 4.74 (95 %
# 0.94-23.6; chi2 872.3 -> 4.5 for N = 16, p = 0.006) and wall slip 1500 -> 1213 (95 % 451-2268; chi2 115.8 -> 8.0,
# p = 0.0036), against the 0.0025 a claim needs; Herschel-Bulkley -0.4 -> -0.217 (p not reached); the null sets get no
# claim (chi2 before 5.8, 8.3, 40.6).
# Session 21 (a fifth candidate, incompressibility, in the catalogue; the claim threshold 0.01 / 5 = 0.002): the same
# statistics to the digit for the three cases and the nulls (best p 0.37, 0.2 -- incompressibility --, 0.14); the
# right effect is still the best in every case; Herschel-Bulkley -0.4 -> -0.217, chi2 14.7 -> 10.3, p = 0.24.
# Session 30 (change K: the model read as the measurement is, docs/diagnosis.md; a fresh clone of 06238bb): thixotropy
# is claimed at 4.99 (95 % 1.82-17.9, p = 0.0016), its chi2 after 4.1 below the band 6.3-27.5; wall slip 1500 -> 1181
# (95 % 445-2440), p = 0.0030, no claim; Herschel-Bulkley as before; the null sets get no claim (best p 0.37, 0.20, 0.14).
FAILS = {
    "thixotropy": "claimed at 4.99 (95 % 1.82-17.9, p = 0.0016; session 30, the model read as the measurement is), "
                  "but chi2 872.3 -> 4.1 for N = 16 falls below the 95 % band 6.3-27.5 of chi2(15) (session 20, "
                  "before: no claim at p = 0.006)",
    "wall-slip": "no claim: wall slip itself the best, 1181 Pa (95 % 445-2440), chi2 115.8 for N = 16, p = 0.0030 "
                 "against the 0.002 a claim needs with five candidates (session 30; session 20: 1213 Pa, p = 0.0036)",
    "herschel-bulkley": "no claim: herschel-bulkley itself the best at -0.217 (95 % -0.7-0.80), chi2 14.7 -> 10.3 "
                        "for N = 16, p = 0.24 (sessions 20-21; 0.13 in 19, 0.094 in 17, 0.088 in 16, 0.018 in 15): "
                        "shear thinning at n - 1 = -0.4 barely moves the `test` observables beyond what the packing "
                        "alone moves them",
}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.xfail(reason="measured: " + FAILS[n]))
                                  if n in FAILS else n for n in sorted(HIDDEN)])
def test_a_hidden_effect_is_named_its_strength_inside_the_95_interval_and_chi2_at_the_noise(campaign, name):
    d = campaign[name]["diagnosis"]
    x = HIDDEN[name][0]
    assert d["claimed"][:1] == [name], d["verdict"]
    fit = next(c for c in d["candidates"] if c["effects"] == [name])
    assert fit["interval95"][0] <= x <= fit["interval95"][1], (fit["strengths"], fit["interval95"], d["verdict"])
    low, high = d["chi2_band_95"]
    assert low <= d["chi2_after"] <= high, (d["chi2_before"], d["chi2_after"], d["observations"])


# null-201 was a false claim until session 15 (thixotropy at 0.755, p = 0.0023 against 0.0025; session 14:
# Herschel-Bulkley, p = 0.0011); with the test along the fit's direction (session 16) it gets none (best p 0.12).
NULL_FAILS = {}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.xfail(reason="measured: " + NULL_FAILS[n]))
                                  if n in NULL_FAILS else n for n in sorted(NULLS)])
def test_no_effect_is_claimed_in_a_null_dataset(campaign, name):
    d = campaign[name]["diagnosis"]
    assert d["claimed"] == [], d["verdict"]
    assert d["verdict"].startswith("No candidate explains the residuals")


def test_the_diagnosis_page_renders_with_its_ledger(campaign):
    """A claimed case's page if there is one, else the first case's: the ledger holds the base and the claim, if any."""
    claimed = [n for n in sorted(HIDDEN) if campaign[n]["diagnosis"]["claimed"]]
    d = campaign[(claimed or sorted(HIDDEN))[0]]["diagnosis"]
    out = Path(d["reports"]["base"]).parents[1]
    assert report.chromium_check(out / "diagnosis.html") == "ok"
    rows = ledger.read(out / "ledger.csv")
    assert [r["version"] for r in rows] == ["base"] + ["+ " + c for c in d["claimed"][:1]]
    assert len({r["sigma"] for r in rows}) == 1
    for page in d["reports"].values():
        assert Path(page).is_file()
