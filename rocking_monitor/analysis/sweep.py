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

import datetime
import json
import math
import os
import pathlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from rocking_monitor.analysis.case import Case
from rocking_monitor.analysis.lyapunov import rocking_lyapunov
from rocking_monitor.analysis.parallel import run_many
from rocking_monitor.analysis.poincare import RESPONSE_TYPES, classify, section

FORMAT = 'rocking_monitor.sweep/1'


@dataclass(frozen=True)
class RunLengths:
    """Periods of transient and of sampling per point, and of the Lyapunov run (0: none)."""

    n_transient: int = 300
    n_sampled: int = 100
    n_lyapunov: int = 0


def run_point(case_dict: dict, lengths: dict) -> dict:
    """One sweep point (a plain function of plain data, so it travels to any worker)."""
    case = Case(**case_dict)
    sec = section(case, lengths['n_transient'], lengths['n_sampled'])
    lam, lam_tau, err = math.nan, None, 0.0
    if lengths.get('n_lyapunov', 0) and not sec.overturned:
        lyap = rocking_lyapunov(case, lengths['n_lyapunov'], lengths['n_transient'])
        lam, err = lyap.per_period, lyap.stderr
        lam_tau = lyap.per_time if math.isfinite(lyap.per_time) or \
            lyap.per_time == -math.inf else None
    cls = classify(sec, lam_tau, lyapunov_stderr=err if math.isfinite(err) else 0.0)
    theta = np.full(lengths['n_sampled'], np.nan)
    theta_dot = np.full(lengths['n_sampled'], np.nan)
    theta[:sec.theta_norm.size] = sec.theta_norm
    theta_dot[:sec.theta_norm_dot.size] = sec.theta_norm_dot
    return {'theta_norm': theta.tolist(), 'theta_norm_dot': theta_dot.tolist(),
            'kind': cls.kind, 'n': cls.n, 'm': cls.m, 'overturned': sec.overturned,
            'tau_overturn': sec.tau_overturn, 'max_theta_norm': sec.max_theta_norm,
            'net_slide_norm': sec.net_slide_norm, 'impacts': sec.impacts,
            'lyapunov_per_period': lam}


@dataclass
class SweepResult:
    """Per point (flattened grid order): Poincare samples ``theta_norm`` and
    ``theta_norm_dot`` (points x n_sampled; NaN after overturning), response ``kind``, ``n``,
    ``m``, ``overturned``, ``max_theta_norm``, ``net_slide_norm``, ``lyapunov_per_period``.
    ``axes`` maps each swept parameter to its values; ``shape`` is the grid's."""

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
    metadata: dict = field(default_factory=dict)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(v.size for v in self.axes.values())

    def labels(self) -> np.ndarray:
        return np.array([f'periodic ({n},{m})' if k == 'periodic' else k
                         for k, n, m in zip(self.kind, self.n, self.m)])

    def save(self, path: str | pathlib.Path) -> pathlib.Path:
        """Write an NPZ with every array and a JSON ``metadata`` entry describing the run."""
        path = pathlib.Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        meta = {'format': FORMAT, 'base_case': self.base.to_dict(),
                'axes': {k: v.tolist() for k, v in self.axes.items()},
                'lengths': vars(self.lengths), 'units': {
                    'theta_norm': 'theta/psi [1]', 'theta_norm_dot': 'dTheta/dtau [1]',
                    'net_slide_norm': 'net slide / R [1]',
                    'lyapunov_per_period': 'largest exponent per excitation period [1]'},
                **self.metadata}
        np.savez_compressed(path, metadata=json.dumps(meta), theta_norm=self.theta_norm,
                            theta_norm_dot=self.theta_norm_dot, kind=self.kind, n=self.n,
                            m=self.m, overturned=self.overturned,
                            max_theta_norm=self.max_theta_norm,
                            net_slide_norm=self.net_slide_norm,
                            lyapunov_per_period=self.lyapunov_per_period,
                            **{f'axis_{k}': v for k, v in self.axes.items()})
        return path

    @classmethod
    def load(cls, path: str | pathlib.Path) -> SweepResult:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z['metadata']))
            if meta.get('format') != FORMAT:
                raise ValueError(f'{path}: not a rocking_monitor sweep file '
                                 f'(format {meta.get("format")!r})')
            arrays = {k: z[k] for k in z.files if k != 'metadata'}
        axes = {k: np.asarray(v) for k, v in meta['axes'].items()}
        extra = {k: v for k, v in meta.items()
                 if k not in ('format', 'base_case', 'axes', 'lengths', 'units')}
        return cls(base=Case(**meta['base_case']), axes=axes,
                   lengths=RunLengths(**meta['lengths']),
                   **{k: arrays[k] for k in ('theta_norm', 'theta_norm_dot', 'kind', 'n', 'm',
                                             'overturned', 'max_theta_norm', 'net_slide_norm',
                                             'lyapunov_per_period')}, metadata=extra)


def _grid(base: Case, axes: dict[str, Sequence[float]]) -> list[Case]:
    names = list(axes)
    mesh = np.meshgrid(*[np.asarray(axes[n], dtype=float) for n in names], indexing='ij')
    flat = [m.ravel() for m in mesh]
    return [base.with_(**{n: float(f[i]) for n, f in zip(names, flat)})
            for i in range(flat[0].size if flat else 0)]


def sweep(base: Case, axes: dict[str, Sequence[float]], lengths: RunLengths | None = None,
          workers: int | None = None, scheduler: str | None = None,
          checkpoint: str | pathlib.Path | None = None,
          on_progress: Callable[[str, float], None] | None = None) -> SweepResult:
    """Run ``base`` over the grid of ``axes`` (``{'A_h': values}`` for a bifurcation diagram,
    two entries for a response map). ``workers`` local processes (default: all cores; 1 runs
    in this process), or a Dask cluster at ``scheduler`` (``tcp://host:port``)."""
    lengths = lengths or RunLengths()
    if not axes:
        raise ValueError('sweep needs at least one parameter to vary')
    for name, values in axes.items():
        base.with_(**{name: float(np.asarray(values).ravel()[0])})  # validates the name
        if np.asarray(values).size == 0:
            raise ValueError(f'no values given for {name}')
    cases = _grid(base, axes)
    signature = json.dumps({'base': base.to_dict(), 'axes': {k: list(map(float, v))
                                                             for k, v in axes.items()},
                            'lengths': vars(lengths)}, sort_keys=True, default=str)
    args = [(case.to_dict(), vars(lengths)) for case in cases]
    res = run_many(run_point, args, signature, checkpoint, workers, scheduler, 'sweep',
                   on_progress)
    return _collect(base, axes, lengths, res,
                    {'workers': 'dask ' + scheduler if scheduler else str(workers or
                                                                           os.cpu_count()),
                     'created': datetime.datetime.now(datetime.timezone.utc).isoformat()})


def _collect(base: Case, axes: dict, lengths: RunLengths, res: list[dict],
             meta: dict) -> SweepResult:
    kinds = [r['kind'] for r in res]
    assert all(k in RESPONSE_TYPES for k in kinds)
    return SweepResult(
        base=base, axes={k: np.asarray(v, dtype=float) for k, v in axes.items()},
        lengths=lengths,
        theta_norm=np.array([r['theta_norm'] for r in res], dtype=float),
        theta_norm_dot=np.array([r['theta_norm_dot'] for r in res], dtype=float),
        kind=np.array(kinds), n=np.array([r['n'] for r in res]),
        m=np.array([r['m'] for r in res]),
        overturned=np.array([r['overturned'] for r in res]),
        max_theta_norm=np.array([r['max_theta_norm'] for r in res]),
        net_slide_norm=np.array([r['net_slide_norm'] for r in res]),
        lyapunov_per_period=np.array([r['lyapunov_per_period'] for r in res], dtype=float),
        metadata=meta)


def bifurcation(base: Case, parameter: str, values: Sequence[float],
                lengths: RunLengths | None = None, **kw) -> SweepResult:
    """Bifurcation diagram: Poincare ``Theta`` against one parameter (gaps: overturned)."""
    return sweep(base, {parameter: values}, lengths, **kw)


def response_map(base: Case, x: str, xs: Sequence[float], y: str, ys: Sequence[float],
                 lengths: RunLengths | None = None, **kw) -> SweepResult:
    """Response type over a grid of two parameters (the safe-region chart)."""
    return sweep(base, {x: xs, y: ys}, lengths, **kw)
