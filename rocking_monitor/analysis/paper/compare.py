"""Two reproductions' verdicts side by side (``analyze compare``): which findings differ,
and whether two ensembles of their size could differ so by sampling alone."""

from __future__ import annotations

import math
import pathlib
from collections.abc import Sequence
from dataclasses import dataclass

from rocking_monitor.analysis.paper.shares import Share, leading_share

VERDICTS = 'verdicts.json'  # a reproduction's verdicts, beside its report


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
