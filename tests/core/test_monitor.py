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


def _stepped_record(jump, at=3000, n=6000, rate=20.0):
    """A rocking deck at ``rate`` whose sample ``at`` is stamped ``jump`` [s] ahead (one
    glitch) or, with ``jump`` < 0, whose clock steps back by ``-jump`` there."""
    block = Block(1.0, 4.0)
    exc = Harmonic.paper(block, A_h=1.2, Omega=4.0, A_v=0.5)  # rocks, never over
    t = 50.0 + np.arange(n) / rate
    a_h, a_v = exc(t - t[0])
    t = t.copy()
    if jump > 0:
        t[at] += jump
    else:
        t[at:] += jump
    return t, a_h, 0.3 * a_h, G + a_v


def test_a_clock_stepped_back_to_boot_time_keeps_the_stamps_exact():
    """From an epoch stamp (1.8e9 s) back to a device's boot time: the clock's origin moves
    with it, so the model's times are exact again (stamp minus origin at the epoch was
    off by 1e-8 s for good: the integrator's tolerances at round-off)."""
    t, fx, fy, fz = _stepped_record(0.0)
    t = t - t[0] + 1.8e9
    t[3000:] = 100.0 + np.arange(t.size - 3000) / 20.0
    mon = Monitor(_objects())
    verdict, out = mon.process_batch(t, fx, fy, fz)
    assert mon.counters.steps_back == 1
    resume = int(np.flatnonzero(verdict == c.ACCEPTED_AFTER_GAP)[-1])
    assert resume > 3000
    np.testing.assert_array_equal(out[resume:, 0, lay.STATUS_T], t[resume:])
    assert mon.clock_origin == 100.0


@pytest.mark.parametrize('jump', [1000.0, -30.0, -0.2])
def test_a_clock_that_steps_back_is_followed_after_a_gaps_worth_of_samples(jump):
    """One sample stamped 1000 s ahead made the monitor reject the 1000 s after it; a clock
    stepped back does the same. Samples behind the last accepted one are refused until they
    have gone on, in order, for more than max_gap; then the monitor restarts there as after a
    gap, exactly as if the refused samples had been a gap in the input."""
    t, fx, fy, fz = _stepped_record(jump)
    mon = Monitor(_objects())
    verdict, out = mon.process_batch(t, fx, fy, fz)
    at = 3000
    first_behind = at + 1 if jump > 0 else at
    behind_from = t[first_behind]
    resume = first_behind + int(np.flatnonzero(t[first_behind:] - behind_from
                                               > mon.settings.max_gap)[0])
    if jump > -mon.settings.max_gap and jump < 0:
        # a step back shorter than a gap: the stamps pass the last accepted one before
        # the run is a gap long, and it goes on without a restart
        later = np.flatnonzero(t > t[at - 1])
        resume = int(later[later > at][0])
        assert verdict[resume] == c.ACCEPTED
        assert mon.counters.steps_back == 0
        assert mon.counters.rejected_stamp == resume - at
        return
    assert verdict[resume] == c.ACCEPTED_AFTER_GAP
    assert (verdict[first_behind:resume] == c.REJECT_STAMP).all()
    n = mon.counters
    assert n.steps_back == 1 and n.rejected_stamp == resume - first_behind
    assert n.gaps == (2 if jump > 0 else 1)
    if jump > 0:
        # the reference: the same input with the glitch and the refused samples left out
        keep = np.r_[0:at, resume:t.size]
        ref = Monitor(_objects())
        ref_verdict, ref_out = ref.process_batch(t[keep], fx[keep], fy[keep], fz[keep])
        assert ref_verdict[at] == c.ACCEPTED_AFTER_GAP
        np.testing.assert_array_equal(mon.states, ref.states)
        np.testing.assert_array_equal(out[resume:], ref_out[at:])
        assert mon.statuses == ref.statuses
        return
    # a clock stepped back: from there on as a monitor started at that sample (its clock's
    # origin elsewhere: equal to round-off, compared over 20 s of rocking; the slide and the
    # maxima are the object's history, kept over a restart)
    ref = Monitor(_objects())
    sl = slice(resume, resume + 400)
    _, ref_out = ref.process_batch(t[sl], fx[sl], fy[sl], fz[sl])
    cols = [lay.STATUS_T, lay.STATUS_MODE, lay.STATUS_THETA, lay.STATUS_THETA_DOT]
    assert (out[:, :, lay.STATUS_MODE] != c.OVERTURNED).all()
    assert np.ptp(ref_out[:, 0, lay.STATUS_THETA]) > 0.01  # it rocks
    np.testing.assert_allclose(out[sl][:, :, cols], ref_out[:, :, cols], rtol=0, atol=1e-7)


def test_the_forecast_window_starts_again_where_the_clock_stepped_back():
    """Fed the monitor's accepted samples, the forecaster's window and its instants start
    again at a step back (else no forecast until the clock came back to where it was), the
    same in batches and sample by sample."""
    from rocking_monitor.core.forecast import Forecaster, ForecastSettings
    t, fx, fy, fz = _stepped_record(1000.0)
    settings = ForecastSettings(window=60.0, min_window=30.0, period=10.0, horizon=10.0,
                                members=8, max_order=4)
    instants = []
    for batch in (500, 1):
        mon = Monitor(_objects())
        fc = Forecaster(mon, settings)
        due = []
        for lo in range(0, t.size, batch):
            sl = slice(lo, lo + batch)
            v, _ = mon.process_batch(t[sl], fx[sl], fy[sl], fz[sl])
            ok = (v == c.ACCEPTED) | (v == c.ACCEPTED_AFTER_GAP)
            for j in np.flatnonzero(ok):  # due is asked per accepted sample, as the node does
                if batch == 1:
                    fc.add_sample(t[lo + j], fx[lo + j], fy[lo + j], fz[lo + j])
                else:
                    fc.add(t[lo + j:lo + j + 1], fx[lo + j:lo + j + 1],
                           fy[lo + j:lo + j + 1], fz[lo + j:lo + j + 1])
                if fc.due(float(t[lo + j])):
                    due.append(float(t[lo + j]))
        assert fc.restarts == 1
        instants.append(due)
    assert instants[0] == instants[1]
    back = t[3011]  # the first sample taken after the step back (0.55 s of refused ones)
    after = [x for x in instants[0] if x >= back]
    assert after and after[0] - back == pytest.approx(30.0, abs=0.06)
    assert np.allclose(np.diff(after), 10.0, atol=0.06)


def test_the_forecast_window_takes_a_step_back_inside_one_batch_as_sample_by_sample():
    """The replay hands the forecaster whole batches: a step back inside one is cut there,
    and the window holds what the node's sample-by-sample path holds."""
    from rocking_monitor.core.forecast import Forecaster, ForecastSettings
    t, fx, fy, fz = _stepped_record(1000.0)
    settings = ForecastSettings(window=60.0, min_window=30.0, period=10.0, max_order=4)
    mon = Monitor(_objects())
    v, _ = mon.process_batch(t, fx, fy, fz)
    ok = (v == c.ACCEPTED) | (v == c.ACCEPTED_AFTER_GAP)
    whole, single = Forecaster(Monitor(_objects()), settings), Forecaster(
        Monitor(_objects()), settings)
    whole.add(t[ok], fx[ok], fy[ok], fz[ok])
    for k in np.flatnonzero(ok):
        single.add_sample(t[k], fx[k], fy[k], fz[k])
    assert whole.restarts == single.restarts == 1  # at the step back after the glitch
    assert whole.window.origin == single.window.origin == t[ok][np.flatnonzero(
        np.diff(t[ok]) <= 0)[-1] + 1]
    a, b = whole.window.fine(), single.window.fine()
    np.testing.assert_array_equal(a.sums, b.sums)
    assert a.first_index == b.first_index
    assert whole.window.seconds() == pytest.approx(
        min(settings.window, t[-1] - whole.window.origin), abs=0.3)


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
