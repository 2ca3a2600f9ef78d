"""Deck motion of a vessel in an irregular sea: a JONSWAP wave spectrum through a simple
linear vessel response, as a deck IMU would measure it.

The model (documented in ``docs/model.md``):

* Waves: JONSWAP spectrum ``S(w)`` [m^2 s/rad] for significant wave height ``hs`` [m], peak
  period ``tp`` [s] and peakedness ``gamma``, scaled so that ``4 sqrt(m0) = hs``; deep water,
  wave number ``k = w^2 / g``; ``n`` components with random phases (seeded, reproducible)
  and frequencies jittered inside their bins so the record does not repeat; with
  ``random_amplitudes`` Rayleigh amplitudes as well (a Gaussian sea).
* Vessel (linear, one degree of freedom per motion): heave follows the wave elevation through
  a second-order resonator (natural period ``heave_period``), roll and pitch follow the wave
  slope ``k a`` through resonators of their own natural periods and damping ratios. Heading
  ``heading`` [rad] is the wave direction relative to the bow: 0 head seas (pitch only), pi/2
  beam seas (roll only). Surge and sway follow the wave's horizontal particle acceleration.
* IMU: at ``imu_position`` [m] (x forward, y left, z up from the centre of rotation). The
  specific force in deck axes is ``f = R^T (a + g z_hat)`` with ``R`` the attitude (roll about
  x, then pitch about y) and ``a`` the absolute acceleration of the IMU point (translation plus
  the Euler and centripetal terms of the rotation, with the attitude's exact angular
  velocity); at rest ``f = (0, 0, g)``. The gyro reads that angular velocity in deck axes.
  Roll and pitch therefore appear as horizontal specific force, ``g sin(phi)``, as on a real
  deck.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

STANDARD_GRAVITY = 9.80665


@dataclass(frozen=True)
class SeaState:
    """A sea state and a vessel (SI units; angles in rad)."""

    hs: float = 3.0            # significant wave height [m]
    tp: float = 9.0            # spectral peak period [s]
    gamma: float = 3.3         # JONSWAP peakedness [1]
    heading: float = math.radians(60.0)  # wave direction from the bow [rad]
    roll_period: float = 10.0  # vessel natural roll period [s]
    roll_damping: float = 0.08  # roll damping ratio [1]
    pitch_period: float = 6.0  # [s]
    pitch_damping: float = 0.2
    heave_period: float = 7.0  # [s]
    heave_damping: float = 0.3
    imu_position: tuple[float, float, float] = (20.0, 5.0, 8.0)  # [m] from rotation centre
    components: int = 256
    seed: int = 1
    # Rayleigh amplitudes (each component's squared amplitude exponential about its spectral
    # share): the record is then a sample of a Gaussian process, whose window statistics
    # scatter as a real sea's do; False keeps every amplitude at its share (less scatter)
    random_amplitudes: bool = False

    def __post_init__(self) -> None:
        for name in ('hs', 'tp', 'gamma', 'roll_period', 'pitch_period', 'heave_period',
                     'roll_damping', 'pitch_damping', 'heave_damping'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise ValueError(f'sea state {name} must be a finite number > 0 (got {value!r})')
        if not math.isfinite(self.heading):
            raise ValueError(f'sea state heading must be finite rad (got {self.heading!r})')
        if not (isinstance(self.components, int) and 8 <= self.components <= 4096):
            raise ValueError(f'sea state components must be an integer in [8, 4096] '
                             f'(got {self.components!r})')


def jonswap(w: np.ndarray, hs: float, tp: float, gamma: float = 3.3) -> np.ndarray:
    """JONSWAP spectral density [m^2 s/rad] at angular frequencies ``w`` [rad/s], scaled to
    the significant wave height ``hs`` (``4 sqrt(m0) = hs``) over the given grid."""
    wp = 2.0 * math.pi / tp
    w = np.asarray(w, dtype=float)
    sigma = np.where(w <= wp, 0.07, 0.09)
    shape = w ** -5.0 * np.exp(-1.25 * (wp / w) ** 4) * gamma ** np.exp(
        -((w - wp) ** 2) / (2.0 * sigma ** 2 * wp ** 2))
    m0 = np.trapezoid(shape, w)
    return shape * (hs / 4.0) ** 2 / m0


def _resonator(w: np.ndarray, period: float, damping: float) -> np.ndarray:
    """Complex response of a unit-static-gain second-order system."""
    r = w * period / (2.0 * math.pi)
    return 1.0 / (1.0 - r ** 2 + 2j * damping * r)


@dataclass
class DeckMotion:
    """Deck motion sampled at ``t`` [s]: IMU specific force ``f`` (m, 3) [m/s^2] and angular
    velocity ``omega`` (m, 3) [rad/s] in deck axes; ``roll``, ``pitch`` [rad], ``heave`` [m]."""

    t: np.ndarray
    f: np.ndarray
    omega: np.ndarray
    roll: np.ndarray
    pitch: np.ndarray
    heave: np.ndarray


def deck_motion(sea: SeaState, duration: float, rate: float, t0: float = 0.0,
                g: float = STANDARD_GRAVITY) -> DeckMotion:
    """Sample the deck motion of ``sea`` for ``duration`` [s] at ``rate`` [Hz] from ``t0``."""
    if not (math.isfinite(duration) and duration > 0.0):
        raise ValueError(f'duration must be > 0 s (got {duration!r})')
    if not (math.isfinite(rate) and 0.0 < rate <= 10000.0):
        raise ValueError(f'rate must be in (0, 10000] Hz (got {rate!r})')
    rng = np.random.default_rng(sea.seed)
    wp = 2.0 * math.pi / sea.tp
    edges = np.linspace(0.3 * wp, 4.0 * wp, sea.components + 1)
    dw = np.diff(edges)
    w = edges[:-1] + dw * rng.uniform(0.0, 1.0, sea.components)
    amp = np.sqrt(2.0 * jonswap(w, sea.hs, sea.tp, sea.gamma) * dw)
    phase = rng.uniform(0.0, 2.0 * math.pi, sea.components)
    if sea.random_amplitudes:
        amp = amp * np.sqrt(rng.exponential(1.0, sea.components))
    k = w ** 2 / g
    ch, sh = math.cos(sea.heading), math.sin(sea.heading)
    # complex amplitudes of each motion per component (elevation eta = a cos(w t + phase))
    heave = amp * _resonator(w, sea.heave_period, sea.heave_damping)
    roll = amp * k * sh * _resonator(w, sea.roll_period, sea.roll_damping)
    pitch = -amp * k * ch * _resonator(w, sea.pitch_period, sea.pitch_damping)
    surge = amp * ch * 0.3  # horizontal orbital motion, reduced by the hull's inertia
    sway = amp * sh * 0.3
    t = t0 + np.arange(int(round(duration * rate)) + 1) / rate
    out = {name: np.empty((3, t.size)) for name in ('heave', 'roll', 'pitch', 'surge', 'sway')}
    for start in range(0, t.size, 20000):
        tt = t[start:start + 20000]
        e = np.exp(1j * (np.outer(tt, w) + phase))  # (m, n)
        for name, c in (('heave', heave), ('roll', roll), ('pitch', pitch), ('surge', surge),
                        ('sway', sway)):
            # value, first and second derivative in time
            z = e * c
            out[name][0, start:start + tt.size] = z.real.sum(axis=1)
            out[name][1, start:start + tt.size] = (z * (1j * w)).real.sum(axis=1)
            out[name][2, start:start + tt.size] = (z * (-w ** 2)).real.sum(axis=1)
    phi, phi_d, phi_dd = out['roll']
    th, th_d, th_dd = out['pitch']
    r = np.asarray(sea.imu_position, dtype=float)
    # attitude R = Rx(phi) Ry(theta) applied as deck -> world; its angular velocity, from
    # R' R^T = [omega]x: omega = phi' x + theta' Rx(phi) y, exact (a gyro on this deck reads
    # R^T omega), and its derivative
    cp, sp, ct, st = np.cos(phi), np.sin(phi), np.cos(th), np.sin(th)
    omega_w = np.stack([phi_d, th_d * cp, th_d * sp], axis=1)
    alpha_w = np.stack([phi_dd, th_dd * cp - th_d * phi_d * sp, th_dd * sp + th_d * phi_d * cp],
                       axis=1)
    # rotation matrices (m, 3, 3): R = Rx(phi) @ Ry(theta)
    R = np.zeros((t.size, 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 0, 2] = ct, 0.0, st
    R[:, 1, 0], R[:, 1, 1], R[:, 1, 2] = sp * st, cp, -sp * ct
    R[:, 2, 0], R[:, 2, 1], R[:, 2, 2] = -cp * st, sp, cp * ct
    r_w = R @ r
    a = np.stack([out['surge'][2], out['sway'][2], out['heave'][2]], axis=1)
    a = a + np.cross(alpha_w, r_w) + np.cross(omega_w, np.cross(omega_w, r_w))
    a[:, 2] += g
    f = np.einsum('mji,mj->mi', R, a)          # R^T (a + g z)
    omega_deck = np.einsum('mji,mj->mi', R, omega_w)
    return DeckMotion(t=t, f=f, omega=omega_deck, roll=phi, pitch=th, heave=out['heave'][0])
