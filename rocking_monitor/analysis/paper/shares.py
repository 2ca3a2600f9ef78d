"""A finding judged over an ensemble: the share of members that satisfy its rule, the
lines that make it yes or no, and when a share is too near a line to tell."""

from __future__ import annotations

import math
import re
from collections.abc import Callable

import numpy as np

Share = tuple[int, int] | None  # (members satisfying a rule, members judged)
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
    return share_of(rule, ctx, members)


def borderline(share: Share) -> bool:
    """A share within one binomial standard error (taken at the line) of SHARE_YES or
    SHARE_NO: an ensemble of its size could fall on either side of the line for the same
    physics, so the finding is judged again on more members (``extend_borderline``)."""
    if not share:
        return False
    k, n = share
    return any(abs(k / n - line) < math.sqrt(line * (1.0 - line) / n)
               for line in (SHARE_YES, SHARE_NO))


def share_of(rule: Callable[[dict], tuple[bool | None, str]], ctx: dict, members: list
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


def fmt(ok: bool | None) -> str:
    return {True: 'yes', False: 'no', None: 'n/a'}[ok]


def leading_share(text: str) -> Share:
    """The share a verdict's text starts with ("k of n members ..."), None if none."""
    m = re.match(r'(\d+) of (\d+) members', text)
    return (int(m.group(1)), int(m.group(2))) if m else None


def cell(text: str) -> str:
    """``text`` for a Markdown table cell: a ``|`` inside it (``max |Theta|``) would end the
    cell."""
    return str(text).replace('|', '\\|')
