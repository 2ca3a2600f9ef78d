"""The undamped findings against the run length: judged on the reproduction's ensemble with
the real core, written to verdicts.json and compared like every other verdict; the
undamped sweeps themselves are judged at their stated horizon, without a doubled window."""

import json

import pytest

from rocking_monitor.analysis import horizon, paper, paper_report
from rocking_monitor.analysis.sweep import RunLengths

TINY = paper.Settings(sweep_undamped=RunLengths(20, 10, 0, exponent_everywhere=False),
                      step_scale=30, members=3, workers=1)


@pytest.fixture(scope='module')
def rows():
    return horizon.study(TINY)


def test_each_undamped_finding_is_judged_at_every_length_on_the_ensemble(rows):
    lengths = sorted({r.transient for r in rows})
    assert lengths == [10, 20, 40, 200]  # 0.5, 1, 2 and 10 times the transient
    assert {r.figure for r in rows} == {'2', '5'}
    per_length = {t: [r for r in rows if r.transient == t] for t in lengths}
    assert len({len(v) for v in per_length.values()}) == 1  # the same findings at each
    for r in rows:
        share = paper.leading_share(r.measured)
        # the members, or twice them where a share of the job lay near a line
        assert share is not None and share[1] in (TINY.members, 2 * TINY.members), r.measured
        same_job = [paper.leading_share(x.measured)[1] for x in rows
                    if (x.figure, x.transient) == (r.figure, r.transient)]
        assert set(same_job) == {share[1]}
        # the verdict follows the share by the rule of the main tables
        k, n = share
        want = True if k / n >= paper.SHARE_YES else False if k / n <= paper.SHARE_NO else None
        assert r.verdict is want
        assert 0 <= r.overturned <= r.points
    # the nominal realization run longer is the same trajectory continued: a point that
    # overturned within the shorter run has overturned in the longer one too
    for fig in ('2', '5'):
        over = {r.transient: r.overturned for r in rows if r.figure == fig}
        assert over[10] <= over[20] <= over[40] <= over[200]


def test_horizon_verdicts_are_written_and_compared_like_the_figures(rows, tmp_path):
    a = paper_report.write_verdicts(tmp_path / 'a.json', {}, TINY, None, rows)
    data = json.loads(a.read_text())
    laws = {r['law'] for r in data['verdicts']}
    # the run length of the main tables is judged there: not written twice
    assert laws == {f'undamped at {t} periods' for t in (10, 40, 200)}
    same = paper_report.compare_verdicts(a, a)
    assert same.shared == sum(1 for r in rows if r.transient != 20) and not same.differ
    flipped = data['verdicts'][0]
    flipped['verdict'] = 'n/a' if flipped['verdict'] != 'n/a' else 'yes'
    b = tmp_path / 'b.json'
    b.write_text(json.dumps(data))
    got = paper_report.compare_verdicts(a, b)
    assert [d[0][1] for d in got.differ] == [flipped['law']]


def test_undamped_sweeps_have_no_doubled_window_and_damped_ones_do():
    s = paper.Settings()
    assert s.sweep.doubled and not s.sweep_undamped.doubled
    assert s.lengths_for('undamped') is s.sweep_undamped
    assert s.lengths_for('housner') is s.sweep
