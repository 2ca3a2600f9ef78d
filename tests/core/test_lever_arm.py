"""Every object excited where it stands: the rigid-body transfer from the IMU, its mounting,
and the rule that a lever arm needs the deck's rotation.

The known answers come from the deck's attitude alone: a point's world position ``c(t) +
R(t) r`` differentiated twice by the chain rule through ``R = Rx(phi) Ry(theta)``, and the
angular velocity and acceleration read off ``R^T R'`` and its derivative. None of that uses
the transfer formula under test.
"""

import math

import numpy as np
import pytest

from rocking_monitor.analysis.seastate import SeaState, deck_motion
from rocking_monitor.core import Block
from rocking_monitor.core import layout as lay
from rocking_monitor.core.input_check import InputCheck
from rocking_monitor.core.kernels.deck_input import transfer
from rocking_monitor.core.monitor import (
    Monitor,
    MonitoredObject,
    MonitorSettings,
    mounting_matrix,
)
from rocking_monitor.io.params import ConfigError, monitor_config

G = 9.80665
# amplitude [rad or m] and angular frequency [rad/s]: 10 deg / 10 s, 3 deg / 7 s, 1 m / 8 s
ROLL = (math.radians(10.0), 2 * math.pi / 10.0)
PITCH = (math.radians(3.0), 2 * math.pi / 7.0)
HEAVE = (1.0, 2 * math.pi / 8.0)


def _rot(axis, q):
    """Rotation about ``axis`` (0 x, 1 y) by ``q`` and its first two derivatives in ``q``."""
    c, s = math.cos(q), math.sin(q)
    if axis == 0:
        R = np.array([[1, 0, 0], [0, c, -s], [0, s, c]], float)
        d = np.array([[0, 0, 0], [0, -s, -c], [0, c, -s]], float)
        dd = np.array([[0, 0, 0], [0, -c, s], [0, -s, -c]], float)
    else:
        R = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], float)
        d = np.array([[-s, 0, c], [0, 0, 0], [-c, 0, -s]], float)
        dd = np.array([[-c, 0, -s], [0, 0, 0], [s, 0, -c]], float)
    return R, d, dd


def _harmonic(amp_w, t):
    a, w = amp_w
    return a * math.sin(w * t), a * w * math.cos(w * t), -a * w * w * math.sin(w * t)


def _deck(t):
    """Attitude R and its two time derivatives, the heave acceleration [m/s^2] at ``t``."""
    phi, dphi, ddphi = _harmonic(ROLL, t)
    th, dth, ddth = _harmonic(PITCH, t)
    Rx, dRx, ddRx = _rot(0, phi)
    Ry, dRy, ddRy = _rot(1, th)
    R = Rx @ Ry
    R1 = dRx @ Ry * dphi + Rx @ dRy * dth
    R2 = (ddRx @ Ry * dphi ** 2 + dRx @ Ry * ddphi + 2.0 * dRx @ dRy * dphi * dth
          + Rx @ ddRy * dth ** 2 + Rx @ dRy * ddth)
    return R, R1, R2, _harmonic(HEAVE, t)[2]


def _vee(S):
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def _truth(t, r):
    """Specific force at deck point ``r`` [m] in deck axes, and the deck's angular velocity
    and acceleration in deck axes, in closed form at ``t`` [s]."""
    R, R1, R2, heave_acc = _deck(t)
    a_world = R2 @ r + np.array([0.0, 0.0, heave_acc])
    f = R.T @ (a_world + np.array([0.0, 0.0, G]))
    omega = _vee(R.T @ R1)                 # [omega]x = R^T R'
    alpha = _vee(R1.T @ R1 + R.T @ R2)     # its time derivative
    return f, omega, alpha


def test_transfer_matches_closed_form_deck_kinematics():
    rng = np.random.default_rng(3)
    imu = np.array([20.0, 5.0, 8.0])
    worst = 0.0
    for t in rng.uniform(0.0, 60.0, 200):
        r_obj = rng.uniform(-40.0, 40.0, 3)
        f_imu, omega, alpha = _truth(t, imu)
        f_obj, _, _ = _truth(t, r_obj)
        got = np.array(transfer(tuple(f_imu), tuple(omega), tuple(alpha), tuple(r_obj - imu)))
        worst = max(worst, np.max(np.abs(got - f_obj)) / np.linalg.norm(f_obj))
    assert worst < 1e-12
    # and it matters: 40 m forward of the IMU the vertical differs by metres per second^2
    f_imu, omega, alpha = _truth(2.0, imu)
    f_far, _, _ = _truth(2.0, np.array([-30.0, -6.0, 14.0]))
    assert np.linalg.norm(f_far - f_imu) > 0.5


@pytest.mark.parametrize('omega, alpha, r, expected', [
    ((0.0, 0.0, 2.0), (0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (-4.0, 0.0, 0.0)),  # centripetal: inward
    ((0.0, 0.0, 0.0), (0.0, 0.0, 3.0), (1.0, 0.0, 0.0), (0.0, 3.0, 0.0)),   # yaw accel: +y
    ((0.0, 0.0, 0.0), (0.5, 0.0, 0.0), (0.0, 0.0, 2.0), (0.0, -1.0, 0.0)),  # roll accel at height
    ((0.0, 0.0, 0.0), (0.0, 0.5, 0.0), (4.0, 0.0, 0.0), (0.0, 0.0, -2.0)),  # pitch accel forward
])
def test_transfer_sign_of_every_axis(omega, alpha, r, expected):
    """REP-103 axes, right-handed rotations: bow down (+pitch accel) lowers a point forward,
    +roll moves a point above the IMU to starboard (-y), a yaw turn pulls inward."""
    assert transfer((0.0, 0.0, 0.0), omega, alpha, r) == pytest.approx(expected, abs=1e-15)


def _sea_objects(position=(0.0, 0.0, 0.0), yaw=0.0, width=1.2):
    return [MonitoredObject('block', Block(width, 4.0, mu_s=0.6, mu_k=0.5), yaw=yaw,
                            position=position)]


# a beam sea that rocks a 0.8 x 4 m block without overturning it
ROCKING_SEA = dict(hs=8.0, heading=math.radians(90.0), seed=4)


def test_the_monitor_excites_an_object_at_its_own_position():
    """End to end through the monitor: gyro differentiated at 1 kHz, the object's a_h, a_v
    against the closed form at its position (the gyro's backward difference lags half a
    sample: about 1e-3 m/s^2 here, against a lever-arm effect of metres per second^2)."""
    imu, where = np.array([20.0, 5.0, 8.0]), np.array([-30.0, -6.0, 14.0])
    t = np.arange(0.0, 20.0, 0.001)
    truth = [_truth(tk, imu) for tk in t]
    f = np.array([x[0] for x in truth])
    w = np.array([x[1] for x in truth])
    yaw = 0.4
    mon = Monitor(_sea_objects(tuple(where), yaw), MonitorSettings(
        deck_rotation='gyro', rotation_filter=0.0, imu_position=tuple(imu)))
    _, rows = mon.process_batch(t, f[:, 0], f[:, 1], f[:, 2], w[:, 0], w[:, 1], w_z=w[:, 2])
    at = np.array([_truth(tk, where)[0] for tk in t])
    a_h = at[:, 0] * math.cos(yaw) + at[:, 1] * math.sin(yaw)
    late = t > 1.0
    np.testing.assert_allclose(rows[late, 0, lay.STATUS_A_H], a_h[late], atol=3e-3)
    np.testing.assert_allclose(rows[late, 0, lay.STATUS_A_V], at[late, 2] - G, atol=3e-3)
    at_imu = f[:, 0] * math.cos(yaw) + f[:, 1] * math.sin(yaw)
    assert np.max(np.abs(a_h - at_imu)) > 0.3 and np.max(np.abs(at[:, 2] - f[:, 2])) > 1.0


def _rotated_sensor(R, *vectors):
    """What a sensor mounted with rotation ``R`` (sensor to deck) reads: ``R^T v``."""
    return [np.einsum('ji,mj->mi', R, v) for v in vectors]


@pytest.mark.parametrize('mounting', [(0.0, 0.0, math.pi / 2), (math.pi, 0.0, 0.0),
                                      (0.3, -0.2, 1.0)])
def test_a_rotated_mounting_reads_as_the_unrotated_sensor(mounting):
    m = deck_motion(SeaState(**ROCKING_SEA, imu_position=(0.0, 0.0, 0.0)), 60.0, 50.0)
    R = mounting_matrix(*mounting)
    f_s, w_s = _rotated_sensor(R, m.f, m.omega)
    settings = dict(deck_rotation='gyro')
    plain = Monitor(_sea_objects(yaw=0.3, width=0.8), MonitorSettings(**settings))
    mounted = Monitor(_sea_objects(yaw=0.3, width=0.8),
                      MonitorSettings(**settings, imu_mounting=mounting))
    _, a = plain.process_batch(m.t, *m.f.T, *m.omega[:, :2].T, w_z=m.omega[:, 2])
    _, b = mounted.process_batch(m.t, *f_s.T, *w_s[:, :2].T, w_z=w_s[:, 2])
    if all(q % (math.pi / 2) == 0.0 for q in mounting):
        np.testing.assert_array_equal(a, b)  # right angles are exact
    else:
        np.testing.assert_allclose(a[:, 0, lay.STATUS_A_H], b[:, 0, lay.STATUS_A_H], atol=1e-12)
    assert np.abs(a[:, 0, lay.STATUS_THETA]).max() > 0.0  # it rocked: a real comparison
    # unconfigured, the input check names the upside-down sensor; configured, it accepts it
    if mounting[0] == math.pi:
        for conf, expected in ((plain, 'about -g on z'), (mounted, '')):
            check = InputCheck()
            for k in range(300):
                check.add(m.t[k], *conf.to_deck(*f_s[k]))
            assert (check.problem == '') if not expected else (expected in check.problem)


def test_objects_at_the_imu_are_the_sensor_bit_for_bit():
    """Zero lever arm skips the transfer: objects and IMU at one point anywhere give the
    results of everything at the origin, under the rotating deck."""
    m = deck_motion(SeaState(**ROCKING_SEA, imu_position=(0.0, 0.0, 0.0)), 60.0, 50.0)
    here = (12.0, -3.0, 4.0)
    base = Monitor(_sea_objects(yaw=1.2, width=0.8), MonitorSettings(deck_rotation='gyro'))
    moved = Monitor(_sea_objects(here, yaw=1.2, width=0.8),
                    MonitorSettings(deck_rotation='gyro', imu_position=here))
    _, a = base.process_batch(m.t, *m.f.T, *m.omega[:, :2].T, w_z=m.omega[:, 2])
    _, b = moved.process_batch(m.t, *m.f.T, *m.omega[:, :2].T, w_z=m.omega[:, 2])
    np.testing.assert_array_equal(a, b)
    assert np.abs(a[:, 0, lay.STATUS_THETA]).max() > 0.0


def test_a_lever_arm_without_the_deck_rotation_is_refused():
    with pytest.raises(ValueError, match='deck_rotation is off'):
        Monitor(_sea_objects((5.0, 0.0, 0.0)))
    flat = {'objects': ['gen'], 'gen.x': 5.0}
    with pytest.raises(ConfigError, match=r'parameters x, y, z and imu_x.*gen stand away'):
        monitor_config(flat)
    node, objects, settings = monitor_config({**flat, 'deck_rotation': 'gyro'})
    assert objects[0].position == (5.0, 0.0, 0.0) and settings.imu_position == (0.0, 0.0, 0.0)


def test_two_independent_paths_give_the_object_the_same_motion():
    """A sea-state record written at the IMU and transferred by the monitor to the object,
    against one written at the object's own point and read with no lever arm: the same
    excitation (to the lag of the gyro's backward difference, half a sample: 7e-3 m/s^2 at
    1 kHz here, 3e-2 at 200 Hz), the same rocking onset."""
    imu, where = (20.0, 5.0, 8.0), (-30.0, -6.0, 14.0)
    sea = dict(hs=5.0, tp=10.0, heading=math.radians(75.0), seed=7)
    at_imu = deck_motion(SeaState(**sea, imu_position=imu), 120.0, 1000.0)
    at_obj = deck_motion(SeaState(**sea, imu_position=where), 120.0, 1000.0)
    runs = []
    for motion, settings, position in (
            (at_imu, MonitorSettings(deck_rotation='gyro', rotation_filter=0.0,
                                     imu_position=imu), where),
            (at_obj, MonitorSettings(deck_rotation='gyro', rotation_filter=0.0,
                                     imu_position=where), where)):
        mon = Monitor(_sea_objects(position, yaw=math.pi / 2, width=0.8), settings)
        _, rows = mon.process_batch(motion.t, *motion.f.T, *motion.omega[:, :2].T,
                                    w_z=motion.omega[:, 2])
        runs.append(rows[:, 0])
    a, b = runs
    late = motion.t > 1.0
    for col in (lay.STATUS_A_H, lay.STATUS_A_V):
        assert np.max(np.abs(a[late, col] - b[late, col])) < 1e-2
    rocked = [np.flatnonzero(r[:, lay.STATUS_THETA] != 0.0) for r in runs]
    assert rocked[0].size and rocked[1].size
    assert abs(motion.t[rocked[0][0]] - motion.t[rocked[1][0]]) < 0.05
    # read at the IMU with no lever arm, the same object would be told something else
    plain = Monitor(_sea_objects(imu, yaw=math.pi / 2, width=0.8), MonitorSettings(
        deck_rotation='gyro', rotation_filter=0.0, imu_position=imu))
    _, rows = plain.process_batch(at_imu.t, *at_imu.f.T, *at_imu.omega[:, :2].T,
                                  w_z=at_imu.omega[:, 2])
    assert np.max(np.abs(rows[late, 0, lay.STATUS_A_H] - b[late, lay.STATUS_A_H])) > 0.3
