"""Replay a bag's deck motion through the monitor, as fast as the model runs.

The same :class:`~rocking_monitor.core.monitor.Monitor` as the live node, fed the recorded
samples in recorded order with the node's own rules (a sample whose
``linear_acceleration_covariance[0]`` is -1 is skipped, as the node skips it; every
``publish_every``-th accepted sample is published), so replaying a node's recording with the
configuration stored in it reproduces the states it recorded, bit for bit.

Outputs: an MCAP file with ``/rocking_monitor/states`` and ``/rocking_monitor/alerts`` (on
each change of level; the node's steady re-publication is a wall-clock timer and is not
replayed), the configuration as metadata; optionally a CSV table of the states.
"""

from __future__ import annotations

import ast
import dataclasses
import json
import math
import pathlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.forecast import (
    Forecaster,
    ForecastLevels,
    ForecastResult,
    compute_forecast,
    forecast_reason,
)
from rocking_monitor.core.monitor import PLANE_NAMES, Monitor, MonitoredObject, Risk, alert_figures
from rocking_monitor.core.output_rules import LevelChange, OutputRules, alert_fields
from rocking_monitor.core.state_fields import FIELD_COLUMN, FLOAT_FIELDS
from rocking_monitor.io import cdr
from rocking_monitor.io import params as table
from rocking_monitor.io.bag_files import BagError, bag_files
from rocking_monitor.io.bag_read import STATE_TYPE, DeckRecord, read_deck
from rocking_monitor.io.forecast_msg import FORECAST_TYPE, encode_forecast, forecast_values
from rocking_monitor.io.mcap_record import Recorder
from rocking_monitor.io.mcap_stream import scan_metadata, walk
from rocking_monitor.io.rosbag2 import (
    alerts_profile,
    array_profile,
    forecast_profile,
    qos_yaml,
    states_profile,
)

ARRAY_TYPE = 'rocking_monitor_msgs/msg/RockingStateArray'
ALERT_TYPE = 'rocking_monitor_msgs/msg/RiskAlert'


# each output topic under the node's name, and the type recorded on it
OUTPUTS = {'states': ('states', STATE_TYPE), 'array': ('state_array', ARRAY_TYPE),
           'alerts': ('alerts', ALERT_TYPE), 'forecast': ('forecast', FORECAST_TYPE),
           'forecast_alerts': ('forecast_alerts', ALERT_TYPE),
           'changes': ('parameter_changes', 'std_msgs/msg/String'),
           # the deck layout (ros.markers), not recorded: the recorded configuration has it
           'markers': ('markers', 'visualization_msgs/msg/MarkerArray')}


@dataclass(frozen=True)
class NodeTopics:
    """The output topics of a node whose fully qualified name is ``prefix`` (``-r __ns:=
    /vessel -r __node:=deck_monitor`` makes it ``/vessel/deck_monitor``): ``states``,
    ``array``, ``alerts``, ``forecast``, ``forecast_alerts``, ``changes`` and ``markers`` (see
    ``OUTPUTS``). The parameter changes topic holds a std_msgs/String with JSON
    ``{"after_accepted": n, "stamp": [sec, nanosec], "changes": {name: value}}``: the change
    applies from the (n + 1)-th accepted sample on, in the node and in a replay alike."""

    prefix: str = f'/{table.NODE_NAME}'

    def __getattr__(self, kind: str) -> str:
        if kind in OUTPUTS:
            return f'{self.prefix}/{OUTPUTS[kind][0]}'
        raise AttributeError(kind)


DEFAULT_TOPICS = NodeTopics()
STATES_TOPIC = DEFAULT_TOPICS.states
ALERTS_TOPIC = DEFAULT_TOPICS.alerts
ARRAY_TOPIC = DEFAULT_TOPICS.array
FORECAST_TOPIC = DEFAULT_TOPICS.forecast
FORECAST_ALERTS_TOPIC = DEFAULT_TOPICS.forecast_alerts
CHANGES_TOPIC = DEFAULT_TOPICS.changes
CHANGES_TYPE = OUTPUTS['changes'][1]


def change_record(after_accepted: int, stamp: tuple[int, int], changes: dict) -> bytes:
    """The recorded form of a run-time parameter change (see ``CHANGES_TOPIC``)."""
    return cdr.encode_string_msg(json.dumps({'after_accepted': int(after_accepted),
                                             'stamp': list(stamp), 'changes': changes}))


def recorded_node(path: str | pathlib.Path, check_crc: bool = True
                  ) -> tuple[NodeTopics, list[tuple[int, dict]], list[str]]:
    """In one pass over the bag: the output topics of the node that recorded it (the one
    prefix under which it holds the node's outputs: a node renamed or namespaced at start-up
    records under its own name; the default name otherwise), the run-time parameter changes
    it recorded there, in order (``(after_accepted, changes)``), and the records that could
    not be read."""
    ends = {f'/{suffix}': datatype for suffix, datatype in OUTPUTS.values()}
    prefixes: set[str] = set()
    found_changes: dict[str, list] = {}  # per candidate changes topic

    def take(found, buf, rows):
        for cid, (topic, datatype) in found.channels.items():
            head, sep, tail = topic.rpartition('/')
            if head and ends.get(sep + tail) == datatype:
                prefixes.add(head)
            if not topic.endswith('/' + OUTPUTS['changes'][0]):
                continue
            for s, n in rows[rows[:, 0] == cid][:, 2:4].tolist():
                found_changes.setdefault(topic, []).append((found.path, buf[s:s + n].tobytes()))

    for f in bag_files(path):
        walk(f, take, check_crc=check_crc)
    topics = NodeTopics(prefixes.pop()) if len(prefixes) == 1 else DEFAULT_TOPICS
    changes, bad = [], []
    for file, payload in found_changes.get(topics.changes, []):
        try:
            item = json.loads(cdr.decode_string_msg(payload))
            changes.append((int(item['after_accepted']), dict(item['changes'])))
        except (ValueError, KeyError, TypeError) as err:
            bad.append(f'{file}: unreadable parameter change ({err})')
    return topics, sorted(changes, key=lambda c: c[0]), bad


def reconfigure(monitor: Monitor, rules: OutputRules, flat_params: dict) -> dict:
    """Apply run-time changeable parameters to a running monitor and its output rules, as
    the node does: the input rules (``max_gap``, ``max_accel``), each object's thresholds,
    the decimation and the alert settings; the blocks stay. Returns the new node values.
    ConfigError if bad."""
    node_cfg, objects, settings = table.monitor_config(flat_params)
    monitor.settings = settings
    monitor.objects = [
        dataclasses.replace(old, thresholds=new.thresholds)
        for old, new in zip(monitor.objects, objects)]
    rules.configure(monitor.objects, node_cfg['publish_every'], table.alert_settings(node_cfg))
    return node_cfg


def new_rules(monitor: Monitor, node_cfg: dict) -> OutputRules:
    """The output rules of a node configuration (see :mod:`core.output_rules`)."""
    return OutputRules(monitor.objects, node_cfg['publish_every'],
                       table.alert_settings(node_cfg))


def _value(text: str) -> object:
    """A parameter value from its repr (``inf`` and ``nan`` are not literals)."""
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return float(text)


def recorded_config(path: str | pathlib.Path) -> dict | None:
    """The node parameters stored in a recording by :class:`Recorder` (flat dotted names),
    or None when the bag has none. Read from the start of each file, so a recording that was
    never finished (a kill -9) has its configuration too."""
    for f in bag_files(path):
        meta = scan_metadata(f, 'rocking_monitor')
        if meta is not None:
            try:
                return {key: _value(v) for key, v in meta.items() if key != 'source_bag'}
            except (ValueError, SyntaxError):
                continue
    return None


@dataclass
class ReplayResult:
    """What a replay did. ``verdict`` per deck sample (``monitor_kernel`` codes; -1 for a
    sample skipped as 'not reported'); ``accepted`` the indices of the accepted samples and
    ``rows`` (a, n, STATUS_COLS) the objects' statuses after each; ``keep`` (a, n) marks the
    published states (every ``publish_every``-th accepted sample per object, the objects
    staggered, as the node's output rules say); ``levels`` (a, n) the annunciated
    alert levels and ``level_changes`` the alerts sent, as the node's output rules give
    them."""

    deck: DeckRecord
    verdict: np.ndarray
    accepted: np.ndarray
    rows: np.ndarray
    keep: np.ndarray
    levels: np.ndarray
    level_changes: list[LevelChange]
    monitor: Monitor
    node_cfg: dict
    flat_params: dict
    not_reported: int
    changes: int = 0  #: recorded run-time parameter changes applied
    #: the recording node's output topics, which a replay writes under too
    topics: NodeTopics = DEFAULT_TOPICS
    alerts: int = 0
    #: ``(accepted sample, result)`` of each forecast, when ``forecast_enabled``
    forecasts: list[tuple[int, ForecastResult]] = dataclasses.field(default_factory=list)
    #: ``(forecast, object index, level, previous)`` at each change of forecast level
    forecast_changes: list[tuple[int, int, int, int]] = dataclasses.field(
        default_factory=list)
    #: ``(t [s], contiguous input [s])`` of the forecast instants that had too little input
    #: (``Forecaster.skipped``)
    forecast_skipped: list[tuple[float, float]] = dataclasses.field(default_factory=list)

    @property
    def objects(self) -> list[MonitoredObject]:
        return self.monitor.objects

    @property
    def published(self) -> np.ndarray:
        """Indices (into the deck record) of the samples at which any state was published."""
        return self.accepted[self.keep.any(axis=1)]

    @property
    def states_published(self) -> int:
        """How many RockingState messages the node would have sent."""
        return int(np.count_nonzero(self.keep))


def run_replay(bag: str | pathlib.Path, flat_params: dict | None = None,
               topic: str | None = None,
               on_progress: Callable[[str, float], None] | None = None,
               check_crc: bool = True, apply_changes: bool = True,
               forecast_at: list[float] | None = None) -> ReplayResult:
    """Read the deck topic of ``bag`` and run the monitor over it. ``flat_params`` are node
    parameters (dotted names); None uses the configuration recorded in the bag. The run-time
    parameter changes the node recorded are applied at the sample they applied to live
    (``apply_changes``), so a replay reproduces a run with changes exactly. With
    ``forecast_enabled`` the forecasts are made at the node's instants, or at the first
    accepted sample at or after each time of ``forecast_at`` [s after the first deck
    sample]."""
    deck = read_deck(bag, topic, None if on_progress is None else
                     lambda x: on_progress('reading', x), check_crc=check_crc)
    if flat_params is None:
        flat_params = recorded_config(bag)
        if flat_params is None:
            raise BagError(f'{bag}: the bag holds no rocking_monitor configuration; give a '
                           f'parameters file (--params-file)')
    node_cfg, objects, settings = table.monitor_config(flat_params)
    monitor = Monitor(objects, settings)
    rules = new_rules(monitor, node_cfg)
    topics, changes, unreadable = recorded_node(bag, check_crc)
    if not apply_changes:
        changes, unreadable = [], []
    deck.problems.extend(unreadable)
    flat_params = dict(flat_params)
    reported = deck.cov0 != -1.0
    verdict = np.full(len(deck), -1, dtype=np.int8)
    idx = np.flatnonzero(reported)
    outs, keeps, levels, level_changes = [], [], [], []
    forecaster = forecast_levels = None
    if node_cfg['forecast_enabled'] or forecast_at is not None:
        fsettings, falerts = table.forecast_settings(node_cfg)
        start = float(deck.t[0]) if len(deck) else 0.0
        forecaster = Forecaster(monitor, fsettings, at=None if forecast_at is None else
                                [start + x for x in forecast_at])
        forecast_levels = ForecastLevels(len(objects), falerts)
    forecasts, forecast_changes = [], []
    step = max(1000, len(idx) // 50)
    pos = 0
    pending = list(changes)
    while pos < len(idx):  # each turn takes at least one sample
        limit = step
        if pending:
            # stop where the next change applies: at most one accepted sample per sample
            limit = max(0, min(limit, pending[0][0] - rules.accepted))
        if limit == 0:
            _, change = pending.pop(0)
            flat_params.update(change)
            node_cfg = reconfigure(monitor, rules, flat_params)
            continue
        sel = idx[pos:pos + limit]
        candidate = -1 if forecaster is None else forecaster.next_candidate(deck.t[sel])
        if candidate >= 0:  # stop right after it: the forecast starts from the state there
            sel = sel[:candidate + 1]
        # the angular columns count only when settings.deck_rotation asks for them
        v, out = monitor.process_batch(deck.t[sel], deck.f[sel, 0], deck.f[sel, 1],
                                       deck.f[sel, 2], deck.omega[sel, 0], deck.omega[sel, 1],
                                       w_z=deck.omega[sel, 2])
        verdict[sel] = v
        ok = (v == c.ACCEPTED) | (v == c.ACCEPTED_AFTER_GAP)
        if forecaster is not None:
            a = sel[ok]
            forecaster.add(deck.t[a], deck.f[a, 0], deck.f[a, 1], deck.f[a, 2],
                           deck.omega[a, 0], deck.omega[a, 1], deck.omega[a, 2])
            last = sel[-1]
            if candidate >= 0 and ok[-1] and forecaster.due(float(deck.t[last])):
                result = compute_forecast(forecaster.job(
                    (int(deck.stamp_sec[last]), int(deck.stamp_nanosec[last]))),
                    None if on_progress is None else
                    lambda x: on_progress('forecasting', x))
                forecast_changes += [(len(forecasts), *ch)
                                     for ch in forecast_levels.update(result)]
                forecasts.append((rules.accepted + int(ok.sum()) - 1, result))
        offset = rules.accepted
        taken = rules.take(out[ok])
        outs.append(out[ok])
        keeps.append(taken.publish.copy())  # a single sample's are the rules' own arrays
        levels.append(taken.levels.copy())
        level_changes += [dataclasses.replace(ch, sample=ch.sample + offset)
                          for ch in taken.changes]
        pos += sel.size
        if on_progress is not None:
            on_progress('monitoring', pos / len(idx))
    for _, change in pending:  # changes after the last sample change nothing published
        flat_params.update(change)
    n = len(objects)
    rows = np.concatenate(outs) if outs else np.empty((0, n, lay.STATUS_COLS))
    ok = (verdict == c.ACCEPTED) | (verdict == c.ACCEPTED_AFTER_GAP)
    return ReplayResult(topics=topics, deck=deck, verdict=verdict,
                        accepted=np.flatnonzero(ok), rows=rows,
                        keep=np.concatenate(keeps) if keeps else np.zeros((0, n), bool),
                        levels=np.concatenate(levels) if levels else np.zeros((0, n), np.int8),
                        level_changes=level_changes, monitor=monitor, node_cfg=node_cfg,
                        flat_params=dict(flat_params),
                        not_reported=int(np.count_nonzero(~reported)), changes=len(changes),
                        forecasts=forecasts, forecast_changes=forecast_changes,
                        forecast_skipped=[] if forecaster is None else
                        list(forecaster.skipped))


def replay(bag: str | pathlib.Path, out_path: str | pathlib.Path,
           flat_params: dict | None = None, topic: str | None = None,
           csv_path: str | pathlib.Path | None = None,
           on_progress: Callable[[str, float], None] | None = None,
           check_crc: bool = True) -> ReplayResult:
    """:func:`run_replay`, then write the states and alerts to ``out_path`` (MCAP) and, when
    given, the states to ``csv_path``."""
    result = run_replay(bag, flat_params, topic, on_progress, check_crc)
    metadata = {key: repr(v) for key, v in sorted(result.flat_params.items())}
    metadata['source_bag'] = str(bag)
    rec = Recorder(out_path, metadata=metadata, chunk_size=4 << 20)
    if not rec.ok:
        raise BagError(rec.error)
    frame = result.node_cfg['frame_id']
    deck = result.deck
    encoder = cdr.StateMessages(frame, [o.name for o in result.objects])
    states_qos = qos_yaml([states_profile(len(result.objects))])
    sel = [result.accepted[result.keep[:, i]] for i in range(len(result.objects))]
    states = [encoder.series(i, result.rows[result.keep[:, i], i], deck.stamp_sec[s],
                             deck.stamp_nanosec[s]) for i, s in enumerate(sel)]
    log_ns = [deck.log_time_ns[s].tolist() for s in sel]
    total = max(1, max(s.size for s in sel))
    # one object after the other, in blocks, so each block is one bulk write
    for start in range(0, total, 20000):
        for i, msgs in enumerate(states):
            rec.write_many(result.topics.states, STATE_TYPE,
                           [row.tobytes() for row in msgs[start:start + 20000]],
                           log_ns[i][start:start + 20000], qos=states_qos)
        if on_progress is not None:
            on_progress('writing', min(1.0, (start + 20000) / total))
    if result.node_cfg['publish_array']:
        acc = result.accepted
        a_sec, a_nsec = deck.stamp_sec[acc], deck.stamp_nanosec[acc]
        a_ns = deck.log_time_ns[acc].tolist()
        for start in range(0, acc.size, 20000):
            stop = min(start + 20000, acc.size)
            rec.write_many(result.topics.array, ARRAY_TYPE, encoder.array_series(
                result.rows[start:stop], a_sec[start:stop], a_nsec[start:stop]),
                a_ns[start:stop], qos=qos_yaml([array_profile()]))
    result.alerts = _write_alerts(rec, result, frame)
    _write_forecasts(rec, result, frame)
    rec.close()
    if not rec.ok:
        raise BagError(rec.error)
    if csv_path is not None:
        write_csv(csv_path, result)
    if on_progress is not None:
        on_progress('writing', 1.0)
    return result


def _write_alerts(rec: Recorder, result: ReplayResult, frame: str) -> int:
    """A RiskAlert at each change of annunciated level (and at the first sample), as the
    node sends them."""
    deck = result.deck
    qos = qos_yaml([alerts_profile(len(result.objects))])
    for ch in result.level_changes:
        obj = result.objects[ch.index]
        s = result.accepted[ch.sample]
        data = cdr.encode_alert(int(deck.stamp_sec[s]), int(deck.stamp_nanosec[s]), frame,
                                obj.name, **alert_fields(obj, result.rows[ch.sample, ch.index],
                                                         ch.level, ch.previous))
        rec.write(result.topics.alerts, ALERT_TYPE, data, int(deck.log_time_ns[s]), qos=qos)
    return len(result.level_changes)


def _write_forecasts(rec: Recorder, result: ReplayResult, frame: str) -> None:
    """Each forecast's RiskForecast per object, and a RiskAlert on ``forecast_alerts`` at each
    change of forecast level, as the node sends them."""
    if not result.forecasts:
        return
    deck = result.deck
    _, alerts = table.forecast_settings(result.node_cfg)
    forecast_qos = qos_yaml([forecast_profile(len(result.objects))])
    alert_qos = qos_yaml([alerts_profile(len(result.objects))])
    changes: dict[int, list] = {}
    for j, i, level, previous in result.forecast_changes:
        changes.setdefault(j, []).append((i, level, previous))
    for j, (sample, fr) in enumerate(result.forecasts):
        s = result.accepted[sample]
        log_ns = int(deck.log_time_ns[s])
        sec, nsec = fr.stamp
        for i, obj in enumerate(result.objects):
            rec.write(result.topics.forecast, FORECAST_TYPE, encode_forecast(
                sec, nsec, frame, obj.name, forecast_values(fr, i, alerts)), log_ns,
                qos=forecast_qos)
        for i, level, previous in changes.get(j, []):
            obj = result.objects[i]
            rec.write(result.topics.forecast_alerts, ALERT_TYPE,
                      forecast_alert(sec, nsec, frame, obj, result.rows[sample, i], fr,
                                     i, level, previous, alerts), log_ns, qos=alert_qos)


def forecast_alert(sec: int, nsec: int, frame: str, obj: MonitoredObject, row: np.ndarray,
                   fr: ForecastResult, i: int, level: int, previous: int, alerts) -> bytes:
    """CDR of the RiskAlert of a change of forecast level (the state's figures at the
    forecast's start, the forecast's reason)."""
    return cdr.encode_alert(sec, nsec, frame, obj.name, level=level, previous_level=previous,
                            changed=True, reason=forecast_reason(fr.objects[i], fr, alerts),
                            **alert_figures(row), clearance=obj.clearance)


def stamp_text(sec: int, nanosec: int) -> str:
    """A header stamp as decimal seconds, exactly (``1800000000.020000000``, not the
    float's ``1800000000.019999981``)."""
    ns = int(sec) * 1_000_000_000 + int(nanosec)
    sign = '-' if ns < 0 else ''
    whole, frac = divmod(abs(ns), 1_000_000_000)
    return f'{sign}{whole}.{frac:09d}'


def write_csv(path: str | pathlib.Path, result: ReplayResult) -> None:
    """One row per published state: stamp [s], object, mode, risk, the state's floats (SI,
    the message's names and units), the impact counts, the flags (``Flag`` bits), the
    governing plane (along or across) and the mode across (NOT_MODELLED for a planar
    object)."""
    path = pathlib.Path(path)
    cols = [FIELD_COLUMN[f] for f in FLOAT_FIELDS]
    sec = result.deck.stamp_sec[result.accepted]
    nsec = result.deck.stamp_nanosec[result.accepted]
    with open(path, 'w') as f:
        f.write('t_s,object,mode,risk,' + ','.join(FLOAT_FIELDS)
                + ',impacts,significant_impacts,flags,governing_plane,mode_across\n')
        for j, i in zip(*np.nonzero(result.keep)):
            obj, row = result.objects[i], result.rows[j, i]
            f.write(f'{stamp_text(sec[j], nsec[j])},{obj.name},'
                    f'{c.Mode(int(row[lay.STATUS_MODE])).name},'
                    f'{Risk(int(row[lay.STATUS_RISK])).name},'
                    + ','.join(f'{row[col]:.9g}' for col in cols)
                    + f',{int(row[lay.STATUS_IMPACTS])},{int(row[lay.STATUS_SIG_IMPACTS])},'
                    f'{int(row[lay.STATUS_FLAGS])},{PLANE_NAMES[int(row[lay.STATUS_PLANE])]},'
                    f'{_mode_name(int(row[lay.STATUS_MODE_ACROSS]))}\n')


def _mode_name(mode: int) -> str:
    """A mode's name; RockingState.MODE_NOT_MODELLED (the plane across a planar object)."""
    return 'NOT_MODELLED' if mode == c.ACROSS_NOT_MODELLED else c.Mode(mode).name


def summary_lines(result: ReplayResult) -> list[str]:
    """A short human-readable account of a replay."""
    deck = result.deck
    span = deck.t[-1] - deck.t[0] if len(deck) > 1 else 0.0
    cnt = result.monitor.counters
    lines = [f'deck topic {deck.topic} [{deck.datatype}]: {len(deck)} samples over '
             f'{span:.1f} s',
             f'accepted {cnt.accepted}, rejected {cnt.rejected} (non-finite '
             f'{cnt.rejected_nonfinite}, stamp {cnt.rejected_stamp}, implausible '
             f'{cnt.rejected_implausible}), not reported {result.not_reported}, gaps '
             f'{cnt.gaps}, undecodable {deck.undecodable}']
    if cnt.steps_back:
        lines.append(f'warning: the deck stamps stepped back {cnt.steps_back} time(s) (a clock '
                     'step, or samples stamped ahead of the rest): the monitor went on from '
                     'the earlier stamps, the objects restarted from rest there')
    lines += [f'warning: {p}' for p in deck.problems]
    if result.changes:
        lines.append(f'applied {result.changes} recorded run-time parameter change(s) at the '
                     'samples they applied to live')
    lines.append('not replayed: the steady alert re-publications (every alert_period); '
                 'replayed: the alerts at each level change')
    for s in result.monitor.statuses:
        lines.append(f'{s.name:>14}: {s.mode.name:<10} risk {s.risk.name:<10} max|theta/psi| '
                     f'{s.max_theta_norm:.3f}  max E/Ecrit {s.max_energy_ratio:.3f}  max slide '
                     f'{s.max_abs_slide:.3f} m  impacts {s.impacts}')
    if not math.isfinite(span):
        lines.append('warning: stamps are not finite')
    return lines
