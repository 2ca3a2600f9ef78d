"""The rocking_monitor ROS 2 node: deck acceleration in; per-object state, risk alerts and
diagnostics out.

Subscribes (sensor-data QoS) to ``sensor_msgs/Imu`` or ``geometry_msgs/AccelStamped``;
integrates the model over header-stamp differences (never arrival times, so ``use_sim_time``
and replays behave); publishes ``~/states`` (``rocking_monitor_msgs/RockingState``, one per
object per accepted sample), ``~/alerts`` (``RiskAlert``, on a change of level and every
``alert_period``; transient-local) and ``/diagnostics``.
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque

import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import AccelStamped
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.serialization import serialize_message
from rocking_monitor_msgs.msg import RiskAlert, RockingState
from sensor_msgs.msg import Imu

from rocking_monitor.core import codes as c
from rocking_monitor.core.input_check import InputCheck
from rocking_monitor.core.monitor import Monitor, Risk
from rocking_monitor.io import params as table
from rocking_monitor.io.mcap_record import RELIABLE_QOS, SENSOR_QOS, Recorder
from rocking_monitor.io.replay import CHANGES_TOPIC, CHANGES_TYPE, change_record, reconfigure
from rocking_monitor.io.rosbag2 import (
    alerts_profile,
    qos_profile,
    qos_yaml,
    sensor_profile,
    states_profile,
)
from rocking_monitor.ros.convert import (
    alert_message,
    offered_qos,
    qos_from_profile,
    seconds_to_stamp,
    stamp_to_seconds,
    state_message,
)

DIAG_NAME = 'rocking_monitor'


class RerunFeed:
    """Live Rerun views fed from the deck callback without slowing it: the callback only
    queues the statuses; a thread logs them five times a second."""

    def __init__(self, objects, mode: str, path: str, draw_rate: float) -> None:
        from rocking_monitor.viz.recording import open_stream
        from rocking_monitor.viz.rerun_log import StreamLogger
        names = [o.name for o in objects]
        self.rec, self.target = open_stream('rocking_monitor', names, mode, path)
        self._logger = StreamLogger(self.rec, names, [o.block for o in objects],
                                    draw_rate=draw_rate)
        self._queue: deque = deque()
        self._t0: float | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name='rerun_feed', daemon=True)
        self._thread.start()

    def add(self, t: float, rows) -> None:
        self._queue.append((t, rows))

    def _drain(self) -> None:
        n = len(self._queue)
        if not n:
            return
        for _ in range(n):
            t, rows = self._queue.popleft()
            if self._t0 is None:
                self._t0 = t
                self._logger.t0 = t
            self._logger.add(t, rows)
        self._logger.flush()

    def _run(self) -> None:
        while not self._stop.wait(0.2):
            self._drain()

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)
        self._drain()
        self.rec.flush()


def _descriptor(p: table.Param) -> ParameterDescriptor:
    d = ParameterDescriptor(description=f'{p.description} [{p.unit}]' if p.unit else
                            p.description, read_only=p.read_only)
    if p.choices:
        d.additional_constraints = 'one of: ' + ', '.join(p.choices)
    if isinstance(p.default, float) and p.low is not None and p.high is not None:
        d.floating_point_range = [FloatingPointRange(from_value=float(p.low),
                                                     to_value=float(p.high), step=0.0)]
    if isinstance(p.default, int) and not isinstance(p.default, bool) and p.low is not None:
        d.integer_range = [IntegerRange(from_value=int(p.low), to_value=int(p.high), step=0)]
    return d


class RockingMonitorNode(Node):
    """See the module docstring. Raises :class:`table.ConfigError` on invalid parameters."""

    def __init__(self, **kwargs) -> None:
        # set first, so a node destroyed half-built (a signal during start-up) cleans up
        self.recorder: Recorder | None = None
        self.rerun: RerunFeed | None = None
        self.sub = None
        super().__init__(table.NODE_NAME, **kwargs)
        # what the params file and the command line set for this node, before any default:
        # a typo there would otherwise be ignored silently
        table.check_names({name: param.value
                           for name, param in self._parameter_overrides.items()})
        for p in table.NODE_PARAMS:
            self._declare(p.name, p)
        names = list(self.get_parameter('objects').value)
        for name in names:
            for p in table.OBJECT_PARAMS:
                self._declare(f'{name}.{p.name}', p)
        self.node_cfg, objects, settings = table.monitor_config(self._flat_parameters())
        self.monitor = Monitor(objects, settings)
        self._warm_up()

        self.frame_id = self.node_cfg['frame_id']
        # the profiles are io.rosbag2's, so replays record the same QoS as the node
        self.state_pub = self.create_publisher(
            RockingState, '~/states', qos_from_profile(states_profile(len(objects))))
        self.alert_pub = self.create_publisher(
            RiskAlert, '~/alerts', qos_from_profile(alerts_profile(len(objects))))
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        sensor_qos = qos_from_profile(sensor_profile(self.node_cfg['input_queue_depth']))
        self._recorded_qos: dict[str, str] = {}
        self.input_type = Imu if self.node_cfg['input_type'] == 'imu' else AccelStamped
        self.input_topic = self.node_cfg['input_topic']
        self.sub = self.create_subscription(self.input_type, self.input_topic, self._on_deck,
                                            sensor_qos, raw=False)
        self.resolved_input = self.sub.topic_name

        self._levels = {o.name: -1 for o in objects}
        self._sample_count = 0
        self._last_stamp = Time()
        self._latencies: deque[float] = deque(maxlen=2000)
        self._max_latency = 0.0
        self._window_start = time.monotonic()
        self._window_accepted = 0
        self._last_reject = ''
        self._lags: deque[float] = deque(maxlen=200)
        self._last_input = time.monotonic()  # start-up counts as the last input
        self._received = False
        self.input_check = InputCheck(settings.gravity_included, settings.g)

        if self.node_cfg['record_path']:
            self.recorder = Recorder(
                self.node_cfg['record_path'], metadata=self._metadata(),
                split_seconds=self.node_cfg['record_split_seconds'],
                split_bytes=int(self.node_cfg['record_split_megabytes'] * 1e6))
            if not self.recorder.ok:
                self.get_logger().error(self.recorder.error)
        if self.node_cfg['rerun_mode'] != 'off':
            self.rerun = RerunFeed(objects, self.node_cfg['rerun_mode'],
                                   self.node_cfg['rerun_path'],
                                   self.node_cfg['rerun_draw_rate'])
            self.get_logger().info(f'Rerun views: {self.rerun.target}')
        self.create_timer(self.node_cfg['diagnostics_period'], self._publish_diagnostics)
        self._alert_timer = self.create_timer(self.node_cfg['alert_period'],
                                              self._publish_alerts_steady)
        self._flush_timer = self.create_timer(1.0, self._flush_recording)
        self.add_on_set_parameters_callback(self._validate_change)
        self.add_post_set_parameters_callback(self._apply_change)
        self.get_logger().info(
            f'monitoring {len(objects)} object(s) ({", ".join(o.name for o in objects)}) on '
            f'{self.resolved_input} [{self.input_type.__name__}, sensor-data QoS, depth '
            f'{self.node_cfg["input_queue_depth"]}]')

    # --- configuration ---------------------------------------------------------------------
    def _declare(self, name: str, p: table.Param) -> None:
        try:
            self.declare_parameter(name, p.default, _descriptor(p))
        except (ParameterException, TypeError) as err:
            accepted = f'one of {", ".join(p.choices)}' if p.choices else (
                f'{type(p.default).__name__}' + (f' in [{p.low}, {p.high}] {p.unit}'
                                                 if p.low is not None else ''))
            raise table.ConfigError(f'parameter {name}: {err} (accepted: {accepted})') from None

    def _flat_parameters(self, overrides: dict | None = None) -> dict:
        flat = {name: param.value for name, param in self._parameters.items()}
        flat.update(overrides or {})
        return flat

    def _metadata(self) -> dict[str, str]:
        flat = self._flat_parameters()
        return {k: repr(v) for k, v in sorted(flat.items()) if k != 'use_sim_time'}

    def _warm_up(self) -> None:
        """Compile (or load from cache) the kernels before the first real sample."""
        probe = Monitor(self.monitor.objects, self.monitor.settings)
        g = self.monitor.settings.g if self.monitor.settings.gravity_included else 0.0
        probe.process(0.0, 0.0, 0.0, g)
        probe.process(0.01, 0.0, 0.0, g)

    def _validate_change(self, changes) -> SetParametersResult:
        overrides = {p.name: p.value for p in changes}
        try:
            table.monitor_config(self._flat_parameters(overrides))
        except ValueError as err:
            return SetParametersResult(successful=False, reason=str(err))
        return SetParametersResult(successful=True)

    def _apply_change(self, changes) -> None:
        # the replay's own rule (io.replay.reconfigure), so a replay of the recording applies
        # the change at the same sample: from the next accepted one on
        self.node_cfg = reconfigure(self.monitor, self._flat_parameters())
        if self.recorder is not None and self.recorder.ok:
            stamp = self._last_stamp
            now = self.get_clock().now().nanoseconds
            self.recorder.write(CHANGES_TOPIC, CHANGES_TYPE, change_record(
                self.monitor.counters.accepted, (stamp.sec, stamp.nanosec),
                {p.name: p.value for p in changes}), now or 1, qos=RELIABLE_QOS)
        if any(p.name == 'alert_period' for p in changes):
            self._alert_timer.cancel()
            self._alert_timer = self.create_timer(self.node_cfg['alert_period'],
                                                  self._publish_alerts_steady)
        self.get_logger().info('parameters changed: ' +
                               ', '.join(f'{p.name}={p.value!r}' for p in changes))

    # --- input -----------------------------------------------------------------------------
    def _on_deck(self, msg) -> None:
        received = time.perf_counter()
        self._last_input = time.monotonic()
        self._received = True
        if isinstance(msg, Imu):
            v = msg.linear_acceleration
            w = msg.angular_velocity
            if msg.linear_acceleration_covariance[0] == -1.0:
                self._reject('linear_acceleration marked as not reported (covariance[0] = -1)')
                return
        else:
            v = msg.accel.linear
            w = msg.accel.angular
        t = stamp_to_seconds(msg.header.stamp)
        if self.recorder is not None and self.recorder.ok:
            now = self.get_clock().now().nanoseconds
            ok = self.recorder.write(self.resolved_input,
                                     'sensor_msgs/msg/Imu' if isinstance(msg, Imu)
                                     else 'geometry_msgs/msg/AccelStamped',
                                     serialize_message(msg), now or int(t * 1e9),
                                     qos=self._qos_of(self.resolved_input, None))
            if not ok:
                self.get_logger().error(self.recorder.error)
        if self.input_check.problem is None and self.input_check.add(t, v.x, v.y, v.z):
            self.get_logger().error(f'input check: {self.input_check.problem}')
        reason = self.monitor.process(t, v.x, v.y, v.z, w.x, w.y)
        if reason is not None:
            self._reject(reason)
            return
        self._window_accepted += 1
        self._sample_count += 1
        stamp = msg.header.stamp
        self._last_stamp = stamp
        statuses = self.monitor.statuses
        if self._sample_count % self.node_cfg['publish_every'] == 0:
            for s in statuses:
                self._publish(self.state_pub, RockingState,
                              state_message(s, stamp, self.frame_id))
        for s, obj in zip(statuses, self.monitor.objects):
            if int(s.risk) != self._levels[s.name]:
                previous = self._levels[s.name]
                self._levels[s.name] = int(s.risk)
                self._publish(self.alert_pub, RiskAlert,
                              alert_message(s, obj, max(previous, 0), stamp, self.frame_id))
                if previous >= 0 and max(previous, int(s.risk)) >= 3:
                    self.get_logger().warning(
                        f'{s.name}: risk {Risk(previous).name} -> {s.risk.name} '
                        f'({s.mode.name}; {s.reason})')
        if self.rerun is not None:
            self.rerun.add(t, self.monitor.status_rows)
        latency = time.perf_counter() - received
        self._latencies.append(latency)
        self._max_latency = max(self._max_latency, latency)
        now_ns = self.get_clock().now().nanoseconds
        if now_ns:
            self._lags.append(now_ns * 1e-9 - t)

    def _publish(self, pub, cls, msg) -> None:
        pub.publish(msg)
        if self.recorder is not None and self.recorder.ok:
            stamp_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            now = self.get_clock().now().nanoseconds or stamp_ns
            self.recorder.write(pub.topic_name, f'rocking_monitor_msgs/msg/{cls.__name__}',
                                serialize_message(msg), now,
                                qos=self._qos_of(pub.topic_name, pub.qos_profile))

    def _qos_of(self, topic: str, own) -> str:
        """The QoS to record for ``topic``: as offered, looked up once (rosbag2 does the same
        when it subscribes); the input's default profile until a publisher is seen."""
        qos = self._recorded_qos.get(topic)
        if qos is None:
            qos = offered_qos(self, topic, own)
            if qos is None:  # not in the graph yet: the profile it was created with
                return SENSOR_QOS if own is None else qos_yaml([qos_profile(
                    own.depth, own.reliability.name.lower(), own.durability.name.lower())])
            self._recorded_qos[topic] = qos
        return qos

    def _reject(self, reason: str) -> None:
        self._last_reject = reason
        self.get_logger().warning(f'sample rejected: {reason}', throttle_duration_sec=5.0)

    # --- periodic outputs ------------------------------------------------------------------
    def _publish_alerts_steady(self) -> None:
        for s, obj in zip(self.monitor.statuses, self.monitor.objects):
            level = self._levels[s.name]
            self._publish(self.alert_pub, RiskAlert,
                          alert_message(s, obj, level, seconds_to_stamp(s.t), self.frame_id))

    def _flush_recording(self) -> None:
        if self.recorder is not None and self.recorder.ok:
            self.recorder.flush()

    def diagnostics(self) -> DiagnosticArray:
        """The current diagnostics (also published every ``diagnostics_period``)."""
        now = time.monotonic()
        span = max(now - self._window_start, 1e-9)
        rate = self._window_accepted / span
        self._window_start, self._window_accepted = now, 0
        lat = sorted(self._latencies)
        p50 = lat[len(lat) // 2] if lat else math.nan
        p99 = lat[min(len(lat) - 1, int(0.99 * len(lat)))] if lat else math.nan
        cnt = self.monitor.counters
        node = DiagnosticStatus(name=f'{DIAG_NAME}: input', hardware_id=self.resolved_input)
        values = {
            'input_topic': self.resolved_input, 'input_rate_hz': f'{rate:.2f}',
            'accepted': cnt.accepted, 'rejected_nonfinite': cnt.rejected_nonfinite,
            'rejected_stamp': cnt.rejected_stamp,
            'rejected_implausible': cnt.rejected_implausible, 'gaps': cnt.gaps,
            'model_stalls': cnt.stalls,
            'latency_p50_ms': f'{p50 * 1e3:.3f}', 'latency_p99_ms': f'{p99 * 1e3:.3f}',
            'latency_max_ms': f'{self._max_latency * 1e3:.3f}',
            'last_rejection': self._last_reject,
            'recording': (self.node_cfg['record_path'] or 'off') if self.recorder is None or
            self.recorder.ok else self.recorder.error,
        }
        if self._lags:
            values['stamp_lag_s'] = f'{self._lags[-1]:.3f}'
        silent = now - self._last_input
        values['seconds_since_input'] = f'{silent:.3f}'
        values['input_check'] = ('pending' if self.input_check.problem is None else
                                 self.input_check.problem or 'OK')
        node.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        waiting = '' if self._received else ' (none yet since start)'
        if silent >= self.node_cfg['silence_error']:
            node.level, node.message = DiagnosticStatus.ERROR, (
                f'no deck input for {silent:.1f} s{waiting}')
        elif self.input_check.problem:
            node.level, node.message = DiagnosticStatus.ERROR, self.input_check.problem
        elif silent >= self.node_cfg['silence_warn']:
            node.level, node.message = DiagnosticStatus.WARN, (
                f'no deck input for {silent:.1f} s{waiting}')
        elif cnt.accepted == 0:
            node.level, node.message = DiagnosticStatus.ERROR, 'No deck samples received'
        elif self.recorder is not None and not self.recorder.ok:
            node.level, node.message = DiagnosticStatus.ERROR, self.recorder.error
        elif cnt.rejected:
            node.level, node.message = DiagnosticStatus.WARN, f'{cnt.rejected} samples rejected'
        elif cnt.stalls:
            node.level, node.message = DiagnosticStatus.WARN, (
                f'model stalled {cnt.stalls} times (objects restarted from rest)')
        else:
            node.level, node.message = DiagnosticStatus.OK, 'OK'
        if len(self._lags) > 20 and self._lags[-1] - self._lags[0] > 1.0:
            node.level = max(node.level, DiagnosticStatus.WARN)
            node.message = 'falling behind: input backlog growing'
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        arr.status.append(node)
        for s in self.monitor.statuses:
            st = DiagnosticStatus(name=f'{DIAG_NAME}: {s.name}', hardware_id=s.name)
            stalled = s.mode == c.Mode.STALLED
            valid = not (s.flags & c.Flag.LIFTOFF) and not stalled
            st.level = DiagnosticStatus.OK if valid and s.risk < 3 else (
                DiagnosticStatus.WARN if (valid or stalled) and s.risk == 3 else
                DiagnosticStatus.ERROR)
            st.message = s.reason if valid or stalled else 'model invalid: lift-off'
            st.values = [KeyValue(key=k, value=str(v)) for k, v in (
                ('mode', s.mode.name), ('risk', int(s.risk)), ('model_valid', valid),
                ('energy_ratio', f'{s.energy_ratio:.4f}'),
                ('theta_norm', f'{s.theta_norm:.4f}'), ('net_slide_m', f'{s.net_slide:.4f}'),
                ('impacts', s.impacts))]
            arr.status.append(st)
        return arr

    def _publish_diagnostics(self) -> None:
        self.diag_pub.publish(self.diagnostics())

    def stop_input(self) -> None:
        """Take no more samples (the first step of a clean shutdown)."""
        if self.sub is not None:
            self.destroy_subscription(self.sub)
            self.sub = None

    def destroy_node(self) -> None:
        if self.recorder is not None:
            self.recorder.flush()
            self.recorder.close()
            self.recorder = None
        if self.rerun is not None:
            self.rerun.close()
            self.rerun = None
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Console entry point: ``rocking-monitor node --ros-args --params-file FILE``.

    SIGINT and SIGTERM, at any moment (start-up, warm-up, full load, recording), only ask
    the loop to stop: it finishes the callback in hand, stops taking samples, closes the
    recording (summary written) and the Rerun feed, then shuts ROS down; exit 0.
    """
    import signal
    import sys

    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from rocking_monitor import stop_signals
    from rocking_monitor.ros.params_file import check_ros_args
    previous = stop_signals.install()
    stop = stop_signals.REQUESTED
    try:
        try:
            check_ros_args(list(sys.argv[1:] if args is None else args))
            # our handlers, not rclpy's: rclpy's would shut the context down under a running
            # callback (InvalidHandle) instead of letting it finish
            rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        except table.ConfigError as err:
            print(f'rocking_monitor: invalid configuration: {err}', file=sys.stderr)
            return 2
        except Exception as err:  # rcl's own errors for arguments it cannot use
            print(f'rocking_monitor: cannot start ROS: {str(err).splitlines()[0]}',
                  file=sys.stderr)
            return 2
        node = None
        try:
            executor = SingleThreadedExecutor()
            node = RockingMonitorNode()
            executor.add_node(node)
            while not stop:
                executor.spin_once(timeout_sec=0.1)
            node.stop_input()
            executor.shutdown(timeout_sec=1.0)
        except table.ConfigError as err:
            print(f'rocking_monitor: invalid configuration: {err}', file=sys.stderr)
            return 2
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
        return 0
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
