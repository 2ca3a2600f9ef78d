"""Checks of the deck input against the configuration.

:class:`InputCheck` looks at the first seconds, and then every ``repeat`` seconds: is
gravity where the settings say it is, along +z, in m/s^2? :class:`RotationCheck` watches,
for as long as the input runs, whether the rotation input can carry the lever arms of
objects that stand away from the IMU.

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
    parameter to set), or is ``''`` when the input agrees with the settings. Then, with
    ``repeat`` [s] > 0, every ``repeat`` s of input is judged again and :attr:`problem` is
    the latest window's: an IMU that turns to g units or upside down later (a driver
    restart, a remount) gave wrong states under an input status of OK. Why 20 s (the
    node's): several wave periods, so a heaving deck's vertical acceleration averages out
    far inside the 30 % the rule allows (a 0.3 g heave of 8 s period leaves at most 4 % of
    g in a 20 s mean, up to 12 % in 2 s)."""

    gravity_included: bool = True
    g: float = 9.80665
    window: float = 2.0
    repeat: float = 0.0
    problem: str | None = None  #: None until the first window is full
    _t0: float | None = None
    _sums: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0])

    def add(self, t: float, fx: float, fy: float, fz: float) -> str | None:
        """Take a sample; returns :attr:`problem` (None while the first window fills)."""
        if (self.problem is not None and not self.repeat > 0.0) or not all(
                map(math.isfinite, (t, fx, fy, fz))):
            return self.problem
        s = self._sums
        if self._t0 is None or t < self._t0:  # a window's first sample, or a clock step
            self._t0 = t
            s[:] = [0.0, 0.0, 0.0, 0.0]
        s[0] += 1.0
        s[1] += fz
        s[2] += math.sqrt(fx * fx + fy * fy + fz * fz)
        span = self.window if self.problem is None else self.repeat
        if t - self._t0 >= span and s[0] >= 10:
            self.problem = self.judge(s[1] / s[0], s[2] / s[0])
            self._t0 = None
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


ROTATION_WINDOW = 10.0  # [s] of input judged at a time
MOVING_STD = 0.05       # [m/s^2] horizontal specific force spread that means the deck moves


@dataclass
class RotationCheck:
    """Is the rotation input usable for the lever arms of ``away`` (objects not at the
    IMU)? Feed it accepted samples (time [s], specific force and rotation input in deck
    axes); every ``window`` [s] :attr:`problem` is judged again: a rotation input that stays
    exactly constant (a gyro stuck at zero, an AccelStamped without angular terms) while the
    horizontal specific force shows the deck moving means the transfer to those objects
    adds nothing, and they are excited as if at the IMU. ``''`` while the input is usable,
    None before the first window is full. :attr:`note` is a standing caveat (the
    centripetal term, left out when only the angular acceleration is given)."""

    away: tuple[str, ...]
    deck_rotation: str = 'gyro'
    window: float = ROTATION_WINDOW
    problem: str | None = None
    _t0: float | None = None
    _n: int = 0
    _first: tuple[float, float, float] = (0.0, 0.0, 0.0)
    _constant: bool = True
    _sums: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0])

    @property
    def note(self) -> str:
        if self.deck_rotation == 'angular_accel':
            return ('deck_rotation angular_accel gives no angular velocity: the centripetal '
                    'term omega x (omega x r) of the lever arm is left out for '
                    f'{", ".join(self.away)}')
        return ''

    def add(self, t: float, fx: float, fy: float, wx: float, wy: float, wz: float
            ) -> str | None:
        """Take an accepted sample; returns :attr:`problem`."""
        if self._t0 is None:
            self._t0, self._first = t, (wx, wy, wz)
        if self._constant and (wx, wy, wz) != self._first:
            self._constant = False
        s = self._sums
        s[0] += fx
        s[1] += fx * fx
        s[2] += fy
        s[3] += fy * fy
        self._n += 1
        if t - self._t0 >= self.window and self._n >= 10:
            n = self._n
            spread = math.sqrt(max(s[1] / n - (s[0] / n) ** 2, 0.0)
                               + max(s[3] / n - (s[2] / n) ** 2, 0.0))
            self.problem = self.judge(self._constant, spread)
            self._t0, self._n, self._constant = None, 0, True
            self._sums = [0.0, 0.0, 0.0, 0.0]
        return self.problem

    def judge(self, constant: bool, spread: float) -> str:
        """What a window says: ``constant`` rotation input, horizontal spread [m/s^2]."""
        if constant and spread > MOVING_STD:
            what = 'angular rate' if self.deck_rotation == 'gyro' else 'angular acceleration'
            return (f'the deck input\'s {what} stayed constant at {self._first} for '
                    f'{self.window:g} s while its specific force moved (horizontal std '
                    f'{spread:.2f} m/s^2): a stuck or missing rotation sensor; '
                    f'{", ".join(self.away)} stand away from the IMU (parameters x, y, z and '
                    'imu_x, imu_y, imu_z) and are excited as if at the IMU')
        return ''
