"""An object with a footprint depth: rocking in both vertical planes through its axes and one
Coulomb cone for its base (docs/model.md, "Two planes"), against closed forms and invariants:
today's planar results bit for bit along one axis, the symmetry of a square footprint, the
2-D sliding threshold and direction, and a slide that turns with the excitation."""

import math

import numpy as np
import pytest

from rocking_monitor.core import Block
from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.monitor import Monitor, MonitoredObject

G = 9.80665
SLENDER = Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)   # rocks and slides (B/H 0.25 < mu)
SQUAT = Block(2.0, 1.0, mu_s=0.35, mu_k=0.3)     # slides only (B/H 2 > mu)
ALONG = [col for col in range(lay.STATUS_PLANE)]


def _run(objects, t, f_x, f_y, f_z=None):
    f_z = np.full_like(t, G) if f_z is None else f_z
    verdict, out = Monitor(objects).process_batch(t, f_x, f_y, f_z)
    assert (verdict == c.ACCEPTED).all()
    return out


def _harmonic(amplitude_g, seconds=12.0, rate=200.0, freq=1.0):
    t = 7.0 + np.arange(int(seconds * rate)) / rate
    return t, amplitude_g * G * np.sin(2 * np.pi * freq * (t - t[0]))


def _sea(seconds=60.0, rate=100.0, seed=3):
    """A rough record: a sum of random tones from 0.05 to 1.2 Hz, heave included."""
    rng = np.random.default_rng(seed)
    t = 3.0 + np.arange(int(seconds * rate)) / rate
    f = rng.uniform(0.05, 1.2, 40)
    ph = rng.uniform(0, 2 * np.pi, (2, 40))
    a = 0.11 * G * np.sin(2 * np.pi * f * (t[:, None] - t[0]) + ph[0]).sum(axis=1) / 3.0
    v = 0.02 * G * np.sin(2 * np.pi * f * (t[:, None] - t[0]) + ph[1]).sum(axis=1) / 3.0
    return t, a, G + v


@pytest.mark.parametrize('yaw', [0.0, 0.5, -2.0])
@pytest.mark.parametrize('block', [SLENDER, SQUAT], ids=['slender', 'squat'])
def test_excitation_along_one_footprint_axis_gives_the_planar_results_bit_for_bit(yaw, block):
    t, a, f_z = _sea()
    planar = MonitoredObject('o', block, yaw=yaw, clearance=0.3)
    deep = MonitoredObject('o', block, yaw=yaw, clearance=0.3, depth=1.7)
    # along the object's x axis: the deck components of an acceleration a along yaw
    f_x, f_y = a * math.cos(yaw), a * math.sin(yaw)
    ref = _run([planar], t, f_x, f_y, f_z)
    got = _run([deep], t, f_x, f_y, f_z)
    moved = (np.abs(ref[:, 0, lay.STATUS_THETA_NORM]).max() if block is SLENDER
             else np.abs(ref[:, 0, lay.STATUS_NET_SLIDE]).max())
    assert moved > 0.01
    np.testing.assert_array_equal(got[:, 0, ALONG], ref[:, 0, ALONG])
    # the across plane stays at rest (at most round-off of the axes' cosines reaches it)
    assert (got[:, 0, lay.STATUS_MODE_ACROSS] == c.REST).all()
    assert np.abs(got[:, 0, lay.STATUS_NET_SLIDE_ACROSS]).max() == 0.0
    assert (ref[:, 0, lay.STATUS_MODE_ACROSS] == c.ACROSS_NOT_MODELLED).all()
    assert np.isnan(ref[:, 0, lay.STATUS_THETA_ACROSS:]).all()


def test_excitation_across_is_the_planar_model_of_the_depth():
    """Across only: the across plane is the planar block of width = depth turned 90 deg."""
    t, a, f_z = _sea(seed=5)
    deep = MonitoredObject('o', Block(2.0, 1.0, mu_s=0.7, mu_k=0.6), depth=0.4)  # D/H 0.4
    side = MonitoredObject('o', Block(0.4, 1.0, mu_s=0.7, mu_k=0.6), yaw=math.pi / 2)
    got = _run([deep], t, np.zeros_like(t), 2.5 * a, f_z)
    ref = _run([side], t, np.zeros_like(t), 2.5 * a, f_z)
    assert np.abs(ref[:, 0, lay.STATUS_THETA_NORM]).max() > 0.1
    for across, along in lay.ACROSS_OF:
        np.testing.assert_array_equal(got[:, 0, across], ref[:, 0, along])
    assert (got[:, 0, lay.STATUS_MODE] == c.REST).all()
    # the risk is the across plane's, and says so
    rocking = got[:, 0, lay.STATUS_MODE_ACROSS] == c.ROCK
    assert rocking.any()
    assert (got[rocking, 0, lay.STATUS_RISK] == ref[rocking, 0, lay.STATUS_RISK]).all()
    assert (got[rocking, 0, lay.STATUS_PLANE] == c.PLANE_ACROSS).all()


def test_a_square_footprint_under_45_degrees_rocks_equally_in_both_planes_and_flags_it():
    t, a = _harmonic(0.4, seconds=6.0)              # 0.4 g / sqrt 2 = 0.283 g > B/H, < mu
    square = MonitoredObject('o', Block(1.0, 4.0, mu_s=0.6, mu_k=0.5), depth=1.0)
    out = _run([square], t, a / math.sqrt(2), a / math.sqrt(2))
    for across, along in lay.ACROSS_OF:
        np.testing.assert_array_equal(out[:, 0, across], out[:, 0, along])
    rocks = out[:, 0, lay.STATUS_MODE] == c.ROCK
    assert rocks.any()
    flagged = (out[:, 0, lay.STATUS_FLAGS].astype(int) & c.F_CORNER_ROCKING) != 0
    # flagged from the first sample both planes rock at once, and kept
    first = int(np.argmax(rocks))
    assert not flagged[:first].any() and flagged[first:].all()
    # below both planes' rocking threshold nothing rocks and nothing is flagged
    quiet = _run([square], t, 0.3 / 0.4 * a / math.sqrt(2), 0.3 / 0.4 * a / math.sqrt(2))
    assert (quiet[:, 0, lay.STATUS_MODE] == c.REST).all()
    assert (quiet[:, 0, lay.STATUS_FLAGS] == 0).all()


@pytest.mark.parametrize('direction', [0.0, 0.3, math.pi / 4, 2.0, -2.6])
def test_the_base_slides_at_mu_s_in_every_direction_and_against_the_excitation(direction):
    """One Coulomb cone: the stick limit is |a| = mu_s g whatever the direction (a planar
    law per axis would hold a 45 deg excitation up to sqrt 2 mu_s), and the slip runs
    straight against the excitation, as far as along an axis."""
    deep = MonitoredObject('o', SQUAT, depth=2.0)
    c_, s_ = math.cos(direction), math.sin(direction)
    t, a = _harmonic(0.349)
    held = _run([deep], t, a * c_, a * s_)
    assert (held[:, 0, lay.STATUS_MAX_SLIDE] == 0.0).all()
    t, a = _harmonic(0.36)
    out = _run([deep], t, a * c_, a * s_)
    along = _run([MonitoredObject('o', SQUAT)], t, a, 0.0 * a)
    slid = out[-1, 0, lay.STATUS_MAX_SLIDE]
    assert slid > 1e-3
    assert slid == pytest.approx(along[-1, 0, lay.STATUS_MAX_SLIDE], rel=1e-9)
    u, v = out[:, 0, lay.STATUS_NET_SLIDE], out[:, 0, lay.STATUS_NET_SLIDE_ACROSS]
    moving = np.hypot(u, v) > 1e-4
    # the slide vector stays on the excitation's line
    np.testing.assert_allclose(u[moving] * s_ - v[moving] * c_, 0.0, atol=1e-12)
    vx, vy = out[:, 0, lay.STATUS_SLIP_V], out[:, 0, lay.STATUS_SLIP_V_ACROSS]
    np.testing.assert_allclose(vx * s_ - vy * c_, 0.0, atol=1e-12)


@pytest.mark.timeout(120)
def test_a_slide_turns_with_the_excitation_at_the_closed_form_speed_second_order():
    """A deck acceleration of constant size A turning at omega drives the base round a
    circle: friction against the slip vector gives the steady slip speed
    sqrt(A^2 - (mu_k g)^2) / omega (per-axis friction would not). The friction's direction is
    the slip's predicted half a sample interval on, so the error falls as its square."""
    A, freq = 0.5 * G, 0.5
    w = 2 * np.pi * freq
    block = Block(2.0, 1.0, mu_s=0.3, mu_k=0.3)
    exact = math.sqrt(A ** 2 - (0.3 * G) ** 2) / w
    errors = []
    for rate in (200.0, 400.0, 800.0):
        t = np.arange(int(16 * rate)) / rate
        out = _run([MonitoredObject('o', block, depth=2.0)], t, A * np.cos(w * t),
                   A * np.sin(w * t))
        late = t > 8.0
        speed = np.hypot(out[late, 0, lay.STATUS_SLIP_V], out[late, 0, lay.STATUS_SLIP_V_ACROSS])
        assert speed.std() < 1e-4 * exact                      # steady
        errors.append(abs(speed.mean() - exact) / exact)
    assert errors[0] < 1e-3
    for coarse, fine in zip(errors, errors[1:]):
        assert 3.3 < coarse / fine < 4.8


def test_the_clearance_is_judged_on_the_slide_vector_length():
    deep = MonitoredObject('o', SQUAT, depth=2.0, clearance=0.05)
    t, a = _harmonic(0.6, seconds=4.0)
    out = _run([deep], t, a / math.sqrt(2), a / math.sqrt(2))
    u, v = out[:, 0, lay.STATUS_NET_SLIDE], out[:, 0, lay.STATUS_NET_SLIDE_ACROSS]
    length = np.hypot(u, v)
    between = (length >= 0.05) & (np.maximum(abs(u), abs(v)) < 0.05)
    assert between.any()
    assert (out[between, 0, lay.STATUS_RISK] == c.RISK_WARNING).all()
    assert (out[between, 0, lay.STATUS_REASON] == c.WHY_CLEARANCE).all()
    np.testing.assert_allclose(out[:, 0, lay.STATUS_MAX_SLIDE], np.maximum.accumulate(length),
                               rtol=1e-12)


def test_the_worse_plane_sets_the_risk_and_the_reason_names_it():
    from rocking_monitor.core.monitor import object_status
    deep = MonitoredObject('o', Block(2.0, 2.0), depth=0.6)  # rocks across only
    t, a = _harmonic(0.4, seconds=3.0, freq=0.5)
    m = Monitor([deep])
    m.process_batch(t, 0.0 * a, a, np.full_like(t, G))
    st = object_status(deep, m.status[0])
    assert st.mode == c.Mode.REST and st.mode_across is not None
    assert st.risk >= c.Risk.WARNING and st.plane == 'across'
    assert st.reason.startswith('across its axis:')
    assert abs(st.theta_norm_across) > 0.0 and st.theta_norm == 0.0
    planar = Monitor([MonitoredObject('o', Block(2.0, 2.0))])
    planar.process_batch(t, 0.0 * a, a, np.full_like(t, G))
    assert object_status(deep, planar.status[0]).mode_across is None


def test_a_depth_is_checked_and_cannot_change_while_monitoring():
    for bad in (-1.0, math.nan, 1e-9):
        with pytest.raises(ValueError, match='depth must be >= 1e-6 m, or 0 for a planar'):
            MonitoredObject('o', SLENDER, depth=bad)
    m = Monitor([MonitoredObject('o', SLENDER, depth=1.0)])
    with pytest.raises(ValueError, match='depths cannot change'):
        m.objects = [MonitoredObject('o', SLENDER)]



def _forecast(obj, t, f_x, f_y, f_z):
    from rocking_monitor.core import forecast
    monitor = Monitor([obj])
    settings = forecast.ForecastSettings(window=30.0, min_window=30.0, horizon=20.0,
                                         members=24, period=30.0, max_order=10)
    fc = forecast.Forecaster(monitor, settings)
    for i in range(t.size):
        monitor.process_batch(t[i:i + 1], f_x[i:i + 1], f_y[i:i + 1], f_z[i:i + 1],
                              store=False)
        fc.add_sample(float(t[i]), float(f_x[i]), float(f_y[i]), float(f_z[i]))
        if fc.due(float(t[i])):
            return forecast.compute_forecast(fc.job())
    raise AssertionError('no forecast was due')


@pytest.mark.timeout(300)
def test_the_forecast_of_an_object_with_depth_runs_its_across_plane():
    """A deck moving across the object only: the forecast of the object with a depth is that
    of the planar block of width = depth turned 90 deg, member for member (the same window
    draws the same futures); without the depth the object never moves."""
    rng = np.random.default_rng(4)
    t = 100.0 + np.arange(0.0, 31.0, 0.05)
    f_y = 2.0 * np.sin(2 * np.pi * 0.3 * (t - t[0])) + 0.4 * rng.normal(size=t.size)
    f_x, f_z = np.zeros_like(t), np.full_like(t, G)
    deep = _forecast(MonitoredObject('o', Block(4.0, 4.0), depth=1.0), t, f_x, f_y, f_z)
    side = _forecast(MonitoredObject('o', Block(1.0, 4.0), yaw=math.pi / 2), t, f_x, f_y, f_z)
    flat = _forecast(MonitoredObject('o', Block(4.0, 4.0)), t, f_x, f_y, f_z)
    assert 0.0 < side.objects[0].p_overturn < 1.0
    np.testing.assert_array_equal(deep.outcomes, side.outcomes)
    assert deep.objects[0].p_overturn == side.objects[0].p_overturn
    assert flat.objects[0].p_overturn == 0.0 and flat.objects[0].theta_norm_max_p95 == 0.0


@pytest.mark.timeout(300)
def test_the_forecast_members_share_the_cone_as_the_monitor_does():
    """A deck moving at 45 deg to a squat object with a depth: the members run its two
    planes in lockstep under one cone, so each member slides as the planar object facing
    the motion (yaw 45 deg) does, member for member (the cone is round: the same law
    turned), and not as two planar laws would (each axis holding to mu_s g on its own: the
    object facing one axis, which feels a component only, slides less)."""
    rng = np.random.default_rng(7)
    t = 100.0 + np.arange(0.0, 31.0, 0.05)
    a = 0.3 * G * np.sin(2 * np.pi * 0.3 * (t - t[0])) + 0.3 * rng.normal(size=t.size)
    a = np.clip(a, -0.42 * G, 0.42 * G)   # |a| / sqrt 2 <= 0.297 g < mu_s = 0.35 per axis
    f_x, f_y, f_z = a / math.sqrt(2), a / math.sqrt(2), np.full_like(t, G)
    deep = _forecast(MonitoredObject('o', SQUAT, depth=2.0, clearance=0.05), t, f_x, f_y, f_z)
    facing = _forecast(MonitoredObject('o', SQUAT, yaw=math.pi / 4, clearance=0.05), t, f_x,
                       f_y, f_z)
    one_axis = _forecast(MonitoredObject('o', SQUAT, clearance=0.05), t, f_x, f_y, f_z)
    slid = deep.outcomes[:, 0, lay.RES_MAX_SLIDE]
    assert slid.max() > 0.5
    # the deck model's futures keep f_x = f_y to about 1e-7 only (the jitter that makes two
    # dependent channels' covariance factorable), which can tip a stick-slip decision at
    # the cone's edge in a member: nearly every member the same, not every one
    same = np.isclose(slid, facing.outcomes[:, 0, lay.RES_MAX_SLIDE], rtol=1e-4, atol=1e-5)
    assert same.mean() >= 0.9, same
    assert abs(deep.objects[0].p_clearance - facing.objects[0].p_clearance) <= 0.1
    assert deep.objects[0].p_clearance > one_axis.objects[0].p_clearance + 0.2


def test_a_plane_that_overturned_leaves_the_other_its_whole_friction():
    """Across overturned (frozen with its last slip velocity): the along plane keeps the
    block's whole friction, as its planar twin does (the frozen velocity drained it)."""
    block = Block(2.0, 2.0, mu_s=0.8, mu_k=0.7)
    t = np.arange(0.0, 6.0, 0.005)
    pulse = np.where(t < 1.0, 1.8 * G * np.sin(np.pi * t), 0.0)
    push = np.where(t > 3.0, 0.2 * G, 0.0)
    out = _run([MonitoredObject('o', block, depth=0.5)], t, push, pulse)
    twin = _run([MonitoredObject('o', block)], t, push, pulse)
    assert (out[:, 0, lay.STATUS_MODE_ACROSS] == c.OVERTURNED).any()
    assert out[-1, 0, lay.STATUS_RISK] == c.RISK_OVERTURNED
    np.testing.assert_array_equal(out[:, 0, lay.STATUS_MODE], twin[:, 0, lay.STATUS_MODE])
    assert (out[t > 3.0, 0, lay.STATUS_MODE] == c.REST).all()


def test_alerts_outcomes_and_charts_read_both_planes():
    """Every reader of output rows outside the kernel takes the across plane in: the alert's
    figures are the governing plane's and the slide vector's length; the outcomes the
    forecast is judged on count an overturn in either plane and the slide vector; the
    operability chart keeps an object's depth."""
    from rocking_monitor.analysis.calibration import outcomes
    from rocking_monitor.analysis.operability import _object_dict, _objects_from
    from rocking_monitor.core.output_rules import alert_fields
    obj = MonitoredObject('o', SQUAT, depth=2.0, clearance=0.5)
    row = np.zeros(lay.STATUS_COLS)
    row[[lay.STATUS_ETA, lay.STATUS_THETA_NORM, lay.STATUS_NET_SLIDE]] = 0.1, 0.2, 0.3
    row[[lay.STATUS_ETA_ACROSS, lay.STATUS_THETA_NORM_ACROSS, lay.STATUS_NET_SLIDE_ACROSS]] = (
        0.7, -0.6, 0.4)
    row[lay.STATUS_MODE_ACROSS] = c.ROCK
    row[lay.STATUS_PLANE], row[lay.STATUS_RISK] = c.PLANE_ACROSS, c.RISK_WARNING
    row[lay.STATUS_REASON] = c.WHY_WARN_ETA
    fields = alert_fields(obj, row, c.RISK_WARNING, c.RISK_REST)
    assert (fields['energy_ratio'], fields['theta_norm']) == (0.7, -0.6)
    assert fields['net_slide'] == pytest.approx(0.5)
    assert fields['reason'].startswith('across its axis: energy ratio 0.700')
    rows = np.stack([row, row])[:, None, :].copy()
    rows[1, 0, lay.STATUS_MODE_ACROSS] = c.OVERTURNED
    assert outcomes(rows, np.array([0.45])).tolist() == [[1.0, 1.0, 1.0]]
    assert outcomes(rows, np.array([0.55])).tolist() == [[1.0, 0.0, 1.0]]
    assert _objects_from([_object_dict(obj)])[0].depth == 2.0
