"""The undamped findings against the run length: judged on the reproduction's ensemble with
the real core, written to verdicts.json and compared like every other verdict; the
undamped sweeps themselves are judged at their stated horizon, without a doubled window."""

import json

import numpy as np
import pytest

from rocking_monitor.analysis.paper import compare, horizon, report, runs, shares
from rocking_monitor.analysis.sweep import RunLengths

TINY = runs.Settings(sweep_undamped=RunLengths(20, 10, 0, exponent_everywhere=False),
                      step_scale=30, members=3, workers=1)


@pytest.fixture(scope='module')
def rows():
    return horizon.study(TINY)


def test_the_long_horizon_is_an_option_to_ten_times_the_transient():
    from dataclasses import replace
    long = horizon.study(replace(TINY, horizon_factors=horizon.LONG_HORIZON, members=1))
    assert sorted({r.transient for r in long}) == [10, 20, 40, 200]
    with pytest.raises(ValueError, match='horizon_factors'):
        runs.Settings(horizon_factors=(1.0, -2.0))


def test_each_undamped_finding_is_judged_at_every_length_on_the_ensemble(rows):
    lengths = sorted({r.transient for r in rows})
    assert lengths == [10, 20, 40, 80]  # 0.5, 1, 2 and 4 times the transient
    assert {r.figure for r in rows} == {'2', '5'}
    # "no stable periodic response" is told by exponents, in the main tables only
    assert not any(r.statement.startswith('no stable periodic') for r in rows)
    per_length = {t: [r for r in rows if r.transient == t] for t in lengths}
    assert len({len(v) for v in per_length.values()}) == 1  # the same findings at each
    for r in rows:
        share = shares.leading_share(r.measured)
        # the members, or twice them where a share of the job lay near a line
        assert share is not None and share[1] in (TINY.members, 2 * TINY.members), r.measured
        same_job = [shares.leading_share(x.measured)[1] for x in rows
                    if (x.figure, x.transient) == (r.figure, r.transient)]
        assert set(same_job) == {share[1]}
        # the verdict follows the share by the rule of the main tables
        k, n = share
        want = True if k / n >= shares.SHARE_YES else False if k / n <= shares.SHARE_NO else None
        assert r.verdict is want
        assert 0 <= r.overturned <= r.points
    # the nominal realization run longer is the same trajectory continued: a point that
    # overturned within the shorter run has overturned in the longer one too
    for fig in ('2', '5'):
        over = {r.transient: r.overturned for r in rows if r.figure == fig}
        assert over[10] <= over[20] <= over[40] <= over[80]


def test_horizon_verdicts_are_written_and_compared_like_the_figures(rows, tmp_path):
    a = report.write_verdicts(tmp_path / 'a.json', {}, TINY, None, rows)
    data = json.loads(a.read_text())
    laws = {r['law'] for r in data['verdicts']}
    # the run length of the main tables is judged there: not written twice
    assert laws == {f"undamped at {t} periods" for t in (10, 40, 80)}
    same = compare.compare_verdicts(a, a)
    assert same.shared == sum(1 for r in rows if r.transient != 20) and not same.differ
    flipped = data['verdicts'][0]
    flipped['verdict'] = 'n/a' if flipped['verdict'] != 'n/a' else 'yes'
    b = tmp_path / 'b.json'
    b.write_text(json.dumps(data))
    got = compare.compare_verdicts(a, b)
    assert [d[0][1] for d in got.differ] == [flipped['law']]


def test_undamped_sweeps_have_no_doubled_window_and_damped_ones_do():
    s = runs.Settings()
    assert s.sweep.doubled and not s.sweep_undamped.doubled
    assert s.lengths_for('undamped') is s.sweep_undamped
    assert s.lengths_for('housner') is s.sweep


def test_a_later_window_of_one_run_is_the_shorter_run_s_own_sweep():
    """One run per point serves every length: its window after 40 periods classifies the
    point as a sweep run to 40 periods does, sample for sample, overturns included."""
    from rocking_monitor.analysis.case import Case
    from rocking_monitor.analysis.sweep import bifurcation
    base = Case(A_h=3.0, Omega=15.708, rocking_impact='undamped')
    values = [0.5, 1.5, 2.0, 2.5, 3.0]
    both = bifurcation(base, 'A_v', values, RunLengths(20, 10, 0, also_after=(40, 200)),
                       workers=1)
    for t in (40, 200):
        alone = bifurcation(base, 'A_v', values, RunLengths(t, 10, 0), workers=1)
        for name in ('theta_norm', 'theta_norm_dot', 'kind', 'n', 'm', 'overturned',
                     'net_slide_norm'):
            np.testing.assert_array_equal(getattr(both.after[t], name), getattr(alone, name))
        # a window that ends before the run does reads its largest angle off the recorded
        # steps, not the peak located inside a step (as the doubled window does): 1e-4 here
        np.testing.assert_allclose(both.after[t].max_theta_norm, alone.max_theta_norm,
                                   rtol=1e-3)
    first = bifurcation(base, 'A_v', values, RunLengths(20, 10, 0), workers=1)
    np.testing.assert_array_equal(both.theta_norm, first.theta_norm)
    assert both.after[200].overturned.sum() > both.overturned.sum()  # a real comparison
    assert not both.after[200].overturned.all()
