"""The forecast's settings: window, horizon, members, bins, the deck model's order and the
members' step, with their checks."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class ForecastSettings:
    """What a forecast covers and how it is computed (SI units)."""

    window: float = 600.0      # [s] deck input the deck model is fitted to
    min_window: float = 120.0  # [s] no forecast from less (flagged WINDOW_SHORT below window)
    horizon: float = 600.0     # [s] how far ahead
    members: int = 200         # futures drawn
    period: float = 60.0       # [s] a forecast at the first sample of each period of stamps
    # [s] the deck model's coarsest bin width; each forecast takes the coarsest width of
    # dt_min x (1, 2, 5, 10, ...) up to dt that holds the input's motion (window.choose_bins)
    dt: float = 0.25
    dt_min: float = 0.05       # [s] the finest bin width (dt where dt is finer; = dt: fixed)
    max_order: int = 40        # highest autoregression order tried
    step_tau: float = 0.05     # the members' RK4 step (normalized; bench_forecast: as good)
    seed: int = 0
    fan_members: int = 20      # members whose theta/psi is kept for plots
    fan_dt: float = 1.0        # [s] spacing of the kept theta/psi
    # False draws the futures from the stationary law of the fitted model, ignoring the last
    # seconds of input (the baseline that conditioning must beat)
    conditioned: bool = True
    # each member's sea is as strong as the window allows, not exactly as strong as the
    # window's estimate (see level_scales); False uses the plug-in estimate
    level_uncertainty: bool = True

    @property
    def finest(self) -> float:
        """[s] the finest bin width: ``dt_min``, or ``dt`` where that is finer."""
        return min(self.dt_min, self.dt)

    def __post_init__(self) -> None:
        def positive(name: str, high: float) -> None:
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0.0 < v <= high):
                raise ValueError(f'forecast {name} must be in (0, {high:g}] (got {v!r})')
        for name, high in (('window', 86400.0), ('min_window', 86400.0),
                           ('horizon', 86400.0), ('period', 86400.0), ('dt', 10.0),
                           ('dt_min', 10.0),
                           ('step_tau', 0.05), ('fan_dt', 3600.0)):
            positive(name, high)
        ratio = self.dt / self.finest
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ValueError(f'forecast dt ({self.dt:g} s) must be a whole multiple of dt_min '
                             f'({self.dt_min:g} s): the bins of every width are sums of '
                             'dt_min bins')
        if self.min_window > self.window:
            raise ValueError(f'forecast min_window ({self.min_window} s) must be <= window '
                             f'({self.window} s)')
        if not (isinstance(self.members, int) and 1 <= self.members <= 100000):
            raise ValueError(f'forecast members must be an integer in [1, 100000] '
                             f'(got {self.members!r})')
        if not (isinstance(self.max_order, int) and 1 <= self.max_order <= 200):
            raise ValueError(f'forecast max_order must be an integer in [1, 200] '
                             f'(got {self.max_order!r})')
        if self.min_window < 4 * self.max_order * self.dt:
            raise ValueError(f'forecast min_window ({self.min_window} s) must hold at least '
                             f'4 x max_order bins ({4 * self.max_order * self.dt:g} s)')
