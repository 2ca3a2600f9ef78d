"""A check of the first seconds of deck input against the configuration: is gravity where
the settings say it is, along +z, in m/s^2?

A deck IMU that reports about -g on z (an NED frame, or mounted upside down), one that
reports in g instead of m/s^2, or a ``gravity_included`` setting that does not match the
signal would otherwise give states that are silently wrong (an NED IMU sends every object to
LIFTOFF). The rule looks at the mean specific force over the window: on a deck at sea the
vertical acceleration averages out, so with gravity included the mean ``f_z`` is close to
``+g`` and the mean ``|f|`` too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass
class InputCheck:
    """Feed it samples (time [s], specific force or acceleration [m/s^2]); after
    ``window`` [s] of input, :attr:`problem` says what looks wrong (the likely cause and the
    parameter to set), or is ``''`` when the input agrees with the settings."""

    gravity_included: bool = True
    g: float = 9.80665
    window: float = 2.0
    problem: str | None = None  #: None until the window is full
    _t0: float | None = None
    _sums: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0])

    def add(self, t: float, fx: float, fy: float, fz: float) -> str | None:
        """Take a sample; returns :attr:`problem` (None while the window fills)."""
        if self.problem is not None or not all(map(math.isfinite, (t, fx, fy, fz))):
            return self.problem
        if self._t0 is None:
            self._t0 = t
        s = self._sums
        s[0] += 1.0
        s[1] += fz
        s[2] += math.sqrt(fx * fx + fy * fy + fz * fz)
        if t - self._t0 >= self.window and s[0] >= 10:
            self.problem = self.judge(s[1] / s[0], s[2] / s[0])
        return self.problem

    def judge(self, mean_fz: float, mean_norm: float) -> str:
        """What the window's mean ``f_z`` and mean ``|f|`` [m/s^2] say ('' when fine)."""
        g = self.g
        if self.gravity_included:
            if abs(mean_fz + g) < 0.3 * g:
                return (f'the deck input reports about -g on z (mean f_z {mean_fz:.2f} m/s^2): '
                        'an NED frame or an upside-down mounting; the model needs z up '
                        '(remap or flip the IMU axes)')
            if abs(mean_norm - 1.0) < 0.3 and abs(mean_fz) < 2.0:
                return (f'the deck input looks like g units, not m/s^2 (mean |f| '
                        f'{mean_norm:.3f}); scale it by {g} m/s^2 per g')
            if abs(mean_fz) < 0.3 * g:
                return (f'the deck input holds no gravity (mean f_z {mean_fz:.2f} m/s^2) but '
                        'gravity_included is true: set gravity_included: false')
            if abs(mean_fz - g) > 0.3 * g:
                return (f'the deck input\'s mean f_z is {mean_fz:.2f} m/s^2, not about +g = '
                        f'{g} m/s^2: check the IMU frame and units')
            return ''
        if abs(abs(mean_fz) - g) < 0.3 * g:
            return (f'the deck input holds gravity (mean f_z {mean_fz:.2f} m/s^2) but '
                    'gravity_included is false: set gravity_included: true')
        return ''
