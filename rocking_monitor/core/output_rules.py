"""What the node publishes after each accepted sample, ROS-free: the rules the live node and
the replay tool share, so a replay of a recording reproduces the node's outputs exactly.

* **States** of object ``i`` (0-based, in the order of ``objects``) go out at the ``n``-th
  accepted sample (counted from 1 since the start) when ``(n + i) % publish_every == 0``:
  every ``publish_every``-th sample per object, the objects staggered, so the node
  publishes about ``n_objects / publish_every`` states at each sample instead of a burst of
  all of them at every ``publish_every``-th. The all-object array goes out at every
  accepted sample.
* **Alerts** go out when an object's *annunciated* level changes (and at its first sample):
  the instantaneous level filtered with a deadband and on/off delays
  (:mod:`rocking_monitor.core.kernels.alarm`), never delaying CRITICAL or OVERTURNED.
* An alert carries the measures of the sample, the reason, and the clearance (an infinite
  clearance is sent as 1e300, which every consumer can parse as a number).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels import alarm
from rocking_monitor.core.monitor import (
    MonitoredObject,
    Risk,
    alert_figures,
    object_row,
    reason_text,
)

CLEARANCE_CAP = 1e300  # [m] what an infinite clearance is sent as


MAX_DEADBAND = 0.9  # [1] the largest alert_deadband (the node's parameter range reads it)


@dataclass(frozen=True)
class AlertSettings:
    """How instantaneous levels become annunciated ones (see ``kernels.alarm``)."""

    deadband: float = 0.1   # [1] relative lowering of every threshold for clearing
    on_delay: float = 0.0   # [s] a rise (below CRITICAL) must hold this long
    off_delay: float = 5.0  # [s] a fall must hold this long

    def __post_init__(self) -> None:
        if not (math.isfinite(self.deadband) and 0.0 <= self.deadband <= MAX_DEADBAND):
            raise ValueError(f'alert_deadband must be in [0, {MAX_DEADBAND}] (got '
                             f'{self.deadband!r})')
        for name in ('on_delay', 'off_delay'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'alert_{name} must be >= 0 s (got {value!r})')


@dataclass(frozen=True)
class LevelChange:
    """An annunciated level change of object ``index`` at accepted sample ``sample`` (the
    position in the rows given to :meth:`OutputRules.take`)."""

    sample: int
    index: int
    level: int
    previous: int


@dataclass(frozen=True)
class Outputs:
    """The rules' verdict on a block of accepted samples: ``publish`` (m, n) marks the
    per-object states that go out; ``levels`` (m, n) the annunciated levels; ``changes``
    the alerts to send, in sample order. For a single sample the arrays are the rules' own,
    overwritten by the next call."""

    publish: np.ndarray
    levels: np.ndarray
    changes: list[LevelChange]


def _clearing_row(obj: MonitoredObject, deadband: float) -> np.ndarray:
    row = object_row(obj)
    for col in (lay.OBJ_WARN_ETA, lay.OBJ_CRIT_ETA, lay.OBJ_WARN_TN, lay.OBJ_CRIT_TN,
                lay.OBJ_CLEARANCE):
        row[col] *= 1.0 - deadband
    return row


class OutputRules:
    """The output rules over a stream of accepted samples (see the module docstring)."""

    def __init__(self, objects: Sequence[MonitoredObject], publish_every: int = 1,
                 alerts: AlertSettings | None = None) -> None:
        self.accepted = 0
        self._state = np.full((len(objects), lay.ALARM_COLS), math.nan)
        self._state[:, lay.ALARM_LEVEL] = -1.0
        self._one_levels = np.empty((1, len(objects)), dtype=np.int8)
        self._one_changes = np.empty((len(objects), 4), dtype=np.int64)
        self._offsets = np.arange(len(objects))
        self.configure(objects, publish_every, alerts or AlertSettings())

    def configure(self, objects: Sequence[MonitoredObject], publish_every: int,
                  alerts: AlertSettings) -> None:
        """New thresholds, decimation or alert settings, from the next sample on."""
        if int(publish_every) < 1:
            raise ValueError(f'publish_every must be >= 1 (got {publish_every!r})')
        self.objects = list(objects)
        self.publish_every = int(publish_every)
        self.alerts = alerts
        self._clear = np.array([_clearing_row(o, alerts.deadband) for o in self.objects])

    @property
    def levels(self) -> np.ndarray:
        """Each object's annunciated level now (-1 before its first sample)."""
        return self._state[:, lay.ALARM_LEVEL].astype(np.int64)

    def take(self, rows: np.ndarray) -> Outputs:
        """Apply the rules to the output rows (m, n, STATUS_COLS) of ``m`` accepted samples."""
        m, n = rows.shape[0], rows.shape[1]
        if m == 1:  # the live node's case, kept free of array allocations
            levels, found = self._one_levels, self._one_changes
        else:
            levels = np.empty((m, n), dtype=np.int8)
            found = np.empty((m * n, 4), dtype=np.int64)
        count = alarm.annunciate(rows, self._clear, self.alerts.on_delay,
                                 self.alerts.off_delay, self._state, levels, found)
        counted = self.accepted + 1 + np.arange(m)
        publish = (counted[:, None] + self._offsets[None, :]) % self.publish_every == 0
        self.accepted += m
        changes = [LevelChange(*row) for row in found[:count].tolist()] if count else []
        return Outputs(publish, levels, changes)


def alert_fields(obj: MonitoredObject, row: np.ndarray, level: int, previous: int) -> dict:
    """The fields of a ``RiskAlert`` (after header and object name) for ``obj`` at its output
    row ``row``, annunciated at ``level`` after ``previous``."""
    reason = reason_text(obj, row)
    raw = int(row[lay.STATUS_RISK])
    if level > raw:
        reason = f'{Risk(level).name} held (now {reason}; clears after the off-delay)'
    elif level < raw:
        reason = f'{reason} (rising: {Risk(level).name} until the on-delay passes)'
    return {'level': int(level), 'previous_level': int(previous),
            'changed': int(previous) != int(level), 'reason': reason, **alert_figures(row),
            'clearance': min(obj.clearance, CLEARANCE_CAP)}
