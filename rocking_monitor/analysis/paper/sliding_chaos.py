"""The sliding-chaos question: which impact law and which start make the paper's sliding
figures (11, 12, 15, 16) chaotic.

The paper reports chaos wherever sliding enters; the model of the spec (Housner's rocking
impact with the incremental friction impulse) finds the same cases periodic from rest at
phase 0. This study runs each sliding case under impact-law variants that exist in
``analysis`` only (never in the node), each named as what it is and with what it violates,
from several initial states, and classifies every run by its largest Lyapunov exponent.

Variants (``VARIANTS``; Case fields):

* ``model``: the spec's law (D2, D3): Housner's rocking impact, the incremental (Routh /
  Stronge) friction impulse within the Coulomb cone.
* ``algebraic impact``: the paper's eqs. 27-31 solved as one linear system with corner
  restitution 0 (``friction_impact='algebraic'``); violates nothing when the impulse stays
  in the cone, and takes a stick impulse outside it where the paper's algebra does.
* ``no-slip impact``: infinite friction during the impact, Coulomb sliding between
  impacts (``friction_impact='none'``): the corner stops dead; violates the Coulomb cone at
  every impact that arrives slipping.
* ``ratio 0.912``: the rocking velocity multiplied by Housner's r = 0.912 (B/H = 1/4), the
  slip velocity carried over (``rocking_impact='ratio'``): no impulse balance at all.
* ``paper-literal``: the paper's eqs. 21-31 with the corner restitution e = e_H of eq. 26
  (``rocking_impact='paper'``, delta = e_H^2 on the rocking energy).

The paper's printed rock-slide equations (``EQUATIONS``; ``Case.rock_slide_equations``):
``printed`` (eqs. 14/15 exactly as printed, eq. 16's gamma = 3/4) and ``printed-friction``
(the spec's equations with only eq. 15's spurious friction factor). Figs. 12, 15 and 16
are run with each, under every impact-law variant and from every start, and each run is
reported by whether and when it overturns (no exponent: the statement is about
overturning), with the share of time in ROCK_SLIDE, the only mode they change.

A run whose outcome round-off can change (not periodic or at rest, or reached through a
chaotic transient) is run as the reproduction's ensemble, ``A_h + k * member_shift`` for
``member_start <= k < member_start + members``, and every statement and the ranking of the
variants judge such a cell by the share of its members (``holds``), as the figure tables do,
on twice the members where a share lies near a line (``paper.borderline``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from rocking_monitor.analysis.case import Case, run
from rocking_monitor.analysis.paper.figures import FIGURES
from rocking_monitor.analysis.paper.rules import MIN_ONE_WAY_SLIDE, slid_one_way
from rocking_monitor.analysis.paper.runs import case_run
from rocking_monitor.analysis.paper.shares import SHARE_NO, SHARE_YES, borderline
from rocking_monitor.analysis.poincare import overturn_tau
from rocking_monitor.analysis.sweep import realization
from rocking_monitor.core import codes


def _base(number: str) -> Case:
    return next(f.base for f in FIGURES if f.number == number)

VARIANTS: dict[str, tuple[dict, str]] = {
    'model': ({}, 'the spec: Housner rocking impact, incremental friction impulse in the '
              'Coulomb cone'),
    'algebraic impact': ({'friction_impact': 'algebraic'}, "the paper's eqs. 27-31, corner "
                         'restitution 0'),
    'no-slip impact': ({'friction_impact': 'none'}, 'infinite friction during the impact: '
                       'violates the Coulomb cone whenever an impact arrives slipping'),
    'ratio 0.912': ({'rocking_impact': 'ratio', 'restitution': 0.912}, 'rocking velocity '
                    'times r, slip velocity kept: no impulse balance'),
    'paper-literal': ({'rocking_impact': 'paper'}, "the paper's eqs. 21-31 with e = e_H "
                      '(delta = e_H^2)'),
}
STARTS: dict[str, dict] = {
    'rest, phase 0': {},
    'rest, phase 1.5': {'Phi': 1.5},
    'tilt 0.05': {'theta_norm0': 0.05},
    'rate 0.05': {'theta_norm_dot0': 0.05},
}
# the reproduction's own cases (Fig. 11 is a sweep: its point at A_h 5.0)
CASES: dict[str, Case] = {'11 (A_h 5.0)': _base('11').with_(A_h=5.0), '12': _base('12'),
                          '15': _base('15'), '16': _base('16')}
EQUATIONS: dict[str, str] = {
    'printed': "eqs. 14/15 as printed: no overall 1/psi in f_1, no psi^2 on Theta'^2, gamma "
               '= 3/4 in 1 + gamma s^2 + ..., and the factor S(Theta) cos psi(1 - |Theta|) on '
               'the friction',
    'printed-friction': "the spec's equations with only eq. 15's factor S(Theta) cos "
                        'psi(1 - |Theta|) on the friction',
}
PRINTED_FIGURES = ('12', '15', '16')


@dataclass(frozen=True)
class Cell:
    """One run: its class by exponent, the exponent per unit tau with its standard error,
    whether and when it overturned, and its net slide (in R) at the end; ``k``: its
    realization (``A_h + k * member_shift``); ``members``: the ensemble, this run first,
    where the run is ``sensitive`` (empty otherwise)."""

    figure: str
    variant: str
    start: str
    label: str
    exponent: float
    stderr: float
    overturned: bool
    overturn_tau: float
    net_slide: float
    slide_min: float
    chaotic_transient_tau: float = math.nan  # a chaotic transient's length (NaN: none)
    k: int = 0
    members: tuple[Cell, ...] = ()

    @property
    def sensitive(self) -> bool:
        """Whether round-off can change the outcome: not periodic or at rest, or reached
        through a chaotic transient (as ``sweep.sensitive``)."""
        return self.label.split(' ')[0] not in ('periodic', 'rest') or self.chaotic_transient

    def ensemble(self) -> tuple[Cell, ...]:
        return self.members or (self,)

    @property
    def chaotic(self) -> bool:
        """Chaotic in its steady state (a chaotic transient alone is not)."""
        return self.label.startswith('chaotic')

    @property
    def chaotic_transient(self) -> bool:
        return math.isfinite(self.chaotic_transient_tau)

    def text(self) -> str:
        first = (f'chaotic transient ({self.chaotic_transient_tau:.0f} tau), then '
                 if self.chaotic_transient else '')
        if self.overturned:
            return f'{first}overturned (tau {self.overturn_tau:.0f})'
        lam = f'{self.exponent:+.3f} +- {2.0 * self.stderr:.3f}' if math.isfinite(
            self.exponent) else 'n/a'
        return f'{first}{self.label}; lambda {lam}; slide {self.net_slide:+.2f} R' + \
            self.members_text()

    def members_text(self) -> str:
        """The ensemble's outcomes ('' for a single run)."""
        if not self.members:
            return ''
        n = len(self.members)
        chaotic = sum(1 for c in self.members if c.chaotic)
        over = sum(1 for c in self.members if c.overturned)
        lam = [c.exponent for c in self.members if math.isfinite(c.exponent)
               and not c.overturned]
        spread = f', lambda {min(lam):+.3f} to {max(lam):+.3f}' if lam else ''
        return f' [{n} members: chaotic {chaotic}, overturned {over}{spread}]'


def holds(cell: Cell, test: Callable[[Cell], bool]) -> tuple[bool | None, str]:
    """``test`` on a cell: on a single run its result; on an ensemble yes when at least
    SHARE_YES of the members pass, no when at most SHARE_NO do, else None (split), with
    the share as text (' (k of n members)'; '' for a single run)."""
    runs = cell.ensemble()
    if len(runs) == 1:
        return bool(test(cell)), ''
    k, n = sum(1 for c in runs if test(c)), len(runs)
    ok = True if k / n >= SHARE_YES else False if k / n <= SHARE_NO else None
    return ok, f' ({k} of {n} members{"" if ok is not None else ", split"})'


def all_of(verdicts: list[bool | None]) -> bool | None:
    """Every verdict yes: yes; any no: no; else None (a split decides it)."""
    if any(v is False for v in verdicts):
        return False
    return True if all(v is True for v in verdicts) else None


@dataclass(frozen=True)
class PrintedRun:
    """One run with the paper's printed rock-slide equations: whether and when it
    overturned, or froze (``frozen``: ``'lift-off'`` or ``'stalled'``, with ``end_tau``), the
    share of its samples in ROCK_SLIDE, and, if it stands to the end, its largest ``|Theta|``
    over the last tenth of the run and its net slide (in R: at the end, and the least and
    the most along the run; all NaN otherwise)."""

    figure: str
    equations: str
    variant: str
    start: str
    overturned: bool
    overturn_tau: float
    rock_slide_share: float
    late_amplitude: float
    net_slide: float
    slide_min: float = math.nan
    slide_max: float = math.nan
    frozen: str = ''
    end_tau: float = math.nan

    @property
    def stands(self) -> bool:
        return not (self.overturned or self.frozen)

    @property
    def slides_one_way(self) -> bool:
        """Standing with a net slide of at least ``MIN_ONE_WAY_SLIDE`` R that never went
        back more than 2 % of it (the paper's rule, either way)."""
        return self.stands and slid_one_way(self.net_slide, self.slide_min, self.slide_max,
                                            positive=False)

    def text(self) -> str:
        if self.overturned:
            return f'overturned (tau {self.overturn_tau:.0f})'
        if self.frozen:
            return f'{self.frozen} (tau {self.end_tau:.0f})'
        return (f'stands, |Theta| <= {self.late_amplitude:.3f}; slide {self.net_slide:+.2f} R; '
                f'ROCK_SLIDE {100 * self.rock_slide_share:.2g} % of the time')


@dataclass(frozen=True)
class Study:
    """The study's runs: the impact-law table (``cells``) and the printed equations'."""

    cells: list[Cell]
    printed: list[PrintedRun]


def case_of(figure: str, variant: str, start: str, equations: str = 'spec') -> Case:
    return CASES[figure].with_(**VARIANTS[variant][0], **STARTS[start],
                               rock_slide_equations=equations)


def run_cell(args: tuple) -> Cell:
    """One (figure, variant, start) with the reproduction's run lengths (``settings``), as
    realization ``k`` (default: ``settings.member_start``, the set's first)."""
    figure, variant, start, settings, *rest = args
    k = rest[0] if rest else settings.member_start
    case = realization(case_of(figure, variant, start), k, settings.member_shift)
    res, _, run_ = case_run(case, settings, record_every=10)
    return Cell(figure, variant, start, run_.classification.label,
                float(run_.lyapunov.per_time), float(run_.lyapunov.stderr),
                bool(run_.overturned), float(overturn_tau(res)) if run_.overturned
                else math.nan, run_.net_slide_final, run_.net_slide_min,
                run_.transient.tau if run_.transient is not None and run_.transient.chaotic
                else math.nan, k=k)


def run_printed(args: tuple) -> PrintedRun:
    """One (figure, equations, variant, start) to the reproduction's single-case length."""
    figure, equations, variant, start, settings = args
    res = run(case_of(figure, variant, start, equations), settings.tau_end + 1e-6,
              record_every=10)
    share = float(np.mean(np.asarray(res.mode) == codes.ROCK_SLIDE))
    key = (figure, equations, variant, start)
    if res.overturned:
        return PrintedRun(*key, True, float(overturn_tau(res)), share, math.nan, math.nan)
    frozen = {codes.LIFTOFF: 'lift-off', codes.STALLED: 'stalled'}.get(int(res.final.mode), '')
    if frozen:  # the run ends where the object froze: no late window to speak of
        return PrintedRun(*key, False, math.nan, share, math.nan, math.nan, frozen=frozen,
                          end_tau=float(res.tau[-1]))
    late = np.asarray(res.tau) >= 0.9 * settings.tau_end
    slide = (np.asarray(res.u) - res.u[0]) / res.block.R
    return PrintedRun(*key, False, math.nan, share,
                      float(np.max(np.abs(np.asarray(res.theta_norm)[late]))),
                      float(slide[-1]), float(slide.min()), float(slide.max()))


def _run_all(job: tuple):
    return run_cell(job[1:]) if job[0] == 'cell' else run_printed(job[1:])


def study(settings, workers: int | None = None,
          on_progress: Callable[[str, float], None] | None = None) -> Study:
    """Every figure x variant x start, the sensitive ones as ensembles, and the printed
    equations' figures x equations x variant x start (``settings``:
    ``analysis.paper.Settings``)."""
    jobs = ([('cell', f, v, s, settings) for f in CASES for v in VARIANTS for s in STARTS]
            + [('printed', f, e, v, s, settings) for f in PRINTED_FIGURES for e in EQUATIONS
               for v in VARIANTS for s in STARTS])
    done = _map(jobs, workers or settings.workers, 'sliding chaos', on_progress)
    cells = [x for x in done if isinstance(x, Cell)]
    k0, n = settings.member_start, settings.members
    grown = _grow({(c.figure, c.variant, c.start): c for c in cells if c.sensitive and n > 1},
                  range(k0 + 1, k0 + n), settings, workers, on_progress)
    if settings.extend_borderline:  # as the figure tables: a share near a line, twice the runs
        near = {key: c for key, c in grown.items() if _borderline(c)}
        grown.update(_grow(near, range(k0 + n, k0 + 2 * n), settings, workers, on_progress))
    return Study([grown.get((c.figure, c.variant, c.start), c) for c in cells],
                 [x for x in done if isinstance(x, PrintedRun)])


# what the statements and the ranking read from a cell's members
SHARED_TESTS: tuple[Callable[[Cell], bool], ...] = (
    lambda c: c.chaotic, lambda c: c.overturned, lambda c: c.label.startswith('periodic'),
    lambda c: not c.chaotic and not c.overturned and c.chaotic_transient)


def _borderline(cell: Cell) -> bool:
    """Whether a share the rules read from the cell's members lies near a verdict line
    (``paper.borderline``)."""
    runs = cell.ensemble()
    tests = (*SHARED_TESTS, PAPER_FINDINGS[cell.figure])
    return any(borderline((sum(1 for c in runs if t(c)), len(runs))) for t in tests)


def _grow(cells: dict[tuple, Cell], ks: range, settings, workers: int | None,
          on_progress: Callable[[str, float], None] | None) -> dict[tuple, Cell]:
    """Each cell with its realizations ``ks`` added to its ensemble (itself first)."""
    chosen = list(cells.values())
    if not chosen or not len(ks):
        return dict(cells)
    more = _map([('cell', c.figure, c.variant, c.start, settings, k) for c in chosen
                 for k in ks], workers or settings.workers, 'sliding chaos members',
                on_progress)
    return {key: dataclasses.replace(c, members=(*c.ensemble(), *more[i * len(ks):
                                                                    (i + 1) * len(ks)]))
            for i, (key, c) in enumerate(cells.items())}


def _map(jobs: list, workers: int | None, label: str,
         on_progress: Callable[[str, float], None] | None) -> list:
    """``_run_all`` of each job on ``workers`` processes, in order, with progress."""
    import concurrent.futures as cf
    import os
    if not jobs:
        return []
    n = min(len(jobs), workers or os.cpu_count() or 1)
    done: list = []
    with cf.ProcessPoolExecutor(n) if n > 1 else _Serial() as pool:
        for item in pool.map(_run_all, jobs):
            done.append(item)
            if on_progress:
                on_progress(label, len(done) / len(jobs))
    return done


class _Serial:
    """``ProcessPoolExecutor``'s ``map`` in this process (one worker)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        return None

    @staticmethod
    def map(fn, jobs):
        return map(fn, jobs)


def _find(cells: list[Cell], figure: str, variant: str, start: str) -> Cell:
    return next(c for c in cells if (c.figure, c.variant, c.start) == (figure, variant, start))


# The statements measured from outside (issue #16), each as a rule over the study's cells:
# (text, rule) with rule(cells) -> (confirmed, what we measured).
def _chaotic(c: Cell) -> bool:
    return c.chaotic


def _counted(verdicts: list[bool | None]) -> str:
    """How many of some cells' verdicts are yes (and split, if any)."""
    split = sum(1 for v in verdicts if v is None)
    return f'{sum(1 for v in verdicts if v is True)} of {len(verdicts)}' + (
        f' ({split} split)' if split else '')


def _s_model_16(cells):
    c = _find(cells, '16', 'model', 'rest, phase 0')
    ok, share = holds(c, lambda x: not x.chaotic and not x.overturned and x.chaotic_transient)
    return ok, c.text() + share


def _s_variants_16(cells):
    got = [_find(cells, '16', v, 'rest, phase 0')
           for v in ('algebraic impact', 'no-slip impact', 'ratio 0.912')]
    verdicts = [holds(c, _chaotic) for c in got]
    return all_of([v for v, _ in verdicts]), '; '.join(
        f'{c.variant}: {c.text()}{share}' for c, (_, share) in zip(got, verdicts))


def _s_no_slip_12(cells):
    chosen = [c for c in cells if (c.figure, c.variant) == ('12', 'no-slip impact')]
    verdicts = [holds(c, _chaotic)[0] for c in chosen]
    rest = _find(cells, '12', 'no-slip impact', 'rest, phase 0')
    calm, share = holds(rest, lambda x: not x.chaotic)
    off = [v for c, v in zip(chosen, verdicts) if c is not rest]
    some = True if any(v is True for v in off) else None if any(v is None for v in off) \
        else False
    return all_of([some, calm]), (f'chaotic from {_counted(verdicts)} starts; from rest at '
                                  f'phase 0: {rest.text()}{share}')


def _s_paper_literal(cells):
    chosen = [c for c in cells if c.variant == 'paper-literal']
    verdicts = [holds(c, _chaotic)[0] for c in chosen]
    ok = all_of([None if v is None else not v for v in verdicts])
    return ok, f'{_counted(verdicts)} paper-literal runs chaotic'


def _s_15_periodic(cells):
    alive = [c for c in cells if c.figure == '15' and holds(
        _find(cells, '16', c.variant, c.start), lambda x: x.overturned)[0] is False]
    verdicts = [holds(c, lambda x: x.label.startswith('periodic'))[0] for c in alive]
    ok = all_of(verdicts) if alive else False
    return ok, f'{_counted(verdicts)} Fig. 15 runs periodic (where Fig. 16 does not overturn)'


def _s_model_phase(cells):
    c = _find(cells, '11 (A_h 5.0)', 'model', 'rest, phase 1.5')
    ok, share = holds(c, _chaotic)
    return ok, c.text() + share


STATEMENTS = (
    ('Fig. 16 in the model, from rest at phase 0, is not chaotic (a chaotic transient, then '
     'periodic, negative exponent)', _s_model_16),
    ('the algebraic impact law, a no-slip impact and the 0.912 ratio keep Fig. 16 chaotic',
     _s_variants_16),
    ('Fig. 12 turns chaotic with a no-slip impact from some starts off the period-1 orbit, '
     'not from rest at phase 0', _s_no_slip_12),
    ('the paper-literal law (delta = e_H^2) removes all sliding chaos', _s_paper_literal),
    ('Fig. 15 stays periodic under every variant that keeps Fig. 16 from overturning',
     _s_15_periodic),
    ('the model is chaotic from rest at phase 1.5 at A_h 5.0 (Fig. 11)', _s_model_phase),
)

def _incomplete(runs: list[PrintedRun], figures: tuple[str, ...]) -> str:
    """What is missing from the printed-equations table for ``figures`` ('' if nothing)."""
    want = {(f, e, v, s) for f in figures for e in EQUATIONS for v in VARIANTS for s in STARTS}
    have = {(r.figure, r.equations, r.variant, r.start) for r in runs}
    return f'incomplete: {len(want & have)} of {len(want)} runs' if want - have else ''


def _s_printed_overturn(runs: list[PrintedRun]):
    missing = _incomplete(runs, PRINTED_FIGURES)
    if missing:
        return None, missing
    k = sum(1 for r in runs if r.overturned)
    per = ', '.join(f'Fig. {f} {sum(1 for r in runs if r.figure == f and r.overturned)} of '
                    f'{sum(1 for r in runs if r.figure == f)}' for f in PRINTED_FIGURES)
    frozen = [r for r in runs if r.frozen]
    standing = [r for r in runs if r.stands]
    why = '' if not standing else (
        f'; the {len(standing)} that stand settle to |Theta| <= '
        f'{max(r.late_amplitude for r in standing):.3f} and spend at most '
        f'{100 * max(r.rock_slide_share for r in standing):.2g} % of the time in ROCK_SLIDE, '
        'the one mode the printed equations change')
    if frozen:
        why += f'; {len(frozen)} froze (' + ', '.join(sorted({r.frozen for r in frozen})) + ')'
    return k == len(runs), f'{k} of {len(runs)} runs overturn ({per}){why}'


def _s_printed_not_the_papers(runs: list[PrintedRun]):
    chosen = [r for r in runs if r.figure in ('15', '16')]
    missing = _incomplete(chosen, ('15', '16'))
    if missing:
        return None, missing
    k = sum(1 for r in chosen if r.overturned)
    standing = [r for r in chosen if r.stands]
    sliding = [r for r in standing if r.slides_one_way]
    slides = ', '.join(f'{r.net_slide:+.2f} R' for r in standing)
    return not sliding, (
        f'{k} of {len(chosen)} runs of Figs. 15 and 16 overturn, and {len(sliding)} of the '
        f'{len(standing)} that stand slide one way by {MIN_ONE_WAY_SLIDE} R or more'
        + (f' (net slides {slides})' if slides else '')
        + '; the paper shows both standing and sliding one way')


PRINTED_STATEMENTS = (
    ("the paper's printed rock-slide equations (eqs. 14/15 as printed, or only eq. 15's "
     'friction factor) overturn Figs. 12, 15 and 16 from every start under every impact law',
     _s_printed_overturn),
    ('so the paper cannot have computed its Figs. 15 and 16 with them (no run stands and '
     'slides one way, as both figures do in the paper)', _s_printed_not_the_papers),
)


def statements(result: Study) -> list[tuple[str, bool | None, str]]:
    """Every measured statement: ``(text, confirmed, what was measured)``; confirmed is None
    when the runs it needs are not all there."""
    return ([(text, *rule(result.cells)) for text, rule in STATEMENTS]
            + [(text, *rule(result.printed)) for text, rule in PRINTED_STATEMENTS])


# What the paper says of its sliding figures, as a test per figure on a cell.
PAPER_FINDINGS: dict[str, Callable[[Cell], bool]] = {
    '11 (A_h 5.0)': lambda c: c.chaotic,
    '12': lambda c: c.chaotic,
    '15': lambda c: c.chaotic,
    '16': lambda c: c.chaotic and not c.overturned,
}


def most_likely(cells: list[Cell]) -> list[tuple[str, int, int]]:
    """Per variant, how many (figure, start) runs reproduce the paper's sliding findings,
    best first."""
    out = []
    for v in VARIANTS:
        chosen = [c for c in cells if c.variant == v]
        out.append((v, sum(1 for c in chosen if _fits(c)), len(chosen)))
    return sorted(out, key=lambda x: -x[1])


def _fits(c: Cell) -> bool:
    """The cell shows what the paper reports (by the members' share where it has them)."""
    return holds(c, PAPER_FINDINGS[c.figure])[0] is True


def printed_lines(runs: list[PrintedRun]) -> list[str]:
    """The printed equations' tables: per figure, equations x impact law by start."""
    if not runs:
        return []
    lines = ["### The paper's printed rock-slide equations", '',
             'Figs. 12, 15 and 16 with the rock-slide equations as the paper prints them '
             '(`rock_slide_equations`, analysis only), under each impact-law variant, from '
             'each start, to the single cases\' length; each run overturns or stands.', '']
    for e, what in EQUATIONS.items():
        lines.append(f'* **{e}**: {what}')
    lines.append('')
    starts = list(STARTS)
    for figure in PRINTED_FIGURES:
        lines += [f'#### Fig. {figure}, printed equations', '',
                  '| equations | variant | ' + ' | '.join(starts) + ' |',
                  '|---|---|' + '---|' * len(starts)]
        for e in EQUATIONS:
            for v in VARIANTS:
                row = [next(r for r in runs if (r.figure, r.equations, r.variant, r.start)
                            == (figure, e, v, st)).text() for st in starts]
                lines.append(f'| {e} | {v} | ' + ' | '.join(row) + ' |')
        lines.append('')
    return lines


def per_figure(cells: list[Cell]) -> list[tuple[str, list[str], int, int]]:
    """Per figure, the variants whose runs show what the paper reports from the most starts:
    ``(figure, variants, starts that fit, starts)``; no variant when none fits from any."""
    out = []
    for figure in PAPER_FINDINGS:
        fits = {v: sum(1 for c in cells if c.figure == figure and c.variant == v and _fits(c))
                for v in VARIANTS}
        best = max(fits.values(), default=0)
        out.append((figure, [v for v, k in fits.items() if k == best and best > 0], best,
                    len(STARTS)))
    return out


def report_lines(result: Study) -> list[str]:
    """The report's section: the tables, the measured statements confirmed or corrected,
    and which model fits the paper's sliding figures best."""
    cells = result.cells
    lines = ['## Sliding chaos: impact law x start x figure', '',
             'Each sliding case under each impact-law variant (analysis only; never in the '
             'node) from four starts, classified by its largest Lyapunov exponent (per unit '
             'tau, +- twice its standard error as in the tables above), at the '
             'reproduction\'s lengths. A run that is not periodic, or reaches its orbit '
             'through a chaotic transient, is run again as the reproduction\'s ensemble '
             '(A_h + k x 1e-6; 24 where a share the rules read lies near a line, as in the '
             'tables above); its cell gives the first member and, in brackets, what the '
             'members did, and the statements and the ranking below judge it by their share '
             f'(yes at {SHARE_YES:.0%} or more, no at {SHARE_NO:.0%} or less).',
             '']
    for v, (_, what) in VARIANTS.items():
        lines.append(f'* **{v}**: {what}')
    lines.append('')
    starts = list(STARTS)
    for figure in CASES:
        lines += [f'### Fig. {figure}', '', '| variant | ' + ' | '.join(starts) + ' |',
                  '|---|' + '---|' * len(starts)]
        for v in VARIANTS:
            lines.append(f'| {v} | ' + ' | '.join(_find(cells, figure, v, s).text()
                                                 for s in starts) + ' |')
        lines.append('')
    lines += printed_lines(result.printed)
    lines += ['### The statements measured from outside, checked with this core', '']
    for text, ok, what in statements(result):
        verdict = {True: 'confirmed', False: 'not confirmed', None: 'n/a'}[ok]
        lines.append(f'* **{verdict}**: {text}. '
                     f'Measured: {what}.')
    ranking = most_likely(cells)
    lines += ['', '### Which model the paper most likely used for its sliding figures', '',
              'Runs (figure x start) that show what the paper reports (chaos in Figs. 11 at '
              'A_h 5.0, 12, 15 and 16; Fig. 16 not overturning), per variant: ' +
              ', '.join(f'{v} {k}/{n}' for v, k, n in ranking) + '.']
    best = ranking[0]
    lines.append('Per figure, the variants that show it from the most starts: ' + '; '.join(
        f'Fig. {f}: ' + (f'{" or ".join(vs)} ({k} of {n} starts)' if vs else
                         f'none, from any of the {n} starts')
        for f, vs, k, n in per_figure(cells)) + '.')
    lines.append(f'Over all four, the best fit is **{best[0]}** ({best[1]} of {best[2]}); '
                 + ('no variant reproduces them all: the paper\'s sliding figures are not the '
                    'output of any one of these laws from one start.' if best[1] < best[2]
                    else 'it reproduces every one.'))
    return lines
