"""Rerun views of the monitor and of simulations: time histories, Poincare section, phase
portrait, the block itself, and impacts and transitions as events.

Entities per object ``<name>`` (timeline ``deck_time``, seconds from the first sample)::

    <name>/theta_norm        Scalars   theta/psi [1]
    <name>/theta_norm/across Scalars   the across plane's (an object with a depth)
    <name>/net_slide         Scalars   [m]
    <name>/net_slide/across  Scalars   [m] along the object's y axis (with a depth)
    <name>/mode/<MODE>       Scalars   the mode's value at the samples in that mode
    <name>/risk/<LEVEL>      Scalars   the level's value at the samples at that level
    <name>/deck              Scalars   [a_h, a_v] in the object's plane [m/s^2]
    <name>/block             LineStrips2D  the block on the deck, coloured by risk
    <name>/phase/path        Points2D  one point per sample in (Theta, dTheta/dtau)
    <name>/phase/recent      LineStrips2D  the last seconds of it, highlighted
    <name>/phase/now         Points2D  the present state
    <name>/poincare          Points2D  one point per Poincare crossing
    <name>/events            TextLog   impacts and mode transitions
    <name>/forecast/p        Scalars   P(overturn), P(clearance), P(WARNING) at each forecast
    <name>/forecast/fan      LineStrips2D  the members' theta/psi over the horizon (x: s ahead)
    deck_plan/objects        LineStrips2D  every footprint on the deck, top view
    deck_3d/objects          Boxes3D   every object's box with both tilts, deck frame

2-D views in Rerun have y pointing down, so every 2-D entity is logged with its y negated
(``Y_UP = -1``): up is up on screen. The Poincare rule (``docs/model.md``): a point at each
upward zero crossing of the object's horizontal deck acceleration, with the state linearly
interpolated to the crossing; for harmonic excitation with phase 0 these are exactly the
stroboscopic samples at ``t = k T``. Simulations log the model's own stroboscopic samples.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.block import Block
from rocking_monitor.core.monitor import Risk
from rocking_monitor.viz.block_shape import box_pose, outline

TIMELINE = 'deck_time'
Y_UP = -1.0
RISK_COLOURS = {0: (150, 150, 150), 1: (60, 140, 220), 2: (60, 180, 120), 3: (240, 180, 40),
                4: (230, 90, 30), 5: (200, 20, 20)}
MODE_NAMES = {m.value: m.name for m in c.Mode}
RISK_NAMES = {r.value: r.name for r in Risk}
# a colour of its own for every mode (the risk levels have RISK_COLOURS): mode and risk were
# two numeric lines of one colour, whose meaning only a legend text gave
MODE_COLOURS = {c.REST: (150, 150, 150), c.SLIDE: (70, 160, 200), c.ROCK: (120, 90, 200),
                c.ROCK_SLIDE: (200, 110, 200), c.OVERTURNED: (200, 20, 20),
                c.LIFTOFF: (230, 130, 30), c.STALLED: (90, 60, 30)}


_UP_TO_NOW = rrb.VisibleTimeRange(TIMELINE, start=rrb.TimeRangeBoundary.infinite(),
                                  end=rrb.TimeRangeBoundary.cursor_relative())


def blueprint(names: Sequence[str]) -> rrb.Blueprint:
    """Default layout: the deck plan (top view: the IMU and every object where it stands, in
    its risk colour), the 3-D deck (every object's box with both tilts), then one tab per
    object with its histories, the block, the phase
    portrait and Poincare section, and its events (the first object's tab open)."""
    tabs = [rrb.Spatial2DView(origin='/deck_plan', name='deck plan (top view, x forward, '
                                                        'y to port) [m]'),
            rrb.Spatial3DView(origin='/deck_3d', name='deck (3-D): every object with both '
                                                      'tilts [m]')]
    for name in names:
        tabs.append(rrb.Horizontal(
            rrb.Vertical(
                rrb.TimeSeriesView(origin=f'/{name}/theta_norm', name='theta/psi'),
                rrb.TimeSeriesView(origin=f'/{name}/net_slide', name='net slide [m]'),
                rrb.TimeSeriesView(origin=f'/{name}/deck', name='deck a_h, a_v [m/s^2]'),
                rrb.TimeSeriesView(origin=f'/{name}/mode', name='mode'),
                rrb.TimeSeriesView(origin=f'/{name}/risk', name='risk level'),
                rrb.TimeSeriesView(origin=f'/{name}/forecast/p', name='forecast P'),
            ),
            rrb.Vertical(
                rrb.Spatial2DView(origin=f'/{name}/block', name='block on the deck'),
                rrb.Horizontal(
                    rrb.Spatial2DView(origin=f'/{name}/phase', time_ranges=[_UP_TO_NOW],
                                      name='phase (Theta, dTheta/dtau)'),
                    rrb.Spatial2DView(origin=f'/{name}/poincare', time_ranges=[_UP_TO_NOW],
                                      name='Poincare section')),
                # the event texts get the column's whole width: beside the fan they were
                # cut off at 1280 x 800
                rrb.TextLogView(origin=f'/{name}/events', name='impacts and transitions'),
                rrb.Spatial2DView(origin=f'/{name}/forecast/fan',
                                  name='forecast fan: theta/psi, s ahead'),
                row_shares=[3, 3, 2, 2],
            ),
            column_shares=[1, 1], name=name))
    # the first object's tab opens: its block and section fit the screen; the plan is the
    # tab beside it
    return rrb.Blueprint(rrb.Tabs(*tabs, active_tab=2 if names else 0), collapse_panels=True)


def log_styles(rec: rr.RecordingStream, names: Sequence[str]) -> None:
    for name in names:
        rec.log(f'{name}/theta_norm', rr.SeriesLines(names='theta/psi'), static=True)
        rec.log(f'{name}/net_slide', rr.SeriesLines(names='net slide [m]'), static=True)
        for value, mode in MODE_NAMES.items():
            rec.log(f'{name}/mode/{mode}', rr.SeriesPoints(
                names=mode, colors=MODE_COLOURS[value], marker_sizes=2.0), static=True)
        for value, level in RISK_NAMES.items():
            rec.log(f'{name}/risk/{level}', rr.SeriesPoints(
                names=level, colors=RISK_COLOURS[value], marker_sizes=2.0), static=True)
        rec.log(f'{name}/deck', rr.SeriesLines(names=['a_h', 'a_v'],
                                               colors=[(31, 119, 180), (255, 127, 14)]),
                static=True)
        rec.log(f'{name}/forecast/p', rr.SeriesLines(
            names=['P(overturn)', 'P(clearance)', 'P(WARNING)'],
            colors=[(200, 20, 20), (60, 180, 120), (240, 180, 40)]), static=True)
        rec.log(f'{name}/phase/path', rr.Points2D.from_fields(
            radii=rr.Radius.ui_points(1.0), colors=(150, 150, 170)), static=True)
        rec.log(f'{name}/poincare', rr.Points2D.from_fields(
            radii=rr.Radius.ui_points(2.0), colors=(230, 230, 230)), static=True)


FAN_X_SCALE = 0.01  # [1/s] the fan's time axis in the 2-D view, so theta/psi stays readable


def log_forecast(rec: rr.RecordingStream, name: str, t: float, p: Sequence[float],
                 fan: np.ndarray | None = None, fan_dt: float = 1.0) -> None:
    """One forecast of object ``name`` at ``t`` [s on the timeline]: its probabilities
    ``p`` (overturn, clearance, WARNING) and, when given, the members' theta/psi ``fan``
    (F, L) every ``fan_dt`` [s] drawn as strips (x = seconds ahead x ``FAN_X_SCALE``)."""
    rec.set_time(TIMELINE, duration=t)
    rec.log(f'{name}/forecast/p', rr.Scalars(np.asarray(p, dtype=float)))
    if fan is not None and fan.size:
        x = np.arange(fan.shape[1]) * fan_dt * FAN_X_SCALE
        strips = [np.stack([x[ok], Y_UP * row[ok]], axis=1)
                  for row in fan for ok in [np.isfinite(row)] if ok.sum() > 1]
        rec.log(f'{name}/forecast/fan', rr.LineStrips2D(strips, colors=(120, 120, 200),
                                                        radii=rr.Radius.ui_points(0.7)))


def log_forecast_result(rec, names, result, t0: float) -> None:
    """Every object's forecast of ``result`` on the timeline (seconds after ``t0``)."""
    for i, name in enumerate(names):
        o = result.objects[i]
        log_forecast(rec, name, result.t0 - t0, (o.p_overturn, o.p_clearance, o.p_warning),
                     result.fan[:, i], result.fan_dt)


def send_levels(rec: rr.RecordingStream, name: str, t: np.ndarray, mode: np.ndarray,
                risk: np.ndarray | None) -> None:
    """Mode and risk level as one named, coloured series per value: each sample goes to the
    series of its mode (``<name>/mode/<MODE>``) and of its level (``<name>/risk/<LEVEL>``),
    at the value's height, so the legend names what the plot shows."""
    for kind, values, names in (('mode', mode, MODE_NAMES), ('risk', risk, RISK_NAMES)):
        if values is None:
            continue
        for value, label in names.items():
            at = np.flatnonzero(values == value)
            if at.size:
                rec.send_columns(f'{name}/{kind}/{label}',
                                 indexes=[rr.TimeColumn(TIMELINE, duration=t[at])],
                                 columns=rr.Scalars.columns(scalars=values[at]))


def upward_crossings(t: np.ndarray, a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices ``i`` with ``a[i] < 0 <= a[i+1]`` and the fraction of the way to the zero."""
    i = np.flatnonzero((a[:-1] < 0.0) & (a[1:] >= 0.0))
    frac = -a[i] / (a[i + 1] - a[i])
    return i, frac


@dataclass(frozen=True)
class DeckPlan:
    """Where the IMU and the objects stand on the deck (deck frame, [m]) and each object's
    yaw [rad], width, depth (its width for a planar object, drawn square) and height [m],
    for the top view and the 3-D deck."""

    imu: tuple[float, float, float]
    positions: tuple[tuple[float, float, float], ...]
    yaws: tuple[float, ...]
    widths: tuple[float, ...]
    depths: tuple[float, ...] = ()
    heights: tuple[float, ...] = ()

    @classmethod
    def of(cls, objects, imu: Sequence[float] = (0.0, 0.0, 0.0)) -> DeckPlan:
        return cls(tuple(float(x) for x in imu), tuple(tuple(o.position) for o in objects),
                   tuple(o.yaw for o in objects), tuple(o.block.width for o in objects),
                   tuple(o.depth or o.block.width for o in objects),
                   tuple(o.block.height for o in objects))

    def footprints(self) -> list[np.ndarray]:
        """Each object's footprint in the view (width along its axis by depth across, turned
        by its yaw; the plan's y axis points up)."""
        out = []
        depths = self.depths or self.widths
        for (x, y, _), yaw, w, d in zip(self.positions, self.yaws, self.widths, depths):
            corners = 0.5 * np.array([[w, d], [-w, d], [-w, -d], [w, -d], [w, d]], float)
            c, s = math.cos(yaw), math.sin(yaw)
            turned = corners @ np.array([[c, s], [-s, c]])
            out.append((turned + [x, y]) * [1.0, Y_UP])
        return out

    def boxes(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every object's box on the 3-D deck at one sample's output rows (n, STATUS_COLS):
        centres (n, 3), half sizes (n, 3) and quaternions (n, 4) [x, y, z, w], with both
        tilts and the slide vector (a planar object's across plane at rest)."""
        centres, quats = [], []
        for i, row in enumerate(rows):
            across = row[lay.STATUS_THETA_ACROSS]
            slide_x = row[lay.STATUS_NET_SLIDE_ACROSS]
            pose = box_pose(float(row[lay.STATUS_THETA]),
                            0.0 if math.isnan(across) else float(across),
                            (float(row[lay.STATUS_NET_SLIDE]),
                             0.0 if math.isnan(slide_x) else float(slide_x)),
                            (self.widths[i], self.depths[i], self.heights[i]), self.yaws[i],
                            self.positions[i])
            centres.append(pose[0])
            quats.append(pose[1])
        half = 0.5 * np.array([self.widths, self.depths, self.heights]).T
        return np.array(centres), half, np.array(quats)


def log_plan(rec: rr.RecordingStream, names: Sequence[str], plan: DeckPlan) -> None:
    """The plan's static part: the IMU, and each object's name at its position."""
    rec.log('deck_plan/imu', rr.Points2D([(plan.imu[0], Y_UP * plan.imu[1])],
                                         labels=['IMU'], colors=[(255, 255, 255)],
                                         radii=rr.Radius.ui_points(6.0)), static=True)
    rec.log('deck_plan/names', rr.Points2D(
        [(x, Y_UP * y) for x, y, _ in plan.positions], labels=list(names),
        colors=[(200, 200, 200)] * len(names), radii=rr.Radius.ui_points(2.0)), static=True)


class StreamLogger:
    """Logs monitor outputs (rows of ``layout.STATUS_COLS`` per object) to Rerun.

    ``add(t, rows)`` buffers one sample (cheap: the node calls it on its hot path);
    ``flush()`` logs what was buffered: every sample as time series and as a point of the
    phase portrait, Poincare points at upward zero crossings of ``a_h``, impacts and mode
    changes as events, and, at most ``draw_rate`` [Hz], the block and the highlighted last
    ``trail_seconds`` of the trajectory. ``add_many`` + ``flush`` serves replays.
    """

    def __init__(self, rec: rr.RecordingStream, names: Sequence[str], blocks: Sequence[Block],
                 t0: float = 0.0, draw_rate: float = 20.0, trail_seconds: float = 5.0,
                 plan: DeckPlan | None = None) -> None:
        self.rec = rec
        self.names = list(names)
        self.blocks = list(blocks)
        self.t0 = t0
        self.draw_dt = 1.0 / draw_rate
        self.trail_seconds = trail_seconds
        self._t: list[float] = []
        self._rows: list[np.ndarray] = []
        self._carry_t = np.empty(0)                       # the tail kept between flushes
        self._carry = np.empty((0, len(self.names), lay.STATUS_COLS))
        self._last_draw = -math.inf
        log_styles(rec, self.names)
        self.plan = plan
        self._footprints = plan.footprints() if plan is not None else []
        if plan is not None:
            log_plan(rec, self.names, plan)

    def add(self, t: float, rows: np.ndarray) -> None:
        self._t.append(t)
        self._rows.append(np.array(rows, copy=True))

    def add_many(self, t: np.ndarray, rows: np.ndarray) -> None:
        self._t.extend(np.asarray(t, dtype=float).tolist())
        self._rows.extend(np.asarray(rows))

    def flush(self) -> None:
        if not self._t:
            return
        t = np.asarray(self._t) - self.t0
        rows = np.stack(self._rows)             # (m, n, STATUS_COLS)
        self._t, self._rows = [], []
        tt = np.concatenate([self._carry_t, t])
        rr_ = np.concatenate([self._carry, rows])
        new = slice(self._carry_t.size, None)    # the samples not logged before
        draw = self._draw_indices(tt, self._carry_t.size)
        for i, name in enumerate(self.names):
            r = rr_[:, i]
            scale = self.blocks[i].p * self.blocks[i].psi
            x, y = r[:, lay.STATUS_THETA_NORM], r[:, lay.STATUS_THETA_DOT] / scale
            self._series(name, t, rows[:, i], x[new], y[new])
            self._events(name, tt, r, self._carry_t.size)
            self._poincare_points(name, tt, r, x, y)
            self._drawings(i, name, tt, r, x, y, draw)
        if self.plan is not None:
            self._draw_plan(tt, rr_, draw)
        keep = tt >= tt[-1] - self.trail_seconds
        keep[-1] = True
        self._carry_t, self._carry = tt[keep], rr_[keep]

    def _draw_plan(self, t: np.ndarray, rows: np.ndarray, draw: list[int]) -> None:
        """Every object's footprint on the plan, and its box with both tilts on the 3-D
        deck, in its risk colour at the drawn samples."""
        for j in draw:
            self.rec.set_time(TIMELINE, duration=float(t[j]))
            risks = [int(r) if math.isfinite(r) else 0 for r in rows[j, :, lay.STATUS_RISK]]
            colours = [RISK_COLOURS[r] for r in risks]
            labels = [f'{n}: {RISK_NAMES[r]}' for n, r in zip(self.names, risks)]
            self.rec.log('deck_plan/objects', rr.LineStrips2D(
                self._footprints, colors=colours, radii=rr.Radius.ui_points(3.0),
                labels=labels))
            if self.plan.heights and np.isfinite(rows[j, :, lay.STATUS_THETA]).all():
                centres, half, quats = self.plan.boxes(rows[j])
                self.rec.log('deck_3d/objects', rr.Boxes3D(
                    centers=centres, half_sizes=half, quaternions=quats, colors=colours,
                    labels=labels, fill_mode='solid'))

    def _draw_indices(self, t: np.ndarray, first_new: int) -> list[int]:
        out = []
        for j in range(first_new, t.size):
            if t[j] >= self._last_draw + self.draw_dt:
                out.append(j)
                self._last_draw = t[j]
        return out

    def _series(self, name: str, t: np.ndarray, r: np.ndarray, x: np.ndarray,
                y: np.ndarray) -> None:
        times = [rr.TimeColumn(TIMELINE, duration=t)]
        self.rec.send_columns(f'{name}/theta_norm', indexes=times,
                              columns=rr.Scalars.columns(scalars=r[:, lay.STATUS_THETA_NORM]))
        self.rec.send_columns(f'{name}/net_slide', indexes=times,
                              columns=rr.Scalars.columns(scalars=r[:, lay.STATUS_NET_SLIDE]))
        across = r[:, lay.STATUS_THETA_NORM_ACROSS]
        if np.isfinite(across).any():  # an object with a depth: its across plane too
            self.rec.send_columns(f'{name}/theta_norm/across', indexes=times,
                                  columns=rr.Scalars.columns(scalars=across))
            self.rec.send_columns(f'{name}/net_slide/across', indexes=times,
                                  columns=rr.Scalars.columns(
                                      scalars=r[:, lay.STATUS_NET_SLIDE_ACROSS]))
        send_levels(self.rec, name, t, r[:, lay.STATUS_MODE], r[:, lay.STATUS_RISK])
        self.rec.send_columns(f'{name}/deck', indexes=times, columns=rr.Scalars.columns(
            scalars=r[:, [lay.STATUS_A_H, lay.STATUS_A_V]]).partition([2] * t.size))
        self.rec.send_columns(f'{name}/phase/path', indexes=times, columns=rr.Points2D.columns(
            positions=np.stack([x, Y_UP * y], axis=1)))

    def _events(self, name: str, t: np.ndarray, r: np.ndarray, first_new: int) -> None:
        mode, impacts = r[:, lay.STATUS_MODE], r[:, lay.STATUS_IMPACTS]
        j0 = max(first_new, 1)
        changed = np.flatnonzero((mode[j0:] != mode[j0 - 1:-1]) |
                                 (impacts[j0:] > impacts[j0 - 1:-1])) + j0
        for j in changed:
            parts = []
            n = int(impacts[j] - impacts[j - 1])
            if n > 0:
                parts.append(f'{n} impact{"s" if n > 1 else ""} (total {int(impacts[j])})')
            if mode[j] != mode[j - 1]:
                parts.append(f'{MODE_NAMES[int(mode[j - 1])]} -> {MODE_NAMES[int(mode[j])]}')
            level = 'WARN' if mode[j] in (c.OVERTURNED, c.LIFTOFF) else 'INFO'
            self.rec.set_time(TIMELINE, duration=float(t[j]))
            self.rec.log(f'{name}/events', rr.TextLog('; '.join(parts), level=level))

    def _poincare_points(self, name: str, t: np.ndarray, r: np.ndarray, x: np.ndarray,
                         y: np.ndarray) -> None:
        first_new = self._carry_t.size
        lo = max(first_new - 1, 0)
        idx, frac = upward_crossings(t[lo:], r[lo:, lay.STATUS_A_H])
        if idx.size == 0:
            return
        idx = idx + lo
        tc = t[idx] + frac * (t[idx + 1] - t[idx])
        xc = x[idx] + frac * (x[idx + 1] - x[idx])
        yc = y[idx] + frac * (y[idx + 1] - y[idx])
        self.rec.send_columns(f'{name}/poincare', indexes=[rr.TimeColumn(TIMELINE,
                                                                        duration=tc)],
                              columns=rr.Points2D.columns(positions=np.stack(
                                  [xc, Y_UP * yc], axis=1)))

    def _drawings(self, i: int, name: str, t: np.ndarray, r: np.ndarray, x: np.ndarray,
                  y: np.ndarray, draw: list[int]) -> None:
        block = self.blocks[i]
        for j in draw:
            row = r[j]
            self.rec.set_time(TIMELINE, duration=float(t[j]))
            sigma = -1.0 if row[lay.STATUS_THETA] < 0 else 1.0
            shape = outline(row[lay.STATUS_THETA], sigma, row[lay.STATUS_NET_SLIDE], block.width,
                            block.height)
            colour = RISK_COLOURS[int(row[lay.STATUS_RISK])]
            floor = np.array([[row[lay.STATUS_NET_SLIDE] - 2 * block.width, 0.0],
                              [row[lay.STATUS_NET_SLIDE] + 2 * block.width, 0.0]])
            self.rec.log(f'{name}/block', rr.LineStrips2D(
                [shape * [1.0, Y_UP], floor], colors=[colour, (90, 90, 90)],
                radii=rr.Radius.ui_points([2.5, 1.0]),
                labels=[f'{MODE_NAMES[int(row[lay.STATUS_MODE])]}, '
                        f'risk {RISK_NAMES[int(row[lay.STATUS_RISK])]}', 'deck']))
            start = np.searchsorted(t, t[j] - self.trail_seconds)
            if j - start >= 1:
                self.rec.log(f'{name}/phase/recent', rr.LineStrips2D(
                    [np.stack([x[start:j + 1], Y_UP * y[start:j + 1]], axis=1)],
                    colors=[colour], radii=rr.Radius.ui_points(2.0)))
            self.rec.log(f'{name}/phase/now', rr.Points2D(
                [(x[j], Y_UP * y[j])], colors=[colour], radii=rr.Radius.ui_points(5.0)))


def log_simulation(rec: rr.RecordingStream, result, name: str = 'block',
                   draw_rate_tau: float = 10.0) -> None:
    """A batch simulation (``core.SimulationResult``) on the ``deck_time`` timeline: the
    series, the events from the event log, the model's stroboscopic samples as the Poincare
    section, and the block drawn ``draw_rate_tau`` times per unit tau."""
    block = result.block
    log_styles(rec, [name])
    times = [rr.TimeColumn(TIMELINE, duration=result.t)]
    rec.send_columns(f'{name}/theta_norm', indexes=times,
                     columns=rr.Scalars.columns(scalars=result.theta_norm))
    rec.send_columns(f'{name}/net_slide', indexes=times,
                     columns=rr.Scalars.columns(scalars=result.u - result.u[0]))
    send_levels(rec, name, result.t, result.mode.astype(float), None)
    ev = result.events
    for j in range(ev.t.size):
        rec.set_time(TIMELINE, duration=float(ev.t[j]))
        text = (f'impact: dTheta/dtau {ev.omega_pre[j] / (block.p * block.psi):+.4f} -> '
                f'{ev.omega_post[j] / (block.p * block.psi):+.4f}' if ev.kind[j] !=
                c.EVENT_TRANSITION else
                f'{MODE_NAMES[int(ev.mode_from[j])]} -> {MODE_NAMES[int(ev.mode_to[j])]}')
        rec.log(f'{name}/events', rr.TextLog(text))
    x, y = result.strobe_theta_norm, result.strobe_theta_norm_dot
    rec.send_columns(f'{name}/phase/path', indexes=times, columns=rr.Points2D.columns(
        positions=np.stack([result.theta_norm, Y_UP * result.theta_norm_dot], axis=1)))
    rec.send_columns(f'{name}/poincare', indexes=[rr.TimeColumn(TIMELINE,
                                                                duration=result.strobe_t)],
                     columns=rr.Points2D.columns(positions=np.stack([x, Y_UP * y], axis=1)))
    step = max(1, int(round(1.0 / (draw_rate_tau * block.p) /
                            max(np.median(np.diff(result.t)), 1e-12))))
    for j in range(0, result.t.size, step):
        rec.set_time(TIMELINE, duration=float(result.t[j]))
        shape = outline(result.theta[j], result.sigma[j], result.u[j] - result.u[0],
                        block.width, block.height)
        rec.log(f'{name}/block', rr.LineStrips2D([shape * [1.0, Y_UP]]))
        rec.log(f'{name}/phase/now', rr.Points2D([(result.theta_norm[j],
                                                   Y_UP * result.theta_norm_dot[j])]))


def log_bifurcation(rec: rr.RecordingStream, sweep, name: str = 'bifurcation') -> None:
    """A one-parameter sweep as points (parameter, Theta) in a 2-D view."""
    (param, values), = sweep.axes.items()
    k_ = sweep.theta_norm.shape[1]
    x = np.repeat(values, k_)
    y = sweep.theta_norm.ravel()
    ok = np.isfinite(y)
    rec.log(f'{name}/points', rr.Points2D(np.stack([x[ok], Y_UP * y[ok]], axis=1),
                                          radii=rr.Radius.ui_points(1.0)), static=True)
    rec.log(f'{name}/overturned', rr.Points2D(
        np.stack([values[sweep.overturned], np.zeros(int(sweep.overturned.sum()))], axis=1),
        colors=(200, 20, 20), labels='overturned'), static=True)
    rec.log(f'{name}/axes', rr.TextDocument(f'x: {param}; y: Theta at the Poincare samples '
                                            f'(negated on screen: y down in 2-D)'), static=True)
