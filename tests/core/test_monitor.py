"""The streaming monitor: one sample at a time and a whole record in one call agree bit for
bit, rules included; risk levels follow the thresholds."""

import math

import numpy as np
import pytest

from rocking_monitor.core import Block, Harmonic, StreamingModel
from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.codes import Mode
from rocking_monitor.core.monitor import (
    Monitor,
    MonitoredObject,
    MonitorSettings,
    Risk,
    RiskThresholds,
    assess_risk,
)

G = 9.80665


def _objects():
    return [MonitoredObject('tall', Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)),
            MonitoredObject('box', Block(1.5, 2.0, mu_s=0.5, mu_k=0.4), yaw=0.5, clearance=0.2)]


def _record(n=600, rate=100.0):
    block = Block(1.0, 4.0)
    exc = Harmonic.paper(block, A_h=3.0, Omega=10.0, A_v=2.5)
    t = 50.0 + np.arange(n) / rate
    a_h, a_v = exc(t - t[0])
    fx, fy, fz = a_h, 0.3 * a_h, G + a_v
    # bad samples in the middle: NaN, repeat, backwards, implausible, then a long gap
    t = t.copy()
    fx[100] = math.nan
    t[200] = t[199]
    t[300] = t[298]
    fz[400] = 100.0
    t[500:] += 2.0
    return t, fx, fy, fz


def test_sample_by_sample_equals_batch_including_every_rule():
    t, fx, fy, fz = _record()
    one, many = Monitor(_objects()), Monitor(_objects())
    reasons = [one.process(*s) for s in zip(t, fx, fy, fz)]
    verdict, out = many.process_batch(t, fx, fy, fz)
    np.testing.assert_array_equal(one.states, many.states)
    assert one.counters == many.counters
    n = many.counters
    assert (n.rejected_nonfinite, n.rejected_stamp, n.rejected_implausible, n.gaps) == (
        1, 2, 1, 1)
    assert [r is None for r in reasons] == [v in (c.ACCEPTED, c.ACCEPTED_AFTER_GAP)
                                            for v in verdict]
    assert 'non-finite' in reasons[100] and 'does not increase' in reasons[200]
    assert 'implausible' in reasons[400]
    assert one.statuses == [s for s in many.statuses]
    assert np.isnan(out[100]).all() and out[599, 0, lay.STATUS_T] == t[599]


def test_monitor_states_equal_the_streaming_model():
    t, fx, fy, fz = _record()
    ok = slice(0, 99)
    mon = Monitor(_objects())
    mon.process_batch(t[ok], fx[ok], fy[ok], fz[ok])
    model = StreamingModel([o.block for o in _objects()])
    yaw = np.array([0.0, 0.5])
    clock = t[ok] - mon.clock_origin  # the monitor's model runs on the time since its origin
    for s in zip(clock, fx[ok], fy[ok], fz[ok]):
        model.update(s[0], s[1] * np.cos(yaw) + s[2] * np.sin(yaw), s[3] - G)
    np.testing.assert_array_equal(mon.states, model.states)


def test_gravity_excluded_input_gives_the_same_state():
    t, fx, fy, fz = (a[:99] for a in _record())
    a = Monitor(_objects())
    b = Monitor(_objects(), MonitorSettings(gravity_included=False))
    a.process_batch(t, fx, fy, fz)
    b.process_batch(t, fx, fy, fz - G)
    np.testing.assert_array_equal(a.states, b.states)


def test_risk_levels_follow_the_thresholds():
    obj = MonitoredObject('o', Block(1.0, 4.0), clearance=0.5,
                          thresholds=RiskThresholds(0.4, 0.8, 0.3, 0.7))
    assert assess_risk(obj, Mode.REST, 0.0, 0.0, 0.0)[0] == Risk.REST
    assert assess_risk(obj, Mode.ROCK, 0.1, 0.1, 0.0)[0] == Risk.ROCKING
    assert assess_risk(obj, Mode.SLIDE, 0.0, 0.0, 0.1)[0] == Risk.SLIDING
    assert assess_risk(obj, Mode.ROCK, 0.41, 0.1, 0.0) == (Risk.WARNING,
                                                           'energy ratio 0.410 >= 0.4')
    assert assess_risk(obj, Mode.ROCK, 0.1, -0.31, 0.0)[0] == Risk.WARNING
    assert assess_risk(obj, Mode.SLIDE, 0.0, 0.0, -0.5)[0] == Risk.WARNING
    assert assess_risk(obj, Mode.ROCK, 0.81, 0.1, 0.0)[0] == Risk.CRITICAL
    assert assess_risk(obj, Mode.ROCK, math.nan, 0.71, 0.0)[0] == Risk.CRITICAL
    assert assess_risk(obj, Mode.LIFTOFF, 0.0, 0.0, 0.0)[0] == Risk.CRITICAL
    assert assess_risk(obj, Mode.OVERTURNED, 0.0, 0.0, 0.0)[0] == Risk.OVERTURNED


def test_objects_blocks_cannot_change():
    mon = Monitor(_objects())
    with pytest.raises(ValueError, match='blocks'):
        mon.objects = [MonitoredObject('tall', Block(2.0, 4.0)), _objects()[1]]


def test_published_x_and_x_dot_equal_the_rigid_body_kinematics():
    """x and x_dot of the centre of mass from the corner geometry, independently of the
    core's formula: the pivot corner O at x_O = u - sigma b, and the vector from O to the
    centre, (sigma b, h) turned by theta: x = x_O + sigma b cos(theta) - h sin(theta)."""
    block = Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)
    mon = Monitor([MonitoredObject('crate', block)], MonitorSettings(gravity_included=False))
    exc = Harmonic.paper(block, A_h=3.0, Omega=10.0, A_v=2.5)
    t = np.arange(0.0, 6.0, 0.005)
    a_h, a_v = exc(t)
    _, out = mon.process_batch(t, a_h, np.zeros_like(t), a_v)
    row = out[:, 0, :]
    theta, omega = row[:, lay.STATUS_THETA], row[:, lay.STATUS_THETA_DOT]
    u, v = row[:, lay.STATUS_NET_SLIDE], row[:, lay.STATUS_SLIP_V]
    moving = theta != 0.0
    assert moving.sum() > 100 and np.ptp(u) > 1e-3  # rocks and slides
    sigma = np.where(theta >= 0.0, 1.0, -1.0)
    b, h = block.b, block.h
    x = u - sigma * b + sigma * b * np.cos(theta) - h * np.sin(theta)
    x_dot = v - sigma * b * np.sin(theta) * omega - h * np.cos(theta) * omega
    np.testing.assert_allclose(row[:, lay.STATUS_X], x, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(row[:, lay.STATUS_X_DOT], x_dot, rtol=0.0, atol=1e-12)
