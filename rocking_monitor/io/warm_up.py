"""Compile (or load from the numba cache) every kernel the node's deck callback can call, so
the first real sample is processed at full speed: the model's streaming step, the alarm
rules, the state encoders, the deck decoders and the forecast's binning (which, missed here,
compiled inside the first callback and lost a cold start's first 0.8 s of input); and, for
``make setup``, the forecast's ensemble, which runs in its own process.

The node calls :func:`warm_up` before it subscribes; ``make setup`` runs this module with
the default configuration (``python -m rocking_monitor.io.warm_up``) so that a first start
loads from the cache instead of compiling. The forecast's ensemble runs in its own process
and is warmed there when it starts (with the node), off the deck callback's path.
"""

from __future__ import annotations

import numpy as np

from rocking_monitor.core.forecast import Forecaster, ForecastSettings
from rocking_monitor.core.monitor import Monitor
from rocking_monitor.io import cdr
from rocking_monitor.io.replay import new_rules


def warm_up(monitor: Monitor, node_cfg: dict, forecast: ForecastSettings | None) -> None:
    """Run each kernel of the deck callback once on a copy of ``monitor`` (its objects and
    settings; the monitor itself is not touched)."""
    probe = Monitor(monitor.objects, monitor.settings)
    g = probe.settings.g if probe.settings.gravity_included else 0.0
    probe.process(0.0, 0.0, 0.0, g)
    probe.process(0.01, 0.0, 0.0, g)
    new_rules(probe, node_cfg).take(probe.status[None])
    encoder = cdr.StateMessages('warm', ['up'])
    encoder.array(probe.status[:1], 0, 0)
    encoder.each(probe.status[:1], 0, 0)
    imu = np.frombuffer(cdr.encode_imu(0, 0, 'warm', (0.0, 0.0, g)), dtype=np.uint8)
    # one compiled decoder serves both input types (the type is an argument)
    cdr.decode_deck(imu, np.zeros(1, dtype=np.int64), np.array([imu.size]), cdr.IMU,
                    np.zeros((1, cdr.DECK_COLS)))
    if forecast is not None:
        forecaster = Forecaster(probe, forecast)
        forecaster.add_sample(0.0, 0.0, 0.0, g)
        forecaster.add_sample(0.01, 0.0, 0.0, g)


def warm_forecast(monitor: Monitor) -> None:
    """Compile the forecast's own kernels (the deck model's ensemble) once, on a tiny job:
    they run in the forecast process, and on a cold cache its first update compiled for
    longer than the demo's forecast period (the later ones were skipped)."""
    from rocking_monitor.core.forecast import compute_forecast
    settings = ForecastSettings(window=10.0, min_window=10.0, horizon=2.0, members=2,
                                period=5.0, max_order=2)
    probe = Monitor(monitor.objects, monitor.settings)
    forecaster = Forecaster(probe, settings)
    g = probe.settings.g if probe.settings.gravity_included else 0.0
    t = np.arange(0.0, 12.0, 0.05)
    f_x = 0.1 * np.sin(t)
    probe.process_batch(t, f_x, 0.0 * t, g + 0.0 * t, store=False)
    forecaster.add(t, f_x, 0.0 * t, g + 0.0 * t)
    forecaster.due(float(t[-1]))
    compute_forecast(forecaster.job())


def main() -> int:
    """Warm the cache for the default configuration (``make setup``): the deck callback's
    kernels and the forecast's."""
    from rocking_monitor.io import params as table
    node_cfg, objects, settings = table.monitor_config({'forecast_enabled': True})
    monitor = Monitor(objects, settings)
    warm_up(monitor, node_cfg, table.forecast_settings(node_cfg)[0])
    warm_forecast(monitor)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
