"""Rerun logging of monitor outputs: time histories per object on the ``deck_time`` timeline.

One ``log_*`` function per visual element; styling logged once as static data; an explicit
``RecordingStream`` is passed in.
"""

from __future__ import annotations

import rerun as rr
import rerun.blueprint as rrb

TIMELINE = 'deck_time'


def blueprint(names: list[str]) -> rrb.Blueprint:
    """Default layout: per object, the normalized rotation, the slide and the risk level."""
    views = []
    for name in names:
        views.append(rrb.Vertical(
            rrb.TimeSeriesView(origin=f'/{name}/theta_norm', name=f'{name}: theta/psi'),
            rrb.TimeSeriesView(origin=f'/{name}/net_slide', name=f'{name}: slide [m]'),
            rrb.TimeSeriesView(origin=f'/{name}/risk', name=f'{name}: mode and risk'),
            name=name))
    views.append(rrb.TimeSeriesView(origin='/deck', name='deck acceleration [m/s^2]'))
    return rrb.Blueprint(rrb.Horizontal(*views), collapse_panels=True)


def log_styles(rec: rr.RecordingStream, names: list[str]) -> None:
    for name in names:
        rec.log(f'{name}/theta_norm', rr.SeriesLines(names='theta/psi'), static=True)
        rec.log(f'{name}/net_slide', rr.SeriesLines(names='net slide [m]'), static=True)
        rec.log(f'{name}/risk', rr.SeriesLines(names=['mode', 'risk']), static=True)
    rec.log('deck', rr.SeriesLines(names=['a_x', 'a_y', 'a_z - g']), static=True)


def log_state(rec: rr.RecordingStream, t: float, name: str, theta_norm: float,
              net_slide: float, mode: int, risk: int) -> None:
    rec.set_time(TIMELINE, duration=t)
    rec.log(f'{name}/theta_norm', rr.Scalars(theta_norm))
    rec.log(f'{name}/net_slide', rr.Scalars(net_slide))
    rec.log(f'{name}/risk', rr.Scalars([float(mode), float(risk)]))


def log_deck(rec: rr.RecordingStream, t: float, a_x: float, a_y: float, a_z: float) -> None:
    rec.set_time(TIMELINE, duration=t)
    rec.log('deck', rr.Scalars([a_x, a_y, a_z]))
