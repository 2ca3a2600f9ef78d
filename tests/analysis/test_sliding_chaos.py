"""The sliding-chaos study's rules, each with cells that must pass it and cells that must
fail it; the variants and starts build the cases their names say."""

import dataclasses
import math

import pytest

from rocking_monitor.analysis.paper import sliding_chaos as sc

CHAOS = dict(label='chaotic', exponent=0.3)
OVER = dict(overturned=True, overturn_tau=120.0, label='overturned')
R0 = 'rest, phase 0'
TRANSIENT = dict(chaotic_transient_tau=290.0)


def _cells(changes):
    """A full table: every run periodic and standing, except where ``changes`` (keyed by
    (figure, variant, start)) says otherwise."""
    out = []
    for f in sc.CASES:
        for v in sc.VARIANTS:
            for s in sc.STARTS:
                kw = dict(label='periodic (1, 1)', exponent=-0.1, stderr=0.01,
                          overturned=False, overturn_tau=math.nan, net_slide=0.5,
                          slide_min=0.0)
                kw.update(changes.get((f, v, s), {}))
                out.append(sc.Cell(f, v, s, **kw))
    return out


@pytest.mark.parametrize('rule, passing, failing', [
    (sc._s_model_16, {('16', 'model', R0): TRANSIENT}, {('16', 'model', R0): CHAOS}),
    (sc._s_model_16, {('16', 'model', R0): TRANSIENT}, {}),  # periodic with no chaos first
    (sc._s_variants_16, {('16', v, R0): CHAOS for v in ('algebraic impact', 'no-slip impact',
                                                        'ratio 0.912')},
     {('16', 'algebraic impact', R0): CHAOS}),
    (sc._s_no_slip_12, {('12', 'no-slip impact', 'tilt 0.05'): CHAOS},
     {('12', 'no-slip impact', R0): CHAOS, ('12', 'no-slip impact', 'tilt 0.05'): CHAOS}),
    (sc._s_paper_literal, {('12', 'model', 'tilt 0.05'): CHAOS},
     {('15', 'paper-literal', 'rate 0.05'): CHAOS}),
    (sc._s_15_periodic, {('15', 'model', R0): CHAOS, ('16', 'model', R0): OVER},
     {('15', 'model', R0): CHAOS}),
    (sc._s_model_phase, {('11 (A_h 5.0)', 'model', 'rest, phase 1.5'): CHAOS},
     {('11 (A_h 5.0)', 'model', R0): CHAOS}),
], ids=lambda x: getattr(x, '__name__', ''))
def test_each_statement_rule_passes_and_fails_where_it_should(rule, passing, failing):
    assert rule(_cells(passing))[0] is True
    assert rule(_cells(failing))[0] is False
    assert any(r is rule for _, r in sc.STATEMENTS)


def test_the_best_fitting_variant_is_the_one_that_shows_the_paper_findings():
    fits = {(f, 'no-slip impact', s): CHAOS for f in sc.CASES for s in sc.STARTS}
    ranking = sc.most_likely(_cells(fits))
    assert ranking[0] == ('no-slip impact', 16, 16)
    assert all(k == 0 for v, k, _ in ranking[1:])
    lines = sc.report_lines(sc.Study(_cells(fits), []))
    assert any('the best fit is **no-slip impact** (16 of 16)' in line for line in lines)
    per = next(line for line in lines if line.startswith('Per figure'))
    assert 'Fig. 12: no-slip impact (4 of 4 starts)' in per
    # a figure no variant shows, and one that two variants show from as many starts
    mixed = {('12', 'model', 'tilt 0.05'): CHAOS, ('12', 'ratio 0.912', R0): CHAOS,
             ('16', 'model', R0): CHAOS, ('16', 'algebraic impact', 'rate 0.05'): CHAOS,
             ('16', 'algebraic impact', R0): CHAOS}
    got = {f: (vs, k) for f, vs, k, _ in sc.per_figure(_cells(mixed))}
    assert got['12'] == (['model', 'ratio 0.912'], 1)
    assert got['16'] == (['algebraic impact'], 2)
    assert got['15'] == ([], 0)
    text = '\n'.join(sc.report_lines(sc.Study(_cells(mixed), [])))
    assert 'Fig. 15: none, from any of the 4 starts' in text
    assert 'Fig. 12: model or ratio 0.912 (1 of 4 starts)' in text
    # an overturned Fig. 16 does not count as the paper's finding even when chaotic before
    over16 = {**fits, ('16', 'no-slip impact', R0): dict(CHAOS, overturned=True)}
    assert sc.most_likely(_cells(over16))[0][1] == 15


def _printed(changes):
    """Every printed-equations run overturned at tau 5, except where ``changes`` (keyed by
    (figure, equations, variant, start)) says otherwise."""
    out = []
    for f in sc.PRINTED_FIGURES:
        for e in sc.EQUATIONS:
            for v in sc.VARIANTS:
                for s in sc.STARTS:
                    kw = dict(overturned=True, overturn_tau=5.0, rock_slide_share=0.4,
                              late_amplitude=math.nan, net_slide=math.nan)
                    kw.update(changes.get((f, e, v, s), {}))
                    out.append(sc.PrintedRun(f, e, v, s, **kw))
    return out


STANDS = dict(overturned=False, overturn_tau=math.nan, rock_slide_share=1e-4,
              late_amplitude=0.062, net_slide=-0.03, slide_min=-0.05, slide_max=0.01)
SLIDES = dict(STANDS, net_slide=0.4, slide_min=-0.001, slide_max=0.41, rock_slide_share=0.2)
LIFTS = dict(STANDS, late_amplitude=math.nan, net_slide=math.nan, frozen='lift-off',
             end_tau=12.0)


@pytest.mark.parametrize('rule, failing', [
    (sc._s_printed_overturn, {('12', 'printed', 'model', 'tilt 0.05'): STANDS}),
    (sc._s_printed_not_the_papers, {('16', 'printed-friction', 'paper-literal', R0): SLIDES}),
], ids=lambda x: getattr(x, '__name__', ''))
def test_each_printed_statement_passes_and_fails_where_it_should(rule, failing):
    assert rule(_printed({}))[0] is True
    ok, measured = rule(_printed(failing))
    assert ok is False and ('of 120' in measured or 'of 80' in measured)
    assert rule([])[0] is None  # no runs: neither confirmed nor not
    assert any(r is rule for _, r in sc.PRINTED_STATEMENTS)


def test_printed_statements_need_every_run_and_count_frozen_and_wandering_runs_right():
    some = [r for r in _printed({}) if r.figure != '12']
    ok, measured = sc._s_printed_overturn(some)
    assert ok is None and measured == 'incomplete: 80 of 120 runs'
    assert sc._s_printed_not_the_papers(some)[0] is True  # it needs Figs. 15 and 16 only
    assert sc._s_printed_not_the_papers(some[1:])[0] is None
    # a lift-off neither overturns nor stands
    ok, measured = sc._s_printed_overturn(_printed({('16', 'printed', 'model', R0): LIFTS}))
    assert ok is False and '119 of 120' in measured and '1 froze (lift-off)' in measured
    assert 'that stand' not in measured
    # a slide that went back and forth is not one way, however far it ends
    wanders = dict(SLIDES, slide_min=-0.3)
    assert sc._s_printed_not_the_papers(_printed({('15', 'printed', 'model', R0):
                                                  wanders}))[0] is True
    backwards = dict(SLIDES, net_slide=-0.4, slide_min=-0.41, slide_max=0.001)
    assert sc._s_printed_not_the_papers(_printed({('15', 'printed', 'model', R0):
                                                  backwards}))[0] is False
    assert sc.PrintedRun('16', 'printed', 'model', R0, **LIFTS).text() == 'lift-off (tau 12)'


def test_a_fig_12_run_that_stands_does_not_change_the_verdict_on_figs_15_and_16():
    runs = _printed({('12', 'printed', 'model', 'tilt 0.05'): STANDS})
    assert sc._s_printed_not_the_papers(runs)[0] is True
    # a Fig. 15 run that stands but barely slides is not the paper's figure either
    ok, measured = sc._s_printed_not_the_papers(_printed({('15', 'printed', 'model', R0):
                                                          STANDS}))
    assert ok is True and '79 of 80' in measured and '0 of the 1 that stand' in measured
    # a Fig. 12 run that slides does not count: the rule is about Figs. 15 and 16
    assert sc._s_printed_not_the_papers(_printed({('12', 'printed', 'model', R0):
                                                  SLIDES}))[0] is True
    ok, measured = sc._s_printed_overturn(runs)
    assert measured.startswith('119 of 120 runs overturn (Fig. 12 39 of 40')
    assert '|Theta| <= 0.062' in measured and 'at most 0.01 % of the time' in measured


def test_the_report_has_the_printed_tables_and_every_statement():
    result = sc.Study(_cells({}), _printed({('15', 'printed', 'model', R0): STANDS}))
    text = '\n'.join(sc.report_lines(result))
    assert "### The paper's printed rock-slide equations" in text
    for f in sc.PRINTED_FIGURES:
        assert f'#### Fig. {f}, printed equations' in text
    assert ('| printed | model | stands, |Theta| <= 0.062; slide -0.03 R; ROCK_SLIDE 0.01 % '
            'of the time |') in text
    said = sc.statements(result)
    assert len(said) == len(sc.STATEMENTS) + len(sc.PRINTED_STATEMENTS)
    for statement, ok, _ in said:
        assert f'{"**confirmed**" if ok else "**not confirmed**"}: {statement}.' in text


def test_printed_runs_with_the_real_core_overturn_fig_16_and_report_the_time():
    """The real kernel with the printed equations: Fig. 16 from rest overturns within the
    first periods, while with the spec's equations the same case stands."""
    from rocking_monitor.analysis.case import run
    from rocking_monitor.analysis.paper import Settings
    short = Settings(tau_end=60.0, psd_start=30.0)
    got = sc.run_printed(('16', 'printed', 'model', R0, short))
    assert got.overturned and 0 < got.overturn_tau < 60 and math.isnan(got.late_amplitude)
    assert math.isnan(got.net_slide)
    assert got.rock_slide_share > 0
    assert not run(sc.case_of('16', 'model', R0), 60.0).overturned
    # Fig. 12 from a small tilt settles on pure rocking and stands even with them
    stands = sc.run_printed(('12', 'printed', 'model', 'tilt 0.05', short))
    assert not stands.overturned and 0 < stands.late_amplitude < 0.2
    assert abs(stands.net_slide) < 0.1 and stands.rock_slide_share < 0.01


def test_variants_and_starts_build_the_cases_they_name():
    c = sc.case_of('16', 'no-slip impact', 'rest, phase 1.5')
    assert (c.friction_impact, c.Phi, c.A_v, c.mu_s) == ('none', 1.5, 2.5, 0.35)
    c = sc.case_of('12', 'ratio 0.912', 'tilt 0.05')
    assert (c.rocking_impact, c.restitution, c.theta_norm0) == ('ratio', 0.912, 0.05)
    assert sc.case_of('15', 'paper-literal', 'rate 0.05').rocking_impact == 'paper'
    assert sc.case_of('15', 'model', R0) == sc.CASES['15']
    assert sc.case_of('12', 'model', R0, 'printed').rock_slide_equations == 'printed'


def test_horizon_rows_count_verdicts_that_change_with_the_run_length():
    from rocking_monitor.analysis.paper import horizon

    def row(t, verdict, overturned):
        return horizon.HorizonRow('5', 'A_v = 2 or higher overturns in all cases', t,
                                  t * 0.4, verdict, 'measured', overturned, 16)
    steady = [row(150, False, 3), row(300, False, 5)]
    lines = horizon.report_lines(steady)
    assert '0 of 1 undamped findings change their verdict' in '\n'.join(lines)
    assert 'Fig. 5: points that overturn, by transient: 150 periods 3 of 16, 300 periods 5 '\
        'of 16.' in lines
    flips = horizon.report_lines([row(150, False, 3), row(300, True, 16)])
    assert '1 of 1 undamped findings change their verdict with the run length: Fig. 5' in \
        '\n'.join(flips)


# --- sensitive cells judged over their ensembles ----------------------------------------------
def _member(k, **kw):
    base = dict(label='periodic (1, 1)', exponent=-0.1, stderr=0.01, overturned=False,
                overturn_tau=math.nan, net_slide=0.5, slide_min=0.0)
    return sc.Cell('11 (A_h 5.0)', 'model', 'rest, phase 1.5', **{**base, **kw}, k=k)


def _ensemble(n_chaotic, n=12):
    members = [_member(k, **CHAOS) if k < n_chaotic else _member(k) for k in range(n)]
    return sc.Cell(**{**vars(members[0]), 'members': tuple(members)})


def test_a_cell_is_sensitive_where_round_off_can_change_it():
    assert not _member(0).sensitive
    assert _member(0, **CHAOS).sensitive and _member(0, **OVER).sensitive
    assert _member(0, label='quasi-periodic').sensitive
    assert _member(0, **TRANSIENT).sensitive  # periodic, but through a chaotic transient
    assert not _member(0, label='rest').sensitive


@pytest.mark.parametrize('n_chaotic, verdict', [(12, True), (9, True), (8, None), (4, None),
                                                (3, False), (0, False)])
def test_an_ensembled_cell_is_judged_by_its_share(n_chaotic, verdict):
    cell = _ensemble(n_chaotic)
    ok, share = sc.holds(cell, lambda c: c.chaotic)
    assert ok is verdict and f'({n_chaotic} of 12 members' in share
    assert f'[12 members: chaotic {n_chaotic}, overturned 0' in cell.text()
    # the statement that reads this cell follows the share, not the first member
    cells = [c if (c.figure, c.variant, c.start) != (cell.figure, cell.variant, cell.start)
             else cell for c in _cells({})]
    got, text = sc._s_model_phase(cells)
    assert got is verdict and f'{n_chaotic} of 12 members' in text
    # a single run is its own verdict, with no share
    assert sc.holds(_member(0, **CHAOS), lambda c: c.chaotic) == (True, '')


def test_a_cell_is_borderline_where_a_share_the_rules_read_is_near_a_line():
    assert sc._borderline(_ensemble(9)) and sc._borderline(_ensemble(3))
    assert not sc._borderline(_ensemble(12)) and not sc._borderline(_ensemble(6))
    assert not sc._borderline(_ensemble(0))
    # the overturned share counts too
    members = [_member(k, **OVER) if k < 10 else _member(k) for k in range(12)]
    assert sc._borderline(sc.Cell(**{**vars(members[0]), 'members': tuple(members)}))


def test_statements_over_several_cells_are_split_when_one_of_them_is():
    key = ('16', 'algebraic impact', R0)
    chaos = {('16', v, R0): CHAOS for v in ('no-slip impact', 'ratio 0.912')}
    split = _ensemble(6)
    cells = [sc.Cell(**{**vars(split), 'figure': '16', 'variant': key[1], 'start': R0})
             if (c.figure, c.variant, c.start) == key else c for c in _cells(chaos)]
    ok, text = sc._s_variants_16(cells)
    assert ok is None and '6 of 12 members, split' in text
    assert sc.all_of([True, None]) is None and sc.all_of([None, False]) is False
    assert sc.all_of([True, True]) is True
    # the ranking counts a split cell as not showing the paper's finding
    assert dict((v, k) for v, k, _ in sc.most_likely(cells))['algebraic impact'] == 0


def test_a_cell_member_is_its_realization_run_by_the_real_core():
    from rocking_monitor.analysis.paper import Settings, case_run
    from rocking_monitor.analysis.sweep import realization
    short = Settings(tau_end=40.0, psd_start=20.0, lyapunov_periods=10)
    got = sc.run_cell(('12', 'no-slip impact', 'tilt 0.05', short, 3))
    want = case_run(realization(sc.case_of('12', 'no-slip impact', 'tilt 0.05'), 3, 1e-6),
                    short, record_every=10)[2]
    assert got.k == 3 and got.exponent == want.lyapunov.per_time
    assert got.net_slide == want.net_slide_final
    first = sc.run_cell(('12', 'no-slip impact', 'tilt 0.05', short))
    assert first.k == 0 and first.net_slide != got.net_slide  # round-off apart, and told
    second_set = sc.run_cell(('12', 'no-slip impact', 'tilt 0.05',
                              Settings(tau_end=40.0, psd_start=20.0, lyapunov_periods=10,
                                       member_start=3)))
    assert second_set.k == 3 and second_set.net_slide == got.net_slide


@pytest.mark.timeout(600)
def test_the_study_runs_every_sensitive_cell_and_only_those_as_an_ensemble():
    from rocking_monitor.analysis.paper import Settings
    short = dict(tau_end=40.0, psd_start=20.0, lyapunov_periods=10, workers=1)
    result = sc.study(Settings(**short, members=2, extend_borderline=False))
    assert len(result.cells) == len(sc.CASES) * len(sc.VARIANTS) * len(sc.STARTS)
    assert any(c.sensitive for c in result.cells) and any(not c.sensitive
                                                          for c in result.cells)
    for c in result.cells:
        if c.sensitive:
            assert [m.k for m in c.members] == [0, 1] and c.members[0] == dataclasses.replace(
                c, members=())
        else:
            assert c.members == ()
    # a share near a line (paper.borderline) doubles the ensemble, with the next members
    grown = sc.study(Settings(**short, members=3))
    for c in grown.cells:
        if not c.sensitive:
            assert c.members == ()
            continue
        ks = [m.k for m in c.members]
        assert ks in ([0, 1, 2], [0, 1, 2, 3, 4, 5])
        first = dataclasses.replace(c, members=c.members[:3])
        assert (len(ks) == 6) is sc._borderline(first)

def test_a_borderline_cell_is_run_again_with_the_next_realizations(monkeypatch):
    """The trigger is replaced (every share of 3 taken for borderline), the runs are real."""
    from rocking_monitor.analysis.paper import Settings
    monkeypatch.setattr(sc, 'borderline', lambda share: share[1] < 6)
    grown = sc.study(Settings(tau_end=40.0, psd_start=20.0, lyapunov_periods=10, workers=1,
                              members=3, member_start=5))
    sensitive = [c for c in grown.cells if c.sensitive]
    assert sensitive and all([m.k for m in c.members] == list(range(5, 11)) for c in sensitive)
    assert all('[6 members: chaotic' in c.text() for c in sensitive)
