"""What an ensemble or a sweep did, in a sentence for the report's tables."""

from __future__ import annotations

import numpy as np

from rocking_monitor.analysis.paper.rules import swept_values
from rocking_monitor.analysis.paper.runs import CaseRun
from rocking_monitor.analysis.sweep import (
    SweepResult,
)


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
    v = swept_values(res)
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
