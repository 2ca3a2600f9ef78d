"""The forecast's sea interval: what the window cannot tell about the sea's level, beside
the members' Monte Carlo error (core.forecast.sea_interval).

The truth here is a probability that depends on the level as a logistic in log(level) with
a slope the interval is not told; the members are drawn at levels from the estimate's
sampling law (deck_model.level_scales), the sea's true level from the same law.
"""

import numpy as np
import pytest

from rocking_monitor.core.forecast import sea_interval, wilson_interval
from rocking_monitor.core.forecast.compute import (
    level_estimates,
    level_probability,
    monte_carlo_interval,
)
from rocking_monitor.core.forecast.deck_model import level_scales

MEMBERS = 200
TRIALS = 200


def _coverage(dof, slope, rng):
    """Shares of TRIALS in which the sea and the Wilson interval hold the true probability,
    and the sea interval's mean width."""
    sea = wilson = 0
    width = 0.0
    for k in range(TRIALS):
        scales = level_scales(dof, np.arange(MEMBERS, dtype=np.int64) + 1000 * k)
        p = 1.0 / (1.0 + np.exp(1.0 - slope * np.log(scales)))
        hits = rng.random(MEMBERS) < p
        true_scale = np.sqrt(dof / rng.chisquare(dof))
        truth = 1.0 / (1.0 + np.exp(1.0 - slope * np.log(true_scale)))
        lo, hi = sea_interval(hits, scales)
        w_lo, w_hi = wilson_interval(int(hits.sum()), MEMBERS)
        m_lo, m_hi = monte_carlo_interval(level_probability(hits, scales), MEMBERS)
        assert lo <= m_lo and hi >= m_hi  # always holds the Monte Carlo interval
        sea += lo <= truth <= hi
        wilson += w_lo <= truth <= w_hi
        width += hi - lo
    return sea / TRIALS, wilson / TRIALS, width / TRIALS


@pytest.mark.parametrize('dof', [20.0, 80.0, 400.0])
def test_the_sea_interval_holds_the_truth_where_the_level_matters(dof):
    rng = np.random.default_rng(int(dof))
    sea, wilson, _ = _coverage(dof, 12.0, rng)
    assert sea >= 0.9
    assert wilson < 0.7  # the Monte Carlo interval alone misleads here


def test_where_the_level_does_not_matter_it_stays_near_the_monte_carlo_interval():
    rng = np.random.default_rng(5)
    sea, wilson, width = _coverage(80.0, 0.0, rng)
    assert sea >= 0.9 and wilson >= 0.88
    assert width < 2.5 * 0.125  # the Wilson interval of p ~ 0.27 of 200 is 0.125 wide


def test_without_a_level_spread_or_an_event_it_is_the_wilson_interval():
    rng = np.random.default_rng(1)
    hits = rng.random(MEMBERS) < 0.3
    w = tuple(float(v) for v in wilson_interval(int(hits.sum()), MEMBERS))
    assert sea_interval(hits, np.ones(MEMBERS)) == pytest.approx(w)
    scales = level_scales(30.0, np.arange(MEMBERS, dtype=np.int64))
    none = np.zeros(MEMBERS, dtype=bool)
    assert sea_interval(none, scales) == pytest.approx(
        tuple(float(v) for v in wilson_interval(0, MEMBERS)))


@pytest.mark.parametrize('truth', [0.1, 0.9])
def test_the_probability_at_the_windows_level_is_not_flattened(truth):
    """The truth's probability is logistic in log(level), steep (doubling for about 7 %
    more sea where rare); the window's level is the true one. Over many forecasts the
    probability at the window's level averages to the truth, while the fraction of members,
    drawn over the level's uncertainty, is pulled toward the middle (convex where rare,
    concave where near certain)."""
    rng = np.random.default_rng(7)
    c0 = np.log(truth / (1.0 - truth))
    at_level, fraction = [], []
    for k in range(TRIALS):
        scales = level_scales(60.0, np.arange(MEMBERS, dtype=np.int64) + 1000 * k)
        hits = rng.random(MEMBERS) < 1.0 / (1.0 + np.exp(-(c0 + 12.0 * np.log(scales))))
        at_level.append(level_probability(hits, scales))
        fraction.append(hits.mean())
    bias = np.mean(at_level) - truth
    flattened = (np.mean(fraction) - truth) * np.sign(0.5 - truth)
    assert abs(bias) < 0.01, bias
    assert flattened > max(0.015, 2.0 * abs(bias)), (flattened, bias)


def test_the_probability_at_the_windows_level_without_a_slope_is_the_fraction():
    scales = level_scales(30.0, np.arange(MEMBERS, dtype=np.int64))
    rng = np.random.default_rng(2)
    hits = rng.random(MEMBERS) < 0.3
    assert level_probability(hits, np.ones(MEMBERS)) == hits.mean()
    assert level_probability(np.zeros(MEMBERS, dtype=bool), scales) == 0.0
    assert level_probability(np.ones(MEMBERS, dtype=bool), scales) == 1.0
    # no dependence on the level: the fit's value at the window's level is the fraction
    assert level_probability(hits, scales) == pytest.approx(hits.mean(), abs=0.03)


def test_members_that_separate_by_level_give_a_finite_probability():
    """The members that had the event are exactly those drawn at the highest levels (few
    members, a steep probability): the plain logistic fit has no finite answer and said
    1e-137 where 12 of 40 members hit; the fit (Firth's) stays finite and says how little
    it knows."""
    scales = np.exp(np.random.default_rng(0).normal(0.0, 0.15, 40))
    for top in (1, 5, 12):
        hits = scales >= np.sort(scales)[-top]
        p, (lo, hi), (s_lo, s_hi) = level_estimates(hits, scales)
        w_lo, w_hi = wilson_interval(p * hits.size, hits.size)
        assert 1e-3 < p < hits.mean()
        assert lo <= p <= hi and hi > w_hi  # wider than a fraction of 40 would be
        assert s_lo <= lo and s_hi >= hi


@pytest.mark.parametrize('members, truth', [(40, 0.05), (40, 0.3), (200, 0.05), (200, 0.3)])
def test_the_monte_carlo_interval_holds_a_steep_truth(members, truth):
    """The truth's probability is logistic in log(level), very steep (slope 25: it doubles
    for 3 % more sea where rare). The Monte Carlo interval holds the truth at the window's
    level in about 95 % of forecasts, with 40 members as with 200 (Wilson's alone: 70 % with
    40 members at 0.3), and the probability's mean is near the truth."""
    rng = np.random.default_rng(members + int(100 * truth))
    c0 = np.log(truth / (1.0 - truth))
    held, estimates = 0, []
    for k in range(TRIALS):
        scales = level_scales(30.0, np.arange(members, dtype=np.int64) + 1000 * k)
        hits = rng.random(members) < 1.0 / (1.0 + np.exp(-(c0 + 25.0 * np.log(scales))))
        p, (lo, hi), _ = level_estimates(hits, scales)
        held += lo <= truth <= hi
        estimates.append(p)
    assert held / TRIALS >= 0.88
    assert abs(np.mean(estimates) - truth) < (0.025 if members == 40 else 0.008)
