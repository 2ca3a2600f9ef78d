"""The reproduction as a whole: run every figure of :mod:`.paper`, the undamped horizon
study (:mod:`.horizon`) and the sliding-chaos study (:mod:`.sliding_chaos`), then write the
report (``report.md``) and the verdicts (``verdicts.json``), and compare two reproductions'
verdicts (``analyze compare``).

It sits above the three it reads, so none of them imports it (``paper`` used to import the
two studies inside its functions, an import circle a test now forbids).
"""

from __future__ import annotations

import math
import pathlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from rocking_monitor.analysis import horizon, sliding_chaos
from rocking_monitor.analysis.paper import (
    FIGURES,
    HELPERS,
    SHARE_NO,
    SHARE_YES,
    Figure,
    Outcome,
    Settings,
    Share,
    _fmt,
    _judge_outcome,
    ensemble_summary,
    extend_outcome,
    has_borderline,
    leading_share,
    run_case,
    run_sweep,
    sweep_summary,
)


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
        _judge_outcome(o, outcomes, settings)
        if settings.extend_borderline and has_borderline(o):
            if on_progress is not None:
                on_progress(f'fig {o.figure.number} {o.law}: more members', 1.0)
            extend_outcome(o, settings)
            _judge_outcome(o, outcomes, settings)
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
        lines.append(f'| {number} | {law} | {text} | **{_fmt(ok)}** ({n_tr}) | '
                     f'**{_fmt(ok2)}** ({2 * n_tr})' + (f': {measured2}' if ok != ok2 else '')
                     + ' |')
    lines += ['', f'{len(changed)} of {len(rows)} sweep findings change their verdict when '
              'the transient doubles' + (': ' + '; '.join(
                  f'Fig. {r[0]} {r[1]} "{r[2]}"' for r in changed) if changed else '') + '.',
              '']
    return lines


def write_report(path: pathlib.Path, figures: list[Figure],
                 outcomes: dict[tuple[str, str], Outcome], settings: Settings,
                 sliding=None, horizons: list | None = None) -> pathlib.Path:
    """The report: a table per figure, the sliding-chaos study (``sliding``: a
    ``sliding_chaos.Study``),
    the undamped findings against the run length (``horizons``: its rows), the summary
    and the reasons results can differ."""
    lines = ['# The paper reproduced', '',
             'Each finding the paper states beside what we compute, with the spec\'s default '
             'impact law (`housner`) and the paper-literal one (`paper`); undamped figures '
             '(e = 1) use `undamped`. "yes" means our result satisfies the rule quoted after '
             'the finding; every rule is in `rocking_monitor/analysis/paper.py`.', '',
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
    summary = {law: [0, 0] for law in ('housner', 'paper', 'undamped')}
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
                if ok is not None:
                    summary[law][0] += bool(ok)
                    summary[law][1] += 1
                cells.append(f'**{_fmt(ok)}**: {text}')
            lines.append(f'| {st.text} | ' + ' | '.join(cells) + ' |')
        if fig.parameter is None and settings.members > 1:
            cells = [ensemble_summary(outcomes[(fig.number, law)].result)
                     if (fig.number, law) in outcomes else 'not run' for law in fig.laws]
            counts = [len(outcomes[(fig.number, law)].result.members) for law in fig.laws
                      if (fig.number, law) in outcomes]
            lines.append(f'| *the ensemble ({_members_text(settings, counts)})* | '
                         + ' | '.join(cells) + ' |')
        elif fig.parameter is not None:
            cells = [sweep_summary(outcomes[(fig.number, law)].result)
                     if (fig.number, law) in outcomes else 'not run' for law in fig.laws]
            lines.append('| *chaotic windows and transients* | ' + ' | '.join(cells) + ' |')
        lines.append('')
        lines += [f'![Fig. {fig.number} {law}]({outcomes[(fig.number, law)].png.name})'
                  for law in fig.laws if (fig.number, law) in outcomes]
        lines.append('')
    lines += convergence_lines(figures, outcomes, settings)
    if sliding:
        lines += sliding_chaos.report_lines(sliding) + ['']
    if horizons:
        lines += horizon.report_lines(horizons) + ['']
    lines += ['## Summary', '']
    for law, (ok, n) in summary.items():
        if n:
            lines.append(f'* `{law}`: {ok} of {n} checked findings reproduced.')
    lines += ['', REASONS]
    path.write_text('\n'.join(lines) + '\n')
    write_verdicts(path.with_name(VERDICTS), outcomes, settings, sliding, horizons)
    return path


VERDICTS = 'verdicts.json'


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
                         'verdict': _fmt(ok), 'measured': measured,
                         'shares': [leading_share(w[i][2]) for w in windows]})
        for text, ok, measured in o.doubled_checks:
            rows.append({'figure': number, 'law': law + ', transient x2', 'finding': text,
                         'verdict': _fmt(ok), 'measured': measured,
                         'shares': [leading_share(measured)]})
    for h in horizons or ():
        if h.transient == settings.sweep_undamped.n_transient:
            continue  # the main table's own verdict: counted there, not twice
        rows.append({'figure': h.figure, 'law': f'undamped at {h.transient} periods',
                     'finding': h.statement, 'verdict': _fmt(h.verdict),
                     'measured': h.measured, 'shares': [leading_share(h.measured)]})
    if sliding:
        for text, ok, measured in sliding_chaos.statements(sliding):
            rows.append({'figure': 'sliding chaos', 'law': 'study', 'finding': text,
                         'verdict': _fmt(ok), 'measured': measured})
    path.write_text(json.dumps({'members': settings.members,
                                'member_start': settings.member_start,
                                'verdicts': rows}, indent=1) + '\n')
    return path


@dataclass
class Comparison:
    """Two reproductions' figure verdicts, undamped findings at each run length and
    sliding-chaos statements (their sensitive runs are the set's realizations): how many
    findings both judged (``shared``), those judged differently (``differ``) and those only
    one has (``missing``). The verdicts after twice the transient are already in each damped
    sweep's verdict (n/a when they change): they are not compared again."""

    shared: int
    differ: list[tuple[tuple, tuple, tuple]]  # (figure, law, finding), (verdict, measured,
    #                                            shares per window) x2
    missing: list[str]

    @property
    def agree(self) -> int:
        return self.shared - len(self.differ)

    @property
    def opposite(self) -> int:
        """Differences that are "yes" in one and "no" in the other (not a split)."""
        return sum(1 for _, x, y in self.differ if {x[0], y[0]} == {'yes', 'no'})

    @property
    def within_sampling(self) -> int:
        """Differences whose shares two ensembles of their size could give for the same
        underlying shares (Fisher's exact test, p >= 0.05 in every window): a threshold
        crossed by sampling, not a change of physics."""
        return sum(1 for _, x, y in self.differ if share_p(x[2], y[2]) >= 0.05)

    @property
    def testable(self) -> int:
        """Differences with a share on both sides in at least one window."""
        return sum(1 for _, x, y in self.differ if not math.isnan(share_p(x[2], y[2])))

    def lines(self) -> list[str]:
        out = []
        for k, x, y in self.differ:
            p = share_p(x[2], y[2])
            note = '' if math.isnan(p) else (
                f' [the shares: Fisher exact p = {p:.2f}, '
                f'{"within sampling" if p >= 0.05 else "not sampling alone"}]')
            out.append(f'Fig. {k[0]} ({k[1]}) "{k[2]}": {x[0]} ({x[1]}) vs {y[0]} ({y[1]})'
                       + note)
        return out + self.missing




def fisher_p(k1: int, n1: int, k2: int, n2: int) -> float:
    """Two-sided Fisher exact p that k1 of n1 and k2 of n2 come from one share."""
    k, n = k1 + k2, n1 + n2

    def prob(i: int) -> float:  # hypergeometric: i of the k successes in the first sample
        return math.comb(k, i) * math.comb(n - k, n1 - i) / math.comb(n, n1)

    seen = prob(k1)
    return min(1.0, sum(q for i in range(max(0, k - n2), min(k, n1) + 1)
                        if (q := prob(i)) <= seen * (1 + 1e-9)))


def share_p(a: Sequence[Share], b: Sequence[Share]) -> float:
    """The smallest Fisher p over the windows (the transient, twice it) where both have a
    share; NaN where none has."""
    ps = [fisher_p(x[0], x[1], y[0], y[1]) for x, y in zip(a, b) if x and y]
    return min(ps) if ps else math.nan


def compare_verdicts(a: str | pathlib.Path, b: str | pathlib.Path) -> Comparison:
    """The figure verdicts of two reproductions (``a`` and ``b``: their ``verdicts.json``
    or the folders holding it)."""
    import json

    def load(p) -> dict:
        p = pathlib.Path(p)
        p = p / VERDICTS if p.is_dir() else p
        try:
            data = json.loads(p.read_text())
            rows = {(r['figure'], r['law'], r['finding']): (
                str(r['verdict']), str(r['measured']),
                tuple(tuple(w) if w else None for w in r['shares']) if 'shares' in r
                else (leading_share(str(r['measured'])),))
                for r in data['verdicts']}
        except (OSError, ValueError, KeyError, TypeError) as err:
            raise ValueError(f'{p}: not a reproduction\'s {VERDICTS} ({err})') from None
        return {k: v for k, v in rows.items() if not k[1].endswith('transient x2')}

    va, vb = load(a), load(b)
    differ = [(k, va[k], vb[k]) for k in sorted(set(va) & set(vb)) if va[k][0] != vb[k][0]]
    missing = [f'Fig. {k[0]} ({k[1]}) "{k[2]}": only in '
               f'{"the first" if k in va else "the second"}'
               for k in sorted(set(va) ^ set(vb))]
    return Comparison(len(set(va) & set(vb)), differ, missing)
