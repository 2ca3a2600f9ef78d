"""Streaming model: advance one object or a batch of objects by one deck sample at a time.

This is what the live monitor calls. Between two samples the deck acceleration is linearly
interpolated, and the model takes its own steps (no longer than ``ModelOptions.step_tau``), so
results depend on the input rate only through the interpolation. A batch run of the same
samples (:func:`rocking_monitor.core.simulate.simulate` with a :class:`Sampled` record) gives
bit-identical states.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from rocking_monitor.core import layout as lay
from rocking_monitor.core.block import Block, ModelOptions, parameter_vector
from rocking_monitor.core.kernels.drivers import segment, stream_batch
from rocking_monitor.core.state import BlockState, initial_state


class StreamingModel:
    """Several blocks driven by one stream of deck samples.

    ``update(t, a_h, a_v)`` takes the sample time [s] and the in-plane deck accelerations
    [m/s^2] (scalars shared by all objects, or one per object). The first sample only sets the
    start; each later one advances every object from the previous sample to this one.
    """

    def __init__(self, blocks: Sequence[Block] | Block,
                 options: ModelOptions | Sequence[ModelOptions] | None = None) -> None:
        self.blocks = [blocks] if isinstance(blocks, Block) else list(blocks)
        if not self.blocks:
            raise ValueError('StreamingModel needs at least one Block')
        if options is None or isinstance(options, ModelOptions):
            self.options = [options or ModelOptions()] * len(self.blocks)
        else:
            self.options = list(options)
            if len(self.options) != len(self.blocks):
                raise ValueError(f'need one ModelOptions per block ({len(self.blocks)}), '
                                 f'got {len(self.options)}')
        self.params = np.array([parameter_vector(b, o)
                                for b, o in zip(self.blocks, self.options)])
        self.states = np.zeros((len(self.blocks), lay.N_STATE))
        self._last: tuple[float, np.ndarray, np.ndarray, np.ndarray] | None = None

    @property
    def started(self) -> bool:
        return self._last is not None

    @property
    def t(self) -> float | None:
        """Time of the last sample [s], or None before the first."""
        return None if self._last is None else self._last[0]

    def _per_object(self, name: str, value: float | np.ndarray) -> np.ndarray:
        if isinstance(value, (float, int)):  # the common case, without numpy's broadcasting
            if not math.isfinite(value):
                raise ValueError(f'{name} must be finite (got {value!r})')
            return np.full(len(self.blocks), float(value))
        arr = np.broadcast_to(np.asarray(value, dtype=float), (len(self.blocks),))
        if not np.all(np.isfinite(arr)):
            raise ValueError(f'{name} must be finite (got {value!r})')
        return np.ascontiguousarray(arr)

    def reset(self, t: float, a_h: float | np.ndarray, a_v: float | np.ndarray = 0.0,
              phi_dd: float | np.ndarray = 0.0) -> None:
        """Start (again) at rest from the sample ``(t, a_h, a_v, phi_dd)``."""
        a_h = self._per_object('a_h', a_h)
        a_v = self._per_object('a_v', a_v)
        phi_dd = self._per_object('phi_dd', phi_dd)
        for i, P in enumerate(self.params):
            exc = segment(t, a_h[i], a_v[i], t + 1.0, a_h[i], a_v[i], phi_dd[i], phi_dd[i])
            self.states[i] = initial_state(P, exc, t0=t)
        self._last = (float(t), a_h, a_v, phi_dd)

    def update(self, t: float, a_h: float | np.ndarray, a_v: float | np.ndarray = 0.0,
               phi_dd: float | np.ndarray = 0.0) -> np.ndarray:
        """Advance to the sample ``(t, a_h, a_v, phi_dd)`` (deck accelerations [m/s^2] and the
        deck's angular acceleration [rad/s^2], theta's sense); returns the state array (n,
        N_STATE).

        ``t`` must be later than the previous sample (the caller decides what to do with
        stamps that repeat or go backwards; see :mod:`rocking_monitor.core.monitor`).
        """
        if self._last is None:
            self.reset(t, a_h, a_v, phi_dd)
            return self.states
        t0, a_h0, a_v0, r0 = self._last
        if not t > t0:
            raise ValueError(f'sample time must increase: got t={t!r} after t={t0!r}')
        a_h = self._per_object('a_h', a_h)
        a_v = self._per_object('a_v', a_v)
        phi_dd = self._per_object('phi_dd', phi_dd)
        stream_batch(self.states, self.params, t0, a_h0, a_v0, float(t), a_h, a_v, r0, phi_dd)
        self._last = (float(t), a_h, a_v, phi_dd)
        return self.states

    def state(self, i: int) -> BlockState:
        """Named view of object ``i``'s state."""
        return BlockState.from_vector(self.states[i], self.blocks[i])
