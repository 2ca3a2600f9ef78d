"""Rerun recordings from the node's outputs: live streams, replays and recorded bags.

``open_stream`` starts a recording that is saved to an ``.rrd`` file, sent to a viewer it
spawns, or served over gRPC for a viewer that connects, always with the default blueprint.
``replay_to_rrd`` and ``bag_to_rrd`` turn a replay's result or any recording with
RockingState messages (ours, or a replay's output) into the same views as the live node.
"""

from __future__ import annotations

import math
import pathlib
from collections.abc import Sequence

import numpy as np
import rerun as rr

from rocking_monitor.core import layout as lay
from rocking_monitor.core.monitor import Monitor, MonitoredObject, MonitorSettings
from rocking_monitor.io import params as table
from rocking_monitor.io.bag_files import BagError
from rocking_monitor.io.bag_read import read_deck, read_forecasts, read_states
from rocking_monitor.viz.rerun_log import (
    DeckPlan,
    StreamLogger,
    blueprint,
    log_forecast,
    log_forecast_result,
)

MODES = ('save', 'spawn', 'serve')


def open_stream(app_id: str, names: Sequence[str], mode: str = 'save',
                path: str | pathlib.Path | None = None) -> tuple[rr.RecordingStream, str]:
    """A recording with the default blueprint; returns it and where it goes (a path or a
    gRPC address)."""
    rec = rr.RecordingStream(app_id)
    bp = blueprint(names)
    if mode == 'save':
        if not path:
            raise ValueError('rerun save mode needs a path')
        pathlib.Path(path).parent.mkdir(parents=True, exist_ok=True)
        rec.save(str(path), default_blueprint=bp)
        return rec, str(path)
    if mode == 'spawn':
        rec.spawn(default_blueprint=bp)
        return rec, 'spawned viewer'
    if mode == 'serve':
        return rec, rec.serve_grpc(default_blueprint=bp)
    raise ValueError(f'rerun mode must be one of {", ".join(MODES)} (got {mode!r})')


def replay_to_rrd(result, path: str | pathlib.Path, draw_rate: float = 2.0) -> pathlib.Path:
    """A replay's statuses (every accepted sample) as a Rerun recording."""
    _rows_to_rrd('rocking_monitor_replay', path, result.objects,
                 result.deck.t[result.accepted], result.rows, draw_rate,
                 forecasts=[fr for _, fr in result.forecasts],
                 imu=result.monitor.settings.imu_position)
    return pathlib.Path(path)


def _rows_to_rrd(app_id: str, path, objects: Sequence[MonitoredObject], t: np.ndarray,
                 rows: np.ndarray, draw_rate: float, forecasts=(), forecast_msgs=(),
                 imu: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> None:
    """Statuses ``rows`` (m, n, STATUS_COLS) at times ``t`` [s] as the default views, with the
    forecasts (``ForecastResult``s, or RiskForecast fields read from a bag) and the deck plan
    (the IMU at ``imu`` [m])."""
    names = [o.name for o in objects]
    rec, _ = open_stream(app_id, names, 'save', path)
    logger = StreamLogger(rec, names, [o.block for o in objects],
                          t0=float(t[0]) if t.size else 0.0, draw_rate=draw_rate,
                          plan=DeckPlan.of(objects, imu))
    for start in range(0, t.size, 20000):
        logger.add_many(t[start:start + 20000], rows[start:start + 20000])
        logger.flush()
    for fr in forecasts:
        log_forecast_result(rec, names, fr, logger.t0)
    for m in forecast_msgs:
        if m['object_name'] in names:
            log_forecast(rec, m['object_name'], m['t'] - logger.t0,
                         (m['p_overturn'], m['p_clearance'], m['p_warning']))
    rec.flush()


def bag_to_rrd(bag: str | pathlib.Path, path: str | pathlib.Path,
               objects: Sequence[MonitoredObject], settings: MonitorSettings | None = None,
               deck_bag: str | pathlib.Path | None = None, draw_rate: float = 5.0,
               check_crc: bool = True) -> tuple[pathlib.Path, list[str]]:
    """The RockingState messages of ``bag`` as the monitor's views. The deck acceleration
    (and so the Poincare section) comes from the deck topic of ``deck_bag`` (default: the
    same bag), matched to the states by header stamp, and is taken to each object where it
    stands by the monitor's own input rule (``settings``: how the run read its input);
    without a deck topic, those views stay empty. Returns the path and the problems met
    (truncated files, missing deck)."""
    settings = settings or MonitorSettings()
    states, problems = read_states(bag, check_crc=check_crc)
    forecast_msgs, forecast_problems = read_forecasts(bag, check_crc=check_crc)
    problems = problems + [p for p in forecast_problems if p not in problems]
    names = [o.name for o in objects if o.name in states]
    if not names:
        raise BagError(f'{bag}: no states of the configured objects '
                       f'({", ".join(o.name for o in objects)}); the bag has '
                       f'{", ".join(states)}')
    by_name = {o.name: o for o in objects}
    t = np.unique(np.concatenate([states[n].t for n in names]))
    rows = np.full((t.size, len(names), lay.STATUS_COLS), math.nan)
    for i, n in enumerate(names):
        s = states[n]
        j = np.searchsorted(t, s.t)
        rows[j, i, :] = s.rows
    rows = _fill_forward(rows)
    try:
        deck = read_deck(deck_bag or bag, check_crc=check_crc)
        problems += deck.problems
        d = np.searchsorted(deck.t, t).clip(0, len(deck) - 1)
        match = deck.t[d] == t
        if not match.all():
            problems.append(f'{int((~match).sum())} states have no deck sample with their '
                            f'stamp')
        shown = [by_name[n] for n in names]
        exc = Monitor(shown, settings).excitations(deck.t, *deck.f.T, *deck.omega.T)[d]
        for i in range(len(names)):
            rows[:, i, lay.STATUS_A_H] = np.where(match, exc[:, i, 0], np.nan)
            rows[:, i, lay.STATUS_A_V] = np.where(match, exc[:, i, 1], np.nan)
    except BagError as err:
        problems.append(f'no deck acceleration: {err}')
    _rows_to_rrd('rocking_monitor_view', path, [by_name[n] for n in names], t, rows,
                 draw_rate, forecast_msgs=forecast_msgs, imu=settings.imu_position)
    return pathlib.Path(path), problems


def _fill_forward(rows: np.ndarray) -> np.ndarray:
    """Objects published at different stamps: hold each one's last state."""
    for i in range(rows.shape[1]):
        valid = ~np.isnan(rows[:, i, lay.STATUS_T])
        idx = np.where(valid, np.arange(rows.shape[0]), 0)
        np.maximum.accumulate(idx, out=idx)
        rows[:, i] = rows[idx, i]
    return rows


def objects_of(bag: str | pathlib.Path, params_file: str | None = None):
    """The monitored objects and settings of a recording: from ``params_file``, else from
    the configuration stored in the bag."""
    from rocking_monitor.io.replay import recorded_config
    flat = table.flatten(table.load_yaml(params_file)) if params_file else recorded_config(bag)
    if flat is None:
        raise BagError(f'{bag}: no configuration stored in the bag; give --params-file')
    _, objects, settings = table.monitor_config(flat)
    return objects, settings

