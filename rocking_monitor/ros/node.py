"""The rocking_monitor ROS 2 node: deck acceleration in; per-object state, risk alerts and
diagnostics out. This module is the wiring; the rules live elsewhere.

Subscribes (sensor-data QoS, serialized: the deck message is read by compiled code) to
``sensor_msgs/Imu`` or ``geometry_msgs/AccelStamped``; integrates the model over header-stamp
differences (never arrival times, so ``use_sim_time`` and replays behave); publishes

* ``~/states`` (``RockingState``, each object at every ``publish_every``-th sample, the
  objects staggered),
* ``~/state_array`` (``RockingStateArray``, every object at every accepted sample),
* ``~/alerts`` (``RiskAlert``, on a change of the annunciated level and every
  ``alert_period``; transient-local),
* ``~/forecast`` (``RiskForecast``, each object at every ``forecast_period`` once
  ``forecast_min_window`` of input is in; computed in its own process,
  :mod:`rocking_monitor.ros.forecast_worker`) and ``~/forecast_alerts`` (``RiskAlert``, on
  a change of forecast level; both transient-local),
* ``/diagnostics`` (:mod:`rocking_monitor.ros.diagnostics`).

States are encoded once per object by compiled code (:class:`io.cdr.StateMessages`) and
published serialized, so the node's cost per object and sample stays a few microseconds.
What goes out when is :class:`core.output_rules.OutputRules`, the replay's rules too.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Iterator

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rocking_monitor_msgs.msg import RiskAlert, RiskForecast, RockingState, RockingStateArray
from visualization_msgs.msg import MarkerArray

from rocking_monitor import stop_signals
from rocking_monitor.core import codes as c
from rocking_monitor.core.forecast import Forecaster, ForecastLevels, forecast_reason
from rocking_monitor.core.input_check import InputCheck, RotationCheck
from rocking_monitor.core.monitor import Monitor, Risk
from rocking_monitor.core.output_rules import LevelChange, alert_fields
from rocking_monitor.io import cdr
from rocking_monitor.io import params as table
from rocking_monitor.io.forecast_msg import FORECAST_TYPE, encode_forecast, forecast_values
from rocking_monitor.io.mcap_record import RELIABLE_QOS, SENSOR_QOS
from rocking_monitor.io.record_process import ProcessRecorder
from rocking_monitor.io.replay import (
    ALERT_TYPE,
    ARRAY_TYPE,
    CHANGES_TYPE,
    STATE_TYPE,
    NodeTopics,
    change_record,
    forecast_alert,
    new_rules,
    reconfigure,
)
from rocking_monitor.io.rosbag2 import (
    alerts_profile,
    array_profile,
    forecast_profile,
    qos_profile,
    qos_yaml,
    sensor_profile,
    states_profile,
)
from rocking_monitor.io.warm_up import warm_up
from rocking_monitor.ros import diagnostics
from rocking_monitor.ros.convert import DECK_CLASSES, offered_qos, qos_from_profile
from rocking_monitor.ros.descriptors import declare
from rocking_monitor.ros.forecast_worker import ForecastWorker
from rocking_monitor.ros.markers import LayoutMarkers

RCLError = _rclpy.RCLError  # what a publish raises once the context has been shut down
InvalidHandle = _rclpy.InvalidHandle
INPUT_RECHECK = 20.0  # [s] of input the input check judges again after its first window
DIAG_CHUNK = 10  # objects' statuses built per deck sample while a diagnostics message is due
DIAG_SPREAD = 0.1  # [s] the longest a message may take to build a part per sample


class RockingMonitorNode(Node):
    """See the module docstring. Raises :class:`table.ConfigError` on invalid parameters."""

    def __init__(self, **kwargs) -> None:
        # set first, so a node destroyed half-built (a signal during start-up) cleans up
        self.recorder: ProcessRecorder | None = None
        self.rerun = None
        self.sub = None
        self.forecast_worker: ForecastWorker | None = None
        self._stopping = False  # set by stop_input: no callback publishes after it
        self._diag_build: Iterator[DiagnosticArray | None] | None = None  # a message due
        # the node's own timers run on wall time: with use_sim_time a /clock that stops (a
        # bag paused or ended) stopped /diagnostics, and with it the silence watchdog
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        super().__init__(table.NODE_NAME, **kwargs)
        # what the params file and the command line set for this node, before any default:
        # a typo there would otherwise be ignored silently
        table.check_names({name: param.value
                           for name, param in self._parameter_overrides.items()})
        for p in table.NODE_PARAMS:
            declare(self, p.name, p)
        names = list(self.get_parameter('objects').value)
        for name in names:
            for p in table.OBJECT_PARAMS:
                declare(self, f'{name}.{p.name}', p)
        self.node_cfg, objects, settings = table.monitor_config(self._flat_parameters())
        self.monitor = Monitor(objects, settings)
        self.rules = new_rules(self.monitor, self.node_cfg)
        try:
            with stop_signals.interruptible():  # a compile on a cold cache can take a minute
                warm_up(self.monitor, self.node_cfg, table.forecast_settings(self.node_cfg)[0]
                        if self.node_cfg['forecast_enabled'] else None)
        except Exception:
            # an interrupt that reached the compiler half way leaves it broken ("no compiled
            # object yet"): after a stop request that is the stop, not a fault to report
            if stop_signals.REQUESTED:
                raise KeyboardInterrupt from None
            raise

        self.frame_id = self.node_cfg['frame_id']
        # under the name the node runs as (remapped or namespaced), which replays follow
        self.topics = NodeTopics(self.get_fully_qualified_name())
        self.encoder = cdr.StateMessages(self.frame_id, names)
        # the profiles are io.rosbag2's, so replays record the same QoS as the node
        # no per-publisher event handlers: each would be polled at every executor turn, and
        # a subscriber with incompatible QoS is told so on its own side
        quiet = PublisherEventCallbacks(use_default_callbacks=False)
        self.state_pub = self.create_publisher(
            RockingState, '~/states', qos_from_profile(states_profile(len(objects))),
            event_callbacks=quiet)
        self.array_pub = self.create_publisher(
            RockingStateArray, '~/state_array', qos_from_profile(array_profile()),
            event_callbacks=quiet)
        self.alert_pub = self.create_publisher(
            RiskAlert, '~/alerts', qos_from_profile(alerts_profile(len(objects))),
            event_callbacks=quiet)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10,
                                              event_callbacks=quiet)
        # the deck layout for RViz and Foxglove, at a diagnostics tick when it changed
        # (latched for late viewers); derived from the configuration, which the recording
        # carries
        self.markers_pub = self.create_publisher(
            MarkerArray, self.topics.markers, QoSProfile(
                depth=1, reliability=ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL), event_callbacks=quiet)
        self._marker_levels: tuple | None = None  # the levels the last ~/markers showed
        self._layout: tuple | None = None  # (layout, its LayoutMarkers)
        self._publish_markers()  # built before the first sample, and latched from now on
        self._setup_forecast(len(objects), quiet)
        sensor_qos = qos_from_profile(sensor_profile(self.node_cfg['input_queue_depth']))
        self._recorded_qos: dict[str, str] = {}
        self._qos_retry: dict[str, float] = {}
        self._topic_names: dict = {}
        self._input_datatype = cdr.INPUT_TYPES[self.node_cfg['input_type']]
        self.input_type = DECK_CLASSES[self._input_datatype]
        self._input_kind = cdr.DECK_TYPES[self._input_datatype]
        self.input_topic = self.node_cfg['input_topic']
        self.health = diagnostics.InputHealth(self.frame_id)
        self.sub = self.create_subscription(
            self.input_type, self.input_topic, self._on_deck, sensor_qos, raw=True,
            event_callbacks=SubscriptionEventCallbacks(
                message_lost=lambda info: self.health.message_lost(info.total_count)))
        self.resolved_input = self.sub.topic_name
        self._deck_row = np.zeros((1, cdr.DECK_COLS))
        self._deck_span = (np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64))
        self._last_stamp = (0, 0)
        self._next_reject_log = 0.0
        self._told_problems: dict[str, str] = {}  # object -> the model problem logged
        self._told_input: set[tuple[int, str]] = set()  # the input problems logged
        self.input_check = InputCheck(settings.gravity_included, settings.g,
                                      repeat=INPUT_RECHECK)
        away = tuple(o.name for o in objects if o.position != settings.imu_position)
        self.rotation_check = RotationCheck(away, settings.deck_rotation) if away else None
        if self.rotation_check is not None and self.rotation_check.note:
            self.get_logger().warning(self.rotation_check.note)

        if self.node_cfg['record_path']:
            # its own process: writing the bag never holds the deck callback
            self.recorder = ProcessRecorder(
                self.node_cfg['record_path'], metadata=self._metadata(),
                split_seconds=self.node_cfg['record_split_seconds'],
                split_bytes=int(self.node_cfg['record_split_megabytes'] * 1e6))
            if not self.recorder.ok:
                self.get_logger().error(self.recorder.error)
        self._recording_error_logged = self.recorder is not None and not self.recorder.ok
        if self.node_cfg['rerun_mode'] != 'off':
            from rocking_monitor.viz.live_feed import RerunFeed  # rerun only when asked for
            self.rerun = RerunFeed(objects, self.node_cfg['rerun_mode'],
                                   self.node_cfg['rerun_path'],
                                   self.node_cfg['rerun_draw_rate'], settings.imu_position)
            self.get_logger().info(f'Rerun views: {self.rerun.target}')
        self.create_timer(self.node_cfg['diagnostics_period'], self._publish_diagnostics,
                          clock=self._steady)
        self._alert_timer = None
        self._start_alert_timer()
        self._flush_timer = self.create_timer(1.0, self._flush_recording, clock=self._steady)
        self.add_on_set_parameters_callback(self._validate_change)
        self.add_post_set_parameters_callback(self._apply_change)
        self.get_logger().info(
            f'monitoring {len(objects)} object(s) ({", ".join(o.name for o in objects)}) on '
            f'{self.resolved_input} [{self.input_type.__name__}, sensor-data QoS, depth '
            f'{self.node_cfg["input_queue_depth"]}]')

    def _setup_forecast(self, n: int, quiet) -> None:
        self.forecaster = None
        self.forecast_settings, self.forecast_alerts = table.forecast_settings(self.node_cfg)
        self.forecast_stats = {'made': 0, 'skipped_busy': 0, 'last_t': None,
                               'last_validity': '', 'last_valid': True,
                               'last_bin_width': math.nan}
        if not self.node_cfg['forecast_enabled']:
            return
        self.forecaster = Forecaster(self.monitor, self.forecast_settings)
        self.forecast_levels = ForecastLevels(n, self.forecast_alerts)
        self.forecast_worker = ForecastWorker(self.node_cfg['forecast_threads'])
        self.forecast_worker.start()
        self._forecast_rows = None  # the objects' rows at the running forecast's start
        self.forecast_pub = self.create_publisher(
            RiskForecast, '~/forecast', qos_from_profile(forecast_profile(n)),
            event_callbacks=quiet)
        self.forecast_alert_pub = self.create_publisher(
            RiskAlert, '~/forecast_alerts', qos_from_profile(forecast_profile(n)),
            event_callbacks=quiet)
        self.create_timer(0.2, self._poll_forecast, clock=self._steady)

    def _start_forecast(self, sec: int, nsec: int) -> None:
        """From the deck callback, when a forecast is due: hand it to the worker (the job is
        taken only when the worker is free to take it)."""
        if not self.forecast_worker.busy and \
                self.forecast_worker.submit(self.forecaster.job((sec, nsec))):
            self._forecast_rows = self.monitor.status.copy()
        else:
            self.forecast_stats['skipped_busy'] += 1
            self.get_logger().warning(
                'forecast skipped: the last one is still running (forecast_period '
                f'{self.forecast_settings.period:g} s is shorter than an update)')

    def _poll_forecast(self) -> None:
        if self._stopping:
            return
        result = self.forecast_worker.poll()
        if self.forecast_worker.error and self.forecast_stats.get('logged') != \
                self.forecast_worker.error:
            self.forecast_stats['logged'] = self.forecast_worker.error
            self.get_logger().error(self.forecast_worker.error)
        if result is None:
            return
        st = self.forecast_stats
        st['made'] += 1
        st['last_t'], st['last_valid'] = result.t0, result.valid
        st['last_validity'] = result.reason
        st['last_bin_width'] = result.bin_width
        sec, nsec = result.stamp
        log_ns = self.get_clock().now().nanoseconds or sec * 1_000_000_000 + nsec
        msgs = [encode_forecast(sec, nsec, self.frame_id, obj.name,
                                forecast_values(result, i, self.forecast_alerts))
                for i, obj in enumerate(self.monitor.objects)]
        for data in msgs:
            self.forecast_pub.publish(data)
        self._record(self.forecast_pub, FORECAST_TYPE, msgs, log_ns)
        lines = []
        for i, level, previous in self.forecast_levels.update(result):
            obj = self.monitor.objects[i]
            data = forecast_alert(sec, nsec, self.frame_id, obj, self._forecast_rows[i],
                                  result, i, level, previous, self.forecast_alerts)
            self.forecast_alert_pub.publish(data)
            self._record(self.forecast_alert_pub, ALERT_TYPE, [data], log_ns)
            if max(level, previous) >= Risk.WARNING:
                why = forecast_reason(result.objects[i], result, self.forecast_alerts)
                lines.append(f'{obj.name}: forecast {Risk(previous).name} -> '
                             f'{Risk(level).name} ({why})')
        if lines:
            self.get_logger().warning('; '.join(lines))
        if not result.valid:
            self.get_logger().info(f'forecast at {result.t0:.3f} s not valid: {result.reason}')
        if self.rerun is not None:
            self.rerun.add_forecast(result)

    # --- configuration ---------------------------------------------------------------------
    def _flat_parameters(self, overrides: dict | None = None) -> dict:
        flat = {name: param.value for name, param in self._parameters.items()}
        flat.update(overrides or {})
        return flat

    def _metadata(self) -> dict[str, str]:
        flat = self._flat_parameters()
        return {k: repr(v) for k, v in sorted(flat.items()) if k != 'use_sim_time'}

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
        self.node_cfg = reconfigure(self.monitor, self.rules, self._flat_parameters())
        if self._recording():
            now = self.get_clock().now().nanoseconds
            self.recorder.write(self.topics.changes, CHANGES_TYPE, change_record(
                self.monitor.counters.accepted, self._last_stamp,
                {p.name: p.value for p in changes}), now or 1, qos=RELIABLE_QOS)
        if any(p.name == 'alert_period' for p in changes):
            self._start_alert_timer()
        self.get_logger().info('parameters changed: ' +
                               ', '.join(f'{p.name}={p.value!r}' for p in changes))

    # --- input -----------------------------------------------------------------------------
    def _on_deck(self, data: bytes, info: dict | None) -> None:
        # two parameters, no default: so rclpy passes the message info (sequence numbers)
        if self._stopping:
            return
        try:
            self._take_deck(data, info)
            if self._diag_build is not None:  # after the sample's outputs, rejected or not
                self._step_diagnostics()
        except (RCLError, InvalidHandle):
            if self.context.ok():
                raise
            self._stopping = True  # the context was shut down under us: stop quietly

    def _take_deck(self, data: bytes, info: dict | None) -> None:
        received = time.perf_counter()
        self.health.arrived(info, cdr.header_frame_id(data))
        buf = np.frombuffer(data, dtype=np.uint8)
        start, length = self._deck_span
        length[0] = buf.shape[0]
        row = self._deck_row
        cdr.decode_deck(buf, start, length, self._input_kind, row)
        d = row[0]
        if d[cdr.D_OK] != 1.0:
            self._reject(f'undecodable {self._input_datatype} message ({len(data)} bytes)')
            return
        sec, nsec = int(d[cdr.D_SEC]), int(d[cdr.D_NANOSEC])
        t = sec + nsec * 1e-9
        now_ns = self.get_clock().now().nanoseconds  # 0 with use_sim_time and no /clock
        log_ns = now_ns or sec * 1_000_000_000 + nsec
        if self._recording():
            self.recorder.write(self.resolved_input, self._input_datatype, data, log_ns,
                                qos=self._qos_of(self.resolved_input, None))
        if d[cdr.D_COV0] == -1.0:
            self._reject('linear_acceleration marked as not reported (covariance[0] = -1)')
            return
        fx, fy, fz = d[cdr.D_FX], d[cdr.D_FY], d[cdr.D_FZ]
        wx, wy, wz = d[cdr.D_WX], d[cdr.D_WY], d[cdr.D_WZ]
        before = self.input_check.problem
        found = self.input_check.add(t, *self.monitor.to_deck(fx, fy, fz))
        # logged when it appears and when it goes (each window's text holds its figures)
        if found and not before:
            self.get_logger().error(f'input check: {found}')
        elif before and found == '':
            self.get_logger().info('input check: the deck input agrees with the '
                                   'configuration again')
        verdict = self.monitor.process_sample(t, fx, fy, fz, wx, wy, wz)
        if verdict != c.ACCEPTED and verdict != c.ACCEPTED_AFTER_GAP:
            self._reject(self.monitor.rejection_text(verdict, t, fx, fy, fz))
            return
        self._last_stamp = (sec, nsec)
        if self.rotation_check is not None:
            self._check_rotation(t, fx, fy, fz, wx, wy, wz)
        self._send(self.monitor.status, sec, nsec, log_ns)
        if self.forecaster is not None:
            self.forecaster.add_sample(t, fx, fy, fz, wx, wy, wz)
            if self.forecaster.due(t):
                self._start_forecast(sec, nsec)
        self.health.processed(time.perf_counter() - received,
                              now_ns * 1e-9 - t if now_ns else None)

    def _check_rotation(self, t: float, fx: float, fy: float, fz: float, wx: float, wy: float,
                        wz: float) -> None:
        """Watch the rotation input that carries the lever arms (logged when it changes)."""
        check = self.rotation_check
        before = check.problem
        dfx, dfy, _ = self.monitor.to_deck(fx, fy, fz)
        now = check.add(t, dfx, dfy, *self.monitor.to_deck(wx, wy, wz))
        if now != before and now is not None and (now or before):
            if now:
                self.get_logger().error(f'lever arm: {now}')
            else:
                self.get_logger().info('lever arm: the rotation input moves again')

    def _send(self, rows: np.ndarray, sec: int, nsec: int, log_ns: int) -> None:
        """The outputs of one accepted sample, as the output rules say (``log_ns``: the
        recording's log time)."""
        out = self.rules.take(rows[None])
        if self.node_cfg['publish_array']:
            data = self.encoder.array(rows, sec, nsec)
            self.array_pub.publish(data)
            self._record(self.array_pub, ARRAY_TYPE, [data], log_ns)
        chosen = out.publish[0]
        if chosen.any():
            msgs = [m for m, go in zip(self.encoder.each(rows, sec, nsec), chosen) if go]
            publish = self.state_pub.publish
            for data in msgs:
                publish(data)
            self._record(self.state_pub, STATE_TYPE, msgs, log_ns)
        if out.changes:
            self._send_alerts(out.changes, rows, sec, nsec, log_ns)
        if self.rerun is not None:
            self.rerun.add(sec + nsec * 1e-9, rows.copy())

    def _recording(self) -> bool:
        return self.recorder is not None and self.recorder.ok

    def _record(self, pub, datatype: str, payloads: list[bytes], log_ns: int) -> None:
        if self._recording():
            topic = self._topic_names.get(pub)
            if topic is None:  # asked of rcl once, not at every sample
                topic = self._topic_names[pub] = pub.topic_name
            self.recorder.write_many(topic, datatype, payloads, [log_ns] * len(payloads),
                                     qos=self._qos_of(topic, pub.qos_profile))

    def _send_alerts(self, changes: list[LevelChange], rows: np.ndarray, sec: int, nsec: int,
                     log_ns: int) -> None:
        """A RiskAlert per level change of this sample, and one log line for all of those
        at or above WARNING (rclpy's logger costs a fraction of a millisecond per call)."""
        lines = []
        for ch in changes:
            obj = self.monitor.objects[ch.index]
            fields = alert_fields(obj, rows[ch.index], ch.level, ch.previous)
            self._publish_alert(cdr.encode_alert(sec, nsec, self.frame_id, obj.name, **fields),
                                log_ns)
            if max(ch.previous, ch.level) >= Risk.WARNING:
                lines.append(f'{obj.name}: alert {Risk(ch.previous).name} -> '
                             f'{Risk(ch.level).name} ({fields["reason"]})')
        if lines:
            shown = '; '.join(lines[:5])
            more = f'; and {len(lines) - 5} more' if len(lines) > 5 else ''
            self.get_logger().warning(shown + more)

    def _publish_alert(self, data: bytes, log_ns: int) -> None:
        self.alert_pub.publish(data)
        self._record(self.alert_pub, ALERT_TYPE, [data], log_ns)

    def _qos_of(self, topic: str, own) -> str:
        """The QoS to record for ``topic``: as offered, looked up once (rosbag2 does the same
        when it subscribes); the input's default profile until a publisher is seen."""
        qos = self._recorded_qos.get(topic)
        if qos is None:
            now = time.monotonic()
            if now < self._qos_retry.get(topic, 0.0):  # the graph is asked once a second
                return self._qos_default(own)
            qos = offered_qos(self, topic, own)
            if qos is None:  # not in the graph yet: the profile it was created with
                self._qos_retry[topic] = now + 1.0
                return self._qos_default(own)
            self._recorded_qos[topic] = qos
        return qos

    @staticmethod
    def _qos_default(own) -> str:
        return SENSOR_QOS if own is None else qos_yaml([qos_profile(
            own.depth, own.reliability.name.lower(), own.durability.name.lower())])

    def _reject(self, reason: str) -> None:
        self.health.last_rejection = reason
        # throttled here: rclpy's own throttle inspects the caller's frame on every call
        now = time.monotonic()
        if now >= self._next_reject_log:
            self._next_reject_log = now + 5.0
            self.get_logger().warning(f'sample rejected: {reason}')

    # --- periodic outputs ------------------------------------------------------------------
    def _publish_alerts_steady(self) -> None:
        if self.monitor.t is None or self._stopping:
            return
        levels = self.rules.levels
        rows = self.monitor.status
        log_ns = self.get_clock().now().nanoseconds
        # the statuses are the last accepted sample's: its header stamp, to the nanosecond
        # (STATUS_T, a float, keeps 240 ns of an epoch stamp)
        sec, nsec = self._last_stamp
        for i, obj in enumerate(self.monitor.objects):
            self._publish_alert(cdr.encode_alert(
                sec, nsec, self.frame_id, obj.name,
                **alert_fields(obj, rows[i], int(levels[i]), int(levels[i]))),
                log_ns or sec * 1_000_000_000 + nsec)

    def _start_alert_timer(self) -> None:
        """The steady alerts every ``alert_period``, half a period out of phase with the
        diagnostics so the two never hold the deck callback up together."""
        if self._alert_timer is not None:
            self.destroy_timer(self._alert_timer)
        self._alert_timer = None
        period = self.node_cfg['alert_period']

        def first() -> None:
            self.destroy_timer(starter)  # one shot (not an entity of every wait any more)
            self._publish_alerts_steady()
            self._alert_timer = self.create_timer(period, self._publish_alerts_steady,
                                                  clock=self._steady)

        starter = self.create_timer(period * 0.5, first, clock=self._steady)
        self._alert_timer = starter

    def _flush_recording(self) -> None:
        if self._stopping:
            return
        if self._recording():
            self.recorder.flush()
        if self.recorder is not None and self.recorder.error and \
                not self._recording_error_logged:
            self._recording_error_logged = True
            self.get_logger().error(self.recorder.error)

    def diagnostics(self) -> DiagnosticArray:
        """The current diagnostics (also published every ``diagnostics_period``)."""
        *_, arr = self._diagnostics_in_parts()
        return arr

    def _diagnostics_in_parts(self) -> Iterator[DiagnosticArray | None]:
        """The diagnostics message, built in parts: None after the input's status and after
        each :data:`DIAG_CHUNK` objects' statuses (each object's as it stands when its part
        is built), then the message."""
        recording = 'off' if not self.node_cfg['record_path'] else (
            self.node_cfg['record_path'] if self._recording() else self.recorder.error)
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        check = self.rotation_check
        arr.status.append(self.health.status(
            self.node_cfg, self.monitor.counters, self.input_check.problem, self.resolved_input,
            recording, None if self.recorder is None else self.recorder.error,
            rotation=None if check is None else (check.problem, check.note)))
        self._log_input_problems()
        for start in range(0, len(self.monitor.objects), DIAG_CHUNK):
            yield None
            levels = self.rules.levels[start:start + DIAG_CHUNK]
            for s, level in zip(self.monitor.statuses_of(start, start + DIAG_CHUNK), levels):
                arr.status.append(diagnostics.object_status(s, int(level)))
                self._log_model_problem(s)
        if self.forecaster is not None:
            arr.status.append(diagnostics.forecast_status(
                self.forecast_stats, self.forecast_worker, self.forecaster,
                self.forecast_settings, self.monitor.t))
        yield arr

    def _log_input_problems(self) -> None:
        """Log each input problem of the status just built when it appears (its figures
        aside: 'no deck input for 5.1 s' and '... 6.2 s' are one), and when all are gone:
        every degraded condition of /diagnostics is in the log too."""
        now = {(level, re.sub(r'\d+(\.\d+)?', '#', text)): (level, text)
               for level, text in self.health.problems}
        for key, (level, text) in now.items():
            # one call site per severity: rclpy's logger refuses a site that changes it
            if key in self._told_input:
                continue
            if level >= diagnostics.ERROR:
                self.get_logger().error(f'input: {text}')
            else:
                self.get_logger().warning(f'input: {text}')
        if self._told_input and not now:
            self.get_logger().info('input: OK again')
        self._told_input = set(now)

    def _log_model_problem(self, s) -> None:
        """Log a state that left its model once per episode (the diagnostics show it for
        as long as it lasts), and its end."""
        problem = diagnostics.model_problem(s)
        told = self._told_problems.get(s.name, '')
        if problem != told:
            self._told_problems[s.name] = problem
            if problem:
                self.get_logger().warning(f'{s.name}: {problem}')
            else:
                self.get_logger().info(f'{s.name}: back inside its model ({told})')

    def _publish_diagnostics(self) -> None:
        """The diagnostics tick. With many objects and a fast deck the message is built a
        part per deck sample (the input's status now, then :data:`DIAG_CHUNK` objects after
        each sample), so no sample waits for the whole of it (100 objects: 3-4 ms at once,
        a p99 to beat at 200 Hz); otherwise at once. A message the deck leaves unfinished
        (it stopped) goes out at the next tick, before that tick's, with its own stamp and
        input status (up to a period old); a parameter set in the middle of a build shows in
        the objects after it."""
        if self._stopping:
            return
        self._finish_diagnostics()  # the last tick's, if the deck stopped in its middle
        parts = -(-len(self.monitor.objects) // DIAG_CHUNK)
        fast = parts >= 2 and self.health.recent_rate() * DIAG_SPREAD >= parts
        self._diag_build = self._diagnostics_in_parts()
        self._step_diagnostics()  # the input's status (which starts its next rate window)
        if not fast:
            self._finish_diagnostics()

    def _step_diagnostics(self) -> None:
        """Build the next part of a due diagnostics message; publish it once whole."""
        try:
            arr = next(self._diag_build)
        except BaseException:
            self._diag_build = None  # not left half-built: the next tick starts anew
            raise
        if arr is not None:
            self._diag_build = None
            self.diag_pub.publish(arr)
            self._publish_markers()

    def _finish_diagnostics(self) -> None:
        while self._diag_build is not None:
            self._step_diagnostics()

    def _publish_markers(self) -> None:
        """``~/markers`` when the layout or an annunciated level changed since the last
        (latched, so a viewer that joins later gets the last one)."""
        objects = self.monitor.objects
        layout = (self.monitor.settings.imu_position, self.frame_id,
                  tuple((o.position, o.yaw, o.block.width, o.block.height) for o in objects))
        levels = tuple(int(x) for x in self.rules.levels)
        if self._layout is None or layout != self._layout[0]:
            self._layout = (layout, LayoutMarkers(objects, layout[0], self.frame_id))
        elif levels == self._marker_levels:
            return
        self._marker_levels = levels
        self.markers_pub.publish(self._layout[1].data(levels))

    def stop_input(self) -> None:
        """Take no more samples and publish nothing more (the first step of a clean
        shutdown; the recording is still closed by :meth:`destroy_node`)."""
        self._stopping = True
        if self.sub is not None:
            self.destroy_subscription(self.sub)
            self.sub = None

    def destroy_node(self) -> None:
        if self.forecast_worker is not None:
            self.forecast_worker.close()
            self.forecast_worker = None
        if self.recorder is not None:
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
    import gc
    import os
    import signal
    import sys

    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from rocking_monitor.ros.deck_loop import DeckLoop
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
            # the start-up heap (numba, rclpy) out of the collector's full passes; and the
            # deck callback waits at most 1 ms for the recorder's or Rerun's thread to let go
            # of the GIL (5 ms by default: a p99 of 8 ms at 1 kHz with recording; 0.5 ms cost a
            # third of a core in hand-overs; bench/bench_node.py)
            gc.freeze()
            sys.setswitchinterval(0.001)
            loop = DeckLoop(executor, lambda: node.sub)
            while not stop:
                loop.spin_once(timeout_sec=0.1)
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
        if node is None:
            # stopped inside the warm-up: an interrupt in the middle of a compile can leave
            # LLVM's state half-built, and its destructors crashed the interpreter's exit
            # (SIGSEGV) once in a loaded run. Nothing is open (no recording, no child
            # process yet): leave without them.
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(0)
        return 0
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
