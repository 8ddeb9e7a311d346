"""The diagnosis statistics on constructed problems whose answer is known (no simulation).

Most problems here have a negligible packing scatter (an ensemble whose packings differ by 1e-7), so the
likelihood is the diagonal Gaussian one and the expectations are those of weighted least squares; the ensemble's
own statistics (scatter, marginalisation, calibration) are tested at the end against independent expectations."""
import functools
import math

import numpy as np
import pytest
from scipy import stats

from extrudem.evidence import misfit
from extrudem.diagnosis import statistics, ensemble
from extrudem.evidence.data import Observation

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


def likelihood(obs, base, sigma):
    """The data against a base ensemble with no packing scatter to speak of: χ² of weighted least squares."""
    Y = np.asarray(base, float) * (1 + 1e-7 * np.random.default_rng(0).standard_normal((20, len(base))))
    scatter = ensemble.estimate_scatter(Y, [statistics.group(o) for o in obs])
    return ensemble.Likelihood(misfit.Measured(obs), sigma, base, scatter)


def response(name, strengths, deltas):
    return ensemble.Response(name, strengths, deltas, np.zeros_like(np.asarray(deltas, float)))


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
    signatures = [response(n, strengths, [f(s) for s in strengths]) for n, f in truth.items()]
    return obs, base, sigma, signatures


def test_a_response_interpolates_through_zero_on_either_side_and_its_uncertainty_too():
    r = ensemble.Response("x", [2.0, -1.0, 1.0], [[4.0, 0.0], [-2.0, 3.0], [1.0, 1.0]], [[4.0, 0.0], [1.0, 9.0],
                                                                                         [1.0, 1.0]])  # unsorted
    np.testing.assert_allclose(r(0.0)[0], [0, 0])
    np.testing.assert_allclose(r(0.5)[0], [0.5, 0.5])
    np.testing.assert_allclose(r(1.5)[0], [2.5, 0.5])
    np.testing.assert_allclose(r(-0.5)[0], [-1.0, 1.5])
    np.testing.assert_allclose(r(-0.5)[1], [0.25, 2.25])    # (0.5 * sd)², sd 1 and 3 at -1, 0 at 0
    np.testing.assert_allclose(r(1.5)[1], [2.25, 0.25])     # ((1 + 2) / 2)² and ((1 + 0) / 2)²
    assert (r.low, r.high) == (-1.0, 2.0)


@pytest.mark.parametrize("hidden,value", [("a-bulk", 0.6), ("b-early", 1.3), ("c-walls", 0.8), ("d-mix", 1.1)])
def test_a_hidden_effect_is_ranked_first_and_its_strength_found(hidden, value):
    obs, base, sigma, sigs = problem({hidden: value}, 7, [1.0, 2.0])
    r = statistics.rank(likelihood(obs, base, sigma), sigs)
    assert r.claimed == (hidden,), r.verdict
    assert r.strengths[0] == pytest.approx(value, rel=0.25)
    assert r.singles[0].reduced_chi2 < 2.0


def test_no_effect_is_claimed_in_noise_alone_beyond_the_stated_rate():
    claims = 0
    trials = 200
    for seed in range(trials):
        obs, base, sigma, sigs = problem({}, seed, [1.0, 2.0])
        claims += bool(statistics.rank(likelihood(obs, base, sigma), sigs).claimed)
    # the family-wise rate is ALPHA = 1 %; 200 trials: more than 3 % would mean the guard is broken
    assert claims / trials <= 0.03


def test_two_hidden_effects_are_both_claimed():
    obs, base, sigma, sigs = problem({"a-bulk": 0.5, "d-mix": 1.5}, 3, [1.0, 2.0])
    r = statistics.rank(likelihood(obs, base, sigma), sigs)
    assert set(r.claimed) == {"a-bulk", "d-mix"}, r.verdict


def test_a_claimed_pair_names_the_best_single_effect_first():
    # d-mix strong, a-bulk weaker: d-mix alone is the best single fit, a-bulk the addition, so d-mix comes first
    # although the catalogue lists a-bulk first (the claim's first effect is what a user adds first)
    obs, base, sigma, sigs = problem({"a-bulk": 0.4, "d-mix": 2.0}, 3, [1.0, 2.0])
    r = statistics.rank(likelihood(obs, base, sigma), sigs)
    assert len(r.claimed) == 2 and r.claimed[0] == r.singles[0].effects[0] == "d-mix", r.verdict
    assert dict(zip(r.claimed, r.strengths)) == dict(zip(r.pairs[0].effects, r.pairs[0].strengths))
    assert r.verdict.startswith("Two effects together explain the residuals: d-mix at")


def test_a_second_effect_too_weak_to_separate_is_named_as_such():
    obs, base, sigma, sigs = problem({"a-bulk": 0.8, "d-mix": 0.05}, 3, [1.0, 2.0])
    r = statistics.rank(likelihood(obs, base, sigma), sigs)
    assert r.claimed == ("a-bulk",), r.verdict
    assert r.unseparated in {"b-early", "c-walls", "d-mix"}
    assert f"A second effect cannot be separated on these data: the best addition, {r.unseparated}" in r.verdict


def test_candidates_with_the_same_signature_are_reported_as_indistinguishable():
    obs, base, sigma, sigs = problem({"b-early": 1.0}, 5, [1.0, 2.0])
    twin = response("b-twin", sigs[1].strengths, sigs[1].deltas * 1.0000001)
    r = statistics.rank(likelihood(obs, base, sigma), sigs + [twin])
    assert set(r.claimed) <= {"b-early", "b-twin"} and len(r.claimed) == 1
    assert set(r.indistinct) | set(r.claimed) == {"b-early", "b-twin"}
    assert "cannot be told apart" in r.verdict


def test_residual_structure_in_plain_words():
    obs = design()
    t = np.array([0.0 if math.isnan(o.time) else o.time for o in obs])
    is_force = np.array([o.experiment == "extrusion_force" for o in obs])
    z = np.where(is_force, 4.0 * (t - 0.75), 0.0) + np.where(is_force, 0.0, [0.1, -0.2, 0.1] + [0] * 8)
    found = {(f.experiment, f.covariate): f for f in statistics.structure(obs, z, MIXES)}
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
    s = statistics.seed_scatter(obs, [a - spread, a, a + spread])  # sample std 10 about a mean of 100
    assert s["extrusion M1 D20"] == 0.0 and s["extrusion M3 D30"] == 0.0
    assert s["slump M2"] == pytest.approx(0.1, rel=1e-12)


def test_the_strength_interval_is_the_analytic_one_for_a_linear_signature():
    obs = design()
    base = np.full(len(obs), 10.0)
    g = np.linspace(1.0, 3.0, len(obs))      # prediction change per unit strength
    sigma = np.full(len(obs), 0.5)
    rng = np.random.default_rng(11)
    data = base + 1.3 * g + sigma * rng.standard_normal(len(obs))
    fit = statistics.fit_one(likelihood(with_values(obs, data, sigma), base, sigma), response("lin", [1.0, 3.0], [g, 3 * g]))
    s_hat = float(np.sum(g * (data - base) / sigma ** 2) / np.sum((g / sigma) ** 2))  # weighted least squares
    half = 1.0 / math.sqrt(float(np.sum((g / sigma) ** 2)))
    assert fit.strengths[0] == pytest.approx(s_hat, rel=1e-5)
    assert fit.interval == pytest.approx((s_hat - half, s_hat + half), rel=1e-5)
    half95 = 1.959964 * half  # χ² is quadratic in s: Δχ² = 3.841 at 1.96 standard errors
    assert fit.interval95 == pytest.approx((s_hat - half95, s_hat + half95), rel=1e-5)


def test_a_strength_the_data_do_not_bound_is_said_to_be_unbounded():
    obs, base, sigma, _ = problem({}, 4, [1.0, 2.0])
    step = 0.3 * base                      # the response saturates: full at 0.5 and above
    sig = response("step", [0.5, 1.0, 2.0], [step, step, step])
    r = statistics.rank(likelihood(with_values(obs, base + step, sigma), base, sigma), [sig])
    assert r.claimed == ("step",)
    lo, hi = r.singles[0].interval
    # below 0.5, χ²(s) = (1 - s/0.5)² Σ(step/σ)²: it reaches 1 at 0.5 (1 - 1/√Σ(step/σ)²)
    assert lo == pytest.approx(0.5 * (1 - 1 / math.sqrt(float(np.sum((step / sigma) ** 2)))), rel=1e-6)
    assert hi == pytest.approx(2.0)
    assert "to at least 2 (the end of the probed range: not bounded there)" in r.verdict


# ------------------------------------------------------------------- the ensemble: a random specimen
def specimens(P, seed=3):
    """Two runs: A (4 observations; a common shift of sd 8 % with loadings +, +, -, + and 3 % of their own) and
    B (3 observations; 5 % common, 2 % own), independent of each other; P packings."""
    rng = np.random.default_rng(seed)
    mean = np.array([100.0, 200.0, 50.0, 80.0, 10.0, 20.0, 30.0])
    sign = np.array([1, 1, -1, 1])
    a = 0.08 * rng.standard_normal((P, 1)) * sign + 0.03 * rng.standard_normal((P, 4))
    b = 0.05 * rng.standard_normal((P, 1)) + 0.02 * rng.standard_normal((P, 3))
    return mean * (1 + np.hstack([a, b])), ["A"] * 4 + ["B"] * 3


def test_the_packing_scatter_of_a_known_common_mode_and_own_spread():
    Y, groups = specimens(4000)
    s = ensemble.estimate_scatter(Y, groups)
    sign = np.array([1, 1, -1, 1])
    true = np.zeros((7, 7))
    true[:4, :4] = 0.08 ** 2 * np.outer(sign, sign) + 0.03 ** 2 * np.eye(4)
    true[4:, 4:] = 0.05 ** 2 + 0.02 ** 2 * np.eye(3)
    np.testing.assert_allclose(s.relative, true, rtol=0.1, atol=1e-12)  # runs independent: exact zeros
    assert s.dof == 3999


def test_the_likelihood_at_known_scales_is_the_gaussian_one():
    Y, groups = specimens(6)
    s = ensemble.estimate_scatter(Y, groups)
    mean = Y.mean(axis=0)
    sigma = 0.02 * mean

    class Data:
        def residuals(self, predicted):
            return predicted - mean * 1.05
    lik = ensemble.Likelihood(Data(), sigma, mean, s, marginalise=False)
    C = np.diag(sigma ** 2) + (1 + 1 / 6) * s.absolute(mean)
    delta = 0.01 * mean
    r = mean + delta - mean * 1.05
    assert lik.deviance(delta) == pytest.approx(-2 * stats.multivariate_normal(np.zeros(7), C).logpdf(r), rel=1e-10)
    assert lik.chi2(delta) == pytest.approx(float(r @ np.linalg.solve(C, r)), rel=1e-10)


def two_quantities(P, rho, seed=4):
    """One run measuring two quantities (a slump's 3 height readings, its 2 spreads): each quantity's readings
    share a common shift (sd 10 % and 4 %), the two shifts correlated by ``rho``, plus 2 % of each reading's own;
    P packings."""
    rng = np.random.default_rng(seed)
    z = rng.standard_normal((P, 2))
    h, w = 0.10 * z[:, 0], 0.04 * (rho * z[:, 0] + math.sqrt(1 - rho ** 2) * z[:, 1])
    rel = np.column_stack([h, h, h, w, w]) + 0.02 * rng.standard_normal((P, 5))
    return np.array([150.0, 120.0, 90.0, 400.0, 380.0]) * (1 + rel), ["slump"] * 5, ["h"] * 3 + ["w"] * 2


@pytest.mark.parametrize("rho", [0.0, -0.6])
def test_each_quantity_of_a_run_has_its_common_mode_and_their_correlation_is_estimated(rho):
    Y, runs, quantities = two_quantities(4000, rho)
    R = ensemble.estimate_scatter(Y, runs, quantities).relative
    loading = np.array([0.10] * 3 + [0.04] * 2)
    corr = np.ones((5, 5))
    corr[:3, 3:] = corr[3:, :3] = rho
    true = np.outer(loading, loading) * corr + 0.02 ** 2 * np.eye(5)
    np.testing.assert_allclose(R, true, atol=0.06 * 0.10 * 0.04, rtol=0.1)


def test_a_correlation_the_few_packings_do_not_support_is_shrunk_toward_none():
    """Independent quantities, 6 packings: the sample correlation of their mean shifts scatters by ~0.4; over 200
    ensembles the shrunk correlation of their common modes has less than half its mean square."""
    shrunk, sample = [], []
    for seed in range(200):
        Y, runs, quantities = two_quantities(6, 0.0, seed)
        (run,) = ensemble.estimate_scatter(Y, runs, quantities).runs
        shrunk.append(run.common[0, 1] / math.sqrt(run.common[0, 0] * run.common[1, 1]))
        U = Y / Y.mean(axis=0)
        sample.append(np.corrcoef(U[:, :3].mean(axis=1), U[:, 3:].mean(axis=1))[0, 1])
    shrunk, sample = np.array(shrunk), np.array(sample)
    assert np.mean(shrunk ** 2) < 0.5 * np.mean(sample ** 2), (np.mean(shrunk ** 2), np.mean(sample ** 2))


def test_the_likelihood_of_a_run_of_two_quantities_at_known_scales_is_the_gaussian_one():
    Y, runs, quantities = two_quantities(7, -0.6)
    s = ensemble.estimate_scatter(Y, runs, quantities)
    mean = Y.mean(axis=0)
    sigma = 0.02 * mean

    class Data:
        def residuals(self, predicted):
            return predicted - mean * np.array([1.1, 1.1, 1.05, 0.97, 0.99])
    lik = ensemble.Likelihood(Data(), sigma, mean, s, marginalise=False)
    C = np.diag(sigma ** 2) + (1 + 1 / 7) * s.absolute(mean)
    delta = 0.01 * mean
    r = Data().residuals(mean + delta)
    assert lik.deviance(delta) == pytest.approx(-2 * stats.multivariate_normal(np.zeros(5), C).logpdf(r), rel=1e-10)
    assert lik.chi2(delta) == pytest.approx(float(r @ np.linalg.solve(C, r)), rel=1e-10)


def test_a_quantity_read_once_carries_its_packing_scatter():
    """A run of a single observation (a final slump alone) has its whole packing variance, not the floor."""
    Y = 100 * (1 + 0.1 * np.random.default_rng(6).standard_normal((4000, 1)))
    s = ensemble.estimate_scatter(Y, ["A"], ["slump"])
    assert math.sqrt(s.relative[0, 0]) == pytest.approx(0.1, rel=0.05)


@pytest.mark.parametrize("at", [2, 0])   # inside its run, and its run's first reading
def test_a_reading_every_packing_gives_alike_adds_no_scatter_and_leaves_the_rest_as_without_it(at):
    """A spread still inside the cone is read as the cone's base (Observable.read), so early in the lift every
    packing may give the same 200 mm. Such a reading has no packing scatter (the floor's own variance, no common
    mode), and the other readings' scatter, and a signature's spread over a run, are what they are without it:
    the same numbers to rounding (nothing of it enters their estimates)."""
    Y, groups = specimens(12)
    alike = np.insert(Y, at, 200.0, axis=1)              # one more reading of run A, 200 in every packing
    s, t = ensemble.estimate_scatter(Y, groups), ensemble.estimate_scatter(alike, ["A"] + groups)
    keep = [i for i in range(8) if i != at]
    np.testing.assert_allclose(t.relative[np.ix_(keep, keep)], s.relative, rtol=1e-12, atol=1e-15)
    assert not np.any(t.relative[at])
    rng = np.random.default_rng(8)
    base = {p: Y[p] for p in range(3)}
    probes = {1.0: {p: Y[p] * (1 + 0.1 * (1 + 0.2 * rng.standard_normal(7))) for p in range(3)}}
    r = ensemble.Response.from_runs("e", base, probes, groups)
    q = ensemble.Response.from_runs("e", {p: np.insert(v, at, 200.0) for p, v in base.items()},
                                    {1.0: {p: np.insert(v, at, 200.0) for p, v in probes[1.0].items()}}, ["A"] + groups)
    np.testing.assert_allclose(q.variances[:, keep], r.variances, rtol=1e-12)
    np.testing.assert_allclose(q.scales[:, keep], r.scales, rtol=1e-12)
    assert q.deltas[0, at] == 0.0 and q.variances[0, at] == 0.0   # nothing moves it: no response, no spread


def test_a_reading_of_none_that_every_packing_and_the_data_give_adds_a_constant_to_the_deviance():
    """A slump every packing reads as none (its range's end, 0 mm) against data of 0 mm, whose stated uncertainty
    (a relative one) is 0 too: the reading is matched exactly whatever the other readings do, so it adds the same
    constant to every deviance (its floor variance taken at its run's scale, not at its own 0)."""
    Y, groups = specimens(12)
    zero = np.insert(Y, 2, 0.0, axis=1)
    data = Y.mean(axis=0) * 1.03
    sigma = 0.03 * data

    def lik(Y, groups, data, sigma):
        return ensemble.Likelihood(misfit.Measured([Observation("slump", "M1", math.nan, math.nan, v, s, "", "", "")
                                                       for v, s in zip(data, sigma)]), sigma, Y.mean(axis=0),
                                   ensemble.estimate_scatter(Y, groups), deviations=Y - Y.mean(axis=0))
    a, b = lik(Y, groups, data, sigma), lik(zero, ["A"] + groups, np.insert(data, 2, 0.0), np.insert(sigma, 2, 0.0))
    shifts = [0.0, 0.02, -0.05]
    with_zero = [b.deviance(np.insert(s * Y.mean(axis=0), 2, 0.0)) for s in shifts]
    without = [a.deviance(s * Y.mean(axis=0)) for s in shifts]
    assert all(math.isfinite(v) for v in with_zero)
    np.testing.assert_allclose(np.diff(with_zero), np.diff(without), rtol=1e-9)
    assert b.direction_inflation(np.insert(0.02 * Y.mean(axis=0), 2, 0.0))[0] == \
        pytest.approx(a.direction_inflation(0.02 * Y.mean(axis=0))[0], rel=1e-9)


def test_the_inflation_along_a_direction_is_what_the_packings_show_beyond_the_covariance():
    """The sandwich wᵀVw / wᵀCw, w = C⁻¹Δ: about 1 when the ensemble's scatter has the covariance's structure; when
    the packings also carry a contrast the structure cannot hold (observation 0 against 1 of run A, sd 6 %), the
    ratio that contrast's true covariance gives."""
    Y, groups = specimens(4000)
    mean = Y.mean(axis=0)
    sigma = 0.02 * mean
    s = ensemble.estimate_scatter(Y, groups)

    class Data:
        def residuals(self, predicted):
            return predicted - mean
    delta = mean * np.array([0.05, -0.05, 0.0, 0.02, 0.0, 0.01, 0.0])
    fitting = ensemble.Likelihood(Data(), sigma, mean, s, deviations=Y - mean)
    assert fitting.direction_inflation(delta)[0] == pytest.approx(1.0, abs=0.05)
    contrast = np.zeros(7)
    contrast[:2] = [1.0, -1.0]
    extra = 0.06 * np.random.default_rng(9).standard_normal((4000, 1)) * contrast * mean
    missed = ensemble.Likelihood(Data(), sigma, mean, s, deviations=Y - mean + extra)
    C = np.diag(sigma ** 2) + (1 + 1 / 4000) * s.absolute(mean)
    w = np.linalg.solve(C, delta)
    E = 0.06 ** 2 * np.outer(contrast * mean, contrast * mean)
    assert missed.direction_inflation(delta)[0] == pytest.approx(1 + (1 + 1 / 4000) * (w @ E @ w) / (w @ delta), rel=0.08)
    assert missed.direction_inflation(delta)[0] > 1.5
    # Welch-Satterthwaite: the packings' part known to P - 1 = 3999, the measurement's exactly: at least 3999
    assert missed.direction_inflation(delta)[1] >= 3999
    f = statistics.Fit(("x",), (1.0,), 0.0, 7, 12.0, inflation=2.0, reference_dof=7.0)
    assert f.p_value() == pytest.approx(stats.f.sf(6.0, 1, 7))  # the drop over the inflation, against F(1, 7)


def test_marginalising_an_estimated_variance_gives_student_t():
    """One observation, no measurement noise, its variance s² estimated from P packings: averaged over the scaled
    inverse χ²(ν = P − 1) posterior of the scale, the Gaussian becomes Student's t with ν degrees of freedom."""
    P = 6
    Y = 100 * (1 + 0.1 * np.random.default_rng(5).standard_normal((P, 1)))
    s = ensemble.estimate_scatter(Y, ["A"])
    mean = Y.mean(axis=0)
    sd = math.sqrt((1 + 1 / P) * s.absolute(mean)[0, 0])
    for z in (0.0, 1.0, 2.0, 3.0):
        class Data:
            def residuals(self, predicted, z=z):
                return predicted - (mean + z * sd)
        lik = ensemble.Likelihood(Data(), [1e-9], mean, s, own_nodes=400)  # a single observation: its own scale
        density = math.exp(-lik.deviance(np.zeros(1)) / 2)
        assert density == pytest.approx(stats.t(P - 1, scale=sd).pdf(z * sd), rel=0.03), z


def test_false_claims_and_interval_coverage_on_a_random_specimen():
    """The calibration bench (bench/diagnosis_calibration.py, its fake specimen fixed before the first run), 40
    null and 40 hidden datasets, each with its own 8-packing ensemble: at most 3 claims on null data (α = 1 %:
    P(≥ 4 of 40) = 0.0008 if calibrated) and the 95 % interval holding the hidden strength in at least 32 of 40
    (P(≤ 31) = 0.002 at 95 % coverage)."""
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
    import diagnosis_calibration as bench
    claims = inside = 0
    for k in range(40):
        seeds = list(range(1000 * k + 1, 1000 * k + 9))
        rng = np.random.default_rng(10 ** 7 + k)
        data = bench.specimen(10 ** 6 + k) * (1 + 0.03 * rng.standard_normal(bench.N))
        claims += bool(bench.diagnose(data, 0.03, seeds, seeds[:3]).claimed)
        e, x = bench.HIDDEN[k % len(bench.HIDDEN)]
        data = bench.specimen(2 * 10 ** 6 + k, e, x) * (1 + 0.03 * rng.standard_normal(bench.N))
        f = next(f for f in bench.diagnose(data, 0.03, seeds, seeds[:3]).singles if f.effects == (e,))
        inside += f.interval95[0] <= x <= f.interval95[1]
    assert claims <= 3 and inside >= 32, (claims, inside)


class _Values:
    def __init__(self, values):
        self.values = values

    def residuals(self, predicted):
        return predicted - self.values


def _coverage(packing, first_seed, n=6, x_true=1.5, probes=(1.0, 2.0, 3.0), draws=200):
    """(in 68 %, in 95 %) of ``draws`` worlds: 8 base packings from ``packing(rng)`` (a function of strength), probes on
    the first 3, data from a new packing at ``x_true`` with 1 % noise, one run of ``n`` readings."""
    in68 = in95 = 0
    for k in range(draws):
        rng = np.random.default_rng(first_seed + k)
        ensemble_runs = [packing(rng) for _ in range(8)]
        Y = np.array([run(0.0) for run in ensemble_runs])
        specimen = packing(rng)(x_true)
        data = specimen * (1 + 0.01 * rng.standard_normal(n))
        scatter = ensemble.estimate_scatter(Y, ["A"] * n)
        lik = ensemble.Likelihood(_Values(data), 0.01 * np.abs(data), Y.mean(axis=0), scatter, deviations=Y - Y.mean(axis=0))
        r = ensemble.Response.from_runs("e", {s: Y[s] for s in range(3)},
                                        {x: {s: ensemble_runs[s](x) for s in range(3)} for x in probes}, ["A"] * n)
        f = statistics.fit_one(lik, r)
        in68 += f.interval[0] <= x_true <= f.interval[1]
        in95 += f.interval95[0] <= x_true <= f.interval95[1]
    return in68, in95


def test_the_intervals_count_the_measured_specimens_own_response_to_the_effect():
    """Packings respond differently to an effect, and the measured specimen is one more packing. The world, fixed
    before the first run: one run of 6 readings (100 each, 2 % own packing scatter), an effect of 10 per unit of
    strength on each, every packing's response off by its own 30 % per reading; probes at 1, 2, 3 on 3 of the 8 base
    packings; data from a new packing at strength 1.5 with 1 % noise; 200 draws. The 68 and 95 % intervals must
    hold 1.5 as often as they say (99 % binomial ranges for 200 draws). Counting only our mean signature's error
    (var / 3) leaves the intervals about 1.6 times too narrow: coverage near 46 and 79 %."""
    n = 6

    def packing(rng):
        base = 100.0 * (1 + 0.02 * rng.standard_normal(n))
        response = 10.0 * (1 + 0.3 * rng.standard_normal(n))
        return lambda x: base + x * response

    in68, in95 = _coverage(packing, 900, n)
    assert 0.59 <= in68 / 200 <= 0.77 and 0.91 <= in95 / 200 <= 0.99, (in68, in95)


def test_the_intervals_count_a_packing_that_scales_the_whole_signature():
    """Packings mostly scale an effect's signature (docs/diagnosis.md: the paired differences' scatter lies mostly
    along the signature). The world, fixed before the first run: one run of 6 readings (100 each, 2 % own packing
    scatter), an effect of 10 per unit of strength on each, every packing's response scaled by its own factor
    1 + 0.3 z (one z per packing) and off by 5 % per reading; probes at 1, 2, 3 on 3 of the 8 base packings; data
    from a new packing at strength 1.5 with 1 % noise; 200 draws. The 68 and 95 % intervals must hold 1.5 as often
    as they say (99 % binomial ranges for 200 draws), as in the test above, whose world differs only in the
    response's scatter being independent per reading."""
    n = 6

    def packing(rng):
        base = 100.0 * (1 + 0.02 * rng.standard_normal(n))
        response = 10.0 * (1 + 0.3 * rng.standard_normal()) * (1 + 0.05 * rng.standard_normal(n))
        return lambda x: base + x * response

    in68, in95 = _coverage(packing, 5100, n)
    assert 0.59 <= in68 / 200 <= 0.77 and 0.91 <= in95 / 200 <= 0.99, (in68, in95)


# ------------------------------------------------------------------- intervals calibrated on known truths
def test_the_conformal_factor_is_the_order_statistic_the_coverage_asks_for():
    """Split conformal: with n scores, the ⌈(n + 1) c⌉-th smallest (Angelopoulos & Bates 2023, Thm. D.1); never below
    1 (the likelihood's own interval is the narrowest stated); ∞ when n is too small for c."""
    from extrudem.diagnosis import coverage
    scores = np.arange(1.0, 100.0) / 10        # 0.1 ... 9.9, n = 99
    assert coverage.conformal_factor(scores, 0.6827) == pytest.approx(6.9)   # ⌈100 × 0.6827⌉ = 69
    assert coverage.conformal_factor(scores, 0.95) == pytest.approx(9.5)     # ⌈95⌉ = 95
    assert coverage.conformal_factor(scores / 100, 0.95) == 1.0             # all well inside: the floor
    assert coverage.conformal_factor([0.5, 2.0], 0.95) == math.inf          # ⌈3 × 0.95⌉ = 3 > 2
    with pytest.raises(ValueError):
        coverage.conformal_factor([1.0, float("nan")], 0.68)


def _linear_problem(seed, noise_factor=1.0, truth=1.3):
    """The linear signature of the analytic interval test above; the data's noise ``noise_factor`` times the stated σ."""
    obs = design()
    base = np.full(len(obs), 10.0)
    g = np.linspace(1.0, 3.0, len(obs))
    sigma = np.full(len(obs), 0.5)
    data = base + truth * g + noise_factor * sigma * np.random.default_rng(seed).standard_normal(len(obs))
    lik = ensemble.Likelihood(misfit.Measured(with_values(obs, data, sigma)), sigma, base,
                              likelihood(obs, base, sigma).scatter, marginalise=False)
    return lik, response("lin", [1.0, 3.0], [g, 3 * g]), g, sigma, data, base


def test_the_score_is_the_least_factor_whose_interval_holds_the_truth():
    """For a linear signature the deviance is quadratic, D(s) − D_min = ((s − ŝ)/h)² with h = 1/√Σ(g/σ)² (weighted
    least squares): the score is that at the truth over 1 (68 %) and over 3.841 (95 %), and the calibrated fit's
    interval holds the truth just above that factor and not just below it."""
    from extrudem.diagnosis import coverage
    lik, sig, g, sigma, data, base = _linear_problem(11, truth=1.3)
    s_hat = float(np.sum(g * (data - base) / sigma ** 2) / np.sum((g / sigma) ** 2))
    h = 1.0 / math.sqrt(float(np.sum((g / sigma) ** 2)))
    truth = s_hat + 1.7 * h
    s68, s95 = statistics.coverage_scores(lik, sig, truth)
    assert s68 == pytest.approx(1.7 ** 2, rel=1e-4)
    assert s95 == pytest.approx(1.7 ** 2 / stats.chi2.ppf(0.95, 1), rel=1e-4)
    for q, inside in ((s68 * 1.001, True), (s68 * 0.999, False)):
        f = statistics.fit_one(lik, sig, calibration=coverage.IntervalCalibration(q68=q, q95=1.0))
        assert (f.interval[0] <= truth <= f.interval[1]) == inside, (q, f.interval, truth)
    assert statistics.coverage_scores(lik, sig, 3.5) == (math.inf, math.inf)   # beyond the probed span [0, 3]


@functools.lru_cache(maxsize=1)
def _understated_world():
    """A world the likelihood misstates, fixed before the first run: the data's noise is 1.6 times the stated σ, so
    the uncalibrated 68 % interval holds the truth with probability P(|Z| < 1/1.6) = 0.47 and the 95 % one 0.78.
    Calibrated on 200 datasets (seeds 2000-2199), judged on 200 others (seeds 3000-3199). Returns (the calibration,
    the uncalibrated and the calibrated counts inside the 68 and 95 % intervals)."""
    from extrudem.diagnosis import coverage
    scores = np.array([statistics.coverage_scores(*_linear_problem(s, 1.6)[:2], 1.3) for s in range(2000, 2200)])
    cal = coverage.IntervalCalibration.from_scores(scores[:, 0], scores[:, 1], "test", [])
    plain = calibrated = np.zeros(2)
    for s in range(3000, 3200):
        lik, sig = _linear_problem(s, 1.6)[:2]
        for k, c in enumerate((None, cal)):
            f = statistics.fit_one(lik, sig, calibration=c)
            held = np.array([f.interval[0] <= 1.3 <= f.interval[1], f.interval95[0] <= 1.3 <= f.interval95[1]])
            if k:
                calibrated = calibrated + held
            else:
                plain = plain + held
    return cal, plain, calibrated


def test_calibrated_intervals_hold_the_truth_as_often_as_they_say_where_the_likelihood_understates_the_noise():
    """In that world (_understated_world) the calibrated intervals must hold the truth as often as they say (99 %
    binomial ranges for 200), the uncalibrated ones must not."""
    _, plain, calibrated = _understated_world()
    assert 0.60 <= calibrated[0] / 200 <= 0.77 and 0.91 <= calibrated[1] / 200 <= 0.99, calibrated
    assert plain[0] / 200 < 0.58 and plain[1] / 200 < 0.88, plain


@pytest.mark.xfail(reason="measured: q68 2.81 and q95 3.66 against 1.6² = 2.56 ± 25 %. This bound, written before the "
                   "first run, ignores the sampling spread of a 95 % order statistic of 200 draws (~13 %); the test "
                   "below, written after this failure, checks the order statistic's exact range instead")
def test_the_calibrated_factors_are_the_noise_misstatement_squared():
    """In that world each factor should be about 1.6² (the deviance rise at the truth is 1.6² χ²(1))."""
    cal, _, _ = _understated_world()
    assert cal.q68 == pytest.approx(1.6 ** 2, rel=0.25) and cal.q95 == pytest.approx(1.6 ** 2, rel=0.25)


def test_the_calibrated_factors_lie_in_their_order_statistics_range():
    """Written after the test above failed (session 31): each factor is 1.6² × an order statistic of χ²(1) over its
    level's quantile, the ⌈201 c⌉-th of 200 draws, whose probability F lies in Beta(k, n − k + 1)'s 99 % range."""
    from extrudem.diagnosis import coverage
    cal, _, _ = _understated_world()
    for q, c in ((cal.q68, coverage.LEVELS[0]), (cal.q95, coverage.LEVELS[1])):
        k = math.ceil(201 * c)
        F = stats.chi2.cdf(q / 1.6 ** 2 * stats.chi2.ppf(c, 1), 1)
        assert stats.beta.ppf(0.005, k, 201 - k) <= F <= stats.beta.ppf(0.995, k, 201 - k), (q, c, F)


def test_an_interval_calibration_applies_only_to_its_design_and_preset_and_a_bad_file_is_named(tmp_path):
    from extrudem.diagnosis import coverage
    from extrudem.validate import ParameterError
    obs = design()
    from extrudem.diagnosis.diagnose import design_key
    keys = [design_key(o) for o in obs]
    settings = {"refine": 0, "packings": 8, "probe_seeds": [1, 2, 3]}
    s68, s95 = [0.5, 2.0, 3.0] * 10, [0.2, 0.5, 0.9] * 9 + [0.2, 0.5, math.inf]
    cal = coverage.IntervalCalibration.from_scores(s68, s95, "test", keys, "made here", settings)
    path = tmp_path / "cal.json"
    path.write_text(cal.to_json())
    back = coverage.IntervalCalibration.read(path)
    assert (back.q68, back.q95, back.design, back.datasets) == (3.0, math.inf, sorted(keys), 30)  # the 22nd and 30th
    assert (back.scores68, back.scores95, back.settings, back.source) == (s68, s95, settings, "made here")
    assert back.unlike(settings) == "" and back.unlike({**settings, "refine": 2}) == "refine 0 here 2"
    few = coverage.IntervalCalibration.from_scores([0.5, 2.0], [0.1, 0.2], "test", keys)   # too few for 95 %: ∞
    path.write_text(few.to_json())
    assert coverage.IntervalCalibration.read(path).q95 == math.inf
    assert back.applies_to(keys, "test") == ""
    assert "preset 'test', not 'quick'" in back.applies_to(keys, "quick")
    assert "another design" in back.applies_to(keys[:-1], "test")
    path.write_text(cal.to_json().replace('"q68": 3.0', '"q68": 0.5'))
    with pytest.raises(ParameterError, match=r"cal.json: q68=0.5: must be >= 1"):
        coverage.IntervalCalibration.read(path)
    path.write_text("{")
    with pytest.raises(ParameterError, match="cal.json: not readable as JSON"):
        coverage.IntervalCalibration.read(path)
    path.write_text(cal.to_json().replace('"q68": 3.0', '"q68": "x"'))
    with pytest.raises(ParameterError, match="cal.json: q68, q95 and the scores must be numbers"):
        coverage.IntervalCalibration.read(path)


def _linear_world(P=6):
    """The scatter of ``specimens`` (two runs, 7 readings, correlated), 2 % measurement noise, scales known
    (no marginalisation, no packing deviations: the likelihood is the Gaussian of covariance C), and a linear
    effect Δ(x) = x d probed at ±1, ±2 with no signature uncertainty. Returns (likelihood, response, C, d)."""
    Y, groups = specimens(P)
    s = ensemble.estimate_scatter(Y, groups)
    mean = Y.mean(axis=0)
    sigma = 0.02 * mean
    d = mean * np.array([0.03, -0.02, 0.01, 0.02, -0.04, 0.0, 0.03])
    lik = ensemble.Likelihood(_Values(mean), sigma, mean, s, marginalise=False)
    C = np.diag(sigma ** 2) + (1 + 1 / P) * s.absolute(mean)
    xs = np.array([-2.0, -1.0, 1.0, 2.0])
    return lik, ensemble.Response("e", xs, np.outer(xs, d), np.zeros((4, 7))), C, d


def test_the_reach_of_a_linear_effect_is_where_its_noncentrality_meets_the_claim_level():
    """With C known and Δ(x) = x d, the drop in deviance from the base to the truth on noise-free data is
    λ(x) = x² dᵀC⁻¹d; the claim needs p < α / K under χ²(1), so the reach is ±√(χ²₁ isf(α / K) / dᵀC⁻¹d), on
    both sides, and with K candidates it moves out by Bonferroni's level (chosen before the first run)."""
    lik, r, C, d = _linear_world()
    lam = float(d @ np.linalg.solve(C, d))
    for K in (1, 3):
        found = statistics.reach(lik, [r] * K)
        expected = math.sqrt(stats.chi2.isf(statistics.ALPHA / K, 1) / lam)
        assert expected < 2.0  # inside the probed span, so the test can fail
        for f in found:
            assert f.positive == pytest.approx(expected, rel=1e-6)
            assert f.negative == pytest.approx(-expected, rel=1e-6)
            assert f.level == pytest.approx(statistics.ALPHA / K)


def test_at_its_reach_about_half_of_the_noisy_datasets_are_claimed():
    """What the reach promises, by simulation: datasets drawn from N(ȳ + Δ(x), C) and fitted as rank() fits them
    (fit_one's p-value below α). For a linear effect the fitted drop is noncentral χ²(1, λ): at the reach, where
    λ is χ²₁'s critical value c, P(claim) = P(|Z + √c| > √c) ≈ 0.50; at half the reach ≈ 0.10 (the value at
    λ = c / 4: P(|Z + √c / 2| > √c) = 0.0989 for α = 0.01). 400 draws each; 99 % binomial ranges."""
    lik, r, C, d = _linear_world()
    (found,) = statistics.reach(lik, [r])
    rng = np.random.default_rng(11)
    L = np.linalg.cholesky(C)
    c = stats.chi2.isf(statistics.ALPHA, 1)
    for x, expected in ((found.positive, stats.norm.sf(0.0) + stats.norm.cdf(-2 * math.sqrt(c))),
                        (found.positive / 2, stats.norm.sf(math.sqrt(c) / 2) + stats.norm.cdf(-1.5 * math.sqrt(c)))):
        claimed = 0
        for _ in range(400):
            data = lik.mean + x * d + L @ rng.standard_normal(len(d))
            claimed += statistics.fit_one(lik.expecting(data), r).p_value() < statistics.ALPHA
        lo, hi = stats.binom.ppf([0.005, 0.995], 400, expected)
        assert lo <= claimed <= hi, (x, claimed, expected)


def test_an_effect_too_weak_for_the_data_has_no_reach_and_says_so():
    """A signature 1000 times smaller than the linear world's: no strength in its probed span is claimed."""
    lik, r, C, d = _linear_world()
    weak = ensemble.Response("weak", r.strengths, r.deltas / 1000, r.variances)
    (f,) = statistics.reach(lik, [weak])
    assert math.isnan(f.positive) and math.isnan(f.negative)
    assert "cannot show it" in f.text()


def test_the_expected_data_keep_the_bounds_of_the_measured():
    """A lower bound that holds leaves no residual in the expected data too (misfit.Measured's convention)."""
    obs = [Observation("slump", "M1", math.nan, math.nan, 0.15, 0.005, "lower", "constructed", ""),
           Observation("slump", "M2", math.nan, math.nan, 0.15, 0.005, "", "constructed", "")]
    lik = likelihood(obs, np.array([0.15, 0.15]), np.array([0.005, 0.005]))
    e = lik.expecting(np.array([0.10, 0.10]))
    np.testing.assert_allclose(e.measured.residuals(np.array([0.12, 0.12])), [0.0, 0.02])
    np.testing.assert_allclose(lik.measured.residuals(np.array([0.12, 0.12])), [-0.03, -0.03])
