"""Transients (#16 item 3, the transient-then-X class): where a response settles, and a
transient called chaotic only when its exponent says so; sweeps that classify after
twice the transient and run ensembles in their chaotic windows."""

import math

import numpy as np
import pytest

from rocking_monitor.analysis.case import Case, run
from rocking_monitor.analysis.poincare import (
    CHAOTIC,
    OVERTURNED,
    PERIODIC,
    REST,
    classify,
    section_of,
)
from rocking_monitor.analysis.sweep import (
    RunLengths,
    SweepResult,
    bifurcation,
    extend_members,
    run_point,
    sensitive,
)
from rocking_monitor.analysis.transient import (
    TRANSIENT_MIN_PERIODS,
    Transient,
    label,
    rest_index,
    settle_index,
    transient_of,
)

SLIDING = dict(mu_s=0.35, mu_k=0.3)
FIG16 = Case(A_h=3.0, A_v=2.5, Omega=10.0, **SLIDING)  # the spec's impact law (housner)


def _noise_then_cycle(k, cycle, n=120, seed=3):
    rng = np.random.default_rng(seed)
    head = rng.uniform(-1.0, 1.0, (k, 3))
    tail = np.array([cycle[j % len(cycle)] for j in range(n - k)], dtype=float)
    return np.vstack([head, tail])


@pytest.mark.parametrize('k, m', [(0, 1), (37, 3), (80, 2), (5, 4)])
def test_settle_index_is_where_the_cycle_starts(k, m):
    cycle = [(0.1 * j, -0.05 * j, 0.0) for j in range(1, m + 1)]
    pts = _noise_then_cycle(k, cycle)
    assert settle_index(pts, m) == k
    pts[k + 30, 0] += 1e-3  # a late departure moves it past that sample
    assert settle_index(pts, m) == k + 31
    pts[-1, 1] = np.nan
    assert settle_index(pts, m) == len(pts) - m  # NaN never counts as settled
    with pytest.raises(ValueError, match='m must be >= 1'):
        settle_index(pts, 0)


def test_rest_index_is_the_first_sample_of_lasting_rest():
    pts = np.zeros((50, 3))
    pts[:12, 0] = 0.2
    pts[20, 2] = 1e-6  # a slip after rest: the rest starts after it
    assert rest_index(pts) == 21
    assert rest_index(np.zeros((5, 3))) == 0


def _classified(case, tau_end, n_transient):
    res = run(case, tau_end, record_every=10 ** 9)
    k = res.strobe_t.size
    sec = section_of(res, case, n_transient, k - n_transient)
    return res, classify(sec, lyapunov_per_tau=None)


def test_fig16_reaches_its_period_10_orbit_through_a_chaotic_transient():
    """The correct model of Fig. 16 wanders chaotically for a few hundred tau, then locks
    onto period 10 (measured from outside: about 385 tau; the exponent there is
    negative)."""
    res, cls = _classified(FIG16, 1300.0, 1200)
    assert cls.kind == PERIODIC and cls.m == 10
    tr = transient_of(res, FIG16, cls)
    assert tr.chaotic and 100.0 < tr.tau < 800.0
    assert tr.lyapunov_per_tau - 2.0 * tr.stderr > 0.1
    assert label(cls, tr).startswith(f'chaotic transient ({tr.tau:.0f} tau), then periodic')


def test_a_regular_approach_is_not_a_chaotic_transient_however_long():
    """Damped (1,1) rocking approaches its orbit over ~50 periods: long enough to measure,
    and the exponent over it is negative, so the label stays plain."""
    case = Case(A_h=3.0, Omega=15.708)
    res, cls = _classified(case, 600.0, 1000)
    tr = transient_of(res, case, cls)
    assert cls.kind == PERIODIC and tr.periods >= TRANSIENT_MIN_PERIODS
    assert tr.lyapunov_per_tau < 0.0 and not tr.chaotic
    assert label(cls, tr) == cls.label


def test_an_overturn_ends_the_transient_and_a_quick_one_is_not_chaotic():
    case = Case(A_h=4.0, Omega=5.0)  # overturns in its fourth period
    res, cls = _classified(case, 60 * case.period_tau, 10)
    assert cls.kind == OVERTURNED
    tr = transient_of(res, case, cls)
    assert tr.periods == 4 and tr.tau == section_of(res, case, 0, 1).tau_overturn
    assert math.isnan(tr.lyapunov_per_tau) and not tr.chaotic


def test_a_response_that_never_settles_has_no_transient():
    case = Case(A_h=3.0, A_v=2.5, Omega=10.0)  # Fig. 10: chaotic to the end
    res, cls = _classified(case, 600.0, 300)
    cls = classify(section_of(res, case, 300, 600), lyapunov_per_tau=0.5)
    assert cls.kind == CHAOTIC and transient_of(res, case, cls) is None


@pytest.mark.parametrize('tr, chaotic', [
    (Transient(100, 60.0, 0.4, 0.05), True),
    (Transient(100, 60.0, 0.4, 0.2), False),   # within its uncertainty of zero
    (Transient(100, 60.0, -0.3, 0.01), False),
    (Transient(TRANSIENT_MIN_PERIODS - 1, 10.0, 0.9, 0.01), False),  # too short to tell
    (Transient(100, 60.0), False),             # not measured
])
def test_a_transient_is_chaotic_only_by_its_exponent(tr, chaotic):
    assert tr.chaotic is chaotic


def test_sensitive_points_are_the_chaotic_windows():
    kind = np.array([PERIODIC, REST, CHAOTIC, OVERTURNED, PERIODIC, 'quasi-periodic'])
    tc = np.array([False, False, False, False, True, False])
    assert sensitive(kind, tc).tolist() == [False, False, True, True, True, True]


@pytest.fixture(scope='module')
def fig16_sweep():
    """Fig. 16 and a regular (1,1) point (no vertical excitation): 300 periods of
    transient are shorter than Fig. 16's chaotic one, 600 are not; the chaotic window gets
    an ensemble of 3."""
    return bifurcation(FIG16, 'A_v', [2.5, 0.0], RunLengths(300, 40, 40, doubled=True),
                       workers=1, members=3)


def test_doubling_the_transient_finds_the_orbit_a_short_one_took_for_chaos(fig16_sweep):
    res = fig16_sweep
    assert res.kind[0] != PERIODIC
    assert res.doubled.kind[0] == PERIODIC and res.doubled.m[0] == 10
    assert res.doubled.transient_chaotic[0] and res.doubled.transient_periods[0] > 300
    assert res.kind[1] == res.doubled.kind[1]  # the regular point is the same in both


def test_a_sweep_ensemble_runs_only_its_chaotic_windows(fig16_sweep, tmp_path):
    res = fig16_sweep
    assert res.ensembled.tolist() == [True, False]
    assert len(res.members) == 3 and res.members[0] is res
    for m in res.members[1:]:  # the regular point is shared, the chaotic one is rerun
        np.testing.assert_array_equal(m.theta_norm[1], res.theta_norm[1])
        assert not np.array_equal(m.theta_norm[0], res.theta_norm[0], equal_nan=True)
    back = SweepResult.load(res.save(tmp_path / 's.npz'))
    assert len(back.members) == 3 and len(back.doubled.members) == 3
    np.testing.assert_array_equal(back.members[2].theta_norm, res.members[2].theta_norm)
    np.testing.assert_array_equal(back.doubled.members[1].kind, res.doubled.members[1].kind)
    assert back.ensembled.tolist() == [True, False]
    assert back.transient_chaotic.tolist() == res.transient_chaotic.tolist()
    with pytest.raises(ValueError, match='members must be an integer >= 1'):
        bifurcation(FIG16, 'A_h', [3.0], members=0)


def test_member_k_of_a_sweep_is_realization_k_of_its_points(fig16_sweep):
    """At the ensembled point member k is the point run with A_h + k x 1e-6, nothing else."""
    lengths = vars(RunLengths(300, 40, 40, doubled=True))
    for k in (1, 2):
        alone = run_point(FIG16.with_(A_h=FIG16.A_h + k * 1e-6).to_dict(), lengths)
        np.testing.assert_array_equal(fig16_sweep.members[k].theta_norm[0], alone['theta_norm'])
        assert fig16_sweep.doubled.members[k].kind[0] == alone['doubled']['kind']


def test_an_extended_ensemble_is_the_larger_ensemble(fig16_sweep):
    """Members added later are the ones a sweep run with that many members has, bit for bit,
    in both windows; the regular point is still shared."""
    two = bifurcation(FIG16, 'A_v', [2.5, 0.0], RunLengths(300, 40, 40, doubled=True),
                      workers=1, members=2)
    assert extend_members(two, 1, workers=1) is two
    assert len(two.members) == 3 and len(two.doubled.members) == 3
    for got, want in ((two.members[2], fig16_sweep.members[2]),
                      (two.doubled.members[2], fig16_sweep.doubled.members[2])):
        for name in ('theta_norm', 'kind', 'm', 'overturned', 'transient_periods'):
            np.testing.assert_array_equal(getattr(got, name), getattr(want, name))
    np.testing.assert_array_equal(two.members[2].theta_norm[1], two.theta_norm[1])
    with pytest.raises(ValueError, match='members > 1'):
        extend_members(bifurcation(FIG16, 'A_v', [0.0], RunLengths(10, 5, 0), workers=1), 1)
    with pytest.raises(ValueError, match='more must be an integer >= 1'):
        extend_members(two, 0)


def test_a_later_overturn_is_not_lent_to_the_first_window():
    """Undamped A_h 8 overturns in period 104: after the first window (50 + 20 periods), in
    the doubled one (100 + 20). The first is judged on what stood at its end."""
    case = Case(A_h=8.0, Omega=15.708, rocking_impact='undamped')
    res = bifurcation(case, 'A_h', [8.0], RunLengths(50, 20, 0, doubled=True), workers=1)
    assert not res.overturned[0] and res.kind[0] != OVERTURNED
    assert res.doubled.overturned[0] and res.doubled.kind[0] == OVERTURNED
    short = bifurcation(case, 'A_h', [8.0], RunLengths(50, 20, 0), workers=1)  # ends there
    assert short.kind[0] == res.kind[0] and not short.overturned[0]
    np.testing.assert_array_equal(short.theta_norm, res.theta_norm)
    assert res.net_slide_norm[0] == short.net_slide_norm[0]
    assert res.max_theta_norm[0] == pytest.approx(short.max_theta_norm[0], rel=1e-3)
    assert res.doubled.max_theta_norm[0] > 1.0  # it went over
