"""The node's ``/diagnostics``: the deck input's health and each object's state.

:class:`InputHealth` keeps the figures of the input as samples arrive (cheap, from the deck
callback) and judges them when diagnostics are due. Every degraded condition is a *problem*
with a level; the status takes the highest level and names every problem, highest first:

* ERROR: no input for ``silence_error`` s (also before the first sample); input arriving
  but none of it taken for ``silence_error`` s (WARN from ``silence_warn``); the objects
  restarted at half or more of the samples since the last status (input spaced wider than
  ``max_gap``); the input check found a misconfigured IMU; a sample arrived more than
  ``max_stamp_lag`` s after its stamp, or stamped that much ahead of the node clock; the
  recording failed; objects stand away from the IMU but its rotation input is stuck
  (:class:`~rocking_monitor.core.input_check.RotationCheck`).
* WARN: no input for ``silence_warn`` s; within the last ``DROP_HOLD`` s: gaps longer than
  ``max_gap`` (the objects restarted), rejected samples, deck stamps that stepped back,
  inputs in a frame other than ``frame_id``, inputs lost (gaps in the publishers' sequence
  numbers, or the middleware's ``message_lost`` event); the stamp lag growing (the node
  falling behind: its input queue fills; a jump of the lag, a clock step, starts its
  history again); model stalls; lever arms read from an angular acceleration input (no
  centripetal term).

The figures go out as values: received, processed, dropped, lost, rate, latency, lag.
"""

from __future__ import annotations

import math
import time
from collections import deque

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

from rocking_monitor.core import codes as c
from rocking_monitor.core.monitor import MonitorCounters, ObjectStatus

DIAG_NAME = 'rocking_monitor'
DROP_HOLD = 10.0    # [s] a loss (a rejection, a gap, ...) keeps the status at WARN this long
LAG_JUMP = 1.0      # [s] a change of the stamp lag between samples that restarts its history
LAG_GROWTH = 0.25   # [s] growth of the stamp lag over the last LAG_WINDOW that means "behind"
LAG_WINDOW = 2.0    # [s] of wall time
OK, WARN, ERROR = 0, 1, 2  # DiagnosticStatus levels, as ints (the message holds bytes)


class InputHealth:
    """Figures of the deck input, updated per sample; judged by :meth:`status`."""

    def __init__(self, frame_id: str) -> None:
        self.frame_id = frame_id
        self.received = 0          # callbacks taken
        self.dropped = 0           # missing publication sequence numbers
        self.lost = 0              # the middleware's message_lost total
        self.frame_mismatches = 0
        self.last_frame = ''
        self.last_rejection = ''
        self._expected_frame = frame_id.encode()
        self._seq: dict[bytes, int] = {}
        self._last_loss = -math.inf
        self._latencies: deque[float] = deque(maxlen=2000)
        self.max_latency = 0.0
        self._lags: deque[tuple[float, float]] = deque(maxlen=4000)  # (monotonic, lag)
        self.last_input = time.monotonic()  # start-up counts as the last input
        self.last_accepted = self.last_input  # ... and as the last sample taken
        self.any_input = False
        self._window_start = time.monotonic()
        self._window_accepted = 0
        # each counted condition: (count at the last status, when it last grew)
        self._held: dict[str, tuple[int, float]] = {}
        #: the problems (level, text) of the last status, highest first
        self.problems: list[tuple[int, str]] = []

    # --- per sample ------------------------------------------------------------------------
    def arrived(self, info: dict | None, frame: bytes) -> None:
        """A deck message arrived (``info``: rclpy's message info; ``frame``: its frame_id)."""
        now = time.monotonic()
        self.last_input = now
        self.any_input = True
        self.received += 1
        if info is not None:
            gid = info.get('publisher_gid')
            gid = bytes(gid.get('data', b'')) if isinstance(gid, dict) else bytes(gid or b'')
            seq = info.get('publication_sequence_number')
            if seq is not None:  # not every middleware reports it
                last = self._seq.get(gid)
                if last is not None and seq > last + 1:
                    self.dropped += seq - last - 1
                    self._last_loss = now
                self._seq[gid] = seq
        if frame and frame != self._expected_frame:
            self.frame_mismatches += 1
            self.last_frame = frame.decode(errors='replace')

    def message_lost(self, total: int) -> None:
        """The middleware's ``message_lost`` event (its running total)."""
        if total > self.lost:
            self._last_loss = time.monotonic()
        self.lost = total

    def processed(self, latency: float, lag: float | None) -> None:
        """An accepted sample: callback time ``latency`` [s], stamp lag ``lag`` [s] (node
        clock minus header stamp; None when the clock is not running)."""
        now = time.monotonic()
        self._window_accepted += 1
        self.last_accepted = now
        self._latencies.append(latency)
        self.max_latency = max(self.max_latency, latency)
        if lag is not None:
            if self._lags:
                was, prev = self._lags[-1]
                if abs(lag - prev) > (now - was) + LAG_JUMP:
                    # the stamps jumped against the clock (a step, a sample stamped ahead):
                    # not a backlog, whose lag grows by the wall time that passed at most
                    # (a callback held up 1.5 s grows it by 1.5 s: kept)
                    self._lags.clear()
            self._lags.append((now, lag))

    def recent_rate(self) -> float:
        """Accepted samples per second [Hz] since the last :meth:`status`."""
        return self._window_accepted / max(time.monotonic() - self._window_start, 1e-9)

    # --- judged when due -------------------------------------------------------------------
    def _lag_figures(self, now: float) -> tuple[float, float]:
        """The latest stamp lag and its growth over the last LAG_WINDOW [s]."""
        if not self._lags:
            return math.nan, 0.0
        latest = self._lags[-1][1]
        recent = [lag for t, lag in self._lags if t >= now - LAG_WINDOW]
        growth = latest - min(recent) if len(recent) > 20 else 0.0
        return latest, growth

    def _grew(self, name: str, count: int, now: float) -> int:
        """How much the count ``name`` grew since the last status (and when it last did).
        Why held and not for ever: a lifetime count kept the status at WARN long after one
        NaN sample, so an operator could not tell a past fault from a present one; the
        counts stay in the values."""
        seen = self._held.get(name, (0, -math.inf))[0]
        if count > seen:
            self._held[name] = (count, now)
        return max(count - seen, 0)

    def _recent(self, name: str, now: float) -> bool:
        return self._age(name, now) < DROP_HOLD

    def _age(self, name: str, now: float) -> float:
        """[s] since the count ``name`` last grew."""
        return now - self._held.get(name, (0, -math.inf))[1]

    def status(self, cfg: dict, counters: MonitorCounters, input_problem: str | None,
               input_name: str, recording: str, recording_error: str | None,
               rotation: tuple[str | None, str] | None = None) -> DiagnosticStatus:
        """The input's DiagnosticStatus now (``cfg``: the node values; ``rotation``: the
        lever-arm check's problem and standing note, None without lever arms)."""
        now = time.monotonic()
        span = max(now - self._window_start, 1e-9)
        rate = self._window_accepted / span
        accepted_in_window = self._window_accepted
        self._window_start, self._window_accepted = now, 0
        lat = sorted(self._latencies)
        p50 = lat[len(lat) // 2] if lat else math.nan
        p99 = lat[min(len(lat) - 1, int(0.99 * len(lat)))] if lat else math.nan
        lag, growth = self._lag_figures(now)
        silent = now - self.last_input
        problems: list[tuple[int, str]] = []
        waiting = '' if self.any_input else ' (none yet since start)'
        if silent >= cfg['silence_error']:
            problems.append((ERROR, f'no deck input for {silent:.1f} s{waiting}'))
        elif silent >= cfg['silence_warn']:
            problems.append((WARN, f'no deck input for {silent:.1f} s{waiting}'))
        refused = now - self.last_accepted
        if self.any_input and silent < cfg['silence_warn'] <= refused:
            # input arrives, yet the model stands still: every sample refused (a stuck or
            # stepped clock, NaN, implausible values)
            problems.append((ERROR if refused >= cfg['silence_error'] else WARN,
                             f'deck samples arrive but none was taken for {refused:.1f} s '
                             f'(the last refused: {self.last_rejection})'))
        if input_problem:
            problems.append((ERROR, input_problem))
        if cfg['max_stamp_lag'] > 0.0 and lag > cfg['max_stamp_lag']:
            problems.append((ERROR, f'samples arrive {lag:.2f} s after their stamps (limit '
                                    f'max_stamp_lag {cfg["max_stamp_lag"]} s)'))
        if cfg['max_stamp_lag'] > 0.0 and lag < -cfg['max_stamp_lag']:
            problems.append((ERROR, f'samples stamped {-lag:.2f} s ahead of the node clock '
                                    f'(limit max_stamp_lag {cfg["max_stamp_lag"]} s)'))
        new_gaps = self._grew('gaps', counters.gaps, now)
        if new_gaps >= 2 and 2 * new_gaps >= accepted_in_window:
            problems.append((ERROR, f'the objects restarted from rest at {new_gaps} of '
                                    f'{accepted_in_window} samples in the last {span:.1f} s: '
                                    'the input is spaced wider than max_gap '
                                    f'({cfg["max_gap"]} s), the states say nothing'))
        elif self._recent('gaps', now):
            problems.append((WARN, f'{counters.gaps} gap(s) in the deck input longer than '
                                   f'max_gap ({cfg["max_gap"]} s), the last '
                                   f'{self._age("gaps", now):.1f} s ago: the objects '
                                   'restarted from rest'))
        if recording_error:
            problems.append((ERROR, recording_error))
        if rotation is not None and rotation[0]:
            problems.append((ERROR, f'lever arm: {rotation[0]}'))
        if rotation is not None and rotation[1]:
            problems.append((WARN, f'lever arm: {rotation[1]}'))
        if now - self._last_loss < DROP_HOLD:
            problems.append((WARN, f'deck inputs lost: {self.dropped} missing in the '
                                   f'publishers\' sequence, {self.lost} reported lost by the '
                                   'middleware (input queue too short, or the node too slow)'))
        if growth > LAG_GROWTH:
            problems.append((WARN, f'falling behind: stamp lag grew {growth:.2f} s in the last '
                                   f'{LAG_WINDOW:g} s (input backlog growing)'))
        self._grew('frame', self.frame_mismatches, now)
        if self._recent('frame', now):
            problems.append((WARN, f'{self.frame_mismatches} inputs in frame '
                                   f'{self.last_frame!r}, not frame_id {self.frame_id!r} '
                                   f'(the last {self._age("frame", now):.1f} s ago)'))
        self._grew('rejected', counters.rejected, now)
        if self._recent('rejected', now):
            problems.append((WARN, f'{counters.rejected} samples rejected (the last '
                                   f'{self._age("rejected", now):.1f} s ago: '
                                   f'{self.last_rejection})'))
        if counters.stalls:
            problems.append((WARN, f'model stalled {counters.stalls} times (objects restarted '
                                   'from rest)'))
        self._grew('steps_back', counters.steps_back, now)
        if self._recent('steps_back', now):
            problems.append((WARN, f'deck stamps stepped back {counters.steps_back} times, '
                                   f'the last {self._age("steps_back", now):.1f} s ago (a '
                                   'clock step or a sample stamped ahead: the objects and '
                                   'the forecast window restarted there)'))
        problems.sort(key=lambda p: -p[0])
        self.problems = problems
        st = DiagnosticStatus(name=f'{DIAG_NAME}: input', hardware_id=input_name)
        st.level = bytes([problems[0][0] if problems else OK])
        st.message = '; '.join(text for _, text in problems) if problems else (
            'OK' if self.any_input else 'waiting for deck input')
        values = {
            'input_topic': input_name, 'input_rate_hz': f'{rate:.2f}',
            'received': self.received, 'processed': counters.accepted,
            'dropped_sequence_gaps': self.dropped, 'message_lost': self.lost,
            'rejected_nonfinite': counters.rejected_nonfinite,
            'rejected_stamp': counters.rejected_stamp,
            'rejected_implausible': counters.rejected_implausible, 'gaps': counters.gaps,
            'stamp_steps_back': counters.steps_back,
            'model_stalls': counters.stalls, 'last_rejection': self.last_rejection,
            'latency_p50_ms': f'{p50 * 1e3:.3f}', 'latency_p99_ms': f'{p99 * 1e3:.3f}',
            'latency_max_ms': f'{self.max_latency * 1e3:.3f}',
            'stamp_lag_s': f'{lag:.3f}', 'stamp_lag_growth_s': f'{growth:.3f}',
            'seconds_since_input': f'{silent:.3f}',
            'input_frame_id': self.last_frame or self.frame_id,
            'frame_mismatches': self.frame_mismatches,
            'input_check': 'pending' if input_problem is None else input_problem or 'OK',
            'recording': recording,
            'lever_arm_check': 'no lever arm' if rotation is None else (
                'pending' if rotation[0] is None else rotation[0] or 'OK'),
        }
        st.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        return st


CORNER_TEXT = ('outside the planar model: rocking in both planes at once (about a corner) '
               'since it last stood flat; the risk shown is the worse plane\'s')
FLAT = (c.Mode.REST, c.Mode.SLIDE)


def model_problem(s: ObjectStatus) -> str:
    """What puts an object's state outside its model now ('' when nothing does): lift-off
    (for good), or corner rocking until both planes stand flat again (the state's
    CORNER_ROCKING flag stays, a record that it happened)."""
    if s.flags & c.Flag.LIFTOFF:
        return 'model invalid: lift-off'
    if s.flags & c.Flag.CORNER_ROCKING and not (s.mode in FLAT and s.mode_across in FLAT):
        return CORNER_TEXT
    return ''


def object_status(s: ObjectStatus, level: int) -> DiagnosticStatus:
    """One object's DiagnosticStatus at its annunciated alert ``level``: ERROR when CRITICAL
    or above or outside the model (lift-off), WARN at WARNING, when the solver stalled or
    while it rocks about a corner (both planes, outside the planar model)."""
    st = DiagnosticStatus(name=f'{DIAG_NAME}: {s.name}', hardware_id=s.name)
    stalled = s.mode == c.Mode.STALLED
    lifted = bool(s.flags & c.Flag.LIFTOFF)
    problem = model_problem(s)
    valid = not problem and not stalled
    st.level = bytes([ERROR if lifted or level > 3 else
                      WARN if level == 3 or stalled or problem else OK])
    reason = s.reason
    if level > int(s.risk) and not lifted:
        # the level is the annunciated one, the reason the sample's: say which is which
        reason = (f'{c.Risk(level).name} held, clears after the off-delay (now '
                  f'{c.Risk(int(s.risk)).name}: {s.reason})')
    st.message = problem if lifted else (f'{reason}; {problem}' if problem else reason)
    values = [('mode', s.mode.name), ('risk', int(s.risk)), ('alert_level', level),
              ('model_valid', valid),
              ('corner_rocking', bool(problem) and not lifted),
              ('corner_rocked', bool(s.flags & c.Flag.CORNER_ROCKING)),
              ('energy_ratio', f'{s.energy_ratio:.4f}'), ('theta_norm', f'{s.theta_norm:.4f}'),
              ('net_slide_m', f'{s.net_slide:.4f}'), ('impacts', s.impacts)]
    if s.mode_across is not None:
        values += [('governing_plane', s.plane), ('mode_across', s.mode_across.name),
                   ('theta_norm_across', f'{s.theta_norm_across:.4f}'),
                   ('energy_ratio_across', f'{s.energy_ratio_across:.4f}'),
                   ('net_slide_across_m', f'{s.net_slide_across:.4f}')]
    st.values = [KeyValue(key=k, value=str(v)) for k, v in values]
    return st


def forecast_status(stats: dict, worker, forecaster, settings, t_now: float | None
                    ) -> DiagnosticStatus:
    """The forecast's DiagnosticStatus: ERROR when its process fails; WARN when the last
    forecast is not valid (which bits), when forecasts were skipped because one ran past its
    period, or when none has come for two periods after the window filled; OK otherwise,
    also while the window fills (said so)."""
    st = DiagnosticStatus(name=f'{DIAG_NAME}: forecast', hardware_id='forecast')
    have = forecaster.window.seconds()
    problems = []
    if worker.error:
        problems.append((ERROR, worker.error))
    if stats['made'] and not stats['last_valid']:
        problems.append((WARN, f'last forecast not valid: {stats["last_validity"]}'))
    if stats['skipped_busy']:
        problems.append((WARN, f'{stats["skipped_busy"]} forecast(s) skipped: an update '
                               'took longer than forecast_period'))
    last = stats['last_t']
    update = worker.last_seconds if math.isfinite(worker.last_seconds) else 0.0
    if t_now is not None and last is not None and t_now - last > 2.0 * settings.period + update:
        short = (f': the window holds {have:.0f} of {settings.min_window:.0f} s of '
                 'contiguous input since a gap' if have < settings.min_window else '')
        problems.append((WARN, f'no forecast since {last:.3f} s (two periods){short}'))
    problems.sort(key=lambda p: -p[0])
    level = problems[0][0] if problems else OK
    st.level = bytes([level])
    if problems:
        st.message = '; '.join(text for _, text in problems)
    elif not stats['made']:
        st.message = (f'collecting input: {have:.0f} of {settings.min_window:.0f} s before the '
                      'first forecast')
    else:
        st.message = f'forecast valid at {last:.3f} s'
    st.values = [KeyValue(key=k, value=str(v)) for k, v in (
        ('forecasts', stats['made']), ('skipped_busy', stats['skipped_busy']),
        ('window_s', f'{have:.1f}'), ('horizon_s', settings.horizon),
        ('members', settings.members), ('update_s', f'{worker.last_seconds:.3f}'),
        ('bin_width_s', f'{stats.get("last_bin_width", math.nan):g}'),
        ('threads', worker.threads), ('restarts', getattr(worker, 'restarts', 0)),
        ('last_t', last))]
    return st
