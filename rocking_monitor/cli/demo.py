"""The demo: the monitor node and a synthetic deck IMU in one process, over real DDS.

The deck moves harmonically as in the paper's case with sliding (Omega = 10, A_h = 3,
A_v = 2.5 for the B = 1 m, H = 4 m block; the same deck motion reaches every object). The
node records its input and outputs to MCAP and logs its views to a Rerun recording. Its
forecast looks 30 s ahead from 10 s of input every 5 s, in 0.05 s bins (``DEMO_FORECAST``),
so forecasts come within the demo's run (the node's defaults: 600 s of input, every 60 s,
0.25 s bins for wave-frequency motion). The IMU adds a little white noise
(``SENSOR_NOISE``): a pure tone has no innovation for the forecast's deck model to learn.
"""

from __future__ import annotations

import math
import pathlib
import sys
import time

from rocking_monitor.core.block import Block
from rocking_monitor.core.codes import Mode
from rocking_monitor.core.monitor import Risk

PAPER_CASE = dict(A_h=3.0, A_v=2.5, Omega=10.0)
# the paper's excitation is a 3 Hz tone (Omega = 10 for this block), faster than the default
# 0.25 s bins resolve: 0.05 s bins here
DEMO_FORECAST = {'forecast_window': 10.0, 'forecast_min_window': 10.0, 'forecast_period': 5.0,
                 'forecast_horizon': 30.0, 'forecast_members': 64, 'forecast_max_order': 10,
                 'forecast_dt': 0.05}
SENSOR_NOISE = 0.02  # [m/s^2] white noise on each axis, as an accelerometer has
DEFAULT_PARAMS = pathlib.Path(__file__).resolve().parents[2] / 'config' / 'deck_equipment.yaml'
# The deck also pitches, by PITCH [rad] at the tone's frequency, read by the IMU's gyro; the
# container stands 10 m forward of the IMU, where the pitch's Euler term adds to its
# vertical excitation (the generator stands at the IMU). The tone's frequency is far above a
# ship's motions, so the gyro is differentiated unfiltered.
PITCH = math.radians(0.01)
DEMO_GEOMETRY = {'deck_rotation': 'gyro', 'rotation_filter': 0.0, 'container.x': 10.0}


def _tilt_and_slide(m, tilt: bool = True) -> str:
    """A state's theta/psi and slide in words: both planes for an object with a depth."""
    if m.mode_across == m.MODE_NOT_MODELLED:
        return (f'theta/psi={m.theta_norm:+.3f} ' if tilt else '') + f'slide={m.net_slide:+.3f} m'
    return ((f'theta/psi={m.theta_norm:+.3f} across {m.theta_norm_across:+.3f} ' if tilt
             else '') + f'slide=({m.net_slide:+.3f}, {m.net_slide_across:+.3f}) m')


def deck_motion(t: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Specific force (f_x, f_y, f_z) [m/s^2] and angular velocity (w_x, w_y, w_z) [rad/s]
    of the demo deck at the IMU, at time t [s] from the start."""
    block = Block(1.0, 4.0)
    scale = block.psi * block.g
    w = PAPER_CASE['Omega'] * block.p
    s = math.sin(w * t)
    pitch = PITCH * s
    return ((PAPER_CASE['A_h'] * scale * s - block.g * math.sin(pitch), 0.0,
             block.g * math.cos(pitch) + PAPER_CASE['A_v'] * scale * s),
            (0.0, PITCH * w * math.cos(w * t), 0.0))


def run_demo(duration: float = 20.0, out_dir: str = 'demo_output',
             params_file: str | None = None, rate: float = 100.0) -> int:
    if not (math.isfinite(duration) and duration > 0.0):
        print(f'rocking-monitor demo: --duration must be a number of seconds > 0 (got '
              f'{duration!r})', file=sys.stderr)
        return 2
    if not (math.isfinite(rate) and 1.0 <= rate <= 10000.0):
        print(f'rocking-monitor demo: --rate must be between 1 and 10000 Hz (got {rate!r})',
              file=sys.stderr)
        return 2
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.qos import qos_profile_sensor_data
    from rclpy.signals import SignalHandlerOptions
    from rocking_monitor_msgs.msg import RiskForecast, RockingState
    from sensor_msgs.msg import Imu

    from rocking_monitor import stop_signals
    from rocking_monitor.io import params as table
    from rocking_monitor.ros.convert import seconds_to_stamp
    from rocking_monitor.ros.node import RockingMonitorNode

    out = pathlib.Path(out_dir).resolve()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        print(f'rocking-monitor demo: cannot create {out}: {err}', file=sys.stderr)
        return 2
    params = pathlib.Path(params_file) if params_file else DEFAULT_PARAMS
    mcap_path = out / 'demo.mcap'
    rrd_path = out / 'demo.rrd'
    stop_signals.install()
    stop = stop_signals.REQUESTED
    # our handlers, not rclpy's: rclpy's shuts the context down from its own thread, under
    # a publish in flight (RCLError at Ctrl-C while recording at full load)
    rclpy.init(args=['--ros-args', '--params-file', str(params)],
               signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = RockingMonitorNode(parameter_overrides=[
            Parameter('record_path', Parameter.Type.STRING, str(mcap_path)),
            Parameter('rerun_mode', Parameter.Type.STRING, 'save'),
            Parameter('rerun_path', Parameter.Type.STRING, str(rrd_path))] + [
            Parameter(k, {float: Parameter.Type.DOUBLE, int: Parameter.Type.INTEGER,
                          str: Parameter.Type.STRING}[type(v)], v)
            for k, v in {**DEMO_FORECAST, **DEMO_GEOMETRY}.items()])
    except table.ConfigError as err:
        print(f'rocking-monitor demo: invalid configuration: {err}', file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    except KeyboardInterrupt:  # a stop request during the warm-up
        rclpy.try_shutdown()
        return 0
    names = [o.name for o in node.monitor.objects]

    deck = Node('demo_deck_imu')
    pub = deck.create_publisher(Imu, node.input_topic, 10)
    listener = Node('demo_listener')
    latest: dict[str, RockingState] = {}

    def on_state(msg: RockingState) -> None:
        latest[msg.object_name] = msg

    listener.create_subscription(RockingState, node.topics.states, on_state,
                                 qos_profile_sensor_data)

    heard = [0]

    def on_forecast(msg: RiskForecast) -> None:
        heard[0] += 1
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9 - start_stamp
        valid = '' if msg.valid else f' (not valid: {msg.validity_reason})'
        if msg.valid and msg.validity:  # members outside the model: they raise nothing
            valid = f' (flags: {msg.validity_reason})'
        print(f'forecast from t={t:5.1f} s  {msg.object_name}: P(overturn within '
              f'{msg.horizon:g} s) {msg.p_overturn:.2f} [{msg.p_overturn_low:.2f}, '
              f'{msg.p_overturn_high:.2f}; with the sea level {msg.p_overturn_sea_low:.2f}, '
              f'{msg.p_overturn_sea_high:.2f}]  P(slide to clearance) {msg.p_clearance:.2f}  '
              f'P(WARNING) {msg.p_warning:.2f}  level {Risk(msg.level).name}{valid}',
              flush=True)

    listener.create_subscription(RiskForecast, node.topics.forecast, on_forecast, 50)
    executor = SingleThreadedExecutor()
    for n in (node, deck, listener):
        executor.add_node(n)
    # Wait for DDS discovery before the first sample.
    deadline = time.monotonic() + 10.0
    while (pub.get_subscription_count() == 0 or node.state_pub.get_subscription_count() == 0) \
            and time.monotonic() < deadline and not stop:
        executor.spin_once(timeout_sec=0.05)
    n_samples = int(duration * rate)
    print(f'demo: {n_samples} deck samples at {rate:g} Hz ({duration:g} s); objects: '
          f'{", ".join(names)}; recording to {out}')
    import numpy as np
    noise = np.random.default_rng(0).normal(0.0, SENSOR_NOISE, (n_samples + 1, 3))
    sent = np.full((n_samples + 1, 7), np.nan)  # t, f, w as sent: the excitation summary
    # stamped as a deck IMU does, by the (here shared) clock at acquisition, from the next
    # whole second: the stamps' fractions, and with them every state and forecast, are then
    # the same in every run of the demo (a float stamp's round-off depends on its fraction)
    start_stamp = float(math.ceil(node.get_clock().now().nanoseconds * 1e-9))
    while node.get_clock().now().nanoseconds * 1e-9 < start_stamp and not stop:
        executor.spin_once(timeout_sec=0.05)
    start = time.monotonic()
    forecasts_made = 0
    try:
        for k in range(n_samples + 1):
            if stop:
                break
            t = k / rate
            (f_x, f_y, f_z), w = deck_motion(t)
            msg = Imu()
            msg.header.stamp = seconds_to_stamp(start_stamp + t)
            msg.header.frame_id = node.frame_id
            msg.linear_acceleration.x = f_x + noise[k, 0]
            msg.linear_acceleration.y = f_y + noise[k, 1]
            msg.linear_acceleration.z = f_z + noise[k, 2]
            msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = w
            sent[k] = (t, msg.linear_acceleration.x, msg.linear_acceleration.y,
                       msg.linear_acceleration.z, *w)
            pub.publish(msg)
            while time.monotonic() < start + (k + 1) / rate:
                executor.spin_once(timeout_sec=max(0.0, start + (k + 1) / rate -
                                                   time.monotonic()))
            if k % max(1, int(rate)) == 0 and latest:
                line = '  '.join(
                    f'{m.object_name}: {Mode(m.mode).name} risk {Risk(m.risk_level).name} '
                    f'{_tilt_and_slide(m)}' for m in latest.values())
                print(f't={t:5.1f} s  {line}', flush=True)
        for _ in range(20 if not stop else 0):
            executor.spin_once(timeout_sec=0.02)
        # the forecast running when the deck stopped: let it come (bounded)
        end = time.monotonic() + 15.0
        while node.forecast_worker is not None and node.forecast_worker.busy and \
                time.monotonic() < end and not stop:
            executor.spin_once(timeout_sec=0.1)
        # ... and every object's message of it heard (published by a 0.2 s timer)
        end = time.monotonic() + 5.0
        while heard[0] < node.forecast_stats['made'] * len(names) and \
                time.monotonic() < end and not stop:
            executor.spin_once(timeout_sec=0.05)
        forecasts_made = node.forecast_stats['made']
    finally:
        # the node's own shutdown order: no sample taken or output published after this
        node.stop_input()
        diag = node.diagnostics()
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()
        deck.destroy_node()
        listener.destroy_node()
        rclpy.try_shutdown()
    print('summary:')
    for name in names:
        m = latest.get(name)
        if m is not None:
            print(f'  {name}: impacts={m.impact_count} max|theta/psi|={m.max_theta_norm:.3f} '
                  f'max E/Ecrit={m.max_energy_ratio:.3f} {_tilt_and_slide(m, tilt=False)} '
                  f'risk {Risk(m.risk_level).name}')
    for line in excitation_summary(node.monitor, sent[~np.isnan(sent[:, 0])]):
        print(f'  {line}')
    for kv in diag.status[0].values:
        if kv.key in ('received', 'processed', 'dropped_sequence_gaps', 'latency_p99_ms',
                      'latency_max_ms'):
            print(f'  {kv.key}: {kv.value}')
    print(f'  forecasts: {forecasts_made} (every {DEMO_FORECAST["forecast_period"]:g} s '
          f'once {DEMO_FORECAST["forecast_min_window"]:g} s of input are in)')
    print(f'outputs in {out}:\n  {mcap_path.name} (MCAP: deck input and every output)\n'
          f'  {rrd_path.name} (Rerun recording: open with `rerun {rrd_path}`)')
    return 0


def excitation_summary(monitor, sent) -> list[str]:
    """How much each object's position changed its excitation: RMS of ``a_h``, ``a_v``
    [m/s^2] where it stands, and of the difference from what it would get at the IMU
    (``sent``: rows of t, f_x, f_y, f_z, w_x, w_y, w_z)."""
    import dataclasses

    import numpy as np

    from rocking_monitor.core.monitor import Monitor

    imu = monitor.settings.imu_position
    at_imu = Monitor([dataclasses.replace(o, position=imu) for o in monitor.objects],
                     monitor.settings)
    cols = sent.T
    here = monitor.excitations(*cols)
    there = at_imu.excitations(*cols)

    def rms(x):
        return float(np.sqrt(np.nanmean(x * x)))

    lines = []
    for i, o in enumerate(monitor.objects):
        where = ', '.join(f'{v:g}' for v in o.position)
        lines.append(f'{o.name} at ({where}) m: RMS a_h {rms(here[:, i, 0]):.2f}, a_v '
                     f'{rms(here[:, i, 1]):.2f} m/s^2; its position changed them by RMS '
                     f'{rms(here[:, i, 0] - there[:, i, 0]):.2f}, '
                     f'{rms(here[:, i, 1] - there[:, i, 1]):.2f} m/s^2')
    return lines
