"""The streaming monitor: timestamped deck samples in, per-object states and risk out.

ROS-free, so the live node and the replay tool drive the very same object and a replay of a
recording reproduces the live outputs exactly.

Input is the deck's acceleration in deck axes (x forward, y left, z up), either as the raw
accelerometer *specific force* (includes gravity: ``(0, 0, +g)`` at rest on a level deck;
roll and pitch show up as horizontal components) or as acceleration without gravity. Each
object rocks in the vertical plane through its own x axis, turned by ``yaw`` [rad] from the
deck's x axis; its in-plane horizontal deck acceleration is ``a_h = f_x cos(yaw) + f_y
sin(yaw)`` and its effective gravity ``g' = f_z`` (spec §9). An object given a footprint
``depth`` also rocks in the plane across it (turned +90 deg, width ``depth``), and its base
slides as one 2-D motion under one Coulomb cone (docs/model.md, "Two planes").

Sample rules (each counted in :class:`MonitorCounters`):

* a sample with a NaN or infinite component is rejected; the state is untouched;
* a sample whose stamp repeats or goes backwards is rejected, unless such samples, each
  after the one before, have gone on for more than ``max_gap`` of their stamps: the deck's
  clock stepped back (or the stamps accepted last were a glitch ahead of it), and the
  monitor goes on from there as after a gap (counted in ``steps_back`` and ``gaps``);
* a sample with ``|a| > max_accel`` (in any axis, gravity removed) is rejected as implausible;
* a gap longer than ``max_gap`` [s] restarts every object that has not overturned from rest
  at the new sample (the model cannot know what the deck did meanwhile);
* otherwise the objects advance from the previous sample to this one, with the deck
  acceleration linearly interpolated in between.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.block import STANDARD_GRAVITY, Block, ModelOptions, parameter_vector
from rocking_monitor.core.codes import Risk
from rocking_monitor.core.kernels import monitor_kernel as k
from rocking_monitor.core.schema import DEFAULT
from rocking_monitor.core.state_fields import STATE_FIELDS

ROTATION_MODES = ('off', 'gyro', 'angular_accel')  # index = codes.ROTATION_*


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


Vector3 = tuple[float, float, float]


def _vector(value: object, what: str) -> Vector3:
    """``value`` as a finite 3-tuple of floats, or ValueError naming ``what``."""
    try:
        v = tuple(float(x) for x in value)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        v = ()
    if len(v) != 3 or not all(math.isfinite(x) for x in v):
        raise ValueError(f'{what} must be three finite numbers (got {value!r})')
    return v  # type: ignore[return-value]


@dataclass(frozen=True)
class MonitoredObject:
    """One object on the deck: its block, where it faces and stands, how far it may slide.

    ``position`` [m] is its base centre in the deck frame (REP-103: x forward, y to port, z
    up), the frame the sensor's position is given in (:class:`MonitorSettings`); the object
    is excited there (rigid-body transfer from the sensor, :mod:`kernels.deck_input`).
    """

    name: str
    block: Block
    yaw: float = DEFAULT['yaw']  # [rad] from the deck's x axis to the object's rocking axis x
    clearance: float = DEFAULT['clearance']  # [m] sliding distance that reaches an obstacle
    options: ModelOptions = field(default_factory=ModelOptions)
    thresholds: RiskThresholds = field(default_factory=RiskThresholds)
    position: Vector3 = (DEFAULT['x'], DEFAULT['y'], DEFAULT['z'])
    depth: float = DEFAULT['depth']  # [m] footprint across the rocking axis; 0: planar object

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f'object name must be a non-empty string (got {self.name!r})')
        if not math.isfinite(self.yaw):
            raise ValueError(f'{self.name}: yaw must be finite (got {self.yaw!r})')
        if not self.clearance > 0.0:
            raise ValueError(f'{self.name}: clearance must be > 0 m (got {self.clearance!r})')
        if not (math.isfinite(self.depth) and (self.depth == 0.0 or self.depth >= 1e-6)):
            raise ValueError(f'{self.name}: depth must be >= 1e-6 m, or 0 for a planar '
                             f'object (got {self.depth!r})')
        object.__setattr__(self, 'position', _vector(self.position, f'{self.name}: position'))


@dataclass(frozen=True)
class MonitorSettings:
    """How the monitor reads its input (see the module docstring for the rules)."""

    gravity_included: bool = True  # input is specific force (raw accelerometer)
    g: float = STANDARD_GRAVITY    # [m/s^2] used to remove gravity from specific force
    max_gap: float = 0.5           # [s]
    max_accel: float = 49.03325    # [m/s^2] plausibility limit, gravity removed (5 g)
    # the deck's rotation (spec §9, D15): 'off'; 'gyro': angular velocity [rad/s] given,
    # differentiated between samples; 'angular_accel': angular acceleration [rad/s^2] given
    deck_rotation: str = 'off'
    rotation_filter: float = 0.05  # [s] time constant of the low-pass on the angular accel.
    # where the sensor is [m] (deck frame) and how it is mounted: roll, pitch, yaw [rad] of
    # its axes against the deck's (URDF/REP-103 fixed axes: R = Rz(yaw) Ry(pitch) Rx(roll),
    # v_deck = R v_sensor)
    imu_position: Vector3 = (0.0, 0.0, 0.0)
    imu_mounting: Vector3 = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'imu_position', _vector(self.imu_position, 'imu_position'))
        object.__setattr__(self, 'imu_mounting', _vector(self.imu_mounting, 'imu_mounting'))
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
    #: times the deck's stamps stepped back (a run of samples behind the last accepted one
    #: longer than ``max_gap``; each also a gap: the objects restarted from rest)
    steps_back: int = 0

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
    # the plane across the object's axis (None without a depth; the same units as above)
    plane: str = 'along'  #: the plane whose state sets the risk: 'along' or 'across'
    mode_across: c.Mode | None = None
    theta_across: float | None = None
    theta_dot_across: float | None = None
    theta_norm_across: float | None = None
    net_slide_across: float | None = None
    slip_velocity_across: float | None = None
    energy_ratio_across: float | None = None
    max_theta_norm_across: float | None = None

REASON_TEXT = {
    c.WHY_REST: 'at rest', c.WHY_ROCKING: 'rocking', c.WHY_SLIDING: 'sliding',
    c.WHY_WARN_ETA: 'energy ratio {eta:.3f} >= {th.warning_energy}',
    c.WHY_WARN_THETA: '|theta/psi| {tn:.3f} >= {th.warning_theta_norm}',
    c.WHY_CLEARANCE: 'slid {slide:.3f} m >= clearance {clearance} m',
    c.WHY_CRIT_ETA: 'energy ratio {eta:.3f} >= {th.critical_energy}',
    c.WHY_CRIT_THETA: '|theta/psi| {tn:.3f} >= {th.critical_theta_norm}',
    c.WHY_LIFTOFF: 'normal force reached zero: lift-off, outside the model',
    c.WHY_OVERTURNED: 'overturning criterion met',
    c.WHY_STALLED: 'model stalled (solver could not advance); restarting from rest',
}


def mounting_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """The rotation from a sensor's axes to the deck's, ``R = Rz(yaw) Ry(pitch) Rx(roll)``
    [rad] (URDF/REP-103 fixed axes). Entries within round-off of 0 or +-1 are made exact, so
    a sensor mounted at right angles (90 deg yaw, 180 deg roll) reads as the unrotated one."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    R = np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                  [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                  [-sp, cp * sr, cp * cr]])
    for exact in (0.0, 1.0, -1.0):
        R[np.abs(R - exact) <= 4.0 * np.finfo(float).eps] = exact
    return R


def lever_arm_problem(objects: Sequence[MonitoredObject], settings: MonitorSettings) -> str:
    """Why the objects' positions cannot be used with these settings ('' when they can): the
    transfer from the sensor needs the deck's rotation."""
    away = [o.name for o in objects if o.position != settings.imu_position]
    if away and settings.deck_rotation == 'off':
        return (f'{", ".join(away)} stand away from the IMU (lever arm) but deck_rotation is '
                "off: the transfer to each object needs the deck's angular rate; set "
                'deck_rotation: gyro (Imu) or angular_accel (AccelStamped), or put the '
                'objects at the IMU position')
    return ''


def across_block(obj: MonitoredObject) -> Block:
    """The block an object with a depth shows in the plane across its axis: width ``depth``,
    the same height and friction (its own B/H, thresholds and impact law follow)."""
    return replace(obj.block, width=obj.depth)


def object_row(obj: MonitoredObject) -> np.ndarray:
    """The kernel's row of an object's along plane (``layout.OBJ_*``): yaw, thresholds,
    clearance, position, friction; unpaired."""
    row = np.zeros(lay.OBJ_COLS)
    row[lay.OBJ_COS], row[lay.OBJ_SIN] = math.cos(obj.yaw), math.sin(obj.yaw)
    row[lay.OBJ_ACROSS] = row[lay.OBJ_OWNER] = -1.0
    b = obj.block
    row[lay.OBJ_MU_S], row[lay.OBJ_MU_K] = b.mu_s, b.mu_k
    row[lay.OBJ_MU_S_IMPACT], row[lay.OBJ_MU_K_IMPACT] = b.mu_s_impact, b.mu_k_impact
    th = obj.thresholds
    row[lay.OBJ_WARN_ETA], row[lay.OBJ_CRIT_ETA] = th.warning_energy, th.critical_energy
    row[lay.OBJ_WARN_TN], row[lay.OBJ_CRIT_TN] = th.warning_theta_norm, th.critical_theta_norm
    row[lay.OBJ_CLEARANCE] = obj.clearance
    row[lay.OBJ_X], row[lay.OBJ_Y], row[lay.OBJ_Z] = obj.position
    return row


def plane_rows(objects: Sequence[MonitoredObject]) -> np.ndarray:
    """The kernel's rows of every plane: the objects' along planes in order, then the across
    plane of each object with a depth, paired both ways (``OBJ_ACROSS``, ``OBJ_OWNER``).

    The across plane's axis is the object's y axis: its yaw's cosine and sine are the along
    plane's turned +90 deg exactly, ``(-sin, cos)``, so an excitation along one footprint axis
    gives exactly zero across the other."""
    rows = [object_row(o) for o in objects]
    for i, obj in enumerate(objects):
        if obj.depth > 0.0:
            j = len(rows)
            across = rows[i].copy()
            across[lay.OBJ_COS], across[lay.OBJ_SIN] = -rows[i][lay.OBJ_SIN], rows[i][lay.OBJ_COS]
            across[lay.OBJ_OWNER], rows[i][lay.OBJ_ACROSS] = i, j
            rows.append(across)
    return np.array(rows)


def plane_params(objects: Sequence[MonitoredObject]) -> np.ndarray:
    """The kernel parameter vectors of every plane, in :func:`plane_rows`' order."""
    blocks = [(o.block, o.options) for o in objects]
    blocks += [(across_block(o), o.options) for o in objects if o.depth > 0.0]
    return np.array([parameter_vector(b, opt) for b, opt in blocks])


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
        self.params = plane_params(objects)
        n = len(objects)
        planes = self.params.shape[0]
        self.states = np.zeros((planes, lay.N_STATE))
        problem = lever_arm_problem(objects, self.settings)
        if problem:
            raise ValueError(problem)
        self._last = np.zeros((planes, lay.LAST_COLS))
        self._last[:, lay.LAST_T] = math.nan
        self._deck = np.zeros(lay.DECK_COLS)
        self._deck[[lay.DECK_BEHIND_FIRST, lay.DECK_BEHIND_LAST]] = math.nan
        self._counts = np.zeros(lay.N_COUNTERS, dtype=np.int64)
        self._status = np.full((n, lay.STATUS_COLS), math.nan)
        self._across = np.empty(lay.STATUS_COLS)  # the kernel's scratch for an across plane
        self._no_out = np.zeros((0, n, lay.STATUS_COLS))
        self._one = np.zeros((1, lay.SAMPLE_COLS))
        self._one_verdict = np.zeros(1, dtype=np.int8)

    @property
    def objects(self) -> list[MonitoredObject]:
        return self._objects

    @objects.setter
    def objects(self, objects: Sequence[MonitoredObject]) -> None:
        """Replace the objects' thresholds, yaw or clearance (not their blocks, depths or
        number)."""
        if self._objects and [(o.block, o.depth) for o in objects] != [
                (o.block, o.depth) for o in self._objects]:
            raise ValueError('the objects\' blocks and depths cannot change while monitoring')
        self._objects = list(objects)
        self._object_rows = plane_rows(objects)

    @property
    def object_rows(self) -> np.ndarray:
        """The kernel's rows of the planes (planes, ``layout.OBJ_COLS``): the n objects'
        along planes, then the across planes of those with a depth (:func:`plane_rows`);
        ``states``, ``params`` and :attr:`last_rows` have the same rows."""
        return self._object_rows

    @property
    def last_rows(self) -> np.ndarray:
        """The last accepted sample per plane (planes, ``layout.LAST_COLS``): what the
        next sample's segment starts from (``LAST_T`` on the model's clock, see
        :attr:`clock_origin`)."""
        return self._last

    @property
    def settings(self) -> MonitorSettings:
        return self._settings

    @settings.setter
    def settings(self, settings: MonitorSettings) -> None:
        self._settings = settings
        row = np.zeros(lay.SET_COLS)
        row[lay.SET_GRAVITY_INCLUDED] = 1.0 if settings.gravity_included else 0.0
        row[lay.SET_G] = settings.g
        row[lay.SET_MAX_GAP] = settings.max_gap
        row[lay.SET_MAX_ACCEL] = settings.max_accel
        row[lay.SET_ROTATION] = ROTATION_MODES.index(settings.deck_rotation)
        row[lay.SET_ROT_TAU] = settings.rotation_filter
        row[lay.SET_IMU_X], row[lay.SET_IMU_Y], row[lay.SET_IMU_Z] = settings.imu_position
        R = mounting_matrix(*settings.imu_mounting)
        row[lay.SET_MOUNTED] = 0.0 if np.array_equal(R, np.eye(3)) else 1.0
        row[lay.SET_R00:lay.SET_R22 + 1] = R.ravel()
        self._settings_row = row
        self._mounting = R if row[lay.SET_MOUNTED] else None

    @property
    def settings_row(self) -> np.ndarray:
        """The kernel's row of the settings (``layout.SET_COLS``)."""
        return self._settings_row

    @property
    def deck_row(self) -> np.ndarray:
        """The deck's rotation at the last accepted sample and the clock's origin
        (``layout.DECK_COLS``)."""
        return self._deck

    def to_deck(self, x: np.ndarray | float, y: np.ndarray | float, z: np.ndarray | float
                ) -> tuple:
        """Sensor-axes vectors ``(x, y, z)`` (floats or arrays) in deck axes, as the kernel
        computes them (the same sums in the same order); unchanged when not mounted
        rotated."""
        R = self._mounting
        if R is None:
            return x, y, z
        return (R[0, 0] * x + R[0, 1] * y + R[0, 2] * z, R[1, 0] * x + R[1, 1] * y + R[1, 2] * z,
                R[2, 0] * x + R[2, 1] * y + R[2, 2] * z)

    @property
    def t(self) -> float | None:
        """Stamp of the last accepted sample [s], or None before the first."""
        t = self._last[0, lay.LAST_T]
        return None if math.isnan(t) else float(t + self._deck[lay.DECK_T_ORIGIN])

    @property
    def clock_origin(self) -> float:
        """The stamp [s] the model's time counts from (``states[:, S_T]`` and
        ``last_rows[:, LAST_T]`` are stamps minus it; 0 before the first sample)."""
        return float(self._deck[lay.DECK_T_ORIGIN])

    @property
    def counters(self) -> MonitorCounters:
        n = self._counts
        return MonitorCounters(accepted=int(n[lay.CNT_ACCEPTED]),
                               rejected_nonfinite=int(n[lay.CNT_NONFINITE]),
                               rejected_stamp=int(n[lay.CNT_STAMP]),
                               rejected_implausible=int(n[lay.CNT_IMPLAUSIBLE]),
                               gaps=int(n[lay.CNT_GAPS]), stalls=int(n[lay.CNT_STALLS]),
                               steps_back=int(n[lay.CNT_STEPS_BACK]))

    def process_batch(self, t: np.ndarray, f_x: np.ndarray, f_y: np.ndarray, f_z: np.ndarray,
                      w_x: np.ndarray | None = None, w_y: np.ndarray | None = None,
                      store: bool = True, w_z: np.ndarray | None = None
                      ) -> tuple[np.ndarray, np.ndarray]:
        """Take samples ``t`` [s], ``f_x, f_y, f_z`` [m/s^2] in order, with the deck's
        angular velocity or acceleration ``w_x, w_y, w_z`` about the sensor's axes when
        ``settings.deck_rotation`` asks for it (zeros otherwise; ``w_z`` counts only for
        objects away from the sensor).

        Returns ``(verdict, out)``: per sample ``codes.ACCEPTED``,
        ``ACCEPTED_AFTER_GAP`` or a ``REJECT_*`` code, and the statuses ``out`` (m, n,
        STATUS_COLS; ``layout.STATUS_*`` columns, NaN rows for rejected samples; zero rows when
        ``store`` is False).
        """
        samples = self._samples(t, f_x, f_y, f_z, w_x, w_y, w_z)
        m = samples.shape[0]
        verdict = np.zeros(m, dtype=np.int8)
        out = (np.full((m, len(self.objects), lay.STATUS_COLS), math.nan) if store
               else self._no_out)
        k.monitor_run(self.states, self.params, self._object_rows, self._settings_row,
                      self._last, self._deck, self._counts, samples, verdict, out,
                      self._status, self._across)
        return verdict, out

    def excitations(self, t: np.ndarray, f_x: np.ndarray, f_y: np.ndarray, f_z: np.ndarray,
                    w_x: np.ndarray | None = None, w_y: np.ndarray | None = None,
                    w_z: np.ndarray | None = None) -> np.ndarray:
        """What each plane is excited by at each sample, by the monitor's input rule and
        without touching its state: (m, planes, 3) ``a_h``, ``a_v`` [m/s^2] in the plane
        where the object stands and the deck's ``phi_dd`` [rad/s^2] about the plane's normal
        (the first n planes are the objects' along planes, :attr:`object_rows`)."""
        samples = self._samples(t, f_x, f_y, f_z, w_x, w_y, w_z)
        out = np.zeros((samples.shape[0], self._object_rows.shape[0], 3))
        k.excitation_run(self._object_rows, self._settings_row, samples, out)
        return out

    def _samples(self, t, f_x, f_y, f_z, w_x, w_y, w_z) -> np.ndarray:
        """The kernel's sample table (m, SAMPLE_COLS) of 1-D arrays of one length."""
        zeros = np.zeros(np.shape(t))
        cols = [np.asarray(a, dtype=float) for a in (
            t, f_x, f_y, f_z, *(zeros if w is None else w for w in (w_x, w_y, w_z)))]
        m = cols[0].shape[0] if cols[0].ndim == 1 else -1
        if any(a.shape != (m,) for a in cols):
            raise ValueError(f't, f_x, f_y, f_z, w_x, w_y, w_z must be 1-D of one length (got '
                             f'{[a.shape for a in cols]})')
        samples = np.empty((m, lay.SAMPLE_COLS))
        for col, a in zip((lay.SAMPLE_T, lay.SAMPLE_FX, lay.SAMPLE_FY, lay.SAMPLE_FZ,
                           lay.SAMPLE_WX, lay.SAMPLE_WY, lay.SAMPLE_WZ), cols):
            samples[:, col] = a
        return samples

    def process_sample(self, t: float, f_x: float, f_y: float, f_z: float, w_x: float = 0.0,
                       w_y: float = 0.0, w_z: float = 0.0) -> int:
        """The live node's path: one sample through the same kernel as
        :meth:`process_batch`, with no allocation; returns its ``monitor_kernel`` verdict.
        :attr:`status` then holds the objects' rows."""
        one = self._one[0]
        one[lay.SAMPLE_T] = t
        one[lay.SAMPLE_FX] = f_x
        one[lay.SAMPLE_FY] = f_y
        one[lay.SAMPLE_FZ] = f_z
        one[lay.SAMPLE_WX] = w_x
        one[lay.SAMPLE_WY] = w_y
        one[lay.SAMPLE_WZ] = w_z
        k.monitor_run(self.states, self.params, self._object_rows, self._settings_row,
                      self._last, self._deck, self._counts, self._one, self._one_verdict,
                      self._no_out, self._status, self._across)
        return int(self._one_verdict[0])

    @property
    def status(self) -> np.ndarray:
        """The objects' output rows after the last accepted sample (n, STATUS_COLS); the
        monitor's own array, overwritten by the next sample (:attr:`status_rows` copies)."""
        return self._status

    def process(self, t: float, f_x: float, f_y: float, f_z: float, w_x: float = 0.0,
                w_y: float = 0.0, w_z: float = 0.0) -> str | None:
        """Take one deck sample at time ``t`` [s]. Returns None when accepted, else the
        reason it was rejected (the state is then unchanged)."""
        last = self.t
        v = self.process_sample(t, f_x, f_y, f_z, w_x, w_y, w_z)
        if v == c.ACCEPTED or v == c.ACCEPTED_AFTER_GAP:
            return None
        return self.rejection_text(v, t, f_x, f_y, f_z, w_x, w_y, last, w_z)

    def rejection_text(self, verdict: int, t: float, f_x: float, f_y: float, f_z: float,
                       w_x: float = 0.0, w_y: float = 0.0, last: float | None = None,
                       w_z: float = 0.0) -> str:
        """Why a sample got ``verdict`` (a ``codes.REJECT_*`` code), in words."""
        if verdict == c.REJECT_NONFINITE:
            return f'non-finite sample {(t, f_x, f_y, f_z, w_x, w_y, w_z)!r}'
        if verdict == c.REJECT_STAMP:
            return f'stamp {t!r} s does not increase (last accepted {last or self.t!r} s)'
        f_x, f_y, f_z = self.to_deck(f_x, f_y, f_z)
        a_z = f_z - self.settings.g if self.settings.gravity_included else f_z
        return (f'implausible acceleration ({f_x:.4g}, {f_y:.4g}, {a_z:.4g}) m/s^2 (deck axes) '
                f'beyond {self.settings.max_accel:.4g} m/s^2')

    @property
    def status_rows(self) -> np.ndarray:
        """A copy of each object's status after the last accepted sample (n, STATUS_COLS)."""
        return self._status.copy()

    @property
    def statuses(self) -> list[ObjectStatus]:
        """Each object's status after the last accepted sample (empty before the first)."""
        return self.statuses_of(0, len(self.objects))

    def statuses_of(self, start: int, stop: int) -> list[ObjectStatus]:
        """The statuses of objects ``start`` to ``stop - 1`` after the last accepted sample
        (empty before the first)."""
        if self.t is None:
            return []
        return [object_status(obj, row) for obj, row in zip(self.objects[start:stop],
                                                             self._status[start:stop])]


def object_status(obj: MonitoredObject, row: np.ndarray) -> ObjectStatus:
    """Name one row of ``monitor_kernel`` output (``O_*`` columns) for object ``obj``."""
    return ObjectStatus(
        name=obj.name, t=float(row[lay.STATUS_T]), mode=c.Mode(int(row[lay.STATUS_MODE])),
        risk=Risk(int(row[lay.STATUS_RISK])), reason=reason_text(obj, row), flags=c.Flag(
            int(row[lay.STATUS_FLAGS])), theta=float(row[lay.STATUS_THETA]),
        theta_dot=float(row[lay.STATUS_THETA_DOT]), theta_norm=float(row[lay.STATUS_THETA_NORM]),
        x=float(row[lay.STATUS_X]), x_dot=float(row[lay.STATUS_X_DOT]),
        net_slide=float(row[lay.STATUS_NET_SLIDE]),
        slip_velocity=float(row[lay.STATUS_SLIP_V]), energy_ratio=float(row[lay.STATUS_ETA]),
        max_theta_norm=float(row[lay.STATUS_MAX_THETA_NORM]),
        max_energy_ratio=float(row[lay.STATUS_MAX_ETA]),
        max_abs_slide=float(row[lay.STATUS_MAX_SLIDE]), impacts=int(row[lay.STATUS_IMPACTS]),
        significant_impacts=int(row[lay.STATUS_SIG_IMPACTS]),
        plane=PLANE_NAMES[int(row[lay.STATUS_PLANE])], **across_fields(row))


def across_fields(row: np.ndarray) -> dict:
    """The across plane's :class:`ObjectStatus` fields of an output row (empty without a
    depth, so they stay None)."""
    if int(row[lay.STATUS_MODE_ACROSS]) == c.ACROSS_NOT_MODELLED:
        return {}
    fields = {'mode_across': c.Mode(int(row[lay.STATUS_MODE_ACROSS]))}
    fields.update((name, float(row[col])) for name, kind, col in STATE_FIELDS
                  if kind == 'float64' and name.endswith('_across'))
    return fields


PLANE_NAMES = ('along', 'across')  # index = codes.PLANE_*


def slide_length(rows: np.ndarray) -> np.ndarray | float:
    """The net slide's length [m] of output rows (..., STATUS_COLS): the slide vector's
    with a depth, |net_slide| without (its across part NaN)."""
    rows = np.asarray(rows)
    across = np.nan_to_num(rows[..., lay.STATUS_NET_SLIDE_ACROSS])
    out = np.hypot(rows[..., lay.STATUS_NET_SLIDE], across)
    return float(out) if out.ndim == 0 else out


def alert_figures(row: np.ndarray) -> dict[str, float]:
    """The measures a RiskAlert carries for an output row: the energy ratio and theta/psi
    [1] of the plane that governs its risk, and the net slide's length [m]."""
    across = int(row[lay.STATUS_PLANE]) == c.PLANE_ACROSS
    eta, tn = ((lay.STATUS_ETA_ACROSS, lay.STATUS_THETA_NORM_ACROSS) if across
               else (lay.STATUS_ETA, lay.STATUS_THETA_NORM))
    return {'energy_ratio': float(row[eta]), 'theta_norm': float(row[tn]),
            'net_slide': float(slide_length(row))}


def overturned(rows: np.ndarray) -> np.ndarray | bool:
    """Whether output rows (..., STATUS_COLS) have overturned, in either plane."""
    rows = np.asarray(rows)
    out = ((rows[..., lay.STATUS_MODE] == c.OVERTURNED) |
           (rows[..., lay.STATUS_MODE_ACROSS] == c.OVERTURNED))
    return bool(out) if out.ndim == 0 else out


def reason_text(obj: MonitoredObject, row: np.ndarray) -> str:
    """Why the object is at its risk level, with the measure and the threshold (and the
    plane, when the plane across the object's axis sets it)."""
    figures = alert_figures(row)
    text = REASON_TEXT[int(row[lay.STATUS_REASON])].format(
        eta=figures['energy_ratio'], tn=abs(figures['theta_norm']),
        slide=abs(figures['net_slide']), clearance=obj.clearance, th=obj.thresholds)
    return f'across its axis: {text}' if int(row[lay.STATUS_PLANE]) == c.PLANE_ACROSS else text


def assess_risk(obj: MonitoredObject, mode: c.Mode, eta: float, theta_norm: float,
                net_slide: float) -> tuple[Risk, str]:
    """Risk level and a reason, from the mode and the spec's measures (§7)."""
    risk, why = k.risk_level(int(mode), float(eta), float(theta_norm), float(net_slide),
                             object_row(obj))
    row = np.zeros(lay.STATUS_COLS)
    row[lay.STATUS_REASON], row[lay.STATUS_ETA], row[lay.STATUS_THETA_NORM] = why, eta, theta_norm
    row[lay.STATUS_NET_SLIDE] = net_slide
    return Risk(risk), reason_text(obj, row)
