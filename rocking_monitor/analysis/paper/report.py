"""The reproduction as a whole: run every figure, the undamped horizon study
(:mod:`.horizon`) and the sliding-chaos study (:mod:`.sliding_chaos`), then write the report
(``report.md``) and the verdicts (``verdicts.json``)."""

from __future__ import annotations

import pathlib
from collections.abc import Callable, Sequence

from rocking_monitor.analysis.paper import horizon, sliding_chaos
from rocking_monitor.analysis.paper.compare import VERDICTS
from rocking_monitor.analysis.paper.figures import FIGURES, HELPERS, Figure
from rocking_monitor.analysis.paper.judging import context_of, has_borderline, judge_outcome
from rocking_monitor.analysis.paper.runs import (
    Outcome,
    Settings,
    extend_outcome,
    run_case,
    run_sweep,
)
from rocking_monitor.analysis.paper.shares import (
    SHARE_NO,
    SHARE_YES,
    cell,
    fmt,
    leading_share,
)
from rocking_monitor.analysis.paper.summaries import ensemble_summary, sweep_summary


def _give_back_memory() -> None:
    """Return the freed history of the last case to the system. Without it glibc keeps the
    heap it grew for each case's arrays (its mmap threshold rises after the first large free),
    and a full reproduction's peak memory grows figure by figure."""
    import ctypes
    import gc
    gc.collect()
    try:
        ctypes.CDLL('libc.so.6').malloc_trim(0)
    except (OSError, AttributeError):  # not glibc: nothing to trim
        pass


def reproduce(out: str | pathlib.Path, settings: Settings | None = None,
              only: tuple[str, ...] | None = None,
              on_progress: Callable[[str, float], None] | None = None) -> pathlib.Path:
    """Run every figure (or those in ``only``), write PNGs, NPZ files and ``report.md``."""
    settings = settings or Settings()
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figures = [f for f in FIGURES if only is None or f.number in only]
    sliding = horizons = None
    if only is None or 'sliding' in only:
        sliding = sliding_chaos.study(settings, on_progress=on_progress)
        _give_back_memory()
    if only is None or 'horizon' in only:
        horizons = horizon.study(settings, on_progress=on_progress)
    wanted = {n for f in figures for n in f.needs}
    extra = [HELPERS[n] if n in HELPERS else next(f for f in FIGURES if f.number == n)
             for n in sorted(wanted) if n not in {f.number for f in figures}]
    outcomes: dict[tuple[str, str], Outcome] = {}
    jobs = [(f, law) for f in extra + figures for law in f.laws]
    for k, (fig, law) in enumerate(jobs):
        label = f'fig {fig.number} {law}'
        if on_progress is not None:
            on_progress(label, k / len(jobs))
        if fig.parameter is None:
            outcomes[(fig.number, law)] = run_case(fig, law, settings, out)
        else:
            outcomes[(fig.number, law)] = run_sweep(fig, law, settings, out)
        _give_back_memory()
    for o in outcomes.values():
        judge_outcome(o, outcomes, settings)
        if settings.extend_borderline and has_borderline(o):
            if on_progress is not None:
                on_progress(f'fig {o.figure.number} {o.law}: more members', 1.0)
            extend_outcome(o, settings)
            judge_outcome(o, outcomes, settings)
            _give_back_memory()
    if on_progress is not None:
        on_progress('report', 1.0)
    return write_report(out / 'report.md', figures, outcomes, settings, sliding, horizons)


REASONS = """\
## Why our results can differ from the paper's

* **Impact law.** The paper's printed impact equations (eqs. 21-31) contain typos; the spec
  corrects them (spec section 8). Read literally, e from eq. 26 enters eq. 24 so that pure
  rocking loses 1 - e_H^4 of its energy per impact instead of Housner's 1 - e_H^2 (spec
  D2b). Which law the paper used is not stated, so every damped figure is run with both and
  the tables say which one reproduces each finding (the summary gives the totals; the
  sliding-chaos study does the same per figure for the impact laws with friction).
* **Sensitivity.** Near-critical and chaotic responses change under a 1e-6 change of A_h
  (the ensembles above) and with the initial state (the paper's Figs. 3 and 4 differ by
  0.001 in A_h, 3.958 against 3.957, which the paper calls the fifth significant figure).
  The paper does not give its initial conditions; we start every
  run at rest at tau = 0 with the excitation phase 0.
* **Transients.** Long chaotic transients that end on a periodic orbit are common here; the
  paper's PSD window (tau 3000-7096) and our Poincare samples (taken in the same window for
  single cases) classify what is left after them.
* **Events.** We locate every impact, slip reversal and threshold crossing to 1e-12 and
  restart the integration there (spec D10); the paper reduced its step by factors of ten
  down to |Theta| <= 1e-6. Chatter settles by the spec's Zeno rule (D5).
* **Mode labels.** The paper writes its subharmonics as (1, m); we label a periodic
  response (n, m) with m its period in excitation periods and n its rocking cycles per
  response period, so a period-doubled rocking cycle is our (2, 2) and the paper's (1, 2).
  The checks compare the period m only.
* **Lyapunov units.** The paper does not say whether its exponents are per unit normalized
  time or per excitation period. Every comparison here takes them per unit tau, the same
  for every figure; per period and per second are printed beside. A response counts as
  chaotic when the exponent's 2-sigma lower bound is above 0.01 per unit tau.
* **One trajectory.** The history, spectrum, Poincare section, overturn (time from the event
  log; no samples after it) and the exponent's reference are one run; the exponent's
  perturbed companion is the only other trajectory.
"""


def _members_text(settings: Settings, counts: Sequence[int] = ()) -> str:
    """The realizations: ``settings.members`` of them, or each of ``counts`` (ensembles
    doubled where a share was borderline)."""
    k0 = settings.member_start
    ends = ' or '.join(str(k0 + n) for n in sorted(set(counts) or {settings.members}))
    return f'A_h + k x {settings.member_shift:g}, ' + (f'k < {ends}' if k0 == 0 else
                                                       f'{k0} <= k < {ends}')


def convergence_lines(figures: list[Figure], outcomes: dict[tuple[str, str], Outcome],
                      settings: Settings) -> list[str]:
    """The sweeps' findings judged after the transient and after twice it (one run: the
    classification of the samples after each)."""
    rows = []
    for fig in figures:
        for law in fig.laws:
            o = outcomes.get((fig.number, law))
            if o is None or not o.doubled_checks:
                continue
            for (text, ok, _), (_, ok2, measured2) in zip(o.transient_checks or o.checks,
                                                          o.doubled_checks):
                rows.append((fig.number, law, text, ok, ok2, measured2))
    if not rows:
        return []
    changed = [r for r in rows if r[3] != r[4]]
    lines = ['## Sweeps: the findings when the transient doubles', '',
             f'Every damped sweep point is classified on the {settings.sweep.n_sampled} '
             'samples after its transient and, from the same run, on those after twice it. '
             'A finding whose verdict changes between the two had too short a transient (a slow '
             'approach to an orbit, or a chaotic transient still going on): its verdict in '
             'the tables above is "n/a" (not converged).', '',
             '| figure | law | finding (paper) | after the transient | after twice it |',
             '|---|---|---|---|---|']
    for number, law, text, ok, ok2, measured2 in rows:
        n_tr = settings.lengths_for(law).n_transient
        lines.append(f'| {number} | {law} | {cell(text)} | **{fmt(ok)}** ({n_tr}) | '
                     f'**{fmt(ok2)}** ({2 * n_tr})' + (f': {cell(measured2)}' if ok != ok2
                                                       else '') + ' |')
    lines += ['', f'{len(changed)} of {len(rows)} sweep findings change their verdict when '
              'the transient doubles' + (': ' + '; '.join(
                  f'Fig. {r[0]} {r[1]} "{r[2]}"' for r in changed) if changed else '') + '.',
              '']
    return lines


LAWS = ('housner', 'paper', 'undamped')


def verdict_table(figures: list[Figure], outcomes: dict[tuple[str, str], Outcome]
                  ) -> list[tuple[Figure, int, dict[str, bool | None]]]:
    """Every finding of the paper once: its figure, its index and its verdict under each
    law it was run with (a finding is one statement of the paper, whatever it contains)."""
    rows = []
    for fig in figures:
        for i in range(len(fig.statements)):
            verdicts = {law: outcomes[(fig.number, law)].checks[i][1] for law in fig.laws
                        if (fig.number, law) in outcomes}
            if verdicts:
                rows.append((fig, i, verdicts))
    return rows


def summary_lines(figures: list[Figure], outcomes: dict[tuple[str, str], Outcome]
                  ) -> list[str]:
    """The report's first screen: how many of the paper's findings reproduce, with which
    law, and for each that reproduces with none the model assumption that explains it."""
    rows = verdict_table(figures, outcomes)
    if not rows:
        return []
    any_yes = [r for r in rows if True in r[2].values()]
    split = [r for r in rows if True not in r[2].values() and None in r[2].values()]
    none = [r for r in rows if True not in r[2].values() and None not in r[2].values()]
    per_law = []
    for law in LAWS:
        judged = [v[law] for _, _, v in rows if law in v]
        if judged:
            per_law.append(f'{sum(v is True for v in judged)} of {len(judged)} with `{law}`')
    lines = ['## Summary', '',
             f'The paper states {len(rows)} findings about these figures. **{len(any_yes)} '
             f'reproduce** with at least one impact law ({", ".join(per_law)}); '
             f'**{len(none)} reproduce with none**; {len(split)} '
             f'{"is" if len(split) == 1 else "are"} undecided (the ensemble '
             'splits, or the verdict changes when the transient doubles). A finding is '
             'counted once, whatever it contains, and the studies\' own statements are not '
             'counted.', '',
             '| Fig. | finding (paper) | ' + ' | '.join(f'`{law}`' for law in LAWS)
             + ' | where no law reproduces it: why |',
             '|---|---|' + '---|' * len(LAWS) + '---|']
    for fig, i, verdicts in rows:
        st = fig.statements[i]
        why = '' if True in verdicts.values() else (st.if_not or 'not explained yet')
        cells = [fmt(verdicts[law]) if law in verdicts else '' for law in LAWS]
        lines.append(f'| {fig.number} | {cell(st.text)} | ' + ' | '.join(cells)
                     + f' | {cell(why)} |')
    return lines + ['']


def numbers_lines(figures: list[Figure], outcomes: dict[tuple[str, str], Outcome]
                  ) -> list[str]:
    """The paper's numbers beside ours, law by law: exponents (the ensemble's mean with
    twice its standard error), thresholds and amplitudes (the case itself)."""
    lines = ['## The paper\'s numbers beside ours', '',
             '| Fig. | finding | paper | ' + ' | '.join(f'`{law}`' for law in LAWS) + ' |',
             '|---|---|---|' + '---|' * len(LAWS)]
    count = 0
    for fig in figures:
        for st in fig.statements:
            number = getattr(st.check, 'number', None)
            if number is None:
                continue
            cells = [number(context_of(outcomes[(fig.number, law)], outcomes))
                     if (fig.number, law) in outcomes else '' for law in LAWS]
            if not any(cells):
                continue
            count += 1
            lines.append(f'| {fig.number} | {cell(st.text)} | {cell(st.check.paper)} | '
                         + ' | '.join(cell(c) for c in cells) + ' |')
    return lines + [''] if count else []


def write_report(path: pathlib.Path, figures: list[Figure],
                 outcomes: dict[tuple[str, str], Outcome], settings: Settings,
                 sliding=None, horizons: list | None = None) -> pathlib.Path:
    """The report: the summary (what reproduces, with which law, and why not), the paper's
    numbers beside ours, how it was judged, a table and the figures per figure, the
    sliding-chaos study (``sliding``: a ``sliding_chaos.Study``), the undamped findings
    against the run length (``horizons``: its rows) and the reasons results can differ."""
    lines = ['# The paper reproduced', '',
             'Each finding the paper states beside what we compute, with the spec\'s default '
             'impact law (`housner`) and the paper-literal one (`paper`); undamped figures '
             '(e = 1) use `undamped`. "yes" means our result satisfies the rule quoted after '
             'the finding; every finding and its rule is in '
             '`rocking_monitor/analysis/paper/figures.py` and `rules.py`.', '']
    lines += summary_lines(figures, outcomes) + numbers_lines(figures, outcomes)
    lines += ['## How it was judged', '',
             f'Run lengths: damped sweeps {settings.sweep.n_transient} transient '
             f'(undamped {settings.sweep_undamped.n_transient}) + {settings.sweep.n_sampled} '
             f'sampled periods per point, the damped ones classified again after twice the '
             'transient (the undamped ones have no attractor: their findings against the run '
             'length are in the section "Undamped findings against the run length"), and '
             f'the largest exponent over {settings.sweep.n_lyapunov} periods after the '
             'transient where it decides the class (a point whose samples are not periodic, '
             'at rest or overturned), '
             + ('the paper\'s grid of swept values' if settings.step_scale == 1 else
                f'every {settings.step_scale}th value of the paper\'s grid')
             + f'; single cases to tau = {settings.tau_end:g}, PSD and Poincare samples over tau '
             f'{settings.psd_start:g}-{settings.tau_end:g}, Lyapunov over '
             f'{settings.lyapunov_periods} periods from tau {settings.psd_start:g} on.',
             '',
             f'A single case is judged over an ensemble of {settings.members} members, '
             f'{_members_text(settings)} ('
             + ('the case itself first' if settings.member_start == 0 else
                'another set of realizations than the default one, whose first is the case '
                'itself')
             + '): in a chaotic case round-off alone changes the outcome, so a finding is '
             f'"yes" when at least {SHARE_YES:.0%} of the members satisfy its rule, "no" '
             f'when at most {SHARE_NO:.0%} do, and "n/a" (split) in between; each cell gives '
             'the share and what the first member shows. '
             + ('Where a share lies within one binomial standard error of a line (8 to 10 '
                'or 2 to 4 of 12), an ensemble of its size could fall on either side of the '
                'line for the same physics: that case or sweep is run again with the next '
                f'{settings.members} realizations of its set and judged on all '
                f'{2 * settings.members}. ' if settings.extend_borderline else '')
             + 'A sweep is judged the same way: '
             'every point in a chaotic window (chaotic, quasi-periodic, overturned, or '
             'reached through a chaotic transient) is run as such an ensemble, member k of '
             'the sweep takes member k at each of them, and a sweep finding is judged on '
             'every member of the sweep. A chaotic transient (a positive exponent, measured '
             'from tau = 0, over at least 20 periods before the response settles or '
             'overturns) is named in the response type: "chaotic transient (T tau), then '
             'X".', '']
    for fig in figures:
        lines += [f'## Fig. {fig.number}: {fig.title}', '']
        lines += ['| finding (paper) | ' + ' | '.join(f'{law}' for law in fig.laws) + ' |',
                  '|---|' + '---|' * len(fig.laws)]
        for i, st in enumerate(fig.statements):
            cells = []
            for law in fig.laws:
                o = outcomes.get((fig.number, law))
                if o is None:
                    cells.append('not run')
                    continue
                _, ok, text = o.checks[i]
                cells.append(f'**{fmt(ok)}**: {cell(text)}')
            lines.append(f'| {cell(st.text)} | ' + ' | '.join(cells) + ' |')
        if fig.parameter is None and settings.members > 1:
            cells = [ensemble_summary(outcomes[(fig.number, law)].result)
                     if (fig.number, law) in outcomes else 'not run' for law in fig.laws]
            counts = [len(outcomes[(fig.number, law)].result.members) for law in fig.laws
                      if (fig.number, law) in outcomes]
            lines.append(f'| *the ensemble ({_members_text(settings, counts)})* | '
                         + ' | '.join(cell(c) for c in cells) + ' |')
        elif fig.parameter is not None:
            cells = [sweep_summary(outcomes[(fig.number, law)].result)
                     if (fig.number, law) in outcomes else 'not run' for law in fig.laws]
            lines.append('| *chaotic windows and transients* | '
                         + ' | '.join(cell(c) for c in cells) + ' |')
        lines.append('')
        lines += [f'![Fig. {fig.number} {law}]({outcomes[(fig.number, law)].png.name})'
                  for law in fig.laws if (fig.number, law) in outcomes]
        lines.append('')
    lines += convergence_lines(figures, outcomes, settings)
    if sliding:
        lines += sliding_chaos.report_lines(sliding) + ['']
    if horizons:
        lines += horizon.report_lines(horizons) + ['']
    lines += [REASONS]
    path.write_text('\n'.join(lines) + '\n')
    write_verdicts(path.with_name(VERDICTS), outcomes, settings, sliding, horizons)
    return path




def write_verdicts(path: pathlib.Path, outcomes: dict[tuple[str, str], Outcome],
                   settings: Settings, sliding=None, horizons: list | None = None
                   ) -> pathlib.Path:
    """Every verdict of the report as JSON (``compare_verdicts`` reads two of them): per
    figure, law and finding, the verdict ("yes", "no", "n/a") and what was measured; the
    sweeps' after twice the transient as ``transient x2``; the undamped findings at each
    horizon other than the main tables' own (``horizons``: law ``undamped at N periods``);
    the sliding-chaos statements (``sliding``: ``sliding_chaos.Study``)."""
    import json
    rows = []
    for (number, law), o in outcomes.items():
        windows = [o.transient_checks, o.doubled_checks] if o.doubled_checks else [o.checks]
        for i, (text, ok, measured) in enumerate(o.checks):
            rows.append({'figure': number, 'law': law, 'finding': text,
                         'verdict': fmt(ok), 'measured': measured,
                         'shares': [leading_share(w[i][2]) for w in windows]})
        for text, ok, measured in o.doubled_checks:
            rows.append({'figure': number, 'law': law + ', transient x2', 'finding': text,
                         'verdict': fmt(ok), 'measured': measured,
                         'shares': [leading_share(measured)]})
    for h in horizons or ():
        if h.transient == settings.sweep_undamped.n_transient:
            continue  # the main table's own verdict: counted there, not twice
        rows.append({'figure': h.figure, 'law': f'undamped at {h.transient} periods',
                     'finding': h.statement, 'verdict': fmt(h.verdict),
                     'measured': h.measured, 'shares': [leading_share(h.measured)]})
    if sliding:
        for text, ok, measured in sliding_chaos.statements(sliding):
            rows.append({'figure': 'sliding chaos', 'law': 'study', 'finding': text,
                         'verdict': fmt(ok), 'measured': measured})
    path.write_text(json.dumps({'members': settings.members,
                                'member_start': settings.member_start,
                                'verdicts': rows}, indent=1) + '\n')
    return path
