"""Operability: for a grid of sea states, the probability that each object overturns (or
slides to its clearance) within a duration, with its Wilson 95 % interval: the limiting
sea-state chart of marine-operations planning.

Each cell (Hs, Tp, heading) runs ``members`` independent deck records of that sea state
(:mod:`.seastate`: JONSWAP waves through the vessel response, Rayleigh amplitudes, a fresh
seed per member, the same seeds in every cell) through the monitor from rest. Cells run in
parallel (local processes or Dask, :mod:`.parallel`) with a resumable checkpoint; the result
is saved as NPZ with its full description in a JSON ``metadata`` entry.
"""

from __future__ import annotations

import dataclasses
import json
import math
import pathlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from rocking_monitor.analysis.parallel import run_many
from rocking_monitor.analysis.seastate import SeaState, deck_motion
from rocking_monitor.core.forecast import wilson_interval
from rocking_monitor.core.monitor import Monitor, MonitoredObject, overturned, slide_length

FORMAT = 'rocking_monitor.operability/1'
DEFAULT_STEP_TAU = 0.05  # the forecast's step: bench_forecast shows the same probabilities


@dataclass
class Operability:
    """P(overturn) and P(clearance) per cell and object, with Wilson intervals."""

    hs: np.ndarray        # (a,) [m]
    tp: np.ndarray        # (b,) [s]
    heading: np.ndarray   # (c,) [rad] wave direction from the bow
    names: list[str]
    members: int
    duration: float       # [s]
    overturned: np.ndarray   # (a, b, c, n) member counts
    clearance: np.ndarray    # (a, b, c, n)
    metadata: dict

    @property
    def p_overturn(self) -> np.ndarray:
        return self.overturned / self.members

    @property
    def p_clearance(self) -> np.ndarray:
        return self.clearance / self.members

    def interval(self, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return wilson_interval(counts, self.members)

    def save(self, path: str | pathlib.Path) -> pathlib.Path:
        path = pathlib.Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        lo, hi = self.interval(self.overturned)
        clo, chi = self.interval(self.clearance)
        np.savez(path, format=FORMAT, hs=self.hs, tp=self.tp, heading=self.heading,
                 names=np.array(self.names), members=self.members, duration=self.duration,
                 overturned=self.overturned, clearance=self.clearance,
                 p_overturn=self.p_overturn, p_overturn_low=lo, p_overturn_high=hi,
                 p_clearance=self.p_clearance, p_clearance_low=clo, p_clearance_high=chi,
                 metadata=json.dumps(self.metadata, sort_keys=True))
        return path

    @classmethod
    def load(cls, path: str | pathlib.Path) -> Operability:
        with np.load(path, allow_pickle=False) as z:
            if str(z['format']) != FORMAT:
                raise ValueError(f'{path}: not an operability file ({z["format"]})')
            return cls(hs=z['hs'], tp=z['tp'], heading=z['heading'],
                       names=[str(n) for n in z['names']], members=int(z['members']),
                       duration=float(z['duration']), overturned=z['overturned'],
                       clearance=z['clearance'], metadata=json.loads(str(z['metadata'])))


def _object_dict(o: MonitoredObject) -> dict:
    return {'name': o.name, 'width': o.block.width, 'height': o.block.height,
            'mu_s': o.block.mu_s, 'mu_k': o.block.mu_k, 'yaw': o.yaw,
            'clearance': o.clearance, 'step_tau': o.options.step_tau, 'depth': o.depth}


def _objects_from(dicts: list[dict]) -> list[MonitoredObject]:
    from rocking_monitor.core.block import Block, ModelOptions
    return [MonitoredObject(d['name'], Block(d['width'], d['height'], mu_s=d['mu_s'],
                                             mu_k=d['mu_k']), yaw=d['yaw'],
                            clearance=d['clearance'], depth=d.get('depth', 0.0),
                            options=ModelOptions(step_tau=d['step_tau'])) for d in dicts]


def run_cell(sea: dict, objects: list[dict], members: int, duration: float, rate: float,
             first_seed: int) -> dict:
    """One cell: ``members`` records of sea state ``sea`` (SeaState fields) through the
    objects (dicts of :func:`_object_dict`); member counts of overturning and clearance."""
    objs = _objects_from(objects)
    clearance = np.array([o.clearance for o in objs])
    over = np.zeros(len(objs), dtype=int)
    slid = np.zeros(len(objs), dtype=int)
    for m in range(members):
        s = SeaState(**{**sea, 'seed': first_seed + m})
        deck = deck_motion(s, duration, rate)
        monitor = Monitor(objs)
        f = deck.f
        _, rows = monitor.process_batch(deck.t, f[:, 0], f[:, 1], f[:, 2])
        over += overturned(rows[-1]).astype(int)
        slid += (slide_length(rows) >= clearance).any(axis=0).astype(int)
    return {'overturned': over.tolist(), 'clearance': slid.tolist()}


def operability(objects: Sequence[MonitoredObject], hs: Sequence[float],
                tp: Sequence[float], heading: Sequence[float], duration: float = 600.0,
                members: int = 50, sea: SeaState | None = None, rate: float = 10.0,
                step_tau: float = DEFAULT_STEP_TAU, first_seed: int = 1,
                workers: int | None = None, scheduler: str | None = None,
                checkpoint: str | pathlib.Path | None = None,
                on_progress: Callable[[str, float], None] | None = None) -> Operability:
    """The grid ``hs`` [m] x ``tp`` [s] x ``heading`` [rad] for sea states like ``sea``
    (its vessel and IMU; Rayleigh amplitudes), ``members`` records of ``duration`` [s] at
    ``rate`` [Hz] per cell, the objects' RK4 step no finer than ``step_tau``."""
    if not objects:
        raise ValueError('operability needs at least one object')
    if not (isinstance(members, int) and members >= 1):
        raise ValueError(f'members must be an integer >= 1 (got {members!r})')
    if not (math.isfinite(duration) and duration > 0.0):
        raise ValueError(f'duration must be > 0 s (got {duration!r})')
    axes = [np.asarray(v, dtype=float).ravel() for v in (hs, tp, heading)]
    for name, v in zip(('hs', 'tp', 'heading'), axes):
        if v.size == 0:
            raise ValueError(f'no values given for {name}')
    base = dataclasses.replace(sea or SeaState(), random_amplitudes=True)
    objs = [dataclasses.replace(o, options=dataclasses.replace(
        o.options, step_tau=max(o.options.step_tau, step_tau))) for o in objects]
    cells = [(h, t, d) for h in axes[0] for t in axes[1] for d in axes[2]]
    seas = [dataclasses.asdict(dataclasses.replace(base, hs=float(h), tp=float(t),
                                                   heading=float(d))) for h, t, d in cells]
    for s in seas:
        s['imu_position'] = tuple(s['imu_position'])
        SeaState(**s)  # refuse a bad cell before any work
    odicts = [_object_dict(o) for o in objs]
    args = [(s, odicts, members, float(duration), float(rate), int(first_seed)) for s in seas]
    signature = json.dumps({'format': FORMAT, 'cells': seas, 'objects': odicts,
                            'members': members, 'duration': duration, 'rate': rate,
                            'first_seed': first_seed}, sort_keys=True, default=str)
    res = run_many(run_cell, args, signature, checkpoint, workers, scheduler, 'cells',
                   on_progress)
    shape = (axes[0].size, axes[1].size, axes[2].size, len(objs))
    over = np.array([r['overturned'] for r in res]).reshape(shape)
    slid = np.array([r['clearance'] for r in res]).reshape(shape)
    meta = {'format': FORMAT, 'sea': {k: v for k, v in seas[0].items()
                                      if k not in ('hs', 'tp', 'heading', 'seed')},
            'objects': odicts, 'rate_hz': rate, 'first_seed': first_seed,
            'workers': 'dask ' + scheduler if scheduler else str(workers)}
    return Operability(hs=axes[0], tp=axes[1], heading=axes[2],
                       names=[o.name for o in objs], members=members,
                       duration=float(duration), overturned=over, clearance=slid,
                       metadata=meta)
