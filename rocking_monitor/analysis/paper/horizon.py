"""How the undamped findings depend on the run length.

With e = 1 the stroboscopic map of the rocking block preserves area: there is no attractor
and no steady state, and overturning is a first-passage event whose chance grows with the
time allowed. A finding such as "all A_v >= 2 overturn" is then a statement about a horizon.
This study runs the undamped sweeps (Figs. 2 and 5) to a multiple of the reproduction's
transient and judges each of their findings after each of ``Settings.horizon_factors`` times
it (half, once, twice and four times by default; ``LONG_HORIZON``, ten times instead of
four), on the reproduction's ensemble: every point in a chaotic window is run as its members, and a
finding's verdict is the share of the member sweeps that satisfy it (as in the main tables),
judged again on twice the members where that share lies near a line (``paper.borderline``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from rocking_monitor.analysis.paper import rules
from rocking_monitor.analysis.paper.figures import FIGURES, LAWS_UNDAMPED
from rocking_monitor.analysis.paper.shares import borderline, cell, judge, leading_share
from rocking_monitor.analysis.sweep import RunLengths, bifurcation, extend_members

LONG_HORIZON = (0.5, 1.0, 2.0, 10.0)  # of the reproduction's sweep transient (an option)


@dataclasses.dataclass(frozen=True)
class HorizonRow:
    """One finding of one undamped sweep at one run length."""

    figure: str
    statement: str
    transient: int      # periods dropped before sampling
    horizon_tau: float  # the run's end at the sweep's base frequency
    verdict: bool | None
    measured: str
    overturned: int     # points of the sweep that overturned
    points: int


def study(settings, on_progress: Callable[[str, float], None] | None = None
          ) -> list[HorizonRow]:
    """Every undamped sweep's findings at each of ``settings.horizon_factors`` x
    ``settings.sweep_undamped``'s
    transient, judged on ``settings``' ensemble (no exponents: the findings judged here are
    about amplitude and overturning). One run per point serves every length: it goes on to
    the longest, and each length's window of samples is classified from it (the shorter
    runs were the same trajectory cut short). Where a share at any length lies near a line,
    every length is judged again on twice the members."""
    figures = [f for f in FIGURES if f.laws == LAWS_UNDAMPED and f.parameter is not None]
    transients = sorted({max(1, int(round(settings.sweep_undamped.n_transient * factor)))
                         for factor in settings.horizon_factors})
    lengths = RunLengths(transients[0], settings.sweep_undamped.n_sampled, 0,
                         also_after=tuple(transients[1:]))
    rows: list[HorizonRow] = []
    for k, fig in enumerate(figures):
        if on_progress is not None:
            on_progress(f'horizon fig {fig.number}', k / len(figures))
        start, stop, step = fig.values
        values = np.round(np.arange(start, stop + 1e-9, step * settings.step_scale), 10)
        case = fig.base.with_(rocking_impact=LAWS_UNDAMPED[0])
        res = bifurcation(case, fig.parameter, values, lengths, workers=settings.workers,
                          members=settings.members, member_shift=settings.member_shift,
                          member_start=settings.member_start)
        # told by exponents in the main tables, not measured here
        statements = [st for st in fig.statements if st.check is not rules.no_periodic]

        verdicts = _judged(res, transients, statements, case)
        if settings.extend_borderline and len(res.members) > 1 and any(
                borderline(leading_share(text)) for v in verdicts.values() for _, text in v):
            extend_members(res, settings.members, workers=settings.workers)
            verdicts = _judged(res, transients, statements, case)
        for t in transients:
            window = res if t == transients[0] else res.after[t]
            horizon = (t + lengths.n_sampled) * case.period_tau
            for st, (ok, text) in zip(statements, verdicts[t]):
                rows.append(HorizonRow(fig.number, st.text, t, horizon, ok, text,
                                       int(np.count_nonzero(window.overturned)),
                                       int(window.overturned.size)))
    return rows


def _judged(res, transients: list[int], statements: list, case) -> dict[int, list]:
    """Each statement's verdict in each length's window (the first is ``res`` itself)."""
    return {t: [judge(st.check, {'self': res if t == transients[0] else res.after[t],
                                 'period': case.period_tau, 'p': case.block().p})
                for st in statements] for t in transients}


def report_lines(rows: list[HorizonRow]) -> list[str]:
    lines = ['## Undamped findings against the run length', '',
             'With e = 1 the stroboscopic map preserves area: there is no attractor and no '
             'steady state, and overturning is a first-passage event, more likely the longer '
             'the run. So each undamped sweep is run again to several lengths (the columns, '
             'in periods of transient before the samples), and its findings judged at each '
             'length on the same ensemble '
             'as the main tables (the damped sweeps settle on attractors; their convergence '
             'with the transient is the table above). The main tables give the undamped '
             'verdicts at the transient they state.', '',
             '| figure | finding (paper) | ' + ' | '.join(
                 f'{t} periods (run to tau {h:.0f})' for t, h in sorted(
                     {(r.transient, r.horizon_tau) for r in rows})) + ' |']
    lengths = sorted({r.transient for r in rows})
    lines.append('|---|---|' + '---|' * len(lengths))
    keys = list(dict.fromkeys((r.figure, r.statement) for r in rows))
    for fig, text in keys:
        cells = []
        for t in lengths:
            r = next(x for x in rows if (x.figure, x.statement, x.transient) == (fig, text, t))
            verdict = {True: 'yes', False: 'no', None: 'n/a'}[r.verdict]
            cells.append(f'**{verdict}**: {cell(r.measured)} ({r.overturned} of {r.points} points '
                         'overturn)')
        lines.append(f'| {fig} | {cell(text)} | ' + ' | '.join(cells) + ' |')
    changed = [k for k in keys if len({r.verdict for r in rows
                                       if (r.figure, r.statement) == k}) > 1]
    lines += ['', f'{len(changed)} of {len(keys)} undamped findings change their verdict with '
              'the run length' + (': ' + '; '.join(f'Fig. {f} "{t}"' for f, t in changed)
                                  if changed else '') + '.']
    for fig in dict.fromkeys(r.figure for r in rows):
        counts = {r.transient: (r.overturned, r.points) for r in rows if r.figure == fig}
        lines.append(f'Fig. {fig}: points that overturn, by transient: ' + ', '.join(
            f'{t} periods {k} of {n}' for t, (k, n) in sorted(counts.items())) + '.')
    return lines
