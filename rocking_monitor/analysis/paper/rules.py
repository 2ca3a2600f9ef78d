"""The rules that check each of the paper's findings on our results: each takes the
results (``ctx['self']``, and those of the figures it needs) and returns its verdict and what
it measured."""

from __future__ import annotations

import math

import numpy as np

from rocking_monitor.analysis.lyapunov import LyapunovResult
from rocking_monitor.analysis.paper.shares import share_of
from rocking_monitor.analysis.poincare import (
    CHAOTIC,
    PERIODIC,
    QUASI_PERIODIC,
)
from rocking_monitor.analysis.sweep import (
    SweepResult,
)

# Exponents are compared per unit tau, everywhere; per period and per second are printed
# beside. Chaos needs the exponent's 2-sigma lower bound above CHAOS_PER_TAU.
CHAOS_PER_TAU = 0.01
MIN_ONE_WAY_SLIDE = 0.1  # [R] a net slide below this is not "sliding one way"


def swept_values(res: SweepResult) -> np.ndarray:
    return next(iter(res.axes.values()))


def first_where(res: SweepResult, mask: np.ndarray) -> float:
    v = swept_values(res)[mask]
    return float(v[0]) if v.size else math.nan


def mode_text(res: SweepResult) -> str:
    labels = res.labels()
    kinds, counts = np.unique(labels, return_counts=True)
    return ', '.join(f'{k} x{n}' for k, n in zip(kinds, counts))


def only_periodic(ctx):
    res = ctx['self']
    kinds = set(res.kind) - {'rest'}
    ok = kinds <= {PERIODIC}
    return ok, f'response types found: {mode_text(res)}'


def no_periodic(ctx):
    res = ctx['self']
    n = int(np.count_nonzero(res.kind == PERIODIC))
    return n == 0, f'{n} of {res.kind.size} points periodic; {mode_text(res)}'


def modes_include(*periods):
    """The paper's (1, m) modes are m-subharmonics: match on the period m only (our label's
    first number counts rocking cycles per response period, see poincare.py)."""
    def check(ctx):
        res = ctx['self']
        found = sorted({int(m) for k, m in zip(res.kind, res.m) if k == PERIODIC})
        missing = [m for m in periods if m not in found]
        return not missing, (f'periods found (in excitation periods): {found}'
                             + (f'; missing {missing}' if missing else ''))
    return check


def standing_amplitude(theta_norm: np.ndarray) -> tuple[float, str]:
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


def small_below(limit_value, amplitude):
    def check(ctx):
        res = ctx['self']
        amp, text = standing_amplitude(res.theta_norm[swept_values(res) < limit_value])
        return amp < amplitude, f'max |Theta| at the Poincare samples below {limit_value}: ' \
                                f'{text}'

    def number(ctx):
        res = ctx['self']
        below = res.theta_norm[swept_values(res) < limit_value]
        return f'max |Theta| {standing_amplitude(below)[1]}'
    check.number = number
    check.paper = f'max |Theta| < {amplitude} below {limit_value}'
    return check


def overturn_summary(res: SweepResult) -> str:
    v = swept_values(res)
    if not res.overturned.any():
        return 'no overturning in the range'
    return (f'overturns at {int(res.overturned.sum())} of {v.size} points, first at '
            f'{v[res.overturned][0]:g}')


def overturns_above(threshold):
    def check(ctx):
        res = ctx['self']
        v = swept_values(res)
        sel = v >= threshold - 1e-9
        frac = float(res.overturned[sel].mean()) if sel.any() else math.nan
        return frac == 1.0, f'overturned fraction for >= {threshold}: {frac:.2f}; ' + \
            overturn_summary(res)

    def number(ctx):
        res = ctx['self']
        sel = swept_values(res) >= threshold - 1e-9
        return f'{float(res.overturned[sel].mean()):.2f} overturn' if sel.any() else 'none'
    check.number = number
    check.paper = f'all points from {threshold} overturn'
    return check


def overturns_somewhere(expected):
    def check(ctx):
        res = ctx['self']
        got = bool(res.overturned.any())
        return got == expected, overturn_summary(res)
    return check


def grows_with_parameter(ctx):
    res = ctx['self']
    v = swept_values(res)
    mid = 0.5 * (v[0] + v[-1])
    lo, hi = v < mid, v >= mid
    (a_lo, t_lo), (a_hi, t_hi) = (standing_amplitude(res.theta_norm[s]) for s in (lo, hi))
    ok = bool(a_hi > a_lo and res.overturned[hi].mean() >= res.overturned[lo].mean())
    return ok, (f'max |Theta| {t_lo} below {mid:g}, {t_hi} above; '
                f'overturned fraction {res.overturned[lo].mean():.2f} / '
                f'{res.overturned[hi].mean():.2f}; ' + overturn_summary(res))


def first_change(expected, tolerance):
    """Where the (1,1) response first changes (the 'initiation of bifurcation')."""
    def check(ctx):
        res = ctx['self']
        lab = res.labels()
        first = first_where(res, (lab != 'periodic (1,1)') & (lab != 'rest'))
        return abs(first - expected) <= tolerance, f'first departure from (1,1) at {first:g}'

    def number(ctx):
        lab = ctx['self'].labels()
        return f'{first_where(ctx["self"], (lab != "periodic (1,1)") & (lab != "rest")):g}'
    check.number = number
    check.paper = f'{expected:g}'
    return check


def first_chaotic(expected, tolerance):
    """Where the sweep first turns chaotic, by the exponent (needs a sweep with exponents;
    an aperiodic point without one is not taken for chaos)."""
    def check(ctx):
        res = ctx['self']
        if not res.lengths.n_lyapunov:
            return None, 'needs a sweep with exponents'
        first = first_where(res, res.kind == CHAOTIC)
        return abs(first - expected) <= tolerance, f'first chaotic point at {first:g}'

    def number(ctx):
        return f'{first_where(ctx["self"], ctx["self"].kind == CHAOTIC):g}'
    check.number = number
    check.paper = f'about {expected:g}'
    return check


MIN_STAGE_POINTS = 2  # grid points in a row that make a stage of a route to chaos


def has_mode_sequence(ctx):
    """(1,1) -> period 2 -> quasi-periodic -> chaotic, in that order as the parameter grows
    (quasi-periodic and chaotic told apart by the exponent). Each stage is a window of at
    least MIN_STAGE_POINTS grid points in a row: the paper describes regions, and one point
    of a class between others is what a narrow window or a point caught in a long transient
    looks like, not a stage of the route."""
    res = ctx['self']
    v = swept_values(res)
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


def chaotic_somewhere(ctx):
    """At least two chaotic points, by the exponent (an aperiodic point is not enough)."""
    res = ctx['self']
    if not res.lengths.n_lyapunov:
        return None, 'needs a sweep with exponents'
    n = int(np.count_nonzero(res.kind == CHAOTIC))
    return n >= 2, f'{n} chaotic points; {mode_text(res)}'


def no_period_in(period, lo, hi, without_sliding=None):
    """No period-``period`` point in [lo, hi]; with ``without_sliding`` (the key of the same
    sweep without sliding) that sweep must have one there too, or "sliding suppresses it"
    would pass where there is nothing to suppress."""
    def hits_in(res):
        v = swept_values(res)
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


def smaller_than(other_key, factor=1.0):
    def check(ctx):
        res, other = ctx['self'], ctx.get(other_key)
        if other is None:
            return None, f'needs {other_key}'
        a = standing_amplitude(res.theta_norm)[0] if isinstance(res, SweepResult) else \
            res.max_theta_norm
        b = standing_amplitude(other.theta_norm)[0] if isinstance(other, SweepResult) \
            else other.max_theta_norm
        return a < factor * b, f'max |Theta| {a:.3f} here vs {b:.3f} in {other_key}'
    return check


def exponent_text(lyap: LyapunovResult, period: float, p: float) -> str:
    return (f'lambda_1 = {lyap.per_time:.3f} +- {2.0 * lyap.stderr:.3f} per unit tau '
            f'({lyap.per_time * period:.3f} per period, {lyap.per_time * p:.3f} per s)')


def chaotic(ctx):
    r = ctx['self']
    lyap = r.lyapunov
    lower = lyap.per_time - 2.0 * lyap.stderr
    ok = (r.classification.kind != PERIODIC and not r.overturned and math.isfinite(lower)
          and lower > CHAOS_PER_TAU)
    return ok, (f'{r.label}; '
                f'{exponent_text(lyap, ctx["period"], ctx.get("p", math.nan))}')


def overturns(ctx):
    r = ctx['self']
    return r.overturned, (r.label if r.overturned else f'no overturning; {r.label}')


def measured_exponent(r, period: float) -> tuple[LyapunovResult, str]:
    """The exponent the paper could have measured on ``r``: the steady one, or for a block
    that overturns the one over the motion before the overturn (the transient's, from
    tau = 0), with where it was taken."""
    tr = r.transient
    if r.overturned and tr is not None and math.isfinite(tr.lyapunov_per_tau):
        return (LyapunovResult(tr.lyapunov_per_tau, tr.lyapunov_per_tau * period, tr.stderr,
                               np.array([]), np.array([]), 0, False),
                f' over the {tr.tau:.0f} tau before the overturn')
    return r.lyapunov, ''


def exponent_estimate(ctx: dict, members: list) -> tuple[float, float, int]:
    """The ensemble's estimate of the largest exponent per unit tau: the members' mean, its
    standard error and how many members were measured. Each member's exponent is one
    finite-time estimate of the same quantity; their mean's standard error is their spread
    over sqrt(n) (each member's own error where the spread is smaller: identical members
    add no information)."""
    measured = [measured_exponent(m, ctx['period'])[0] for m in members]
    finite = [m for m in measured if math.isfinite(m.per_time)]
    lam = np.array([m.per_time for m in finite])
    if lam.size == 0:
        return math.nan, math.nan, 0
    errs = [m.stderr for m in finite if math.isfinite(m.stderr)]
    sd = float(lam.std(ddof=1)) if lam.size > 1 else 0.0
    spread = max(sd, float(np.median(errs)) if errs else 0.0)
    return float(lam.mean()), spread / math.sqrt(lam.size), int(lam.size)


def lyapunov_is(value):
    """The paper's exponent, taken per unit tau (its unit is not stated; one unit for
    every figure, never whichever fits). A block that overturns has no steady exponent:
    the paper's can only have been measured on the motion before the overturn, so that
    is what ours is then.

    Over an ensemble the exponent is not judged member by member: each member's is one
    finite-time estimate of the same quantity. Our estimate is the members' mean, and the
    paper's value is reproduced when it lies within twice that mean's own standard error
    (:func:`exponent_estimate`); within the members' spread would pass any value a single
    finite-time run could give. The paper's number has an error of its own that it does not
    state, so a "no" says ours differs from it by more than our uncertainty. When twice the
    standard error is wider than the value itself the ensemble does not pin the exponent
    down and the verdict is n/a."""
    def check(ctx):
        lyap, where = measured_exponent(ctx['self'], ctx['period'])
        lt, err = lyap.per_time, lyap.stderr if math.isfinite(lyap.stderr) else 0.0
        if not math.isfinite(lt):
            return False, 'not defined: the block overturns before it can be measured'
        ok = abs(lt - value) <= 2.0 * err
        return ok, (f'ours {exponent_text(lyap, ctx["period"], ctx.get("p", math.nan))}'
                    f'{where} (paper: {value}, taken per unit tau)')

    def over_ensemble(ctx, members):
        _, text = check(ctx)
        mean, se, n = exponent_estimate(ctx, members)
        if n < 2:  # no spread to judge against: member by member
            return share_of(check, ctx, members)
        head = (f'{n} of {len(members)} members measured, lambda_1 mean {mean:.3f} '
                f'+- {2.0 * se:.3f} (twice its standard error) per unit tau '
                f'({mean * ctx["period"]:.3f} per period)')
        if 2.0 * se > abs(value):
            return None, f'{head}: too wide to test {value}; this case: {text}'
        return abs(mean - value) <= 2.0 * se, f'{head}; this case: {text}'

    def number(ctx):
        members = getattr(ctx['self'], 'members', None) or [ctx['self']]
        mean, se, n = exponent_estimate(ctx, members)
        return (f'{mean:.3f} +- {2.0 * se:.3f} per unit tau ({n} members)' if n else
                'not defined (overturns first)')

    check.number = number
    check.paper = f'{value} (unit not stated; taken per unit tau)'
    check.over_ensemble = over_ensemble
    return check


def period_is(m):
    def check(ctx):
        r = ctx['self']
        c = r.classification
        return (c.kind == PERIODIC and c.m == m), c.label
    return check


def amplitude_about(value, rel):
    def check(ctx):
        r = ctx['self']
        if not r.section.theta_norm.size:
            return False, 'no Poincare samples: overturned before they start'
        a = float(np.max(np.abs(r.section.theta_norm)))
        return abs(a - value) <= rel * value, f'max |Theta| at the Poincare samples {a:.3f}'

    def number(ctx):
        theta = ctx['self'].section.theta_norm
        return f'{float(np.max(np.abs(theta))):.3f}' if theta.size else 'overturns first'
    check.number = number
    check.paper = f'around {value:g}'
    return check


def slid_one_way(final: float, least: float, most: float, positive: bool) -> bool:
    """A net slide (in R) of at least ``MIN_ONE_WAY_SLIDE`` that never went back by more
    than 2 % of it: ``least``/``most`` are the smallest and largest net slide along the run;
    ``positive``: only in the +x direction ("sliding always positive"), else either way."""
    if final >= MIN_ONE_WAY_SLIDE:
        return least > -0.02 * final
    return not positive and final <= -MIN_ONE_WAY_SLIDE and most < 0.02 * -final


def slides_one_way_rule(positive: bool):
    def check(ctx):
        r = ctx['self']
        ok = slid_one_way(r.net_slide_final, r.net_slide_min, r.net_slide_max, positive)
        return ok, (f'net slide u/R: final {r.net_slide_final:.3f} (at least '
                    f'{MIN_ONE_WAY_SLIDE} needed{", positive" if positive else ", either way"}'
                    f'), least {r.net_slide_min:.4f}, most {r.net_slide_max:.4f}')
    return check


slides_one_way = slides_one_way_rule(positive=True)
slides_either_way = slides_one_way_rule(positive=False)


def no_slide_period(key, m):
    def check(ctx):
        other = ctx.get(key)
        if other is None:
            return None, f'needs {key}'
        c = other.classification
        return (c.kind == PERIODIC and c.m == m), f'without sliding: {c.label}'
    return check
