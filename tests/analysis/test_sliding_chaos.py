"""The sliding-chaos study's rules, each with cells that must pass it and cells that must
fail it; the variants and starts build the cases their names say."""

import math

import pytest

from rocking_monitor.analysis import sliding_chaos as sc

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
    lines = sc.report_lines(_cells(fits))
    assert any('The best fit is **no-slip impact** (16 of 16)' in line for line in lines)
    # an overturned Fig. 16 does not count as the paper's finding even when chaotic before
    over16 = {**fits, ('16', 'no-slip impact', R0): dict(CHAOS, overturned=True)}
    assert sc.most_likely(_cells(over16))[0][1] == 15


def test_variants_and_starts_build_the_cases_they_name():
    c = sc.case_of('16', 'no-slip impact', 'rest, phase 1.5')
    assert (c.friction_impact, c.Phi, c.A_v, c.mu_s) == ('none', 1.5, 2.5, 0.35)
    c = sc.case_of('12', 'ratio 0.912', 'tilt 0.05')
    assert (c.rocking_impact, c.restitution, c.theta_norm0) == ('ratio', 0.912, 0.05)
    assert sc.case_of('15', 'paper-literal', 'rate 0.05').rocking_impact == 'paper'
    assert sc.case_of('15', 'model', R0) == sc.CASES['15']


def test_horizon_rows_count_verdicts_that_change_with_the_run_length():
    from rocking_monitor.analysis import horizon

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
