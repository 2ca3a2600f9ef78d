"""Deck excitations: harmonic (SI or the paper's units) and sampled records.

The paper writes ``a_{h,v} = A_{h,v} psi g sin(Omega tau + Phi)`` with ``tau = p t``; the
classes here hold SI amplitudes [m/s^2], angular frequencies [rad/s] and phases [rad], and
:meth:`Harmonic.paper` converts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rocking_monitor.core import layout as lay
from rocking_monitor.core.block import Block


@dataclass(frozen=True)
class Harmonic:
    """``a_h = a_h_amp sin(omega_h t + phase_h)``, ``a_v = a_v_amp sin(omega_v t + phase_v)``.

    Amplitudes in m/s^2, angular frequencies in rad/s (``omega_v`` defaults to ``omega_h``),
    phases in rad. ``a_v`` is upward deck acceleration (effective gravity ``g + a_v``).
    Optionally the deck's angular acceleration about the axis normal to the rocking plane,
    in the sense of theta: ``phi_dd = phi_dd_amp sin(omega_phi t + phase_phi)`` [rad/s^2]
    (the Euler moment of spec §9; ``omega_phi`` defaults to ``omega_h``).
    """

    a_h_amp: float
    omega_h: float
    phase_h: float = 0.0
    a_v_amp: float = 0.0
    omega_v: float | None = None
    phase_v: float = 0.0
    phi_dd_amp: float = 0.0
    omega_phi: float | None = None
    phase_phi: float = 0.0

    def __post_init__(self) -> None:
        if self.omega_v is None:
            object.__setattr__(self, 'omega_v', self.omega_h)
        if self.omega_phi is None:
            object.__setattr__(self, 'omega_phi', self.omega_h)
        for name in ('a_h_amp', 'omega_h', 'phase_h', 'a_v_amp', 'omega_v', 'phase_v',
                     'phi_dd_amp', 'omega_phi', 'phase_phi'):
            value = getattr(self, name)
            if not math.isfinite(float(value)):
                raise ValueError(f'{name} must be finite (got {value!r})')
        if self.omega_h <= 0.0 or self.omega_v <= 0.0 or self.omega_phi <= 0.0:
            raise ValueError(f'omega_h, omega_v and omega_phi must be > 0 rad/s (got '
                             f'{self.omega_h!r}, {self.omega_v!r}, {self.omega_phi!r})')

    @classmethod
    def paper(cls, block: Block, A_h: float, Omega: float, A_v: float = 0.0,  # noqa: N803
              Phi: float = 0.0, Omega_v: float | None = None,  # noqa: N803
              Phi_v: float | None = None) -> Harmonic:  # noqa: N803
        """From the paper's normalized amplitudes (multiples of ``psi g``) and frequency
        ratio ``Omega = omega / p``; the vertical motion shares Omega and Phi by default."""
        scale = block.psi * block.g
        return cls(a_h_amp=A_h * scale, omega_h=Omega * block.p, phase_h=Phi,
                   a_v_amp=A_v * scale, omega_v=(Omega if Omega_v is None else Omega_v) * block.p,
                   phase_v=Phi if Phi_v is None else Phi_v)

    @property
    def period(self) -> float:
        """Period of the horizontal motion [s]."""
        return 2.0 * math.pi / self.omega_h

    def vector(self) -> np.ndarray:
        """Kernel excitation vector (``layout.EXC_*``; see
        :func:`rocking_monitor.core.kernels.dynamics.deck_accel`)."""
        exc = np.zeros(lay.EXC_LEN)
        exc[lay.EXC_KIND] = lay.EXC_HARMONIC
        exc[[lay.EXC_A_H, lay.EXC_W_H, lay.EXC_PHI_H]] = self.a_h_amp, self.omega_h, self.phase_h
        exc[[lay.EXC_A_V, lay.EXC_W_V, lay.EXC_PHI_V]] = self.a_v_amp, self.omega_v, self.phase_v
        exc[[lay.EXC_A_R, lay.EXC_W_R, lay.EXC_PHI_R]] = (self.phi_dd_amp, self.omega_phi,
                                                          self.phase_phi)
        return exc

    def __call__(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Deck acceleration ``(a_h, a_v)`` [m/s^2] at times ``t`` [s]."""
        t = np.asarray(t, dtype=float)
        return (self.a_h_amp * np.sin(self.omega_h * t + self.phase_h),
                self.a_v_amp * np.sin(self.omega_v * t + self.phase_v))

    def sampled(self, t: np.ndarray) -> Sampled:
        """This motion sampled at times ``t`` [s] (linear interpolation in between)."""
        a_h, a_v = self(t)
        phi_dd = self.phi_dd_amp * np.sin(self.omega_phi * np.asarray(t, dtype=float) +
                                          self.phase_phi)
        return Sampled(t, a_h, a_v, phi_dd)


class Sampled:
    """A sampled deck acceleration record, linearly interpolated; zero outside (D11).

    ``t`` [s] strictly increasing; ``a_h``, ``a_v`` [m/s^2] and optionally the deck's angular
    acceleration ``phi_dd`` [rad/s^2] (theta's sense, spec §9), finite, same length.
    """

    def __init__(self, t: np.ndarray, a_h: np.ndarray, a_v: np.ndarray | None = None,
                 phi_dd: np.ndarray | None = None) -> None:
        t = np.ascontiguousarray(t, dtype=float)
        a_h = np.ascontiguousarray(a_h, dtype=float)
        a_v = np.zeros_like(a_h) if a_v is None else np.ascontiguousarray(a_v, dtype=float)
        phi_dd = np.zeros_like(a_h) if phi_dd is None else np.ascontiguousarray(phi_dd,
                                                                                 dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise ValueError(f't must be a 1-D array of at least 2 samples (got shape {t.shape})')
        if a_h.shape != t.shape or a_v.shape != t.shape or phi_dd.shape != t.shape:
            raise ValueError(f'a_h, a_v and phi_dd must have the shape of t {t.shape} '
                             f'(got {a_h.shape}, {a_v.shape} and {phi_dd.shape})')
        for name, arr in (('t', t), ('a_h', a_h), ('a_v', a_v), ('phi_dd', phi_dd)):
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                raise ValueError(f'{name} must be finite; sample {bad[0]} is {arr[bad[0]]!r}')
        steps = np.diff(t)
        if np.any(steps <= 0.0):
            i = int(np.flatnonzero(steps <= 0.0)[0])
            raise ValueError(f't must be strictly increasing; t[{i + 1}]={t[i + 1]!r} '
                             f'follows t[{i}]={t[i]!r}')
        self.t = t
        self.a_h = a_h
        self.a_v = a_v
        self.phi_dd = phi_dd

    def __call__(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Deck acceleration ``(a_h, a_v)`` [m/s^2] at times ``t`` [s]."""
        return (np.interp(t, self.t, self.a_h, left=0.0, right=0.0),
                np.interp(t, self.t, self.a_v, left=0.0, right=0.0))

    def mirrored(self) -> Sampled:
        """The same record with the horizontal acceleration reversed."""
        return Sampled(self.t, -self.a_h, self.a_v, -self.phi_dd)
