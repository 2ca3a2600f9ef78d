"""Every finding of an outcome judged against the results it needs, a sweep's after its
transient and after twice it."""

from __future__ import annotations

from rocking_monitor.analysis.paper.runs import Outcome, Settings
from rocking_monitor.analysis.paper.shares import borderline, fmt, judge, leading_share
from rocking_monitor.analysis.sweep import SweepResult


def has_borderline(o: Outcome) -> bool:
    """Whether any of an outcome's verdicts, in any window, rests on a borderline share."""
    return any(borderline(leading_share(text)) for checks in
               (o.checks, o.transient_checks, o.doubled_checks) for _, _, text in checks)


def context_of(o: Outcome, outcomes: dict[tuple[str, str], Outcome]) -> dict:
    """What a rule reads: the outcome's result (``self``), its excitation period [tau] and
    frequency parameter p [1/s], and the results of the figures it needs (same law)."""
    ctx = {'self': o.result, 'period': o.figure.base.period_tau,
           'p': o.figure.base.block().p}
    for need in o.figure.needs:
        other = outcomes.get((need, o.law))
        if other is not None:
            ctx[need] = other.result
    return ctx


def judge_outcome(o: Outcome, outcomes: dict[tuple[str, str], Outcome],
                  settings: Settings) -> None:
    """Every finding of an outcome, against the results it needs (``o.figure.needs``, same
    law); a sweep's after its transient and after twice it."""
    ctx = context_of(o, outcomes)
    o.checks = [(s.text, *judge(s.check, ctx)) for s in o.figure.statements]
    if isinstance(o.result, SweepResult) and o.result.doubled is not None:
        dctx = {**ctx, 'self': o.result.doubled}
        for need in o.figure.needs:
            other = ctx.get(need)
            if other is not None:
                dctx[need] = getattr(other, 'doubled', None) or other
        o.doubled_checks = [(s.text, *judge(s.check, dctx)) for s in o.figure.statements]
        o.transient_checks = o.checks
        o.checks = [converged(c, d, settings.lengths_for(o.law).n_transient)
                    for c, d in zip(o.checks, o.doubled_checks)]


def converged(check: tuple, doubled: tuple, n_transient: int) -> tuple:
    """A sweep finding's verdict: its own when twice the transient gives the same, else
    none (not converged), with both."""
    text, ok, measured = check
    ok2 = doubled[1]
    if ok == ok2:
        return check
    return (text, None, f'not converged: {fmt(ok)} after {n_transient} periods ({measured}), '
                        f'{fmt(ok2)} after {2 * n_transient} ({doubled[2]})')
