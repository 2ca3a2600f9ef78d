"""The streaming monitor: timestamped deck samples in, per-object states and risk out.

ROS-free, so the live node and the replay tool drive the very same object and a replay of a
recording reproduces the live outputs exactly.

Input is the deck's acceleration in deck axes (x forward, y left, z up), either as the raw
accelerometer *specific force* (includes gravity: ``(0, 0, +g)`` at rest on a level deck;
roll and pitch show up as horizontal components) or as acceleration without gravity. Each
object rocks in the vertical plane through its own x axis, turned by ``yaw`` [rad] from the
deck's x axis; its in-plane horizontal deck acceleration is ``a_h = f_x cos(yaw) + f_y
sin(yaw)`` and its effective gravity ``g' = f_z`` (spec §9).

Sample rules (each counted in :class:`MonitorCounters`):

* a sample with a NaN or infinite component is rejected; the state is untouched;
* a sample whose stamp repeats or goes backwards is rejected;
* a sample with ``|a| > max_accel`` (in any axis, gravity removed) is rejected as implausible;
* a gap longer than ``max_gap`` [s] restarts every object that has not overturned from rest
  at the new sample (the model cannot know what the deck did meanwhile);
* otherwise the objects advance from the previous sample to this one, with the deck
  acceleration linearly interpolated in between.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from rocking_monitor.core import codes as c
from rocking_monitor.core.block import STANDARD_GRAVITY, Block, ModelOptions, parameter_vector
from rocking_monitor.core.dynamics import energy_ratio
from rocking_monitor.core.streaming import StreamingModel


class Risk(IntEnum):
    """Risk level of an object (mirrored in ``msg/RockingState.msg``)."""

    REST = 0
    ROCKING = 1
    SLIDING = 2
    WARNING = 3
    CRITICAL = 4
    OVERTURNED = 5


@dataclass(frozen=True)
class RiskThresholds:
    """When an object is at WARNING or CRITICAL (energy ratio and theta/psi are [1])."""

    warning_energy: float = 0.5
    critical_energy: float = 0.9
    warning_theta_norm: float = 0.5
    critical_theta_norm: float = 0.9

    def __post_init__(self) -> None:
        for name in ('warning_energy', 'critical_energy', 'warning_theta_norm',
                     'critical_theta_norm'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and 0.0 < value <= 1.0):
                raise ValueError(f'{name} must be in (0, 1] (got {value!r})')
        if self.warning_energy > self.critical_energy:
            raise ValueError(f'warning_energy ({self.warning_energy}) must be <= '
                             f'critical_energy ({self.critical_energy})')
        if self.warning_theta_norm > self.critical_theta_norm:
            raise ValueError(f'warning_theta_norm ({self.warning_theta_norm}) must be <= '
                             f'critical_theta_norm ({self.critical_theta_norm})')


@dataclass(frozen=True)
class MonitoredObject:
    """One object on the deck: its block, where it faces, how far it may slide."""

    name: str
    block: Block
    yaw: float = 0.0         # [rad] from the deck's x axis to the object's rocking axis x
    clearance: float = math.inf  # [m] sliding distance that reaches an obstacle
    options: ModelOptions = field(default_factory=ModelOptions)
    thresholds: RiskThresholds = field(default_factory=RiskThresholds)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f'object name must be a non-empty string (got {self.name!r})')
        if not math.isfinite(self.yaw):
            raise ValueError(f'{self.name}: yaw must be finite (got {self.yaw!r})')
        if not self.clearance > 0.0:
            raise ValueError(f'{self.name}: clearance must be > 0 m (got {self.clearance!r})')


@dataclass(frozen=True)
class MonitorSettings:
    """How the monitor reads its input (see the module docstring for the rules)."""

    gravity_included: bool = True  # input is specific force (raw accelerometer)
    g: float = STANDARD_GRAVITY    # [m/s^2] used to remove gravity from specific force
    max_gap: float = 0.5           # [s]
    max_accel: float = 5.0 * STANDARD_GRAVITY  # [m/s^2] plausibility limit, gravity removed

    def __post_init__(self) -> None:
        if not self.max_gap > 0.0:
            raise ValueError(f'max_gap must be > 0 s (got {self.max_gap!r})')
        if not self.max_accel > 0.0:
            raise ValueError(f'max_accel must be > 0 m/s^2 (got {self.max_accel!r})')


@dataclass
class MonitorCounters:
    """What happened to the input so far."""

    accepted: int = 0
    rejected_nonfinite: int = 0
    rejected_stamp: int = 0
    rejected_implausible: int = 0
    gaps: int = 0

    @property
    def rejected(self) -> int:
        return self.rejected_nonfinite + self.rejected_stamp + self.rejected_implausible


@dataclass(frozen=True)
class ObjectStatus:
    """One object's state and risk after a sample (SI units; fields as in RockingState)."""

    name: str
    t: float
    mode: c.Mode
    risk: Risk
    reason: str
    flags: c.Flag
    theta: float
    theta_dot: float
    theta_norm: float
    x: float
    x_dot: float
    net_slide: float
    slip_velocity: float
    energy_ratio: float
    max_theta_norm: float
    max_energy_ratio: float
    max_abs_slide: float
    impacts: int
    significant_impacts: int


class Monitor:
    """Several objects driven by one stream of deck samples."""

    def __init__(self, objects: Sequence[MonitoredObject],
                 settings: MonitorSettings | None = None) -> None:
        if not objects:
            raise ValueError('the monitor needs at least one object')
        names = [o.name for o in objects]
        if len(set(names)) != len(names):
            raise ValueError(f'object names must be unique (got {names})')
        self.objects = list(objects)
        self.settings = settings or MonitorSettings()
        self.counters = MonitorCounters()
        self.model = StreamingModel([o.block for o in objects], [o.options for o in objects])
        self._cos = np.array([math.cos(o.yaw) for o in objects])
        self._sin = np.array([math.sin(o.yaw) for o in objects])
        self._params = [parameter_vector(o.block, o.options) for o in objects]
        n = len(objects)
        self._max_eta = np.zeros(n)
        self._max_slide = np.zeros(n)
        self.statuses: list[ObjectStatus] = []

    def deck_to_objects(self, f_x: float, f_y: float, f_z: float) -> tuple[np.ndarray,
                                                                             np.ndarray]:
        """Per-object ``(a_h, a_v)`` [m/s^2] from one deck sample (see module docstring)."""
        a_h = f_x * self._cos + f_y * self._sin
        a_z = f_z - self.settings.g if self.settings.gravity_included else f_z
        return a_h, np.full(len(self.objects), a_z)

    def process(self, t: float, f_x: float, f_y: float, f_z: float) -> str | None:
        """Take one deck sample at time ``t`` [s]. Returns None when accepted, else the
        reason it was rejected (the state is then unchanged)."""
        values = (t, f_x, f_y, f_z)
        if not all(math.isfinite(v) for v in values):
            self.counters.rejected_nonfinite += 1
            return f'non-finite sample {values!r}'
        last = self.model.t
        if last is not None and t <= last:
            self.counters.rejected_stamp += 1
            return f'stamp {t!r} s does not increase (last accepted {last!r} s)'
        a_z = f_z - self.settings.g if self.settings.gravity_included else f_z
        if max(abs(f_x), abs(f_y), abs(a_z)) > self.settings.max_accel:
            self.counters.rejected_implausible += 1
            return (f'implausible acceleration ({f_x:.4g}, {f_y:.4g}, {a_z:.4g}) m/s^2 beyond '
                    f'{self.settings.max_accel:.4g} m/s^2')
        a_h, a_v = self.deck_to_objects(f_x, f_y, f_z)
        if last is not None and t - last > self.settings.max_gap:
            self.counters.gaps += 1
            self._restart_after_gap(t, a_h, a_v)
        else:
            self.model.update(t, a_h, a_v)
        self.counters.accepted += 1
        self._assess(a_v)
        return None

    def _restart_after_gap(self, t: float, a_h: np.ndarray, a_v: np.ndarray) -> None:
        kept = self.model.states.copy()
        self.model.reset(t, a_h, a_v)
        for i in range(len(self.objects)):
            if kept[i, c.S_MODE] == c.OVERTURNED or kept[i, c.S_MODE] == c.LIFTOFF:
                kept[i, c.S_T] = t
                self.model.states[i] = kept[i]
            else:
                fresh = self.model.states[i]
                fresh[c.S_U] = kept[i, c.S_U]
                fresh[c.S_IMPACTS] = kept[i, c.S_IMPACTS]
                fresh[c.S_SIG_IMPACTS] = kept[i, c.S_SIG_IMPACTS]
                fresh[c.S_MAX_THETA_NORM] = kept[i, c.S_MAX_THETA_NORM]
                fresh[c.S_FLAGS] = int(fresh[c.S_FLAGS]) | int(kept[i, c.S_FLAGS])
                fresh[c.S_U0] = kept[i, c.S_U0]

    def _assess(self, a_v: np.ndarray) -> None:
        statuses = []
        for i, obj in enumerate(self.objects):
            s = self.model.state(i)
            g_eff = obj.block.g + a_v[i]
            eta = energy_ratio(s.theta, s.theta_dot, g_eff, self._params[i])
            flags = s.flags
            if not math.isfinite(eta):
                flags |= c.Flag.ENERGY_UNDEFINED
            else:
                self._max_eta[i] = max(self._max_eta[i], eta)
            self._max_slide[i] = max(self._max_slide[i], abs(s.net_slide))
            risk, reason = assess_risk(obj, s.mode, eta, s.theta_norm, s.net_slide)
            statuses.append(ObjectStatus(
                name=obj.name, t=s.t, mode=s.mode, risk=risk, reason=reason, flags=flags,
                theta=s.theta, theta_dot=s.theta_dot, theta_norm=s.theta_norm, x=s.x,
                x_dot=s.x_dot, net_slide=s.net_slide, slip_velocity=s.u_dot,
                energy_ratio=eta, max_theta_norm=s.max_theta_norm,
                max_energy_ratio=float(self._max_eta[i]),
                max_abs_slide=float(self._max_slide[i]), impacts=s.impacts,
                significant_impacts=s.significant_impacts))
        self.statuses = statuses


def assess_risk(obj: MonitoredObject, mode: c.Mode, eta: float, theta_norm: float,
                net_slide: float) -> tuple[Risk, str]:
    """Risk level and a reason, from the mode and the spec's measures (§7)."""
    th = obj.thresholds
    if mode == c.Mode.OVERTURNED:
        return Risk.OVERTURNED, 'overturning criterion met'
    if mode == c.Mode.LIFTOFF:
        return Risk.CRITICAL, 'normal force reached zero: lift-off, outside the model'
    tn = abs(theta_norm)
    if math.isfinite(eta) and eta >= th.critical_energy:
        return Risk.CRITICAL, f'energy ratio {eta:.3f} >= {th.critical_energy}'
    if tn >= th.critical_theta_norm:
        return Risk.CRITICAL, f'|theta/psi| {tn:.3f} >= {th.critical_theta_norm}'
    if math.isfinite(eta) and eta >= th.warning_energy:
        return Risk.WARNING, f'energy ratio {eta:.3f} >= {th.warning_energy}'
    if tn >= th.warning_theta_norm:
        return Risk.WARNING, f'|theta/psi| {tn:.3f} >= {th.warning_theta_norm}'
    if abs(net_slide) >= obj.clearance:
        return Risk.WARNING, f'slid {abs(net_slide):.3f} m >= clearance {obj.clearance} m'
    if mode in (c.Mode.SLIDE, c.Mode.ROCK_SLIDE):
        return Risk.SLIDING, 'sliding'
    if mode == c.Mode.ROCK:
        return Risk.ROCKING, 'rocking'
    return Risk.REST, 'at rest'
