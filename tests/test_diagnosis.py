"""The diagnosis statistics on constructed problems whose answer is known (no simulation)."""
import math

import numpy as np
import pytest
from scipy import stats

from extrudem import diagnosis
from extrudem.data import Observation

MIXES = {"M1": 3.3, "M2": 2.9, "M3": 2.5}


def design():
    """Slump per mix and forces at four times for two nozzles: 3 + 8 observations (values set later)."""
    obs = [Observation("slump", m, math.nan, math.nan, 0.15, 0.005, "", "constructed", "") for m in MIXES]
    for mix, d in (("M1", 0.020), ("M3", 0.030)):
        obs += [Observation("extrusion_force", mix, d, t, 50.0, 1.5, "", "constructed", "") for t in (0.3, 0.6, 0.9, 1.2)]
    return obs


def with_values(obs, values, sigma):
    return [Observation(o.experiment, o.mix, o.nozzle, o.time, float(v), float(s), "", "constructed", "")
            for o, v, s in zip(obs, values, sigma)]


def effects(obs, baseline):
    """Four constructed, nonlinear signatures of distinct shape (their 'truth' as functions of strength)."""
    t = np.array([0.0 if math.isnan(o.time) else o.time for o in obs])
    is_slump = np.array([o.experiment == "slump" for o in obs])
    fm = np.array([MIXES[o.mix] for o in obs])
    return {
        "a-bulk": lambda s: baseline * (0.3 * s + 0.1 * s ** 2) * np.where(is_slump, -1.0, 1.0),
        "b-early": lambda s: baseline * 0.4 * s * np.where(is_slump, -0.5, np.exp(-t / 0.4)),
        "c-walls": lambda s: baseline * 0.25 * np.sqrt(s) * np.where(is_slump, 0.0, 1.0),
        "d-mix": lambda s: baseline * 0.2 * s * (fm - 2.9),
    }


def problem(hidden, noise_seed, strengths):
    obs = design()
    base = np.array([0.15, 0.16, 0.17] + [40, 45, 50, 55] + [20, 22, 24, 26], float)
    truth = effects(obs, base)
    clean = base.copy()
    for name, s in hidden.items():
        clean = clean + truth[name](s)
    rng = np.random.default_rng(noise_seed)
    sigma = 0.03 * np.abs(clean)
    data = clean + sigma * rng.standard_normal(len(clean))
    obs = with_values(obs, data, sigma)
    signatures = [diagnosis.Signature(n, strengths, [f(s) for s in strengths]) for n, f in truth.items()]
    return obs, base, sigma, signatures


def test_signature_interpolates_through_zero_and_extends_linearly():
    sig = diagnosis.Signature("x", [2.0, 1.0], [[4.0, 0.0], [1.0, 1.0]])  # unsorted on purpose
    np.testing.assert_allclose(sig(0.0), [0, 0])
    np.testing.assert_allclose(sig(0.5), [0.5, 0.5])
    np.testing.assert_allclose(sig(1.5), [2.5, 0.5])
    np.testing.assert_allclose(sig(3.0), [7.0, -1.0])  # the last segment continued
    assert sig.limit == 4.0
    np.testing.assert_allclose(sig.with_point(1.0, [2.0, 2.0])(1.0), [2.0, 2.0])


@pytest.mark.parametrize("hidden,value", [("a-bulk", 0.6), ("b-early", 1.3), ("c-walls", 0.8), ("d-mix", 1.1)])
def test_a_hidden_effect_is_ranked_first_and_its_strength_found(hidden, value):
    obs, base, sigma, sigs = problem({hidden: value}, 7, [1.0, 2.0])
    r = diagnosis.rank(obs, base, sigma, sigs)
    assert r.claimed == (hidden,), r.verdict
    assert r.strengths[0] == pytest.approx(value, rel=0.25)
    assert r.singles[0].reduced_chi2 < 2.0


def test_no_effect_is_claimed_in_noise_alone_beyond_the_stated_rate():
    claims = 0
    trials = 200
    for seed in range(trials):
        obs, base, sigma, sigs = problem({}, seed, [1.0, 2.0])
        claims += bool(diagnosis.rank(obs, base, sigma, sigs).claimed)
    # the family-wise rate is ALPHA = 1 %; 200 trials: more than 3 % would mean the guard is broken
    assert claims / trials <= 0.03


def test_two_hidden_effects_are_both_claimed():
    obs, base, sigma, sigs = problem({"a-bulk": 0.5, "d-mix": 1.5}, 3, [1.0, 2.0])
    r = diagnosis.rank(obs, base, sigma, sigs)
    assert set(r.claimed) == {"a-bulk", "d-mix"}, r.verdict


def test_a_second_effect_too_weak_to_separate_is_named_as_such():
    obs, base, sigma, sigs = problem({"a-bulk": 0.8, "d-mix": 0.05}, 3, [1.0, 2.0])
    r = diagnosis.rank(obs, base, sigma, sigs)
    assert r.claimed == ("a-bulk",), r.verdict
    assert r.unseparated in {"b-early", "c-walls", "d-mix"}
    assert f"A second effect cannot be separated on these data: the best addition, {r.unseparated}" in r.verdict


def test_candidates_with_the_same_signature_are_reported_as_indistinguishable():
    obs, base, sigma, sigs = problem({"b-early": 1.0}, 5, [1.0, 2.0])
    twin = diagnosis.Signature("b-twin", sigs[1].strengths, sigs[1].deltas * 1.0000001)
    r = diagnosis.rank(obs, base, sigma, sigs + [twin])
    assert set(r.claimed) <= {"b-early", "b-twin"} and len(r.claimed) == 1
    assert set(r.indistinct) | set(r.claimed) == {"b-early", "b-twin"}
    assert "cannot be told apart" in r.verdict


def test_residual_structure_in_plain_words():
    obs = design()
    t = np.array([0.0 if math.isnan(o.time) else o.time for o in obs])
    is_force = np.array([o.experiment == "extrusion_force" for o in obs])
    z = np.where(is_force, 4.0 * (t - 0.75), 0.0) + np.where(is_force, 0.0, [0.1, -0.2, 0.1] + [0] * 8)
    found = {(f.experiment, f.covariate): f for f in diagnosis.structure(obs, z, MIXES)}
    trend = found[("extrusion_force", "time")]
    assert trend.slope == pytest.approx(4.0)
    sxx = 2 * (0.45 ** 2 + 0.15 ** 2) * 2  # times 0.3..1.2 about their mean 0.75, two nozzles
    assert trend.p_value == pytest.approx(2 * stats.norm.sf(4.0 * math.sqrt(sxx)), rel=1e-9)
    assert trend.text.startswith("the extrusion force residual grows with time") and trend.text.endswith("at every nozzle")
    assert "does not depend on the fineness modulus" in found[("slump", "fineness modulus")].text
    assert "no significant offset" in found[("slump", "offset")].text


def test_seed_scatter_of_a_known_relative_spread():
    obs = design()
    a = np.full(len(obs), 100.0)
    spread = np.where([o.experiment == "slump" for o in obs], 10.0, 0.0)
    s = diagnosis.seed_scatter(obs, [a - spread, a, a + spread])  # sample std 10 about a mean of 100
    assert s["extrusion_force M1 D20"] == 0.0 and s["extrusion_force M3 D30"] == 0.0
    assert s["slump M2"] == pytest.approx(0.1, rel=1e-12)
    sigma = diagnosis.scatter_sigma(obs, a, s)
    assert sigma[0] == pytest.approx(10.0) and sigma[-1] == 0.0


def test_the_strength_interval_is_the_analytic_one_for_a_linear_signature():
    obs = design()
    base = np.full(len(obs), 10.0)
    g = np.linspace(1.0, 3.0, len(obs))      # prediction change per unit strength
    sigma = np.full(len(obs), 0.5)
    rng = np.random.default_rng(11)
    data = base + 1.3 * g + sigma * rng.standard_normal(len(obs))
    fit = diagnosis.fit_one(with_values(obs, data, sigma), base, sigma, diagnosis.Signature("lin", [1.0, 2.0], [g, 2 * g]))
    s_hat = float(np.sum(g * (data - base) / sigma ** 2) / np.sum((g / sigma) ** 2))  # weighted least squares
    half = 1.0 / math.sqrt(float(np.sum((g / sigma) ** 2)))
    assert fit.strengths[0] == pytest.approx(s_hat, rel=1e-5)
    assert fit.interval == pytest.approx((s_hat - half, s_hat + half), rel=1e-5)
    half95 = 1.959964 * half  # χ² is quadratic in s: Δχ² = 3.841 at 1.96 standard errors
    assert fit.interval95 == pytest.approx((s_hat - half95, s_hat + half95), rel=1e-5)


def test_a_strength_the_data_do_not_bound_is_said_to_be_unbounded():
    obs, base, sigma, _ = problem({}, 4, [1.0, 2.0])
    step = 0.3 * base                      # the response saturates: full at 0.5 and above
    sig = diagnosis.Signature("step", [0.5, 1.0, 2.0], [step, step, step], upper=2.0)
    r = diagnosis.rank(with_values(obs, base + step, sigma), base, sigma, [sig])
    assert r.claimed == ("step",)
    lo, hi = r.singles[0].interval
    # below 0.5, χ²(s) = (1 - s/0.5)² Σ(step/σ)²: it reaches 1 at 0.5 (1 - 1/√Σ(step/σ)²)
    assert lo == pytest.approx(0.5 * (1 - 1 / math.sqrt(float(np.sum((step / sigma) ** 2)))), rel=1e-6)
    assert hi == pytest.approx(2.0)
    assert "not bounded above" in r.verdict
