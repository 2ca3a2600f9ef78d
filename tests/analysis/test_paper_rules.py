"""The paper reproduction's foundations (#16): one trajectory per case, the overturn time
from the event log, and every verdict rule with a case it must pass and one it must fail."""

import json
import math
import pathlib
import re
from types import SimpleNamespace

import numpy as np
import pytest

from rocking_monitor.analysis.case import Case, run
from rocking_monitor.analysis.lyapunov import LyapunovResult, _Pair
from rocking_monitor.analysis.paper import (
    compare,
    figures,
    judging,
    report,
    rules,
    runs,
    shares,
    summaries,
)
from rocking_monitor.analysis.poincare import (
    APERIODIC,
    CHAOTIC,
    OVERTURNED,
    PERIODIC,
    QUASI_PERIODIC,
    Classification,
    overturn_tau,
    section_of,
)
from rocking_monitor.analysis.sweep import RunLengths, SweepResult
from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay

FIG3 = Case(A_h=3.958, Omega=15.708, rocking_impact='undamped')  # the paper's chaotic case


@pytest.mark.parametrize('record_every', [1, 10 ** 9])
def test_the_exponent_reference_is_the_run_itself_bit_for_bit(record_every):
    """In a chaotic case two integrations that differ by round-off part within tens of
    periods; the exponent's reference steps as the run does, so they never part."""
    n = 400
    res = run(FIG3, (n + 0.5) * FIG3.period_tau, record_every=record_every)
    pair = _Pair(FIG3, 1e-9)
    got = []
    for _ in range(n):
        pair.advance(1)
        got.append((pair.ref[lay.S_THETA], pair.ref[lay.S_OMEGA], pair.ref[lay.S_V]))
    want = np.stack([res.strobe_theta[:n], res.strobe_theta_dot[:n], res.strobe_u_dot[:n]], 1)
    np.testing.assert_array_equal(np.array(got), want)
    alone = _Pair(FIG3, 1e-9)  # the transient steps the reference alone: the same run
    alone.advance(n, reference_only=True)
    np.testing.assert_array_equal(alone.ref, pair.ref)


def test_a_section_stops_at_the_overturn_of_the_event_log():
    case = Case(A_h=4.0, Omega=5.0)  # overturns in its fourth period
    res = run(case, 60 * case.period_tau)
    assert res.overturned
    t_over = overturn_tau(res)
    event = res.events.t[res.events.mode_to == c.OVERTURNED][0] * res.block.p
    assert t_over == event < res.final.t * res.block.p  # the run goes on to its end
    sec = section_of(res, case, 0, 50)
    assert sec.tau_overturn == t_over and sec.overturned
    assert sec.tau.size and (sec.tau < t_over).all()  # no sample lying on its side
    assert sec.tau.size == 3


# --- the rules, each with a case that passes and one that fails -------------------------
def _lyap(per_time, stderr=0.01):
    return LyapunovResult(per_time, per_time * FIG3.period_tau, stderr, np.array([per_time]),
                          np.array([1.0]), 100, True)


def _case_run(kind=PERIODIC, m=1, lam=-0.5, stderr=0.01, overturned=False, theta=0.1,
              slide_final=0.0, slide_min=0.0, max_theta=0.2, slide_max=None):
    sec = SimpleNamespace(theta_norm=np.full(10, theta))
    return runs.CaseRun(section=sec, classification=Classification(kind, 1, m),
                         lyapunov=_lyap(lam, stderr), max_theta_norm=max_theta,
                         net_slide_min=slide_min, net_slide_final=slide_final,
                         overturned=overturned, spectral_flatness=0.1,
                         net_slide_max=max(0.0, slide_final) if slide_max is None
                         else slide_max)


def _ctx(result, **others):
    return {'self': result, 'period': FIG3.period_tau, 'p': 1.9, **others}


def _verdict(rule, result, **others):
    ok, text = rule(_ctx(result, **others))
    assert isinstance(text, str) and text
    return ok


SINGLE = [
    ('chaotic', rules.chaotic, _case_run(CHAOTIC, lam=0.3),
     [_case_run(CHAOTIC, lam=0.3, stderr=0.2),        # within its uncertainty of zero
      _case_run(PERIODIC, lam=0.3), _case_run(CHAOTIC, lam=0.3, overturned=True)]),
    ('overturns', rules.overturns, _case_run(overturned=True), [_case_run()]),
    ('lyapunov 1.04', rules.lyapunov_is(1.04), _case_run(CHAOTIC, lam=1.03),
     # 1.04 per period is 0.165 per tau here: the old rule took whichever unit fitted; 1.0
     # misses 1.04 by four of its standard errors (10 % of the value no longer passes)
     [_case_run(CHAOTIC, lam=1.04 / FIG3.period_tau), _case_run(lam=math.nan),
      _case_run(CHAOTIC, lam=1.0)]),
    ('period 2', rules.period_is(2), _case_run(m=2), [_case_run(m=1),
                                                       _case_run(CHAOTIC, m=0)]),
    ('amplitude 0.1', rules.amplitude_about(0.1, 0.3), _case_run(theta=0.11),
     [_case_run(theta=0.3)]),
    ('slides one way', rules.slides_one_way, _case_run(slide_final=2.0, slide_min=-0.01),
     [_case_run(slide_final=1e-4), _case_run(slide_final=2.0, slide_min=-0.5),
      _case_run(slide_final=-2.0, slide_min=-2.0)]),
    ('slides one way, either', rules.slides_either_way,
     _case_run(slide_final=-2.0, slide_min=-2.0, slide_max=0.01),
     [_case_run(slide_final=-1e-4, slide_min=-1e-4), _case_run(slide_final=-2.0,
                                                              slide_min=-2.0, slide_max=0.5),
      _case_run(slide_final=2.0, slide_min=-0.5)]),
]


@pytest.mark.parametrize('name,rule,good,bad', SINGLE, ids=[s[0] for s in SINGLE])
def test_single_case_rules_pass_and_fail(name, rule, good, bad):
    assert _verdict(rule, good) is True
    for case in bad:
        assert _verdict(rule, case) is False


def test_comparison_rules_need_their_other_case_and_can_fail():
    rule = rules.smaller_than('other', 1.0)
    assert _verdict(rule, _case_run(max_theta=0.1), other=_case_run(max_theta=0.2))
    assert not _verdict(rule, _case_run(max_theta=0.3), other=_case_run(max_theta=0.2))
    no_slide = rules.no_slide_period('other', 1)
    assert _verdict(no_slide, _case_run(), other=_case_run(m=1))
    assert not _verdict(no_slide, _case_run(), other=_case_run(m=3))
    assert no_slide(_ctx(_case_run()))[0] is None  # missing: said, not passed


def _sweep(kind, m=None, overturned=None, theta=None, values=None, lam=None):
    k = len(kind)
    values = np.linspace(1.0, 2.0, k) if values is None else np.asarray(values)
    return SweepResult(
        base=FIG3, axes={'A_h': values}, lengths=RunLengths(10, 10, 0 if lam is None else 10),
        theta_norm=np.full((k, 5), 0.1) if theta is None else np.asarray(theta),
        theta_norm_dot=np.zeros((k, 5)), kind=np.array(kind),
        n=np.ones(k, dtype=int), m=np.array([1] * k if m is None else m),
        overturned=np.zeros(k, bool) if overturned is None else np.array(overturned),
        max_theta_norm=np.zeros(k), net_slide_norm=np.zeros(k),
        lyapunov_per_period=np.full(k, np.nan) if lam is None else np.asarray(lam))


def test_sweep_rules_pass_and_fail():
    P, A, CH, Q = PERIODIC, APERIODIC, CHAOTIC, QUASI_PERIODIC
    assert _verdict(rules.only_periodic, _sweep([P, P, 'rest']))
    assert not _verdict(rules.only_periodic, _sweep([P, A, P]))
    assert _verdict(rules.no_periodic, _sweep([A, CH]))
    assert not _verdict(rules.no_periodic, _sweep([A, P]))
    assert _verdict(rules.modes_include(1, 3), _sweep([P, P], m=[1, 3]))
    assert not _verdict(rules.modes_include(1, 3), _sweep([P, P], m=[1, 2]))
    lam = np.full(3, 0.1)
    assert rules.chaotic_somewhere(_ctx(_sweep([P, A, CH])))[0] is None  # no exponents
    assert _verdict(rules.chaotic_somewhere, _sweep([P, CH, CH], lam=lam))
    assert not _verdict(rules.chaotic_somewhere, _sweep([P, A, CH], lam=lam))
    assert not _verdict(rules.chaotic_somewhere, _sweep([P, Q, Q], lam=lam))
    seq = _sweep([P, P, P, P, Q, Q, CH, CH], m=[1, 1, 2, 2, 0, 0, 0, 0],
                 values=np.arange(8.0), lam=np.full(8, 0.1))
    assert _verdict(rules.has_mode_sequence, seq)
    back = _sweep([P, P, P, P, CH, CH, Q, Q], m=[1, 1, 2, 2, 0, 0, 0, 0], values=np.arange(8.0))
    assert not _verdict(rules.has_mode_sequence, back)
    no_doubling = _sweep([P, P, P, P, Q, Q, CH, CH], m=[1, 1, 3, 3, 0, 0, 0, 0],
                         values=np.arange(8.0))
    assert not _verdict(rules.has_mode_sequence, no_doubling)
    # one quasi-periodic point inside a periodic window is not a stage of the route
    lone = _sweep([P, P, P, P, Q, P, CH, CH], m=[1, 1, 2, 2, 0, 4, 0, 0],
                  values=np.arange(8.0))
    ok, text = rules.has_mode_sequence(_ctx(lone))
    assert not ok and 'quasi-periodic (4)' in text and 'periodic (1,2) (2, 2 points)' in text
    over = _sweep([P, P, 'overturned', 'overturned'], overturned=[0, 0, 1, 1],
                  values=[1.0, 1.5, 2.0, 2.5])
    assert _verdict(rules.overturns_above(2.0), over)
    assert not _verdict(rules.overturns_above(1.5), over)
    assert _verdict(rules.overturns_somewhere(True), over)
    assert not _verdict(rules.overturns_somewhere(False), over)
    first = _sweep([P, P, A, A], values=[1.0, 1.5, 2.0, 2.5])
    assert rules.first_chaotic(2.0, 0.1)(_ctx(first))[0] is None  # aperiodic is not chaos
    chaos = _sweep([P, Q, CH, CH], values=[1.0, 1.5, 2.0, 2.5], lam=np.full(4, 0.1))
    assert _verdict(rules.first_chaotic(2.0, 0.1), chaos)
    assert not _verdict(rules.first_chaotic(1.5, 0.1), chaos)
    assert _verdict(rules.no_period_in(2, 1.0, 2.5), first)
    assert not _verdict(rules.no_period_in(1, 1.0, 1.6), first)
    # "sliding suppresses it": the sweep without sliding must have the period there
    suppressed = rules.no_period_in(3, 1.0, 2.5, without_sliding='8b')
    free = _sweep([P, P, P, P], m=[1, 3, 3, 1], values=[1.0, 1.5, 2.0, 2.5])
    assert suppressed({'self': first, '8b': free})[0] is True
    assert suppressed({'self': first, '8b': first})[0] is False  # nothing to suppress
    assert suppressed({'self': free, '8b': free})[0] is False    # not suppressed
    assert suppressed({'self': first})[0] is None
    doubling = _sweep([P, 'rest', P, P], m=[1, 1, 2, 2], values=[1.0, 1.5, 2.0, 2.5])
    assert _verdict(rules.first_change(2.0, 0.1), doubling)  # rest is not a departure
    assert not _verdict(rules.first_change(1.5, 0.1), doubling)
    assert not _verdict(rules.first_change(2.0, 0.1), _sweep([P, P], values=[1.0, 2.0]))
    small = _sweep([P, P], theta=[[0.05] * 5, [0.5] * 5], values=[1.0, 2.0])
    assert _verdict(rules.small_below(1.5, 0.1), small)
    assert not _verdict(rules.small_below(2.5, 0.1), small)


def test_amplitude_rules_read_a_half_where_every_point_overturned_as_overturned():
    """Samples after an overturn are NaN: a range where every point overturned has the
    overturning angle's amplitude, said so, and no NaN warning on the way."""
    import warnings
    P, OV = PERIODIC, 'overturned'
    gone = [np.nan] * 5
    up = _sweep([P, P, OV, OV], theta=[[0.05] * 5, [0.2] * 5, gone, gone],
                overturned=[False, False, True, True], values=[1.0, 1.5, 2.0, 2.5])
    down = _sweep([OV, OV, P, P], theta=[gone, gone, [0.05] * 5, [0.2] * 5],
                  overturned=[True, True, False, False], values=[1.0, 1.5, 2.0, 2.5])
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        ok, text = rules.grows_with_parameter(_ctx(up))
        assert ok is True and 'max |Theta| 0.200 below 1.75, all overturn above' in text
        assert rules.grows_with_parameter(_ctx(down))[0] is False
        ok, text = rules.small_below(1.75, 0.1)(_ctx(down))
        assert ok is False and text.endswith('below 1.75: all overturn')
        assert rules.small_below(1.75, 0.3)(_ctx(up))[0] is True
    assert rules.standing_amplitude(np.array([[0.1, np.nan], [0.3, 0.2]]))[0] == 0.3
    assert np.isnan(rules.standing_amplitude(np.empty((0, 5)))[0])


# --- verdicts over an ensemble ---------------------------------------------------------------
def _ensemble(overturned):
    nominal = _case_run(overturned=overturned[0])
    nominal.members = [nominal] + [_case_run(overturned=o) for o in overturned[1:]]
    return nominal


@pytest.mark.parametrize('overturned,verdict', [
    ([True] * 12, True), ([True] * 9 + [False] * 3, True),     # 9 of 12: holds
    ([True] * 8 + [False] * 4, None),                          # 8 of 12: split
    ([False] * 9 + [True] * 3, False), ([True] + [False] * 11, False),  # the nominal alone
])
def test_an_ensemble_verdict_is_its_share_not_the_nominal_run(overturned, verdict):
    ok, text = shares.judge(rules.overturns, _ctx(_ensemble(overturned)))
    assert ok is verdict
    assert f'{sum(overturned)} of 12 members' in text


def test_members_are_round_off_apart_with_the_case_first():
    settings = runs.Settings(members=4, member_shift=1e-6)
    members = runs.members_of(FIG3, settings)
    assert members[0] == FIG3
    assert [m.A_h - FIG3.A_h for m in members] == pytest.approx([0, 1e-6, 2e-6, 3e-6],
                                                                abs=1e-12)


def test_a_single_case_report_states_each_verdict_s_share(tmp_path):
    settings = runs.Settings(tau_end=800.0, psd_start=300.0, lyapunov_periods=100,
                              members=3, workers=1, extend_borderline=False)
    text = report.reproduce(tmp_path, settings, only=('3',)).read_text()
    assert text.count('of 3 members') >= 2  # every finding of Fig. 3
    assert '*the ensemble (A_h + k x 1e-06, k < 3)*' in text and 'overturn in' in text
    rows = json.loads((tmp_path / compare.VERDICTS).read_text())['verdicts']
    shared = [r for r in rows if shares.leading_share(r['measured'])]
    assert shared and all(r['shares'] == [list(shares.leading_share(r['measured']))]
                          for r in shared)


@pytest.mark.parametrize('share, near', [
    ((10, 12), True), ((9, 12), True), ((8, 12), True), ((11, 12), False), ((12, 12), False),
    ((7, 12), False), ((5, 12), False), ((4, 12), True), ((2, 12), True), ((1, 12), False),
    ((0, 12), False), ((20, 24), True), ((22, 24), False), (None, False)])
def test_a_share_within_a_standard_error_of_a_line_is_borderline(share, near):
    assert shares.borderline(share) is near


def test_a_borderline_case_is_judged_again_on_the_next_realizations():
    """The added members are realizations 3..5 of the case (A_h + k x 1e-6), run by the real
    core; the verdict is then the share of all six."""
    settings = runs.Settings(tau_end=300.0, psd_start=100.0, lyapunov_periods=20,
                              members=3, workers=1)
    fig = figures.Figure('3x', 'test', FIG3, ('undamped',),
                       statements=(figures.Statement('overturns', rules.overturns),))
    first, _ = runs.run_members(runs.members_of(FIG3, settings), settings)
    o = runs.Outcome(fig, 'undamped', first[0], None)
    o.result.members = first
    o.checks = [('overturns', True, '2 of 3 members; x')]
    assert judging.has_borderline(o)
    runs.extend_outcome(o, settings)
    assert len(o.result.members) == 6 and all(a is b for a, b in zip(o.result.members, first))
    want = runs.run_member((FIG3.with_(A_h=FIG3.A_h + 4 * 1e-6), settings))
    assert o.result.members[4].section.theta_norm.tolist() == want.section.theta_norm.tolist()
    ok, text = shares.judge(rules.overturns, {'self': o.result})
    assert 'of 6 members' in text
    o.checks = [('overturns', True, '3 of 3 members; x')]
    assert not judging.has_borderline(o)


def test_reproduce_judges_a_borderline_case_on_twice_the_members(tmp_path, monkeypatch):
    """The whole path with the real core: a share of 3 taken for borderline (the trigger is
    replaced, the runs are not) sends the case back for 3 more members, and the report and
    verdicts.json give shares of 6."""
    monkeypatch.setattr(judging, 'borderline', lambda share: bool(share) and share[1] < 6)
    settings = runs.Settings(tau_end=800.0, psd_start=300.0, lyapunov_periods=100,
                              members=3, workers=1)
    text = report.reproduce(tmp_path, settings, only=('3',)).read_text()
    assert 'judged on all 6' in text and '6 members: overturn in' in text
    assert text.count('of 6 members') >= 2 and 'of 3 members;' not in text
    assert '*the ensemble (A_h + k x 1e-06, k < 6)*' in text
    rows = json.loads((tmp_path / compare.VERDICTS).read_text())['verdicts']
    assert {tuple(r['shares'][0])[1] for r in rows if r['shares'][0]} == {6}


# --- sweeps judged over their ensembles, and after twice the transient ------------------------
def _sweep_members(overturned_by_member):
    """A sweep of three points whose last (its chaotic window) overturns in the members
    given; the other two stand in every member."""
    members = [_sweep([CHAOTIC, PERIODIC, CHAOTIC], overturned=[False, False, o])
               for o in overturned_by_member]
    first = members[0]
    first.members = members
    first.ensembled = np.array([True, False, True])
    return first


@pytest.mark.parametrize('overturned, verdict', [
    ([True] * 10 + [False] * 2, True), ([True] * 6 + [False] * 6, None),
    ([True] + [False] * 11, False)])
def test_a_sweep_verdict_is_the_share_of_its_realizations(overturned, verdict):
    ok, text = shares.judge(rules.overturns_somewhere(True), _ctx(_sweep_members(overturned)))
    assert ok is verdict and f'{sum(overturned)} of 12 members' in text


def test_a_sweep_without_a_chaotic_window_is_one_realization_not_twelve_confirmations():
    res = _sweep_members([False] * 12)
    res.ensembled = np.zeros(3, bool)
    ok, text = shares.judge(rules.overturns_somewhere(False), _ctx(res))
    assert ok is True and text.startswith('one realization') and 'of 12 members' not in text
    assert shares.leading_share(text) is None


def test_sweep_summary_names_the_windows_the_splits_and_the_transients():
    res = _sweep_members([True, False, False])
    res.members[1].kind = np.array([QUASI_PERIODIC, PERIODIC, CHAOTIC])
    res.transient_chaotic = np.array([False, True, False])
    res.transient_periods = np.array([-1, 400, -1])
    res.doubled = _sweep([CHAOTIC, PERIODIC, PERIODIC], m=[1, 1, 4])
    text = summaries.sweep_summary(res)
    assert 'ensembles of 3 at 2 of 3 points' in text
    assert 'disagree on the response type at 1 (e.g. 1: chaotic x2, quasi-periodic x1)' in text
    assert f'longest {400 * FIG3.period_tau:.0f} tau, at 1.5' in text
    assert 'with the transient doubled 1 points change class (2: chaotic -> periodic (1,4))' \
        in text


def test_a_sweep_verdict_records_the_share_of_each_window(tmp_path):
    fig = figures.Figure('9x', 'test', FIG3, ('housner',), 'A_v', (0, 1, 1))
    first = [('b', True, '11 of 12 members; x')]
    doubled = [('b', None, '5 of 12 members, split; x')]
    o = runs.Outcome(fig, 'housner', _sweep([PERIODIC]), None, transient_checks=first,
                      doubled_checks=doubled,
                      checks=[judging.converged(first[0], doubled[0], 300)])
    report.write_verdicts(tmp_path / 'v.json', {('9x', 'housner'): o}, runs.Settings())
    rows = json.loads((tmp_path / 'v.json').read_text())['verdicts']
    assert [(r['law'], r['verdict'], r['shares']) for r in rows] == [
        ('housner', 'n/a', [[11, 12], [5, 12]]), ('housner, transient x2', 'n/a', [[5, 12]])]


def test_the_convergence_table_counts_the_verdicts_that_change():
    fig = figures.Figure('9x', 'test', FIG3, ('housner',), 'A_v', (0, 1, 1))
    o = runs.Outcome(fig, 'housner', _sweep([PERIODIC]), None,
                      checks=[('a', True, ''), ('b', False, ''), ('c', None, '')],
                      doubled_checks=[('a', True, ''), ('b', True, 'now so'), ('c', None, '')])
    lines = report.convergence_lines([fig], {('9x', 'housner'): o}, runs.Settings())
    text = '\n'.join(lines)
    assert '1 of 3 sweep findings change their verdict' in text
    assert '| 9x | housner | b | **no** (600) | **yes** (1200): now so |' in text
    assert judging.converged(o.checks[0], o.doubled_checks[0], 600) == o.checks[0]
    assert judging.converged(o.checks[1], o.doubled_checks[1], 600) == (
        'b', None, 'not converged: no after 600 periods (), yes after 1200 (now so)')
    assert report.convergence_lines([fig], {}, runs.Settings()) == []


def test_an_overturning_case_s_exponent_is_the_one_before_the_overturn():
    from rocking_monitor.analysis.transient import Transient
    rule = rules.lyapunov_is(0.31)
    r = _case_run(OVERTURNED, lam=math.nan, overturned=True)
    assert _verdict(rule, r) is False  # nothing measured: not defined
    r.transient = Transient(3000, 1200.0, 0.30, 0.02)
    ok, text = rule(_ctx(r))
    assert ok is True and 'over the 1200 tau before the overturn' in text
    r.transient = Transient(3000, 1200.0, 0.04, 0.02)
    assert _verdict(rule, r) is False
    assert r.label == 'overturned'  # a transient within its uncertainty of zero
    r.transient = Transient(3000, 1200.0, 0.30, 0.02)
    assert r.label == 'chaotic transient (1200 tau), then overturned'


def _exponent_ensemble(lams, stderr=0.01):
    members = [_case_run(CHAOTIC, lam=v, stderr=stderr) for v in lams]
    members[0].members = members
    return members[0]


def _spread(mean, sd, n=12):
    """n estimates with exactly this mean and sample standard deviation."""
    z = np.linspace(-1.0, 1.0, n)
    return mean + sd * z / z.std(ddof=1)


def test_an_ensemble_s_exponent_is_its_mean_within_twice_its_own_standard_error():
    rule = rules.lyapunov_is(0.31)
    around = _spread(0.30, 0.06)
    # a third of the members miss 0.31 by more than their own uncertainty: member by
    # member the ensemble would be split; their mean is 0.31 within its standard error
    assert sum(abs(v - 0.31) > 0.02 for v in around) >= 4
    ok, text = shares.judge(rule, _ctx(_exponent_ensemble(around)))
    assert ok is True and '12 of 12 members measured, lambda_1 mean 0.300 +- 0.035' in text
    # the Fig. 7: a mean of 0.25 with a spread of 0.054 holds 0.31 within twice the
    # spread (the old rule said yes) but not within twice the mean's standard error (0.031)
    low = _spread(0.25, 0.054)
    assert abs(0.25 - 0.31) < 2 * 0.054
    ok, text = shares.judge(rule, _ctx(_exponent_ensemble(low)))
    assert ok is False and '+- 0.031 (twice its standard error)' in text
    assert shares.judge(rules.lyapunov_is(1.1), _ctx(_exponent_ensemble(around)))[0] is False
    wide = np.linspace(-0.5, 1.5, 12)  # twice the standard error wider than the value
    ok, text = shares.judge(rule, _ctx(_exponent_ensemble(wide)))
    assert ok is None and 'too wide to test 0.31' in text
    # identical members add nothing: their own uncertainty counts where it is wider than
    # their spread
    near = np.full(12, 0.33)
    assert shares.judge(rule, _ctx(_exponent_ensemble(near, stderr=0.01)))[0] is False
    assert shares.judge(rule, _ctx(_exponent_ensemble(near, stderr=0.1)))[0] is True
    # the numbers table reads the same estimate
    assert rule.number(_ctx(_exponent_ensemble(low))) == \
        '0.250 +- 0.031 per unit tau (12 members)'


def test_an_ensemble_exponent_of_overturning_members_is_the_one_before_the_overturn():
    from rocking_monitor.analysis.transient import Transient
    rule = rules.lyapunov_is(0.31)
    members = [_case_run(OVERTURNED, lam=math.nan, overturned=True) for _ in range(4)]
    for m, v in zip(members, (0.29, 0.33, 0.30, 0.32)):
        m.transient = Transient(3000, 1200.0, v, 0.02)
    members[0].members = members
    ok, text = shares.judge(rule, _ctx(members[0]))
    assert ok is True and 'mean 0.310' in text
    for m in members[1:]:  # one measured member: no spread, judged member by member
        m.transient = None
    ok, text = shares.judge(rule, _ctx(members[0]))
    assert ok is False and '1 of 4 members' in text


@pytest.mark.parametrize('k1,n1,k2,n2', [(10, 12, 8, 12), (12, 12, 0, 12), (3, 12, 11, 12),
                                         (0, 5, 0, 7), (7, 9, 2, 14)])
def test_the_share_test_is_fisher_s_exact_test(k1, n1, k2, n2):
    from scipy.stats import fisher_exact
    want = fisher_exact([[k1, n1 - k1], [k2, n2 - k2]])[1]
    a = shares.leading_share(f'{k1} of {n1} members; x')
    b = shares.leading_share(f'{k2} of {n2} members, split; y')
    assert (a, b) == ((k1, n1), (k2, n2))
    assert compare.fisher_p(*a, *b) == pytest.approx(want, rel=1e-9)
    assert shares.leading_share('ours lambda_1 = 0.3') is None
    # over windows (the transient, twice it) the most discrepant one counts
    assert compare.share_p([(11, 12), a], [(11, 12), b]) == pytest.approx(min(1.0, want))
    assert math.isnan(compare.share_p([a, None], [None, b]))


def test_another_member_start_is_another_set_of_realizations():
    members = runs.members_of(FIG3, runs.Settings(members=3, member_start=12))
    assert [m.A_h - FIG3.A_h for m in members] == pytest.approx([12e-6, 13e-6, 14e-6],
                                                                abs=1e-12)


def _verdicts(path, rows):
    path.mkdir()
    (path / compare.VERDICTS).write_text(json.dumps({'verdicts': [
        {'figure': f, 'law': 'housner', 'finding': t, 'verdict': v, 'measured': m}
        for f, t, v, *rest in rows for m in (rest[0] if rest else 'm',)]}))
    return path


def test_comparing_two_reproductions_names_every_verdict_that_differs(tmp_path):
    a = _verdicts(tmp_path / 'a', [('3', 'chaotic', 'yes'), ('7', 'overturns', 'no'),
                                   ('9b', 'x', 'n/a')])
    same = _verdicts(tmp_path / 'same', [('3', 'chaotic', 'yes'), ('7', 'overturns', 'no'),
                                         ('9b', 'x', 'n/a')])
    other = _verdicts(tmp_path / 'other', [('3', 'chaotic', 'yes'), ('7', 'overturns', 'yes')])
    cmp = compare.compare_verdicts(a, same)
    assert (cmp.shared, cmp.agree, cmp.differ, cmp.missing) == (3, 3, [], [])
    cmp = compare.compare_verdicts(a, other / compare.VERDICTS)
    assert (cmp.shared, cmp.agree, cmp.opposite) == (2, 1, 1)
    assert cmp.lines() == ['Fig. 7 (housner) "overturns": no (m) vs yes (m)',
                           'Fig. 9b (housner) "x": only in the first']
    split = _verdicts(tmp_path / 'split', [('3', 'chaotic', 'n/a'), ('7', 'overturns', 'no'),
                                           ('9b', 'x', 'n/a')])
    assert compare.compare_verdicts(a, split).opposite == 0  # yes against split: no reversal
    near = _verdicts(tmp_path / 'near', [('3', 'chaotic', 'yes', '10 of 12 members; z')])
    nearer = _verdicts(tmp_path / 'nearer', [('3', 'chaotic', 'n/a', '8 of 12 members; z')])
    far = _verdicts(tmp_path / 'far', [('3', 'chaotic', 'no', '1 of 12 members; z')])
    cmp = compare.compare_verdicts(near, nearer)
    assert cmp.within_sampling == 1 and 'p = 0.64, within sampling' in cmp.lines()[0]
    cmp = compare.compare_verdicts(near, far)
    assert cmp.within_sampling == 0 and 'not sampling alone' in cmp.lines()[0]
    assert compare.compare_verdicts(a, other).within_sampling == 0  # no shares to test
    assert (cmp.testable, compare.compare_verdicts(a, other).testable) == (1, 0)
    # a sweep's not-converged verdict has no share of its own: its windows' shares count
    unsettled = tmp_path / 'unsettled'
    unsettled.mkdir()
    (unsettled / compare.VERDICTS).write_text(json.dumps({'verdicts': [
        {'figure': '3', 'law': 'housner', 'finding': 'chaotic', 'verdict': 'n/a',
         'measured': 'not converged: ...', 'shares': [[11, 12], [5, 12]]}]}))
    settled = _verdicts(tmp_path / 'settled', [('3', 'chaotic', 'yes', '11 of 12 members')])
    verdicts = settled / compare.VERDICTS
    verdicts.write_text(verdicts.read_text().replace(
        '"measured": "11 of 12 members"', '"measured": "11 of 12 members", '
        '"shares": [[11, 12], [10, 12]]'))
    cmp = compare.compare_verdicts(settled, unsettled)
    assert cmp.testable == 1 and 'p = 0.09, within sampling' in cmp.lines()[0]
    for bad in ('{"verdicts": 3}', '{"verdicts": [{"figure": "3", "law": "housner", '
                '"finding": "chaotic", "measured": "m"}]}'):  # no verdict
        (tmp_path / 'bad.json').write_text(bad)
        with pytest.raises(ValueError, match='not a reproduction'):
            compare.compare_verdicts(a, tmp_path / 'bad.json')
    from rocking_monitor.cli.main import main
    assert main(['analyze', 'compare', str(a), str(same)]) == 0
    assert main(['analyze', 'compare', str(a), str(other)]) == 1
    assert main(['analyze', 'compare', str(a), str(tmp_path / 'bad.json')]) == 2


@pytest.mark.parametrize('field, value', [('members', 0), ('member_start', -1),
                                          ('member_shift', 0.0), ('step_scale', 0)])
def test_bad_reproduction_settings_are_refused_before_anything_runs(field, value):
    with pytest.raises(ValueError, match=field):
        runs.Settings(**{field: value})


def test_the_sliding_chaos_statements_are_compared_the_doubled_windows_are_not(tmp_path):
    """The sliding-chaos study's sensitive runs are the set's realizations: its statements
    can differ between sets and are compared; a sweep's doubled window is already in its
    verdict and is not compared again."""
    def write(name, sliding, doubled):
        d = tmp_path / name
        d.mkdir()
        (d / compare.VERDICTS).write_text(json.dumps({'verdicts': [
            {'figure': 'sliding chaos', 'law': 'study', 'finding': 'Fig. 16 chaotic',
             'verdict': sliding, 'measured': 'm'},
            {'figure': '9a', 'law': 'housner, transient x2', 'finding': 'x',
             'verdict': doubled, 'measured': 'm'}]}))
        return d
    cmp = compare.compare_verdicts(write('a', 'yes', 'yes'), write('b', 'n/a', 'no'))
    assert cmp.shared == 1 and len(cmp.differ) == 1
    assert cmp.lines() == ['Fig. sliding chaos (study) "Fig. 16 chaotic": yes (m) vs n/a (m)']


def test_the_summary_counts_each_finding_once_and_says_why_none_reproduces():
    """A finding run with two laws is one finding: reproduced when either law reproduces
    it; where none does, the summary gives the assumption that explains it; the numbers
    table sets the paper's exponent beside each law's."""
    rule = rules.lyapunov_is(0.31)
    fig = figures.Figure('9z', 'test', Case(Omega=10.0), ('housner', 'paper'), statements=(
        figures.Statement('chaotic', rules.chaotic, 'the friction impulse'),
        figures.Statement('exponent 0.31', rule, 'the unit'),
        figures.Statement('overturns', rules.overturns, 'a horizon')))
    outcomes = {}
    for law, verdicts, lams in (('housner', (True, False, None), _spread(0.25, 0.054)),
                                ('paper', (False, False, None), _spread(0.30, 0.06))):
        o = runs.Outcome(fig, law, _exponent_ensemble(lams), pathlib.Path('x.png'))
        o.checks = [(st.text, ok, 'measured') for st, ok in zip(fig.statements, verdicts)]
        outcomes[('9z', law)] = o
    text = '\n'.join(report.summary_lines([fig], outcomes))
    assert 'The paper states 3 findings' in text
    assert '**1 reproduce** with at least one impact law (1 of 3 with `housner`, 0 of 3 with ' \
           '`paper`)' in text
    assert '**1 reproduce with none**; 1 is undecided' in text
    rows = {line.split(' | ')[1]: line for line in text.splitlines() if line.startswith('| 9z')}
    assert rows['chaotic'].endswith('| yes | no |  |  |')  # reproduced: no reason given
    assert rows['exponent 0.31'].endswith('| no | no |  | the unit |')
    assert rows['overturns'].endswith('| n/a | n/a |  | a horizon |')
    numbers = '\n'.join(report.numbers_lines([fig], outcomes))
    assert ('| 9z | exponent 0.31 | 0.31 (unit not stated; taken per unit tau) | 0.250 +- '
            '0.031 per unit tau (12 members) | 0.300 +- 0.035 per unit tau (12 members) |  |'
            ) in numbers


def test_a_bar_inside_a_report_cell_does_not_end_the_cell():
    row = f"| 2 | {shares.cell('max |Theta| < 0.1')} | yes |"
    assert [c.strip() for c in re.split(r'(?<!\\)\|', row)[1:-1]] == \
        ['2', 'max \\|Theta\\| < 0.1', 'yes']
