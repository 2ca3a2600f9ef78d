"""Forecast levels and their alerts: when a forecast may raise one, at which level, and
the text that says why (or why not)."""

from __future__ import annotations

from dataclasses import dataclass

from rocking_monitor.core.forecast.compute import ForecastResult, ObjectForecast
from rocking_monitor.core.forecast.validity import Validity, validity_text

LEVEL_REST, LEVEL_WARNING, LEVEL_CRITICAL, LEVEL_OVERTURNED = 0, 3, 4, 5


@dataclass(frozen=True)
class ForecastAlertSettings:
    """When a forecast raises an alert (probabilities [1])."""

    alert_probability: float = 0.1     # P(overturn) or P(clearance) for WARNING
    critical_probability: float = 0.5  # P(overturn) for CRITICAL

    def __post_init__(self) -> None:
        if not 0.0 < self.alert_probability <= self.critical_probability <= 1.0:
            raise ValueError(f'forecast alert_probability ({self.alert_probability}) and '
                             f'critical_probability ({self.critical_probability}) must '
                             'satisfy 0 < alert_probability <= critical_probability <= 1')


def alertable(result: ForecastResult, o: ObjectForecast) -> bool:
    """Whether object ``o``'s forecast may raise an alert: the forecast is valid and every
    one of the object's members stayed inside the model (none lifted off or stalled). Any
    other is published with its figures and flags, and holds the object at LEVEL_REST: a
    forecast the model cannot make is never an alarm (the demo's first forecast, with
    lift-off in members, said CRITICAL for a block that never overturns)."""
    return result.valid and o.lifted_off == 0 and o.stalled == 0


def no_alert_reason(result: ForecastResult, o: ObjectForecast) -> str:
    """Why :func:`alertable` says no ('' when it says yes)."""
    # the object's own members outside the model are said below, with their count
    why = [] if result.valid else [validity_text(
        result.validity & ~(Validity.STALLED | Validity.LIFTOFF))]
    if o.lifted_off:
        why.append(f'lift-off in {o.lifted_off} of {result.members} members')
    if o.stalled:
        why.append(f'the solver stalled in {o.stalled} of {result.members} members')
    return '; '.join(why)


def forecast_level(o: ObjectForecast, alerts: ForecastAlertSettings,
                   result: ForecastResult | None = None) -> int:
    """The forecast's level for one object (``LEVEL_*``): OVERTURNED when it overturned
    before the forecast's start; REST for a forecast that is not :func:`alertable`."""
    if o.already_overturned:
        return LEVEL_OVERTURNED
    if result is not None and not alertable(result, o):
        return LEVEL_REST
    if o.p_overturn >= alerts.critical_probability:
        return LEVEL_CRITICAL
    if o.p_overturn >= alerts.alert_probability or o.p_clearance >= alerts.alert_probability:
        return LEVEL_WARNING
    return LEVEL_REST


def forecast_reason(o: ObjectForecast, result: ForecastResult,
                    alerts: ForecastAlertSettings) -> str:
    """Why the forecast is at its level, with the figures (and the validity if not valid)."""
    if o.already_overturned:
        return 'forecast: already overturned at the forecast start'
    lo, hi = o.p_overturn_interval
    text = (f'forecast: P(overturn within {result.horizon:g} s) {o.p_overturn:.2f} '
            f'[{lo:.2f}, {hi:.2f}]')
    level = forecast_level(o, alerts, result)
    if level == LEVEL_CRITICAL:
        text += f' >= {alerts.critical_probability:g}'
    elif level == LEVEL_WARNING:
        if o.p_overturn >= alerts.alert_probability:
            text += f' >= {alerts.alert_probability:g}'
        elif o.already_at_clearance:
            text += '; slid as far as its clearance before the forecast start'
        else:
            clo, chi = o.p_clearance_interval
            text += (f'; P(slide reaches clearance) {o.p_clearance:.2f} [{clo:.2f}, '
                     f'{chi:.2f}] >= {alerts.alert_probability:g}')
    if not alertable(result, o):
        text += f' (no alert: {no_alert_reason(result, o)})'
    return text


class ForecastLevels:
    """Each object's forecast level; :meth:`update` says which changed."""

    def __init__(self, n: int, alerts: ForecastAlertSettings | None = None) -> None:
        self.alerts = alerts or ForecastAlertSettings()
        self.levels = [LEVEL_REST] * n
        self._first = True

    def update(self, result: ForecastResult) -> list[tuple[int, int, int]]:
        """``(index, level, previous)`` for each object whose level changed (every object
        at the first forecast)."""
        changes = []
        for i, o in enumerate(result.objects):
            level = forecast_level(o, self.alerts, result)
            if self._first or level != self.levels[i]:
                changes.append((i, level, self.levels[i]))
            self.levels[i] = level
        self._first = False
        return changes
