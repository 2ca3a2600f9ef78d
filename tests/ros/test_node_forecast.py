"""The live forecast end to end: the node in-process on a synthetic sea, its ~/forecast and
~/forecast_alerts heard over DDS, recorded to MCAP (decoded by mcap_ros2, an independent
reader), and a replay of the recording giving the same forecasts."""

import dataclasses
import math

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy')

from mcap.reader import make_reader  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rocking_monitor_msgs.msg import RiskAlert, RiskForecast  # noqa: E402

from rocking_monitor.analysis import calibration as cal  # noqa: E402
from rocking_monitor.analysis.seastate import deck_motion  # noqa: E402
from rocking_monitor.io.bag_read import read_forecasts  # noqa: E402
from rocking_monitor.io.replay import FORECAST_TOPIC, replay  # noqa: E402
from tests.ros.helpers import Harness  # noqa: E402

T0 = 1000.0
FORECAST = [('forecast_window', 20.0), ('forecast_min_window', 20.0),
            ('forecast_period', 10.0), ('forecast_horizon', 15.0),
            ('forecast_members', 24), ('forecast_max_order', 5)]


def _params(path):
    ps = [Parameter(name, Parameter.Type.DOUBLE, v) if isinstance(v, float) else
          Parameter(name, Parameter.Type.INTEGER, v) for name, v in FORECAST]
    return ps + [Parameter('record_path', Parameter.Type.STRING, str(path))]


def _decoded(path, topic):
    with open(path, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [d.decoded_message for d in reader.iter_decoded_messages(topics=[topic])]


@pytest.fixture(scope='module')
def live_run(ros, tmp_path_factory):
    """45 s of a rough sea at 20 Hz into the node (paced so that no forecast is skipped);
    what it published and recorded."""
    path = tmp_path_factory.mktemp('forecast') / 'live.mcap'
    deck = deck_motion(dataclasses.replace(cal.standard_sea(4.0), seed=3), 45.0, 20.0,
                       t0=T0)
    h = Harness(_params(path))
    heard, alerts = [], []
    h.peer.create_subscription(RiskForecast, '/rocking_monitor/forecast', heard.append, 100)
    h.peer.create_subscription(RiskAlert, '/rocking_monitor/forecast_alerts', alerts.append,
                               100)
    try:
        for t, f in zip(deck.t, deck.f):
            h.send(float(t), tuple(f))
            # a deck is real time; here the stamps run far ahead of the clock, so wait for a
            # running forecast as a real-time deck would
            h.spin_until(lambda: not h.node.forecast_worker.busy, timeout=120.0)
        n = len(h.node.monitor.objects)
        made = h.node.forecast_stats['made']
        h.spin_until(lambda: len(heard) >= made * n and len(alerts) >= n, timeout=10.0)
        diag = h.node.diagnostics()
        stats = dict(h.node.forecast_stats)
        names = [o.name for o in h.node.monitor.objects]
    finally:
        h.close()
    return path, heard, alerts, diag, stats, names


def test_node_publishes_a_forecast_per_object_each_period(live_run):
    path, heard, alerts, diag, stats, names = live_run
    # window full at 20 s of bins, then one per 10 s period of stamps: 3 forecasts in 45 s
    assert stats['made'] == 3 and stats['skipped_busy'] == 0
    assert sorted({m.object_name for m in heard}) == sorted(names)
    assert len(heard) == 3 * len(names)
    stamps = sorted({m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in heard})
    assert np.diff(stamps) == pytest.approx([10.0, 10.0], abs=0.06)
    for m in heard:
        assert m.members == 24 and m.horizon == 15.0 and m.header.frame_id == 'deck_link'
        for p in ('overturn', 'clearance', 'warning'):
            lo, mid, hi = (getattr(m, f'p_{p}_low'), getattr(m, f'p_{p}'),
                           getattr(m, f'p_{p}_high'))
            assert 0.0 <= lo <= mid <= hi <= 1.0
            # at the window's level, within the sea interval that holds the Monte Carlo one
            assert getattr(m, f'p_{p}_sea_low') <= lo and hi <= getattr(m, f'p_{p}_sea_high')
        assert m.window == pytest.approx(20.0, abs=0.5)
        assert m.valid == (m.validity & ~(32 | 64) == 0)
        # the 20 Hz input fills 0.1 s and 0.25 s bins (0.05 s ones are as wide as its
        # sample spacing): one of those, chosen per forecast
        assert any(m.bin_width == pytest.approx(w) for w in (0.1, 0.25)), m.bin_width
    # the first forecast of each object is told on ~/forecast_alerts
    assert {a.object_name for a in alerts} == set(names)
    assert all(a.reason.startswith('forecast: P(overturn within 15 s)') for a in alerts)
    status = [s for s in diag.status if s.name.endswith('forecast')][0]
    values = {kv.key: kv.value for kv in status.values}
    assert values['forecasts'] == '3'
    assert float(values['bin_width_s']) == pytest.approx(stats['last_bin_width'])


def test_recorded_forecasts_are_read_by_mcap_ros2_as_sent(live_run):
    path, heard, *_ = live_run
    decoded = _decoded(path, FORECAST_TOPIC)
    key = ('object_name', 'p_overturn', 'p_warning', 'p_clearance', 'theta_norm_max_p95',
           'slide_max_p95', 'validity', 'level', 'model_order', 'bin_width')
    assert sorted(tuple(getattr(m, k) for k in key) for m in decoded) == \
        sorted(tuple(getattr(m, k) for k in key) for m in heard)
    ours, problems = read_forecasts(path)
    assert not problems
    assert sorted((m['object_name'], m['p_warning'], m['validity']) for m in ours) == \
        sorted((m.object_name, m.p_warning, m.validity) for m in decoded)


def test_replay_of_the_recording_reproduces_the_forecasts(live_run, tmp_path):
    path, *_ = live_run
    out = tmp_path / 'replay.mcap'
    result = replay(path, out)
    assert len(result.forecasts) == 3
    live, _ = read_forecasts(path)
    again, problems = read_forecasts(out)
    assert not problems

    def key(m):
        return tuple(np.float64(v).tobytes() if isinstance(v, float) else v
                     for k, v in sorted(m.items()))
    assert sorted(map(key, again)) == sorted(map(key, live))
    alerts_live = _decoded(path, '/rocking_monitor/forecast_alerts')
    alerts_replay = _decoded(out, '/rocking_monitor/forecast_alerts')
    assert sorted((a.object_name, a.header.stamp.sec, a.level, a.reason) for a in alerts_live) \
        == sorted((a.object_name, a.header.stamp.sec, a.level, a.reason) for a in alerts_replay)


def test_forecast_status_names_each_degraded_condition():
    from types import SimpleNamespace

    from rocking_monitor.core.forecast import ForecastSettings
    from rocking_monitor.ros import diagnostics as d
    settings = ForecastSettings(window=60.0, min_window=60.0, max_order=10)
    window = SimpleNamespace(seconds=lambda: 25.0)
    fc = SimpleNamespace(window=window)
    idle = SimpleNamespace(error=None, last_seconds=float('nan'), threads=1)
    fresh = {'made': 0, 'skipped_busy': 0, 'last_t': None, 'last_valid': True,
             'last_validity': ''}
    st = d.forecast_status(fresh, idle, fc, settings, 1000.0)
    assert st.level == bytes([d.OK]) and 'collecting input: 25 of 60 s' in st.message
    bad = dict(fresh, made=2, last_t=990.0, last_valid=False,
               last_validity='non-stationary input', skipped_busy=1)
    st = d.forecast_status(bad, idle, fc, settings, 1000.0)
    assert st.level == bytes([d.WARN])
    assert 'non-stationary input' in st.message and '1 forecast(s) skipped' in st.message
    dead = SimpleNamespace(error='forecast process died (code -9) during an update',
                           last_seconds=3.0, threads=1)
    st = d.forecast_status(dict(fresh, made=1, last_t=700.0), dead, fc, settings, 1000.0)
    assert st.level == bytes([d.ERROR])
    assert 'died' in st.message and 'no forecast since 700.000 s' in st.message


def test_forecasts_show_in_rerun_from_a_replay_and_from_the_recording(live_run, tmp_path):
    from rocking_monitor.viz.recording import bag_to_rrd, objects_of, replay_to_rrd
    from tests.viz.rrd import components, scalars
    path, heard, *_ = live_run
    result = replay(path, tmp_path / 'replay.mcap')
    rrd = replay_to_rrd(result, tmp_path / 'replay.rrd')
    got = components(str(rrd))
    name = result.objects[0].name
    p = scalars(got[f'/{name}/forecast/p'])
    want = np.array([(fr.objects[0].p_overturn, fr.objects[0].p_clearance,
                      fr.objects[0].p_warning) for _, fr in result.forecasts])
    np.testing.assert_array_equal(p, want)
    t0 = result.deck.t[result.accepted[0]]
    assert got[f'/{name}/forecast/p']['deck_time'] == pytest.approx(
        [fr.t0 - t0 for _, fr in result.forecasts], abs=1e-6)
    strips = got[f'/{name}/forecast/fan']['LineStrips2D:strips']
    assert len(strips) == 3 and len(strips[0]) == 20  # the fan's 20 members each time
    objects, _ = objects_of(path)
    view, problems = bag_to_rrd(path, tmp_path / 'view.rrd', objects)
    assert not problems
    seen = scalars(components(str(view))[f'/{name}/forecast/p'])
    np.testing.assert_array_equal(seen, want)


def test_a_killed_forecast_process_is_an_error_then_restarted(ros):
    import os
    import signal
    params = [p for p in _params('') if p.name != 'record_path']
    params.append(Parameter('forecast_members', Parameter.Type.INTEGER, 400))
    deck = deck_motion(dataclasses.replace(cal.standard_sea(4.0), seed=4), 45.0, 20.0, t0=T0)
    h = Harness(params)
    try:
        worker = h.node.forecast_worker
        killed = False
        for t, f in zip(deck.t, deck.f):
            h.send(float(t), tuple(f))
            if worker.busy and not killed:  # the first update is running: kill it
                os.kill(worker._proc.pid, signal.SIGKILL)
                killed = True
                assert h.spin_until(lambda: worker.error is not None, timeout=30.0)
                status = [s for s in h.node.diagnostics().status
                          if s.name.endswith('forecast')][0]
                assert status.level == bytes([2]) and 'died' in status.message
            h.spin_until(lambda: not worker.busy, timeout=120.0)
        assert killed
        assert h.node.forecast_stats['made'] >= 1 and worker.restarts == 1
        assert worker.error is None
        status = [s for s in h.node.diagnostics().status if s.name.endswith('forecast')][0]
        # no longer an error (a 20 s window of a rough sea may still be flagged otherwise)
        assert status.level != bytes([2]) and 'died' not in status.message, status.message
        assert {kv.key: kv.value for kv in status.values}['restarts'] == '1'
    finally:
        h.close()


def test_over_dds_a_forecast_outside_its_model_raises_nothing_and_an_overturned_object_says_so(
        ros):
    """A deck that throws the slender generator over within seconds, forecast from a window
    shorter than forecast_window (flagged WINDOW_SHORT, not valid): every ~/forecast is
    published with its flags, and ~/forecast_alerts says OVERTURNED (already, at the start)
    for the generator and raises no WARNING or CRITICAL for anything."""
    short = dict(FORECAST, forecast_window=30.0, forecast_min_window=12.0,
                 forecast_period=5.0)  # forecasts at 15 and 20 s, from windows under 30 s
    params = [Parameter(name, Parameter.Type.DOUBLE, v) if isinstance(v, float) else
              Parameter(name, Parameter.Type.INTEGER, v) for name, v in short.items()]
    h = Harness(params)
    heard, alerts = [], []
    h.peer.create_subscription(RiskForecast, '/rocking_monitor/forecast', heard.append, 100)
    h.peer.create_subscription(RiskAlert, '/rocking_monitor/forecast_alerts', alerts.append,
                               100)
    try:
        t = T0 + np.arange(0.0, 25.0, 0.05)
        for ti in t:
            h.send(float(ti), (4.0 * math.sin(2.0 * (ti - T0)), 0.0, 9.80665))
            h.spin_until(lambda: not h.node.forecast_worker.busy, timeout=120.0)
        n = len(h.node.monitor.objects)
        h.spin_until(lambda: len(heard) >= 2 * n and len(alerts) >= n, timeout=20.0)
    finally:
        h.close()
    assert len(heard) >= 2 * n
    assert all(not m.valid and m.validity & RiskForecast.VALIDITY_WINDOW_SHORT for m in heard)
    generator = [m for m in heard if m.object_name == 'generator']
    assert generator and all(m.level == RiskAlert.LEVEL_OVERTURNED for m in generator)
    assert all(m.level == RiskAlert.LEVEL_REST for m in heard if m.object_name != 'generator')
    assert alerts and all(a.level in (RiskAlert.LEVEL_REST, RiskAlert.LEVEL_OVERTURNED)
                          for a in alerts)
    said = [a for a in alerts if a.object_name == 'generator']
    assert said and 'already overturned' in said[0].reason
