"""A box on a moving deck in MuJoCo: the independent 3-D rigid-body engine that the monitor's
two-plane model is judged against (issue #24; docs/model.md, "Two planes").

MuJoCo knows nothing of planes, pivots or impact laws: a free box of half sizes
``(b, d, h)`` stands on a plane with an elliptic friction cone (one coefficient ``mu``:
static = kinetic) and soft, critically damped contacts (so an impact at the new corner is
close to plastic, which is what the rigid model's impulse law assumes). The deck translates
without rotating, so in its frame every particle feels gravity plus the d'Alembert force:
the deck's acceleration enters as a time-varying gravity vector ``(-a_x, -a_y, -g - a_z)``,
exact for a translating frame. The contact is stiff enough (time constant ``timeconst``,
penetration at rest ~ g timeconst^2 = 40 um at 2 ms) that the quasi-static rocking and sliding
thresholds come out as theory's: B/H and mu (checked in tests/core/test_against_mujoco.py).

What is read back, at the monitor's sample instants, in the monitor's sign conventions:
``theta`` the tilt in the plane along the box's x axis (> 0 leaning to -x, as the monitor's
theta), ``theta_across`` in the plane along its y axis (> 0 leaning to -y), and the slide of
the box's centre in the deck plane [m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

G = 9.80665

_XML = """<mujoco>
  <option timestep="{dt}" cone="elliptic" gravity="0 0 -{g}" integrator="implicitfast"/>
  <default><geom friction="{mu} 0 0" solref="{tc} 1" solimp="0.99 0.999 0.0001" condim="3"/>
  </default>
  <worldbody>
    <geom name="deck" type="plane" size="100 100 0.1"/>
    <body name="box" pos="0 0 {h}"><freejoint/>
      <geom type="box" size="{b} {d} {h}" density="1000"/></body>
  </worldbody>
</mujoco>"""


@dataclass(frozen=True)
class BoxRun:
    """A MuJoCo run read at the sample instants ``t`` [s] (see the module docstring)."""

    t: np.ndarray
    theta: np.ndarray         # [rad] along the box's x axis, > 0 leaning to -x
    theta_across: np.ndarray  # [rad] along its y axis, > 0 leaning to -y
    slide: np.ndarray         # (m, 2) [m] the centre's displacement in the deck plane
    psi: float                # [rad] atan(B/H)
    psi_across: float         # [rad] atan(D/H)

    @property
    def overturned(self) -> bool:
        """The monitor's criterion (|theta| >= psi, spec §7 D6) in either plane."""
        return bool((np.abs(self.theta) >= self.psi).any() or
                    (np.abs(self.theta_across) >= self.psi_across).any())


def box_on_deck(width: float, depth: float, height: float, mu: float, t: np.ndarray,
                acc: np.ndarray, timestep: float = 1e-4, timeconst: float = 0.002,
                settle: float = 0.2) -> BoxRun:
    """The box ``width`` x ``depth`` x ``height`` [m] (along x, y, z) with friction ``mu``
    under the deck acceleration ``acc`` (m, 3) [m/s^2] (gravity not included) sampled at
    ``t`` (m,) [s], linearly interpolated between samples; it first settles ``settle`` [s]
    under gravity alone."""
    b, d, h = 0.5 * width, 0.5 * depth, 0.5 * height
    model = mujoco.MjModel.from_xml_string(_XML.format(dt=timestep, g=G, mu=mu, tc=timeconst,
                                                       b=b, d=d, h=h))
    data = mujoco.MjData(model)
    for _ in range(int(round(settle / timestep))):
        mujoco.mj_step(model, data)
    start = data.qpos[:2].copy()
    m = t.shape[0]
    theta, across, slide = np.zeros(m), np.zeros(m), np.zeros((m, 2))
    gravity = model.opt.gravity
    now = t[0]
    for k in range(m):
        # steps up to the sample, the acceleration interpolated from the previous one
        while now < t[k] - 0.5 * timestep:
            j = max(k, 1)
            w = (now + 0.5 * timestep - t[j - 1]) / (t[j] - t[j - 1])  # mid-step
            a = acc[j - 1] + min(max(w, 0.0), 1.0) * (acc[j] - acc[j - 1])
            gravity[0], gravity[1], gravity[2] = -a[0], -a[1], -G - a[2]
            mujoco.mj_step(model, data)
            now += timestep
        z_axis = data.xmat[1].reshape(3, 3)[:, 2]
        theta[k] = -math.atan2(z_axis[0], z_axis[2])
        across[k] = -math.atan2(z_axis[1], z_axis[2])
        slide[k] = data.qpos[:2] - start
    return BoxRun(t=t, theta=theta, theta_across=across, slide=slide,
                  psi=math.atan(width / height), psi_across=math.atan(depth / height))


def crossing(t: np.ndarray, theta: np.ndarray, level: float = 1e-3) -> float:
    """The first instant [s] |theta| passes ``level`` [rad], interpolated linearly between
    samples (NaN if it never does): the rocking onset as both models are read."""
    above = np.abs(theta) > level
    if not above.any():
        return math.nan
    i = int(np.argmax(above))
    if i == 0:
        return float(t[0])
    lo, hi = abs(theta[i - 1]), abs(theta[i])
    return float(t[i - 1] + (level - lo) / (hi - lo) * (t[i] - t[i - 1]))


def irregular_deck(t: np.ndarray, sigma: float, direction: float, seed: int,
                   peak: float = 0.8) -> np.ndarray:
    """A translating deck's irregular acceleration (m, 3) [m/s^2]: 60 random-phase tones
    with a Pierson-Moskowitz-like spectrum peaking at ``peak`` [Hz], of standard deviation
    ``sigma`` [m/s^2] along ``direction`` [rad] from x, a fifth of it across and a fifth in
    heave (independent phases). Not the project's sea model: only an input."""
    rng = np.random.default_rng(seed)
    f = np.linspace(0.3 * peak, 3.0 * peak, 60)
    s = (f / peak) ** -5 * np.exp(-1.25 * (f / peak) ** -4)
    amp = np.sqrt(2.0 * s / s.sum())
    parts = []
    for _ in range(3):
        ph = rng.uniform(0.0, 2.0 * np.pi, f.size)
        parts.append((amp * np.sin(2 * np.pi * f * (t[:, None] - t[0]) + ph)).sum(axis=1))
    main, side, heave = (sigma * p for p in parts)
    c, s_ = math.cos(direction), math.sin(direction)
    return np.stack([main * c - 0.2 * side * s_, main * s_ + 0.2 * side * c, 0.2 * heave],
                    axis=1)


@dataclass(frozen=True)
class Verdicts:
    """One cell of the comparison: what each model says."""

    overturned: bool          # the monitor
    overturned_3d: bool       # MuJoCo
    flagged: bool             # the monitor said the state left its planar model
    onset: float              # [s] the monitor's rocking onset (``crossing``), NaN: none
    onset_3d: float           # [s] MuJoCo's

    @property
    def agree(self) -> bool:
        return self.overturned == self.overturned_3d


def monitor_on_deck(width: float, depth: float, height: float, mu: float, t: np.ndarray,
                    acc: np.ndarray) -> np.ndarray:
    """The monitor's output rows (m, STATUS_COLS) of the same box (yaw 0, a footprint depth)
    under the same deck acceleration, as specific force with gravity."""
    from rocking_monitor.core.block import Block
    from rocking_monitor.core.monitor import Monitor, MonitoredObject
    obj = MonitoredObject('box', Block(width, height, mu_s=mu, mu_k=mu), depth=depth)
    _, out = Monitor([obj]).process_batch(t, acc[:, 0], acc[:, 1], G + acc[:, 2])
    return out[:, 0]


def compare(width: float, depth: float, height: float, mu: float, t: np.ndarray,
            acc: np.ndarray) -> Verdicts:
    """Both models on one cell."""
    from rocking_monitor.core import codes as c
    from rocking_monitor.core import layout as lay
    rows = monitor_on_deck(width, depth, height, mu, t, acc)
    box = box_on_deck(width, depth, height, mu, t, acc)
    flags = int(rows[-1, lay.STATUS_FLAGS])
    outside = c.F_CORNER_ROCKING | c.F_LIFTOFF | c.F_STALLED
    theta = np.where(np.abs(rows[:, lay.STATUS_THETA]) >= np.abs(rows[:, lay.STATUS_THETA_ACROSS]),
                     rows[:, lay.STATUS_THETA], rows[:, lay.STATUS_THETA_ACROSS])
    theta_3d = np.where(np.abs(box.theta) >= np.abs(box.theta_across), box.theta,
                        box.theta_across)
    return Verdicts(overturned=bool((rows[:, lay.STATUS_MODE] == c.OVERTURNED).any() or
                                    (rows[:, lay.STATUS_MODE_ACROSS] == c.OVERTURNED).any()),
                    overturned_3d=box.overturned, flagged=bool(flags & outside),
                    onset=crossing(t, theta), onset_3d=crossing(t, theta_3d))
