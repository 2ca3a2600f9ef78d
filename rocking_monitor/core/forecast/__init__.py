"""Ensemble forecast of overturning and sliding from the recent deck motion.

The parts, in the order a forecast uses them: ``settings``, ``window`` (the input's bins),
``validity`` (does the input fit the deck model), ``deck_model`` (the autoregression and its
futures), ``compute`` (a job to a result: the members and the probabilities), ``forecaster``
(beside a monitor: when a forecast is due, its job) and ``alerts`` (levels and reasons).
The names below are the package's public ones.

How a forecast is made (the choices and their reasons are in ``docs/model.md``):

1. The accepted deck samples are averaged into bins of ``dt`` [s] (the deck's wave-frequency
   motion; a bin mean is a boxcar anti-alias filter): channels ``f_x``, ``f_y`` [m/s^2] in
   deck axes, ``a_z`` without gravity [m/s^2], and the deck's ``w_x``, ``w_y``, ``w_z`` when the
   monitor uses the deck's rotation.
2. A vector autoregression of order chosen by BIC is fitted by least squares to the last
   ``window`` seconds of bins (:func:`fit_deck_model`). Run forward from the last bins with
   noise drawn from its residual covariance, it gives futures drawn from the Gaussian law of
   the future given the past: the cross-correlations between channels are kept, and short
   horizons are sharper than the stationary statistics.
3. Every object is run from its current state (mode, angle, rates, slide, pivot) through
   each of ``members`` futures (:func:`rocking_monitor.core.kernels.ensemble.run_ensemble`,
   members in parallel on numba's threads).
4. Probabilities at the sea level the window shows (the members' fit on their levels) with
   Monte Carlo 95 % intervals, and sea intervals that hold the level's uncertainty.

Everything is decided by the sample stamps (bins, forecast instants, seeds), so a replay of a
recording reproduces the live forecasts bit for bit.
"""

from rocking_monitor.core.forecast.alerts import (
    LEVEL_CRITICAL,
    LEVEL_OVERTURNED,
    LEVEL_REST,
    LEVEL_WARNING,
    ForecastAlertSettings,
    ForecastLevels,
    alertable,
    forecast_level,
    forecast_reason,
    no_alert_reason,
)
from rocking_monitor.core.forecast.compute import (
    WILSON_Z,
    ForecastJob,
    ForecastResult,
    ObjectForecast,
    compute_forecast,
    forecast_params,
    member_seeds,
    sea_interval,
    wilson_interval,
)
from rocking_monitor.core.forecast.deck_model import (
    DeckModel,
    burn_in,
    draw_futures,
    fit_deck_model,
)
from rocking_monitor.core.forecast.forecaster import Forecaster
from rocking_monitor.core.forecast.settings import ForecastSettings
from rocking_monitor.core.forecast.validity import (
    Validity,
    input_validity,
    line_share,
    validity_text,
)
from rocking_monitor.core.forecast.window import DeckWindow

__all__ = ['alertable', 'burn_in', 'compute_forecast', 'DeckModel', 'DeckWindow',
           'draw_futures', 'fit_deck_model', 'forecast_level', 'forecast_params',
           'forecast_reason', 'ForecastAlertSettings', 'Forecaster', 'ForecastJob',
           'ForecastLevels', 'ForecastResult', 'ForecastSettings', 'input_validity',
           'LEVEL_CRITICAL', 'LEVEL_OVERTURNED', 'LEVEL_REST', 'LEVEL_WARNING', 'line_share',
           'member_seeds', 'no_alert_reason', 'ObjectForecast', 'sea_interval', 'Validity',
           'validity_text',
           'wilson_interval', 'WILSON_Z']
