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
from rocking_monitor.core.kernels import monitor_kernel as k
from rocking_monitor.core.schema import DEFAULT

ROTATION_MODES = ('off', 'gyro', 'angular_accel')  # index = monitor_kernel.ROTATION_*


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

    warning_energy: float = DEFAULT['warning_energy']
    critical_energy: float = DEFAULT['critical_energy']
    warning_theta_norm: float = DEFAULT['warning_theta_norm']
    critical_theta_norm: float = DEFAULT['critical_theta_norm']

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
    yaw: float = DEFAULT['yaw']  # [rad] from the deck's x axis to the object's rocking axis x
    clearance: float = DEFAULT['clearance']  # [m] sliding distance that reaches an obstacle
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
    # the deck's rotation (spec §9, D15): 'off'; 'gyro': angular velocity [rad/s] given,
    # differentiated between samples; 'angular_accel': angular acceleration [rad/s^2] given
    deck_rotation: str = 'off'
    rotation_filter: float = 0.05  # [s] time constant of the low-pass on the angular accel.

    def __post_init__(self) -> None:
        if not (math.isfinite(self.rotation_filter) and self.rotation_filter >= 0.0):
            raise ValueError(f'rotation_filter must be >= 0 s (got {self.rotation_filter!r})')
        if self.deck_rotation not in ROTATION_MODES:
            raise ValueError(f'deck_rotation must be one of {", ".join(ROTATION_MODES)} '
                             f'(got {self.deck_rotation!r})')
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
    stalls: int = 0  #: objects the solver froze (``Mode.STALLED``) and the monitor restarted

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


REASON_TEXT = {
    k.WHY_REST: 'at rest', k.WHY_ROCKING: 'rocking', k.WHY_SLIDING: 'sliding',
    k.WHY_WARN_ETA: 'energy ratio {eta:.3f} >= {th.warning_energy}',
    k.WHY_WARN_THETA: '|theta/psi| {tn:.3f} >= {th.warning_theta_norm}',
    k.WHY_CLEARANCE: 'slid {slide:.3f} m >= clearance {clearance} m',
    k.WHY_CRIT_ETA: 'energy ratio {eta:.3f} >= {th.critical_energy}',
    k.WHY_CRIT_THETA: '|theta/psi| {tn:.3f} >= {th.critical_theta_norm}',
    k.WHY_LIFTOFF: 'normal force reached zero: lift-off, outside the model',
    k.WHY_OVERTURNED: 'overturning criterion met',
    k.WHY_STALLED: 'model stalled (solver could not advance); restarting from rest',
}


def object_row(obj: MonitoredObject) -> np.ndarray:
    """The kernel's row of an object (``monitor_kernel.OBJ_*``): yaw, thresholds, clearance."""
    row = np.zeros(k.OBJ_COLS)
    row[k.OBJ_COS], row[k.OBJ_SIN] = math.cos(obj.yaw), math.sin(obj.yaw)
    th = obj.thresholds
    row[k.OBJ_WARN_ETA], row[k.OBJ_CRIT_ETA] = th.warning_energy, th.critical_energy
    row[k.OBJ_WARN_TN], row[k.OBJ_CRIT_TN] = th.warning_theta_norm, th.critical_theta_norm
    row[k.OBJ_CLEARANCE] = obj.clearance
    return row


class Monitor:
    """Several objects driven by one stream of deck samples.

    :meth:`process` takes one sample (the live node); :meth:`process_batch` a whole record
    (replays). Both run :func:`rocking_monitor.core.kernels.monitor_kernel.monitor_run`, so they
    give bit-identical results.
    """

    def __init__(self, objects: Sequence[MonitoredObject],
                 settings: MonitorSettings | None = None) -> None:
        if not objects:
            raise ValueError('the monitor needs at least one object')
        names = [o.name for o in objects]
        if len(set(names)) != len(names):
            raise ValueError(f'object names must be unique (got {names})')
        self._objects: list[MonitoredObject] = []
        self.objects = objects
        self.settings = settings or MonitorSettings()
        self.params = np.array([parameter_vector(o.block, o.options) for o in objects])
        n = len(objects)
        self.states = np.zeros((n, c.N_STATE))
        self._last = np.zeros((n, k.LAST_COLS))
        self._last[:, k.LAST_T] = math.nan
        self._counts = np.zeros(k.N_COUNTERS, dtype=np.int64)
        self._status = np.full((n, k.OUT_COLS), math.nan)
        self._no_out = np.zeros((0, n, k.OUT_COLS))
        self._one = np.zeros((6, 1))
        self._one_verdict = np.zeros(1, dtype=np.int8)

    @property
    def objects(self) -> list[MonitoredObject]:
        return self._objects

    @objects.setter
    def objects(self, objects: Sequence[MonitoredObject]) -> None:
        """Replace the objects' thresholds, yaw or clearance (not their blocks or number)."""
        if self._objects and [o.block for o in objects] != [o.block for o in self._objects]:
            raise ValueError('the objects\' blocks cannot change while monitoring')
        self._objects = list(objects)
        self._object_rows = np.array([object_row(o) for o in objects])

    @property
    def object_rows(self) -> np.ndarray:
        """The kernel's rows of the objects (n, ``monitor_kernel.OBJ_COLS``)."""
        return self._object_rows

    @property
    def last_rows(self) -> np.ndarray:
        """The last accepted sample per object (n, ``monitor_kernel.LAST_COLS``): what the
        next sample's segment starts from."""
        return self._last

    @property
    def settings(self) -> MonitorSettings:
        return self._settings

    @settings.setter
    def settings(self, settings: MonitorSettings) -> None:
        self._settings = settings
        row = np.zeros(k.SET_COLS)
        row[k.SET_GRAVITY_INCLUDED] = 1.0 if settings.gravity_included else 0.0
        row[k.SET_G] = settings.g
        row[k.SET_MAX_GAP] = settings.max_gap
        row[k.SET_MAX_ACCEL] = settings.max_accel
        row[k.SET_ROTATION] = ROTATION_MODES.index(settings.deck_rotation)
        row[k.SET_ROT_TAU] = settings.rotation_filter
        self._settings_row = row

    @property
    def t(self) -> float | None:
        """Stamp of the last accepted sample [s], or None before the first."""
        t = self._last[0, k.LAST_T]
        return None if math.isnan(t) else float(t)

    @property
    def counters(self) -> MonitorCounters:
        n = self._counts
        return MonitorCounters(accepted=int(n[k.CNT_ACCEPTED]),
                               rejected_nonfinite=int(n[k.CNT_NONFINITE]),
                               rejected_stamp=int(n[k.CNT_STAMP]),
                               rejected_implausible=int(n[k.CNT_IMPLAUSIBLE]),
                               gaps=int(n[k.CNT_GAPS]), stalls=int(n[k.CNT_STALLS]))

    def process_batch(self, t: np.ndarray, f_x: np.ndarray, f_y: np.ndarray, f_z: np.ndarray,
                      w_x: np.ndarray | None = None, w_y: np.ndarray | None = None,
                      store: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Take samples ``t`` [s], ``f_x, f_y, f_z`` [m/s^2] in order, with the deck's
        angular velocity or acceleration ``w_x, w_y`` about its x and y axes when
        ``settings.deck_rotation`` asks for it (zeros otherwise).

        Returns ``(verdict, out)``: per sample ``monitor_kernel.ACCEPTED``,
        ``ACCEPTED_AFTER_GAP`` or a ``REJECT_*`` code, and the statuses ``out`` (m, n,
        OUT_COLS; ``monitor_kernel.O_*`` columns, NaN rows for rejected samples; zero rows when
        ``store`` is False).
        """
        zeros = np.zeros(np.shape(t))
        cols = [np.ascontiguousarray(a, dtype=float) for a in (
            t, f_x, f_y, f_z, zeros if w_x is None else w_x, zeros if w_y is None else w_y)]
        m = cols[0].shape[0]
        if any(a.shape != (m,) for a in cols):
            raise ValueError(f't, f_x, f_y, f_z, w_x, w_y must be 1-D of one length (got '
                             f'{[a.shape for a in cols]})')
        verdict = np.zeros(m, dtype=np.int8)
        out = np.full((m, len(self.objects), k.OUT_COLS), math.nan) if store else self._no_out
        k.monitor_run(self.states, self.params, self._object_rows, self._settings_row,
                      self._last, self._counts, *cols, verdict, out, self._status)
        return verdict, out

    def process_sample(self, t: float, f_x: float, f_y: float, f_z: float, w_x: float = 0.0,
                       w_y: float = 0.0) -> int:
        """The live node's path: one sample through the same kernel as
        :meth:`process_batch`, with no allocation; returns its ``monitor_kernel`` verdict.
        :attr:`status` then holds the objects' rows."""
        one = self._one
        one[:, 0] = (t, f_x, f_y, f_z, w_x, w_y)
        k.monitor_run(self.states, self.params, self._object_rows, self._settings_row,
                      self._last, self._counts, one[0], one[1], one[2], one[3], one[4], one[5],
                      self._one_verdict, self._no_out, self._status)
        return int(self._one_verdict[0])

    @property
    def status(self) -> np.ndarray:
        """The objects' output rows after the last accepted sample (n, OUT_COLS); the
        monitor's own array, overwritten by the next sample (:attr:`status_rows` copies)."""
        return self._status

    def process(self, t: float, f_x: float, f_y: float, f_z: float, w_x: float = 0.0,
                w_y: float = 0.0) -> str | None:
        """Take one deck sample at time ``t`` [s]. Returns None when accepted, else the
        reason it was rejected (the state is then unchanged)."""
        last = self.t
        v = self.process_sample(t, f_x, f_y, f_z, w_x, w_y)
        if v == k.ACCEPTED or v == k.ACCEPTED_AFTER_GAP:
            return None
        return self.rejection_text(v, t, f_x, f_y, f_z, w_x, w_y, last)

    def rejection_text(self, verdict: int, t: float, f_x: float, f_y: float, f_z: float,
                       w_x: float = 0.0, w_y: float = 0.0, last: float | None = None) -> str:
        """Why a sample got ``verdict`` (a ``monitor_kernel.REJECT_*`` code), in words."""
        if verdict == k.REJECT_NONFINITE:
            return f'non-finite sample {(t, f_x, f_y, f_z, w_x, w_y)!r}'
        if verdict == k.REJECT_STAMP:
            return f'stamp {t!r} s does not increase (last accepted {last or self.t!r} s)'
        a_z = f_z - self.settings.g if self.settings.gravity_included else f_z
        return (f'implausible acceleration ({f_x:.4g}, {f_y:.4g}, {a_z:.4g}) m/s^2 beyond '
                f'{self.settings.max_accel:.4g} m/s^2')

    @property
    def status_rows(self) -> np.ndarray:
        """A copy of each object's status after the last accepted sample (n, OUT_COLS)."""
        return self._status.copy()

    @property
    def statuses(self) -> list[ObjectStatus]:
        """Each object's status after the last accepted sample (empty before the first)."""
        if self.t is None:
            return []
        return [object_status(obj, row) for obj, row in zip(self.objects, self._status)]


def object_status(obj: MonitoredObject, row: np.ndarray) -> ObjectStatus:
    """Name one row of ``monitor_kernel`` output (``O_*`` columns) for object ``obj``."""
    return ObjectStatus(
        name=obj.name, t=float(row[k.O_T]), mode=c.Mode(int(row[k.O_MODE])),
        risk=Risk(int(row[k.O_RISK])), reason=reason_text(obj, row), flags=c.Flag(
            int(row[k.O_FLAGS])), theta=float(row[k.O_THETA]),
        theta_dot=float(row[k.O_THETA_DOT]), theta_norm=float(row[k.O_THETA_NORM]),
        x=float(row[k.O_X]), x_dot=float(row[k.O_X_DOT]), net_slide=float(row[k.O_NET_SLIDE]),
        slip_velocity=float(row[k.O_SLIP_V]), energy_ratio=float(row[k.O_ETA]),
        max_theta_norm=float(row[k.O_MAX_THETA_NORM]), max_energy_ratio=float(row[k.O_MAX_ETA]),
        max_abs_slide=float(row[k.O_MAX_SLIDE]), impacts=int(row[k.O_IMPACTS]),
        significant_impacts=int(row[k.O_SIG_IMPACTS]))


def reason_text(obj: MonitoredObject, row: np.ndarray) -> str:
    """Why the object is at its risk level, with the measure and the threshold."""
    return REASON_TEXT[int(row[k.O_REASON])].format(
        eta=row[k.O_ETA], tn=abs(row[k.O_THETA_NORM]), slide=abs(row[k.O_NET_SLIDE]),
        clearance=obj.clearance, th=obj.thresholds)


def assess_risk(obj: MonitoredObject, mode: c.Mode, eta: float, theta_norm: float,
                net_slide: float) -> tuple[Risk, str]:
    """Risk level and a reason, from the mode and the spec's measures (§7)."""
    risk, why = k.risk_level(int(mode), float(eta), float(theta_norm), float(net_slide),
                             object_row(obj))
    row = np.zeros(k.OUT_COLS)
    row[k.O_REASON], row[k.O_ETA], row[k.O_THETA_NORM] = why, eta, theta_norm
    row[k.O_NET_SLIDE] = net_slide
    return Risk(risk), reason_text(obj, row)
