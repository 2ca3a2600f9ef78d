"""Parameter sweeps: bifurcation diagrams (one parameter) and response maps (two), run in
parallel on local processes (default: every core) or on a Dask distributed cluster.

Each point runs :func:`~rocking_monitor.analysis.poincare.section` (and, when asked,
:func:`~rocking_monitor.analysis.lyapunov.rocking_lyapunov`) and is classified. A sweep
with a ``checkpoint`` file appends each finished point to it (one JSON line per point), and a
sweep started again with the same checkpoint skips the points already there: a long sweep
can be stopped and resumed. Results are saved as NPZ with the full description (the base
case, the swept values, the run lengths) in a JSON ``metadata`` entry.
"""

from __future__ import annotations

import dataclasses
import datetime
import json
import math
import os
import pathlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from rocking_monitor.analysis.case import Case, run
from rocking_monitor.analysis.lyapunov import rocking_lyapunov
from rocking_monitor.analysis.parallel import run_many
from rocking_monitor.analysis.poincare import (
    OVERTURNED,
    PERIODIC,
    RESPONSE_TYPES,
    REST,
    Classification,
    Section,
    classify,
    overturn_tau,
    section_of,
)
from rocking_monitor.analysis.transient import Transient, transient_of

FORMAT = 'rocking_monitor.sweep/2'


@dataclass(frozen=True)
class RunLengths:
    """Periods of transient and of sampling per point, and of the Lyapunov run (0: none).
    ``doubled``: also classify the samples after twice the transient, from the same run
    (the convergence check: a sweep whose verdicts change then had too short a
    transient). ``also_after``: further transients [periods] whose windows are classified
    from the same run too (``SweepResult.after``), so one run serves several horizons."""

    n_transient: int = 300
    n_sampled: int = 100
    n_lyapunov: int = 0
    doubled: bool = False
    exponent_everywhere: bool = True  # False: only where the samples are not periodic,
    #                                   at rest or overturned (where the exponent decides)
    also_after: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, 'also_after', tuple(int(w) for w in self.also_after))
        if any(w < 1 for w in self.also_after):
            raise ValueError(f'also_after must hold transients >= 1 (got {self.also_after})')


ARRAYS = ('theta_norm', 'theta_norm_dot', 'kind', 'n', 'm', 'overturned', 'max_theta_norm',
          'net_slide_norm', 'lyapunov_per_period', 'transient_periods', 'transient_lambda',
          'transient_chaotic')


def _record(res, case: Case, sec: Section, n_sampled: int, lyap,
            known: tuple[Classification, Transient | None] | None = None) -> dict:
    """What a sweep keeps of one point, from the run ``res`` and the section ``sec`` of
    its window of ``n_sampled`` samples (``lyap``: the exponent, or None). ``known``: a
    classification of the same run with its transient, reused when this one agrees (the
    transient is measured on the whole run, so it is the same)."""
    lam, lam_tau, err = math.nan, None, 0.0
    if lyap is not None and not sec.overturned:
        lam, err = lyap.per_period, lyap.stderr
        lam_tau = lyap.per_time if math.isfinite(lyap.per_time) or \
            lyap.per_time == -math.inf else None
    cls = classify(sec, lam_tau, lyapunov_stderr=err if math.isfinite(err) else 0.0)
    transient = known[1] if known is not None and known[0] == cls else \
        transient_of(res, case, cls)
    theta = np.full(n_sampled, np.nan)
    theta_dot = np.full(n_sampled, np.nan)
    theta[:sec.theta_norm.size] = sec.theta_norm
    theta_dot[:sec.theta_norm_dot.size] = sec.theta_norm_dot
    return {'theta_norm': theta.tolist(), 'theta_norm_dot': theta_dot.tolist(),
            'kind': cls.kind, 'n': cls.n, 'm': cls.m, 'overturned': sec.overturned,
            'tau_overturn': sec.tau_overturn, 'max_theta_norm': sec.max_theta_norm,
            'net_slide_norm': sec.net_slide_norm, 'impacts': sec.impacts,
            'lyapunov_per_period': lam,
            'transient_periods': -1 if transient is None else transient.periods,
            'transient_lambda': math.nan if transient is None else
            transient.lyapunov_per_tau,
            'transient_chaotic': transient is not None and transient.chaotic,
            '_known': (cls, transient)}


def _window(res, case: Case, n_transient: int, n_sampled: int) -> Section:
    """The section of the samples in ``[n_transient, n_transient + n_sampled)``, with the
    overturn, the largest angle and the net slide as they stood at the window's end: a run
    that goes on past it (``doubled``) must not lend the first window a later overturn."""
    sec = section_of(res, case, n_transient, n_sampled)
    k_end = n_transient + n_sampled  # the window ends at strobe k_end - 1, time k_end T
    if res.strobe_t.size <= k_end:
        return sec  # the run ends with the window
    end_tau = k_end * case.period_tau
    over = sec.overturned and sec.tau_overturn <= end_tau
    block = res.block
    upto = res.tau <= end_tau
    return dataclasses.replace(
        sec, overturned=over, tau_overturn=sec.tau_overturn if over else math.nan,
        max_theta_norm=float(np.max(np.abs(res.theta[upto]))) / block.psi,
        net_slide_norm=float(res.strobe_u[k_end - 1] - res.u[0]) / block.R)


def run_point(case_dict: dict, lengths: dict) -> dict:
    """One sweep point (a plain function of plain data, so it travels to any worker): one
    run feeds the section, the overturn and the transient; the exponent's reference is the
    same run, bit for bit. With ``doubled`` the run goes on to twice the transient and the
    record carries the classification there under ``'doubled'`` (with the same exponent:
    a steady exponent does not depend on where its measurement starts)."""
    case = Case(**case_dict)
    n_tr, n_s = lengths['n_transient'], lengths['n_sampled']
    doubled = lengths.get('doubled', False)
    after = [int(w) for w in lengths.get('also_after', ())]
    windows = [n_tr] + ([2 * n_tr] if doubled else []) + after
    end = max(windows) + n_s
    # a run with several windows records every step: each window's largest angle is read
    # from it
    res = run(case, (end + 0.5) * case.period_tau,
              record_every=1 if len(windows) > 1 else 10 ** 9)
    lyap = None
    overturned_early = res.overturned and overturn_tau(res) <= (n_tr + n_s) * case.period_tau
    sections = [_window(res, case, w, n_s) for w in windows]
    needed = lengths.get('exponent_everywhere', True) or any(
        classify(sec).kind not in (PERIODIC, REST, OVERTURNED) for sec in sections)
    if lengths.get('n_lyapunov', 0) and not overturned_early and needed:
        lyap = rocking_lyapunov(case, lengths['n_lyapunov'], n_tr)
    rec = _record(res, case, sections[0], n_s, lyap)
    known = rec.pop('_known')
    if doubled:
        rec['doubled'] = _record(res, case, sections[1], n_s, lyap, known)
        del rec['doubled']['_known']
    if after:
        rec['after'] = []
        for sec in sections[len(windows) - len(after):]:
            # no exponent beyond the first windows: it was measured after n_tr only
            r = _record(res, case, sec, n_s, None, known)
            del r['_known']
            rec['after'].append(r)
    return rec


def check_ensemble(members: int, member_shift: float, member_start: int) -> None:
    """Refuse an ensemble that is not one: ``members`` >= 1 and ``member_start`` >= 0
    integers, ``member_shift`` > 0 [psi g]."""
    for name, value, low in (('members', members, 1), ('member_start', member_start, 0)):
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise ValueError(f'{name} must be an integer >= {low} (got {value!r})')
    if not (math.isfinite(member_shift) and member_shift > 0.0):
        raise ValueError(f'member_shift must be > 0 (got {member_shift!r})')


def realization(case: Case, k: int, member_shift: float) -> Case:
    """Realization ``k`` of ``case``: ``A_h + k * member_shift`` (``k`` = 0: the case)."""
    return case.with_(A_h=case.A_h + k * member_shift) if k else case


def sensitive(kind: np.ndarray, transient_chaotic: np.ndarray) -> np.ndarray:
    """The points in chaotic windows, where round-off alone can change the outcome:
    chaotic, quasi-periodic, aperiodic or overturned, or reached through a chaotic
    transient. A periodic orbit or rest reached regularly is an attractor a round-off
    change cannot leave."""
    return ~np.isin(kind, (PERIODIC, REST)) | np.asarray(transient_chaotic, dtype=bool)


@dataclass
class SweepResult:
    """Per point (flattened grid order): Poincare samples ``theta_norm`` and
    ``theta_norm_dot`` (points x n_sampled; NaN after overturning), response ``kind``, ``n``,
    ``m``, ``overturned``, ``max_theta_norm``, ``net_slide_norm``, ``lyapunov_per_period``,
    the transient before the final state (``transient_periods``, -1: none, the response
    never settles; its exponent per tau ``transient_lambda``; ``transient_chaotic``).
    ``axes`` maps each swept parameter to its values; ``shape`` is the grid's.

    ``members``: the ensemble (this sweep first), each member the sweep with every point in
    a chaotic window (``ensembled``) replaced by a realization of it with
    ``A_h + k * member_shift``; ``doubled``: the same sweep classified after twice the
    transient (its own members too); ``after``: the same sweep classified after each of
    ``lengths.also_after`` (from the same runs, its own members too; not saved)."""

    base: Case
    axes: dict[str, np.ndarray]
    lengths: RunLengths
    theta_norm: np.ndarray
    theta_norm_dot: np.ndarray
    kind: np.ndarray
    n: np.ndarray
    m: np.ndarray
    overturned: np.ndarray
    max_theta_norm: np.ndarray
    net_slide_norm: np.ndarray
    lyapunov_per_period: np.ndarray
    transient_periods: np.ndarray | None = None
    transient_lambda: np.ndarray | None = None
    transient_chaotic: np.ndarray | None = None
    metadata: dict = field(default_factory=dict)
    members: list[SweepResult] = field(default_factory=list)
    ensembled: np.ndarray | None = None
    doubled: SweepResult | None = None
    after: dict[int, SweepResult] = field(default_factory=dict)

    def __post_init__(self) -> None:
        k = self.kind.size
        if self.transient_periods is None:
            self.transient_periods = np.full(k, -1)
        if self.transient_lambda is None:
            self.transient_lambda = np.full(k, np.nan)
        if self.transient_chaotic is None:
            self.transient_chaotic = np.zeros(k, dtype=bool)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(v.size for v in self.axes.values())

    def labels(self) -> np.ndarray:
        return np.array([f'periodic ({n},{m})' if k == 'periodic' else k
                         for k, n, m in zip(self.kind, self.n, self.m)])

    def arrays(self) -> dict[str, np.ndarray]:
        return {k: getattr(self, k) for k in ARRAYS}

    def save(self, path: str | pathlib.Path) -> pathlib.Path:
        """Write an NPZ with every array (members ``m<k>_``, the doubled transient
        ``d_``) and a JSON ``metadata`` entry describing the run."""
        path = pathlib.Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        meta = {'format': FORMAT, 'base_case': self.base.to_dict(),
                'axes': {k: v.tolist() for k, v in self.axes.items()},
                'lengths': vars(self.lengths), 'units': {
                    'theta_norm': 'theta/psi [1]', 'theta_norm_dot': 'dTheta/dtau [1]',
                    'net_slide_norm': 'net slide / R [1]',
                    'lyapunov_per_period': 'largest exponent per excitation period [1]',
                    'transient_lambda': 'largest exponent over the transient per tau [1]',
                    'transient_periods': 'excitation periods before the final state '
                                         '(-1: it never settles)'},
                'members': len(self.members), **self.metadata}
        out = _prefixed(self, '')
        if self.doubled is not None:
            out.update(_prefixed(self.doubled, 'd_'))
        if self.ensembled is not None:
            out['ensembled'] = self.ensembled
        np.savez_compressed(path, metadata=json.dumps(meta), **out,
                            **{f'axis_{k}': v for k, v in self.axes.items()})
        return path

    @classmethod
    def load(cls, path: str | pathlib.Path) -> SweepResult:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z['metadata']))
            if meta.get('format') not in (FORMAT, 'rocking_monitor.sweep/1'):
                raise ValueError(f'{path}: not a rocking_monitor sweep file '
                                 f'(format {meta.get("format")!r})')
            arrays = {k: z[k] for k in z.files if k != 'metadata'}
        axes = {k: np.asarray(v) for k, v in meta['axes'].items()}
        extra = {k: v for k, v in meta.items()
                 if k not in ('format', 'base_case', 'axes', 'lengths', 'units', 'members')}
        base, lengths = Case(**meta['base_case']), RunLengths(**meta['lengths'])

        def build(prefix: str) -> SweepResult:
            res = cls(base=base, axes=axes, lengths=lengths, metadata=extra,
                      **{k: arrays.get(prefix + k) for k in ARRAYS})
            n = meta.get('members', 0)
            if n > 1:
                res.members = [res] + [cls(base=base, axes=axes, lengths=lengths,
                                           **{k: arrays[f'{prefix}m{j}_{k}'] for k in ARRAYS})
                                       for j in range(1, n)]
                res.ensembled = arrays.get('ensembled')
            return res

        res = build('')
        if 'd_kind' in arrays:
            res.doubled = build('d_')
        return res


def _prefixed(res: SweepResult, prefix: str) -> dict[str, np.ndarray]:
    out = {prefix + k: v for k, v in res.arrays().items()}
    for j, m in enumerate(res.members[1:], start=1):
        out.update({f'{prefix}m{j}_{k}': v for k, v in m.arrays().items()})
    return out


def _grid(base: Case, axes: dict[str, Sequence[float]]) -> list[Case]:
    names = list(axes)
    mesh = np.meshgrid(*[np.asarray(axes[n], dtype=float) for n in names], indexing='ij')
    flat = [m.ravel() for m in mesh]
    return [base.with_(**{n: float(f[i]) for n, f in zip(names, flat)})
            for i in range(flat[0].size if flat else 0)]


def sweep(base: Case, axes: dict[str, Sequence[float]], lengths: RunLengths | None = None,
          workers: int | None = None, scheduler: str | None = None,
          checkpoint: str | pathlib.Path | None = None,
          on_progress: Callable[[str, float], None] | None = None,
          members: int = 1, member_shift: float = 1e-6, member_start: int = 0
          ) -> SweepResult:
    """Run ``base`` over the grid of ``axes`` (``{'A_h': values}`` for a bifurcation diagram,
    two entries for a response map). ``workers`` local processes (default: all cores; 1 runs
    in this process), or a Dask cluster at ``scheduler`` (``tcp://host:port``).

    ``members`` > 1: every point in a chaotic window (:func:`sensitive`) is run again
    ``members - 1`` times with ``A_h + k * member_shift`` [psi g], a round-off-scale change,
    so that a verdict can be given as a share of realizations (``SweepResult.members``);
    their checkpoint is ``checkpoint`` with ``.members`` added. ``member_start`` > 0 shifts
    every point by ``member_start * member_shift`` first (another set of realizations)."""
    lengths = lengths or RunLengths()
    if not axes:
        raise ValueError('sweep needs at least one parameter to vary')
    for name, values in axes.items():
        base.with_(**{name: float(np.asarray(values).ravel()[0])})  # validates the name
        if np.asarray(values).size == 0:
            raise ValueError(f'no values given for {name}')
    check_ensemble(members, member_shift, member_start)
    cases = [realization(c, member_start, member_shift) for c in _grid(base, axes)]
    signature = json.dumps({'base': base.to_dict(), 'axes': {k: list(map(float, v))
                                                             for k, v in axes.items()},
                            'lengths': vars(lengths), **({'member_start': member_start}
                                                         if member_start else {})},
                           sort_keys=True, default=str)
    args = [(case.to_dict(), vars(lengths)) for case in cases]
    res = run_many(run_point, args, signature, checkpoint, workers, scheduler, 'sweep',
                   on_progress)
    meta = {'workers': 'dask ' + scheduler if scheduler else str(workers or os.cpu_count()),
            'created': datetime.datetime.now(datetime.timezone.utc).isoformat()}
    nominal = [res]
    points = np.zeros(len(res), dtype=bool)
    if members > 1:
        points = sensitive(np.array([r['kind'] for r in res]),
                           np.array([r['transient_chaotic'] for r in res]))
        for w in _windows(lengths):
            points |= sensitive(np.array([w(r)['kind'] for r in res]),
                                np.array([w(r)['transient_chaotic'] for r in res]))
        idx = np.flatnonzero(points)
        margs = [(realization(cases[i], k, member_shift).to_dict(), vars(lengths))
                 for i in idx for k in range(1, members)]
        extra = run_many(run_point, margs, json.dumps(
            {'sweep': signature, 'members': members, 'shift': member_shift}),
            None if checkpoint is None else str(checkpoint) + '.members', workers,
            scheduler, 'sweep members', on_progress)
        for k in range(1, members):
            rk = list(res)
            for j, i in enumerate(idx):
                rk[i] = extra[j * (members - 1) + k - 1]
            nominal.append(rk)
        meta.update(member_shift=member_shift, member_start=member_start,
                    ensembled_points=int(idx.size))
    out = _ensemble(base, axes, lengths, nominal, meta, points if members > 1 else None)
    if lengths.doubled:
        out.doubled = _ensemble(base, axes, lengths,
                                [[r['doubled'] for r in rk] for rk in nominal], meta,
                                points if members > 1 else None)
    for j, w in enumerate(lengths.also_after):
        out.after[w] = _ensemble(base, axes, lengths,
                                 [[r['after'][j] for r in rk] for rk in nominal], meta,
                                 points if members > 1 else None)
    return out


def _windows(lengths: RunLengths) -> list[Callable[[dict], dict]]:
    """How to read each window beside the first from a point's record."""
    out = [lambda r: r['doubled']] if lengths.doubled else []
    return out + [lambda r, j=j: r['after'][j] for j in range(len(lengths.also_after))]


def _ensemble(base: Case, axes: dict, lengths: RunLengths, records: list[list[dict]],
              meta: dict, points: np.ndarray | None) -> SweepResult:
    first = _collect(base, axes, lengths, records[0], meta)
    if len(records) > 1:
        first.members = [first] + [_collect(base, axes, lengths, r, meta)
                                   for r in records[1:]]
        first.ensembled = points
    return first


def extend_members(res: SweepResult, more: int, workers: int | None = None,
                   on_progress: Callable[[str, float], None] | None = None) -> SweepResult:
    """Add ``more`` realizations to an ensemble sweep, in place: members ``n .. n + more - 1``
    of its set (``n`` members so far) at every point of its chaotic windows (``ensembled``),
    every other point as in all members; the doubled transient's ensemble grows with it.
    Member ``k`` is the one :func:`sweep` with ``members > k`` would give."""
    if res.ensembled is None or len(res.members) < 2:
        raise ValueError('extend_members needs a sweep run with members > 1')
    if isinstance(more, bool) or not isinstance(more, int) or more < 1:
        raise ValueError(f'more must be an integer >= 1 (got {more!r})')
    shift = float(res.metadata['member_shift'])
    start = int(res.metadata.get('member_start', 0))
    n = len(res.members)
    idx = np.flatnonzero(res.ensembled)
    cases = [realization(c, start, shift) for c in _grid(res.base, res.axes)]
    margs = [(realization(cases[i], k, shift).to_dict(), vars(res.lengths))
             for i in idx for k in range(n, n + more)]
    records = run_many(run_point, margs, '', None, workers, None, 'sweep members',
                       on_progress)
    for j in range(more):
        recs = [records[q * more + j] for q in range(idx.size)]
        res.members.append(_with_points(res, idx, recs))
        if res.doubled is not None:
            res.doubled.members.append(_with_points(res.doubled, idx,
                                                    [r['doubled'] for r in recs]))
        for q, w in enumerate(res.lengths.also_after):
            res.after[w].members.append(_with_points(res.after[w], idx,
                                                     [r['after'][q] for r in recs]))
    return res


def _with_points(res: SweepResult, idx: np.ndarray, records: list[dict]) -> SweepResult:
    """``res`` (its own arrays, copied) with the points ``idx`` taken from ``records``."""
    arrays = {}
    new = _fields(records) if records else {}
    for name in ARRAYS:
        a = getattr(res, name).copy()
        if a.dtype.kind == 'U':  # a longer label must not be cut to the old width
            a = a.astype(object)
        if records:
            a[idx] = new[name]
        arrays[name] = np.array(a.tolist()) if a.dtype == object else a
    return SweepResult(base=res.base, axes=res.axes, lengths=res.lengths,
                       metadata=res.metadata, **arrays)


def _collect(base: Case, axes: dict, lengths: RunLengths, res: list[dict],
             meta: dict) -> SweepResult:
    return SweepResult(base=base, axes={k: np.asarray(v, dtype=float) for k, v in axes.items()},
                       lengths=lengths, metadata=meta, **_fields(res))


def _fields(res: list[dict]) -> dict[str, np.ndarray]:
    """The per-point arrays (``ARRAYS``) of point records (``run_point``'s)."""
    kinds = [r['kind'] for r in res]
    assert all(k in RESPONSE_TYPES for k in kinds)
    return dict(
        theta_norm=np.array([r['theta_norm'] for r in res], dtype=float),
        theta_norm_dot=np.array([r['theta_norm_dot'] for r in res], dtype=float),
        kind=np.array(kinds), n=np.array([r['n'] for r in res]),
        m=np.array([r['m'] for r in res]),
        overturned=np.array([r['overturned'] for r in res]),
        max_theta_norm=np.array([r['max_theta_norm'] for r in res]),
        net_slide_norm=np.array([r['net_slide_norm'] for r in res]),
        lyapunov_per_period=np.array([r['lyapunov_per_period'] for r in res], dtype=float),
        transient_periods=np.array([r.get('transient_periods', -1) for r in res]),
        transient_lambda=np.array([r.get('transient_lambda', math.nan) for r in res],
                                  dtype=float),
        transient_chaotic=np.array([r.get('transient_chaotic', False) for r in res],
                                   dtype=bool))


def bifurcation(base: Case, parameter: str, values: Sequence[float],
                lengths: RunLengths | None = None, **kw) -> SweepResult:
    """Bifurcation diagram: Poincare ``Theta`` against one parameter (gaps: overturned)."""
    return sweep(base, {parameter: values}, lengths, **kw)


def response_map(base: Case, x: str, xs: Sequence[float], y: str, ys: Sequence[float],
                 lengths: RunLengths | None = None, **kw) -> SweepResult:
    """Response type over a grid of two parameters (the safe-region chart)."""
    return sweep(base, {x: xs, y: ys}, lengths, **kw)
