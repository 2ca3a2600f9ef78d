"""Reproduce the paper's figures 2, 3 and 5-16 and set its findings beside ours.

Each figure is run with the spec's default impact law (``housner``: the impulse law at the
new corner, exact e_H) and with the paper-literal one (``paper``, spec D2b); the undamped
figures (e = 1) use ``undamped`` only, where the two coincide in intent. Every stated finding
is checked by a rule written out beside it, and the report says which law reproduces it.
Figure 4 (the overturning twin of Fig. 3) is run too, since the paper's point about
sensitivity is made by the pair.
"""

from __future__ import annotations

import math
import pathlib
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from rocking_monitor.analysis import plots
from rocking_monitor.analysis.case import Case, run
from rocking_monitor.analysis.lyapunov import LyapunovResult, rocking_lyapunov
from rocking_monitor.analysis.poincare import (
    CHAOTIC,
    PERIODIC,
    QUASI_PERIODIC,
    classify,
    overturn_tau,
    section_of,
)
from rocking_monitor.analysis.spectrum import response_psd
from rocking_monitor.analysis.sweep import (
    RunLengths,
    SweepResult,
    bifurcation,
    check_ensemble,
    extend_members,
    realization,
)
from rocking_monitor.analysis.transient import Transient, transient_of
from rocking_monitor.analysis.transient import label as transient_label

Share = tuple[int, int] | None  # (members satisfying a rule, members judged)
SLIDING = dict(mu_s=0.35, mu_k=0.3)
LAWS_DAMPED = ('housner', 'paper')
LAWS_UNDAMPED = ('undamped',)


@dataclass(frozen=True)
class Statement:
    """A finding of the paper and the rule that checks it on our results."""

    text: str
    check: Callable[[dict], tuple[bool | None, str]]


@dataclass(frozen=True)
class Figure:
    number: str
    title: str
    base: Case
    laws: tuple[str, ...]
    parameter: str | None = None      # swept parameter (bifurcation figures)
    values: tuple[float, float, float] | None = None  # start, stop, step
    statements: tuple[Statement, ...] = ()
    needs: tuple[str, ...] = ()       # other results the checks compare with ("8b/paper")


@dataclass
class CaseRun:
    """What a single-case figure computes."""

    section: object
    classification: object
    lyapunov: LyapunovResult
    max_theta_norm: float
    net_slide_min: float
    net_slide_final: float
    overturned: bool
    spectral_flatness: float
    members: list[CaseRun] = field(default_factory=list)  # the ensemble, this run first
    transient: Transient | None = None  # before the final state (None: it never settles)
    net_slide_max: float = math.nan     # [R] the largest net slide along the run

    @property
    def label(self) -> str:
        """The response type, prefixed by a chaotic transient when one came first."""
        return transient_label(self.classification, self.transient)


@dataclass
class Outcome:
    figure: Figure
    law: str
    result: SweepResult | CaseRun
    png: pathlib.Path
    checks: list[tuple[str, bool | None, str]] = field(default_factory=list)
    doubled_checks: list[tuple[str, bool | None, str]] = field(default_factory=list)
    transient_checks: list[tuple[str, bool | None, str]] = field(default_factory=list)
    #                   ^ a sweep's verdicts after its transient alone, before convergence


# --- rules used by the statements -------------------------------------------------------
def _values(res: SweepResult) -> np.ndarray:
    return next(iter(res.axes.values()))


def _first(res: SweepResult, mask: np.ndarray) -> float:
    v = _values(res)[mask]
    return float(v[0]) if v.size else math.nan


def _modes(res: SweepResult) -> str:
    labels = res.labels()
    kinds, counts = np.unique(labels, return_counts=True)
    return ', '.join(f'{k} x{n}' for k, n in zip(kinds, counts))


def _only_periodic(ctx):
    res = ctx['self']
    kinds = set(res.kind) - {'rest'}
    ok = kinds <= {PERIODIC}
    return ok, f'response types found: {_modes(res)}'


def _no_periodic(ctx):
    res = ctx['self']
    n = int(np.count_nonzero(res.kind == PERIODIC))
    return n == 0, f'{n} of {res.kind.size} points periodic; {_modes(res)}'


def _modes_include(*periods):
    """The paper's (1, m) modes are m-subharmonics: match on the period m only (our label's
    first number counts rocking cycles per response period, see poincare.py)."""
    def check(ctx):
        res = ctx['self']
        found = sorted({int(m) for k, m in zip(res.kind, res.m) if k == PERIODIC})
        missing = [m for m in periods if m not in found]
        return not missing, (f'periods found (in excitation periods): {found}'
                             + (f'; missing {missing}' if missing else ''))
    return check


def _standing_amplitude(theta_norm: np.ndarray) -> tuple[float, str]:
    """The largest ``|Theta|`` over the Poincare samples of the points that stand (samples
    after an overturn are NaN), and its text. Where every sample is gone, every point
    overturned: the amplitude is the overturning angle's, 1 ("all overturn"). NaN for no
    points at all."""
    a = np.abs(np.asarray(theta_norm, dtype=float))
    if a.size == 0:
        return math.nan, 'nan'
    standing = a[np.isfinite(a)]
    if standing.size == 0:
        return 1.0, 'all overturn'
    return float(standing.max()), f'{standing.max():.3f}'


def _small_below(limit_value, amplitude):
    def check(ctx):
        res = ctx['self']
        amp, text = _standing_amplitude(res.theta_norm[_values(res) < limit_value])
        return amp < amplitude, f'max |Theta| at the Poincare samples below {limit_value}: ' \
                                f'{text}'
    return check


def _overturn_summary(res: SweepResult) -> str:
    v = _values(res)
    if not res.overturned.any():
        return 'no overturning in the range'
    return (f'overturns at {int(res.overturned.sum())} of {v.size} points, first at '
            f'{v[res.overturned][0]:g}')


def _overturns_above(threshold):
    def check(ctx):
        res = ctx['self']
        v = _values(res)
        sel = v >= threshold - 1e-9
        frac = float(res.overturned[sel].mean()) if sel.any() else math.nan
        return frac == 1.0, f'overturned fraction for >= {threshold}: {frac:.2f}; ' + \
            _overturn_summary(res)
    return check


def _overturns_somewhere(expected):
    def check(ctx):
        res = ctx['self']
        got = bool(res.overturned.any())
        return got == expected, _overturn_summary(res)
    return check


def _grows_with_parameter(ctx):
    res = ctx['self']
    v = _values(res)
    mid = 0.5 * (v[0] + v[-1])
    lo, hi = v < mid, v >= mid
    (a_lo, t_lo), (a_hi, t_hi) = (_standing_amplitude(res.theta_norm[s]) for s in (lo, hi))
    ok = bool(a_hi > a_lo and res.overturned[hi].mean() >= res.overturned[lo].mean())
    return ok, (f'max |Theta| {t_lo} below {mid:g}, {t_hi} above; '
                f'overturned fraction {res.overturned[lo].mean():.2f} / '
                f'{res.overturned[hi].mean():.2f}; ' + _overturn_summary(res))


def _first_change(expected, tolerance):
    """Where the (1,1) response first changes (the 'initiation of bifurcation')."""
    def check(ctx):
        res = ctx['self']
        lab = res.labels()
        first = _first(res, (lab != 'periodic (1,1)') & (lab != 'rest'))
        return abs(first - expected) <= tolerance, f'first departure from (1,1) at {first:g}'
    return check


def _first_chaotic(expected, tolerance):
    """Where the sweep first turns chaotic, by the exponent (needs a sweep with exponents;
    an aperiodic point without one is not taken for chaos)."""
    def check(ctx):
        res = ctx['self']
        if not res.lengths.n_lyapunov:
            return None, 'needs a sweep with exponents'
        first = _first(res, res.kind == CHAOTIC)
        return abs(first - expected) <= tolerance, f'first chaotic point at {first:g}'
    return check


MIN_STAGE_POINTS = 2  # grid points in a row that make a stage of a route to chaos


def _has_mode_sequence(ctx):
    """(1,1) -> period 2 -> quasi-periodic -> chaotic, in that order as the parameter grows
    (quasi-periodic and chaotic told apart by the exponent). Each stage is a window of at
    least MIN_STAGE_POINTS grid points in a row: the paper describes regions, and one point
    of a class between others is what a narrow window or a point caught in a long transient
    looks like, not a stage of the route."""
    res = ctx['self']
    v = _values(res)
    period = np.where(res.kind == PERIODIC, res.m, 0)
    runs = []  # (first value, label, period, points in a row)
    for x, label, m in zip(v, res.labels(), period):
        if runs and runs[-1][1] == label:
            runs[-1][3] += 1
        else:
            runs.append([x, label, m, 1])
    stages = [r for r in runs if r[3] >= MIN_STAGE_POINTS]
    ok = False
    if stages and stages[0][2] == 1:
        wanted = [lambda r: r[2] == 2, lambda r: r[1] == QUASI_PERIODIC,
                  lambda r: r[1] == CHAOTIC]
        for r in stages[1:]:
            if wanted and wanted[0](r):
                wanted.pop(0)
        ok = not wanted
    text = ' -> '.join(f'{label} ({x:g}{"" if n == 1 else f", {n} points"})'
                       for x, label, _, n in runs[:8])
    return ok, (f'sequence: {text}' + (' ...' if len(runs) > 8 else '')
                + f'; stages of >= {MIN_STAGE_POINTS} points: '
                + (' -> '.join(r[1] for r in stages[:8]) or 'none'))


def _chaotic_somewhere(ctx):
    """At least two chaotic points, by the exponent (an aperiodic point is not enough)."""
    res = ctx['self']
    if not res.lengths.n_lyapunov:
        return None, 'needs a sweep with exponents'
    n = int(np.count_nonzero(res.kind == CHAOTIC))
    return n >= 2, f'{n} chaotic points; {_modes(res)}'


def _no_period_in(period, lo, hi, without_sliding=None):
    """No period-``period`` point in [lo, hi]; with ``without_sliding`` (the key of the same
    sweep without sliding) that sweep must have one there too, or "sliding suppresses it"
    would pass where there is nothing to suppress."""
    def hits_in(res):
        v = _values(res)
        sel = (v >= lo) & (v <= hi)
        return sum(1 for k, m in zip(res.kind[sel], res.m[sel]) if k == PERIODIC and m == period)

    def check(ctx):
        n = hits_in(ctx['self'])
        text = f'period-{period} points in [{lo}, {hi}]: {n}'
        if without_sliding is None:
            return n == 0, text
        other = ctx.get(without_sliding)
        if other is None:
            return None, f'needs {without_sliding}'
        n_free = hits_in(other)
        return n == 0 and n_free > 0, f'{text}; without sliding ({without_sliding}): {n_free}'
    return check


def _smaller_than(other_key, factor=1.0):
    def check(ctx):
        res, other = ctx['self'], ctx.get(other_key)
        if other is None:
            return None, f'needs {other_key}'
        a = _standing_amplitude(res.theta_norm)[0] if isinstance(res, SweepResult) else \
            res.max_theta_norm
        b = _standing_amplitude(other.theta_norm)[0] if isinstance(other, SweepResult) \
            else other.max_theta_norm
        return a < factor * b, f'max |Theta| {a:.3f} here vs {b:.3f} in {other_key}'
    return check


# Exponents are compared per unit tau, everywhere; per period and per second are printed
# beside. Chaos needs the exponent's 2-sigma lower bound above CHAOS_PER_TAU.
CHAOS_PER_TAU = 0.01
MIN_ONE_WAY_SLIDE = 0.1  # [R] a net slide below this is not "sliding one way"


def _exponent_text(lyap: LyapunovResult, period: float, p: float) -> str:
    return (f'lambda_1 = {lyap.per_time:.3f} +- {2.0 * lyap.stderr:.3f} per unit tau '
            f'({lyap.per_time * period:.3f} per period, {lyap.per_time * p:.3f} per s)')


def _chaotic(ctx):
    r = ctx['self']
    lyap = r.lyapunov
    lower = lyap.per_time - 2.0 * lyap.stderr
    ok = (r.classification.kind != PERIODIC and not r.overturned and math.isfinite(lower)
          and lower > CHAOS_PER_TAU)
    return ok, (f'{r.label}; '
                f'{_exponent_text(lyap, ctx["period"], ctx.get("p", math.nan))}')


def _overturns(ctx):
    r = ctx['self']
    return r.overturned, (r.label if r.overturned else f'no overturning; {r.label}')


def _measured_exponent(r, period: float) -> tuple[LyapunovResult, str]:
    """The exponent the paper could have measured on ``r``: the steady one, or for a block
    that overturns the one over the motion before the overturn (the transient's, from
    tau = 0), with where it was taken."""
    tr = r.transient
    if r.overturned and tr is not None and math.isfinite(tr.lyapunov_per_tau):
        return (LyapunovResult(tr.lyapunov_per_tau, tr.lyapunov_per_tau * period, tr.stderr,
                               np.array([]), np.array([]), 0, False),
                f' over the {tr.tau:.0f} tau before the overturn')
    return r.lyapunov, ''


def _lyapunov_is(value):
    """The paper's exponent, taken per unit tau (its unit is not stated; one unit for
    every figure, never whichever fits). A block that overturns has no steady exponent:
    the paper's can only have been measured on the motion before the overturn, so that
    is what ours is then.

    Over an ensemble the exponent is not judged member by member: each member's is one
    finite-time estimate of the same quantity, and so is the paper's. The paper's value is
    reproduced when it lies within twice the spread of the members' estimates (their
    standard deviation, or their own uncertainty where larger) of the members' mean, or
    within 10 % of it; when that spread is wider than the value itself the ensemble does
    not pin the exponent down and the verdict is n/a."""
    def check(ctx):
        lyap, where = _measured_exponent(ctx['self'], ctx['period'])
        lt, err = lyap.per_time, lyap.stderr if math.isfinite(lyap.stderr) else 0.0
        if not math.isfinite(lt):
            return False, 'not defined: the block overturns before it can be measured'
        ok = abs(lt - value) <= max(2.0 * err, 0.1 * value)
        return ok, (f'ours {_exponent_text(lyap, ctx["period"], ctx.get("p", math.nan))}'
                    f'{where} (paper: {value}, taken per unit tau)')

    def over_ensemble(ctx, members):
        _, text = check(ctx)
        measured = [_measured_exponent(m, ctx['period'])[0] for m in members]
        lam = np.array([m.per_time for m in measured if math.isfinite(m.per_time)])
        if lam.size < 2:  # no spread to judge against: member by member
            return _share_of(check, ctx, members)
        errs = [m.stderr for m in measured if math.isfinite(m.per_time)]
        errs = [e for e in errs if math.isfinite(e)]
        mean, sd = float(lam.mean()), float(lam.std(ddof=1))
        width = 2.0 * max(sd, float(np.median(errs)) if errs else 0.0)
        head = (f'{lam.size} of {len(members)} members measured, lambda_1 mean {mean:.3f} '
                f'+- {width:.3f} (twice the spread) per unit tau '
                f'({mean * ctx["period"]:.3f} per period)')
        if width > abs(value):
            return None, f'{head}: too wide to test {value}; this case: {text}'
        return abs(mean - value) <= max(width, 0.1 * abs(value)), f'{head}; this case: {text}'

    check.over_ensemble = over_ensemble
    return check


def _period_is(m):
    def check(ctx):
        r = ctx['self']
        c = r.classification
        return (c.kind == PERIODIC and c.m == m), c.label
    return check


def _amplitude_about(value, rel):
    def check(ctx):
        r = ctx['self']
        if not r.section.theta_norm.size:
            return False, 'no Poincare samples: overturned before they start'
        a = float(np.max(np.abs(r.section.theta_norm)))
        return abs(a - value) <= rel * value, f'max |Theta| at the Poincare samples {a:.3f}'
    return check


def slid_one_way(final: float, least: float, most: float, positive: bool) -> bool:
    """A net slide (in R) of at least ``MIN_ONE_WAY_SLIDE`` that never went back by more
    than 2 % of it: ``least``/``most`` are the smallest and largest net slide along the run;
    ``positive``: only in the +x direction ("sliding always positive"), else either way."""
    if final >= MIN_ONE_WAY_SLIDE:
        return least > -0.02 * final
    return not positive and final <= -MIN_ONE_WAY_SLIDE and most < 0.02 * -final


def _slides_one_way_rule(positive: bool):
    def check(ctx):
        r = ctx['self']
        ok = slid_one_way(r.net_slide_final, r.net_slide_min, r.net_slide_max, positive)
        return ok, (f'net slide u/R: final {r.net_slide_final:.3f} (at least '
                    f'{MIN_ONE_WAY_SLIDE} needed{", positive" if positive else ", either way"}'
                    f'), least {r.net_slide_min:.4f}, most {r.net_slide_max:.4f}')
    return check


_slides_one_way = _slides_one_way_rule(positive=True)
_slides_either_way = _slides_one_way_rule(positive=False)


def _no_slide_period(key, m):
    def check(ctx):
        other = ctx.get(key)
        if other is None:
            return None, f'needs {key}'
        c = other.classification
        return (c.kind == PERIODIC and c.m == m), f'without sliding: {c.label}'
    return check


def _r(start, stop, step):
    return (start, stop, step)


FIGURES: tuple[Figure, ...] = (
    Figure('2', 'undamped, horizontal only', Case(Omega=15.708), LAWS_UNDAMPED, 'A_h',
           _r(1.0, 10.0, 0.05), (
               Statement('no stable periodic response; only quasi-periodic, chaotic and '
                         'overturning', _no_periodic),
               Statement('for A_h below about 3.8 the response amplitude is below 0.1',
                         _small_below(3.8, 0.1)),
               Statement('the maximum amplitude grows with A_h and overturning becomes more '
                         'likely (likely beyond A_h = 10)', _grows_with_parameter),
           )),
    Figure('3', 'undamped chaotic, horizontal only', Case(A_h=3.958, Omega=15.708),
           LAWS_UNDAMPED, statements=(
               Statement('chaotic response', _chaotic),
               Statement('rocking amplitude restricted to around 0.1', _amplitude_about(
                   0.1, 0.5)),
           )),
    Figure('4', 'undamped overturning twin of Fig. 3', Case(A_h=3.957, Omega=15.708),
           LAWS_UNDAMPED, statements=(
               Statement('overturns (A_h 3.957, Fig. 3\'s 3.958: "a unit difference in the '
                         'fifth significant figure")', _overturns),
           )),
    Figure('5', 'undamped, vertical excitation added (caption: Omega 15.807, read as the '
           'text\'s 15.708)', Case(A_h=3.0, Omega=15.708),
           LAWS_UNDAMPED, 'A_v', _r(0.0, 3.0, 0.02), (
               Statement('A_v = 2 or higher overturns in all cases', _overturns_above(2.0)),
           )),
    Figure('6', 'undamped, stable chaotic, horizontal + vertical',
           Case(A_h=2.0, A_v=0.15, Omega=15.708), LAWS_UNDAMPED, statements=(
               Statement('stable chaotic response (strange attractor)', _chaotic),
               Statement('largest Lyapunov exponent 1.1', _lyapunov_is(1.1)),
           )),
    Figure('7', 'undamped, overturning, horizontal + vertical',
           Case(A_h=2.0, A_v=0.35, Omega=15.708), LAWS_UNDAMPED, statements=(
               Statement('diverges, leading to overturning', _overturns),
               Statement('largest Lyapunov exponent 0.31', _lyapunov_is(0.31)),
           )),
    Figure('8a', 'damped, horizontal only, Omega = 15.708', Case(Omega=15.708), LAWS_DAMPED,
           'A_h', _r(1.0, 10.0, 0.05), (
               Statement('periodic responses only (harmonic, 1/3 and 1/4 subharmonics)',
                         _only_periodic),
               Statement('(1,1), (1,3) and (1,4) modes occur', _modes_include(1, 3, 4)),
           )),
    Figure('8b', 'damped, horizontal only, Omega = 10', Case(Omega=10.0), LAWS_DAMPED, 'A_h',
           _r(1.0, 10.0, 0.05), (
               Statement('periodic responses only', _only_periodic),
               Statement('(1,1), (1,3) and (1,4) modes occur', _modes_include(1, 3, 4)),
           )),
    Figure('9a', 'damped, A_h = 3, vertical swept, Omega = 15.708', Case(Omega=15.708),
           LAWS_DAMPED, 'A_v', _r(0.0, 3.0, 0.02), (
               Statement('(1,1) -> (1,2) -> quasi-periodic -> chaotic as A_v grows',
                         _has_mode_sequence),
               Statement('no overturning at Omega = 15.708', _overturns_somewhere(False)),
           )),
    Figure('9b', 'damped, A_h = 3, vertical swept, Omega = 10', Case(Omega=10.0), LAWS_DAMPED,
           'A_v', _r(0.0, 3.0, 0.02), (
               Statement('(1,1) -> (1,2) -> quasi-periodic -> chaotic as A_v grows',
                         _has_mode_sequence),
               Statement('overturning occurs at Omega = 10', _overturns_somewhere(True)),
               Statement('bifurcation starts at A_v = 1.7', _first_change(1.7, 0.05)),
               Statement('1/2 subharmonic turns chaotic at A_v about 2.3',
                         _first_chaotic(2.3, 0.1)),
           )),
    Figure('10', 'damped chaotic, horizontal + vertical, no sliding',
           Case(A_h=3.0, A_v=2.5, Omega=10.0), LAWS_DAMPED, statements=(
               Statement('chaotic response', _chaotic),
               Statement('largest Lyapunov exponent 1.04', _lyapunov_is(1.04)),
           )),
    Figure('11', 'sliding, horizontal only, Omega = 10', Case(Omega=10.0, **SLIDING),
           LAWS_DAMPED, 'A_h', _r(1.0, 10.0, 0.05), (
               Statement('chaotic for several A_h once sliding is allowed',
                         _chaotic_somewhere),
               Statement('between A_h 3.5 and 7.7 no (1,3) mode (sliding suppresses it)',
                         _no_period_in(3, 3.5, 7.7, without_sliding='8b')),
           ), needs=('8b',)),
    Figure('12', 'sliding, A_h = 5.2, Omega = 10', Case(A_h=5.2, Omega=10.0, **SLIDING),
           LAWS_DAMPED, statements=(
               Statement('chaotic with sliding', _chaotic),
               Statement('without sliding the same case is a 1/3 subharmonic (1,3)',
                         _no_slide_period('12-no-sliding', 3)),
           ), needs=('12-no-sliding',)),
    Figure('13', 'sliding, mu_s = 0.4, mu_k = 0.35, A_h = 5.2',
           Case(A_h=5.2, Omega=10.0, mu_s=0.4, mu_k=0.35), LAWS_DAMPED, statements=(
               Statement('a 1/3 subharmonic (1,3) with these friction coefficients',
                         _period_is(3)),
           )),
    Figure('14', 'sliding, A_h = 3, vertical swept, Omega = 10', Case(Omega=10.0, **SLIDING),
           LAWS_DAMPED, 'A_v', _r(0.0, 3.0, 0.02), (
               Statement('bifurcation starts at A_v = 1.7 (as without sliding)',
                         _first_change(1.7, 0.05)),
               Statement('the 1/2 -> chaotic transition starts near A_v = 2.0',
                         _first_chaotic(2.0, 0.1)),
               Statement('no overturning', _overturns_somewhere(False)),
               Statement('smaller amplitudes than without sliding (Fig. 9b)',
                         _smaller_than('9b')),
           ), needs=('9b',)),
    Figure('15', 'sliding, A_h = 3, A_v = 2.0, Omega = 10',
           Case(A_h=3.0, A_v=2.0, Omega=10.0, **SLIDING), LAWS_DAMPED, statements=(
               Statement('chaotic (a 1/2 subharmonic without sliding)', _chaotic),
               Statement('sliding always positive (one direction)', _slides_one_way),
           )),
    Figure('16', 'sliding, A_h = 3, A_v = 2.5, Omega = 10 (Fig. 10 with sliding)',
           Case(A_h=3.0, A_v=2.5, Omega=10.0, **SLIDING), LAWS_DAMPED, statements=(
               Statement('chaotic response', _chaotic),
               Statement('largest Lyapunov exponent 1.76 (up from 1.04 without sliding)',
                         _lyapunov_is(1.76)),
               Statement('sliding occurs in one direction only', _slides_either_way),
               Statement('rocking amplitude reduced significantly compared with Fig. 10',
                         _smaller_than('10', 0.8)),
           ), needs=('10',)),
)
HELPERS = {'12-no-sliding': Figure('12-no-sliding', 'Fig. 12 without sliding',
                                   Case(A_h=5.2, Omega=10.0), LAWS_DAMPED)}


@dataclass(frozen=True)
class Settings:
    """Run lengths: bifurcation points, single cases (the PSD window is the paper's)."""

    # damped sweeps: an exponent wherever it decides the class (not at a periodic orbit
    # reached to 1e-5), and the classes after twice the transient too (convergence)
    sweep: RunLengths = RunLengths(600, 100, 200, doubled=True, exponent_everywhere=False)
    # undamped ones: judged at this horizon, with no doubled transient. With e = 1 there is
    # no attractor to converge to, so a verdict that changes when the run doubles is a
    # statement about the horizon, not a transient too short; analysis/horizon.py judges
    # those findings at four run lengths instead (issue #16, item 5)
    sweep_undamped: RunLengths = RunLengths(300, 100, 200, exponent_everywhere=False)
    step_scale: int = 1          # take every n-th swept value (1: the paper's resolution)
    tau_end: float = 7096.0
    psd_start: float = 3000.0
    lyapunov_periods: int = 3000
    workers: int | None = None
    members: int = 12            # ensemble of a case or of a sweep's points in chaotic
    #                              windows: A_h + k * member_shift, k < members
    member_shift: float = 1e-6   # [psi g] a round-off-scale change of the amplitude
    member_start: int = 0        # first k: another start is another set of realizations
    extend_borderline: bool = True  # a verdict on a share near a line: members x 2

    def __post_init__(self) -> None:
        check_ensemble(self.members, self.member_shift, self.member_start)
        for name in ('step_scale', 'lyapunov_periods'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f'{name} must be an integer >= 1 (got {value!r})')

    def lengths_for(self, law: str) -> RunLengths:
        """The sweep run lengths for an impact law (undamped or damped)."""
        return self.sweep_undamped if law in LAWS_UNDAMPED else self.sweep


def case_run(case: Case, settings: Settings, record_every: int = 1):
    """One member: the run and everything the rules read from it (see ``run_case``)."""
    # one trajectory feeds everything: the history, its spectrum, the section and the
    # overturn are this run; the exponent's reference is this run too, bit for bit
    # (lyapunov._Pair steps like the run), so only its perturbation is a second trajectory
    res = run(case, settings.tau_end + 1e-6, record_every=record_every)
    t_over = overturn_tau(res)
    # an overturned block's series ends there: take the spectrum of what came before
    end = min(settings.tau_end, float(res.tau[-1]), t_over if res.overturned else math.inf)
    start = settings.psd_start if end == settings.tau_end else max(
        0.0, end - (settings.tau_end - settings.psd_start))
    spec = response_psd(res, case.Omega, start, end)
    T = case.period_tau
    n_tr = int(settings.psd_start / T)
    sec = section_of(res, case, n_tr, max(int((settings.tau_end - settings.psd_start) / T), 1))
    lyap = rocking_lyapunov(case, settings.lyapunov_periods, n_transient=n_tr)
    cls = classify(sec, lyap.per_time if not sec.overturned else None,
                   lyapunov_stderr=lyap.stderr if math.isfinite(lyap.stderr) else 0.0)
    transient = transient_of(res, case, cls)
    net = (res.u - res.u[0]) / res.block.R
    return res, spec, CaseRun(
        section=sec, classification=cls, lyapunov=lyap,
        max_theta_norm=float(np.max(np.abs(sec.theta_norm))) if sec.theta_norm.size
        else math.nan, net_slide_min=float(net.min()), net_slide_final=float(net[-1]),
        overturned=res.overturned, spectral_flatness=spec.spectral_flatness(),
        transient=transient, net_slide_max=float(net.max()))


def _member(args: tuple) -> CaseRun:
    case, settings = args
    # the history at every 10th step is enough for the slide's minimum; the trajectory is
    # the same whatever is recorded
    return case_run(case, settings, record_every=10)[2]


def members_of(case: Case, settings: Settings) -> list[Case]:
    """The ensemble of a single case: ``A_h + k * member_shift`` for ``member_start <= k
    < member_start + members`` (by default the case itself first): realizations as close
    as round-off, which a chaotic case tells apart within tens of periods."""
    start = settings.member_start
    return [realization(case, k, settings.member_shift)
            for k in range(start, start + max(1, settings.members))]


def _run_members(cases: list[Case], settings: Settings) -> list[CaseRun]:
    """``_member`` of each case, on ``settings.workers`` processes."""
    if not cases:
        return []
    import concurrent.futures as cf
    import os
    workers = min(len(cases), settings.workers or os.cpu_count() or 1)
    if workers == 1:
        return [_member((m, settings)) for m in cases]
    with cf.ProcessPoolExecutor(workers) as pool:
        return list(pool.map(_member, [(m, settings) for m in cases]))


def run_case(fig: Figure, law: str, settings: Settings, out: pathlib.Path) -> Outcome:
    case = fig.base.with_(rocking_impact=law)
    # the members first, from a small parent: forked workers carry its whole memory
    first, *others = members_of(case, settings)
    rest = _run_members(others, settings)
    res, spec, run_ = case_run(first, settings)
    run_.members = [run_] + rest
    T = case.period_tau
    png = plots.case_figure(res, spec, run_.section, run_.lyapunov,
                            out / f'fig{fig.number}_{law}.png',
                            title=f'Fig. {fig.number} ({law} impact law): {fig.title}; '
                                  f'{run_.label}', period=T,
                            slide=math.isfinite(case.mu_s))
    return Outcome(fig, law, run_, png)


SHARE_YES = 0.75  # a finding holds when at least this share of the members satisfies it ...
SHARE_NO = 0.25   # ... fails at most this share; in between the ensemble is split


def judge(rule: Callable[[dict], tuple[bool | None, str]], ctx: dict
          ) -> tuple[bool | None, str]:
    """A rule's verdict. On a single case with an ensemble it is judged on every member:
    yes when at least SHARE_YES of them satisfy it, no when at most SHARE_NO, else split
    (None); the text says the share and what the case itself (the first member) shows. A
    rule that estimates one quantity from all the members (``rule.over_ensemble``) judges
    them together instead."""
    members = getattr(ctx['self'], 'members', None)
    if not members or len(members) < 2:
        return rule(ctx)
    if hasattr(rule, 'over_ensemble'):
        return rule.over_ensemble(ctx, members)
    ensembled = getattr(ctx['self'], 'ensembled', None)
    if ensembled is not None and not np.any(ensembled):
        ok, text = rule(ctx)  # a share of n identical sweeps would read as n confirmations
        return ok, f'one realization (no point in a chaotic window: every member is this ' \
                   f'sweep); {text}'
    return _share_of(rule, ctx, members)


def borderline(share: Share) -> bool:
    """A share within one binomial standard error (taken at the line) of SHARE_YES or
    SHARE_NO: an ensemble of its size could fall on either side of the line for the same
    physics, so the finding is judged again on more members (``extend_borderline``)."""
    if not share:
        return False
    k, n = share
    return any(abs(k / n - line) < math.sqrt(line * (1.0 - line) / n)
               for line in (SHARE_YES, SHARE_NO))


def has_borderline(o: Outcome) -> bool:
    """Whether any of an outcome's verdicts, in any window, rests on a borderline share."""
    return any(borderline(leading_share(text)) for checks in
               (o.checks, o.transient_checks, o.doubled_checks) for _, _, text in checks)


def extend_outcome(o: Outcome, settings: Settings) -> None:
    """Add ``settings.members`` realizations to an outcome's ensemble, the next ones of its
    set (``k`` from ``member_start`` + the members it has)."""
    res = o.result
    if isinstance(res, SweepResult):
        extend_members(res, settings.members, workers=settings.workers)
        return
    case = o.figure.base.with_(rocking_impact=o.law)
    more = replace(settings, member_start=settings.member_start + len(res.members))
    res.members = list(res.members) + _run_members(members_of(case, more), more)


def _share_of(rule: Callable[[dict], tuple[bool | None, str]], ctx: dict, members: list
              ) -> tuple[bool | None, str]:
    verdicts = [rule({**ctx, 'self': m})[0] for m in members]
    _, text = rule(ctx)
    judged = [v for v in verdicts if v is not None]
    if not judged:
        return None, text
    share = sum(judged) / len(judged)
    ok = True if share >= SHARE_YES else False if share <= SHARE_NO else None
    split = '' if ok is not None else ', split'
    return ok, f'{sum(judged)} of {len(judged)} members{split}; this case: {text}'


def ensemble_summary(r: CaseRun) -> str:
    """What the members did: overturns, response types, the exponent's spread per tau."""
    members = r.members or [r]
    n = len(members)
    over = sum(m.overturned for m in members)
    kinds: dict[str, int] = {}
    lengths = []
    for m in members:
        chaotic_first = m.transient is not None and m.transient.chaotic
        key = f'chaotic transient, then {m.classification.label}' if chaotic_first else \
            m.classification.label
        kinds[key] = kinds.get(key, 0) + 1
        if chaotic_first:
            lengths.append(m.transient.tau)
    lam = np.array([m.lyapunov.per_time for m in members if not m.overturned])
    lam = lam[np.isfinite(lam)]
    spread = (f'lambda_1 per unit tau median {np.median(lam):.3f}, range {lam.min():.3f} to '
              f'{lam.max():.3f}' if lam.size else 'no steady exponent (all overturn)')
    before = np.array([m.transient.lyapunov_per_tau for m in members
                       if m.overturned and m.transient is not None])
    before = before[np.isfinite(before)]
    if before.size:
        spread += (f'; before the overturn median {np.median(before):.3f}, range '
                   f'{before.min():.3f} to {before.max():.3f}')
    transients = (f'; chaotic transients of {min(lengths):.0f} to {max(lengths):.0f} tau'
                  if lengths else '')
    return (f'{n} members: overturn in {over} of {n}; ' +
            ', '.join(f'{k} x{v}' for k, v in sorted(kinds.items())) + transients +
            f'; {spread}')


def sweep_summary(res: SweepResult) -> str:
    """A sweep's chaotic windows: where ensembles ran and where their members disagree,
    the chaotic transients, and the points that change class when the transient doubles."""
    v = _values(res)
    parts = []
    if res.ensembled is not None and len(res.members) > 1:
        idx = np.flatnonzero(res.ensembled)
        labels = np.array([m.labels() for m in res.members])  # members x points
        split = [i for i in idx if len(set(labels[:, i])) > 1]
        text = (f'ensembles of {len(res.members)} at {idx.size} of {v.size} points; the '
                f'members disagree on the response type at {len(split)}')
        if split:
            i = split[0]
            kinds, counts = np.unique(labels[:, i], return_counts=True)
            text += f' (e.g. {v[i]:g}: ' + ', '.join(
                f'{k} x{c}' for k, c in sorted(zip(kinds, counts), key=lambda x: -x[1])) + ')'
        parts.append(text)
    chaotic = np.flatnonzero(res.transient_chaotic)
    if chaotic.size:
        j = chaotic[np.argmax(res.transient_periods[chaotic])]
        parts.append(f'a chaotic transient before the final state at {chaotic.size} points '
                     f'(longest {res.transient_periods[j] * res.base.period_tau:.0f} tau, at '
                     f'{v[j]:g})')
    else:
        parts.append('no chaotic transients')
    if res.doubled is not None:
        changed = np.flatnonzero(res.labels() != res.doubled.labels())
        parts.append(f'with the transient doubled {changed.size} points change class' + (
            ' (' + ', '.join(f'{v[i]:g}: {a} -> {b}' for i, a, b in zip(
                changed[:3], res.labels()[changed[:3]], res.doubled.labels()[changed[:3]]))
            + (' ...' if changed.size > 3 else '') + ')' if changed.size else ''))
    return '; '.join(parts)


def run_sweep(fig: Figure, law: str, settings: Settings, out: pathlib.Path,
              on_progress=None) -> Outcome:
    start, stop, step = fig.values
    values = np.round(np.arange(start, stop + 1e-9, step * settings.step_scale), 10)
    res = bifurcation(fig.base.with_(rocking_impact=law), fig.parameter, values,
                      settings.lengths_for(law), workers=settings.workers,
                      on_progress=on_progress,
                      members=settings.members, member_shift=settings.member_shift,
                      member_start=settings.member_start)
    res.save(out / f'fig{fig.number}_{law}.npz')
    png = plots.bifurcation(res, out / f'fig{fig.number}_{law}.png',
                            title=f'Fig. {fig.number} ({law} impact law): {fig.title}')
    return Outcome(fig, law, res, png)


def _judge_outcome(o: Outcome, outcomes: dict[tuple[str, str], Outcome],
                   settings: Settings) -> None:
    """Every finding of an outcome, against the results it needs (``o.figure.needs``, same
    law); a sweep's after its transient and after twice it."""
    ctx = {'self': o.result, 'period': o.figure.base.period_tau,
           'p': o.figure.base.block().p}
    for need in o.figure.needs:
        other = outcomes.get((need, o.law))
        if other is not None:
            ctx[need] = other.result
    o.checks = [(s.text, *judge(s.check, ctx)) for s in o.figure.statements]
    if isinstance(o.result, SweepResult) and o.result.doubled is not None:
        dctx = {**ctx, 'self': o.result.doubled}
        for need in o.figure.needs:
            other = ctx.get(need)
            if other is not None:
                dctx[need] = getattr(other, 'doubled', None) or other
        o.doubled_checks = [(s.text, *judge(s.check, dctx)) for s in o.figure.statements]
        o.transient_checks = o.checks
        o.checks = [_converged(c, d, settings.lengths_for(o.law).n_transient)
                    for c, d in zip(o.checks, o.doubled_checks)]


def _converged(check: tuple, doubled: tuple, n_transient: int) -> tuple:
    """A sweep finding's verdict: its own when twice the transient gives the same, else
    none (not converged), with both."""
    text, ok, measured = check
    ok2 = doubled[1]
    if ok == ok2:
        return check
    return (text, None, f'not converged: {_fmt(ok)} after {n_transient} periods ({measured}), '
                        f'{_fmt(ok2)} after {2 * n_transient} ({doubled[2]})')


def _fmt(ok: bool | None) -> str:
    return {True: 'yes', False: 'no', None: 'n/a'}[ok]


def leading_share(text: str) -> Share:
    """The share a verdict's text starts with ("k of n members ..."), None if none."""
    import re
    m = re.match(r'(\d+) of (\d+) members', text)
    return (int(m.group(1)), int(m.group(2))) if m else None
