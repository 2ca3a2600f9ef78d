"""The forecast against synthetic truth: calibration on three sea states, and its limits.

Truth: independent deck records of a Gaussian sea state of known spectrum (``seastate``); the
forecast is made from each record's first 600 s (the default window) and compared with what
the monitor does in the next 120 s of the same record. Tolerances are statistical: the pairs
are few, so a score must lie within what chance allows, not on a number.
"""

import dataclasses

import numpy as np
import pytest

from rocking_monitor.analysis import calibration as cal
from rocking_monitor.analysis.seastate import deck_motion
from rocking_monitor.core import forecast
from rocking_monitor.core.monitor import Monitor

PAIRS = {'benign': 8, 'marginal': 40, 'severe': 30}


@pytest.fixture(scope='module')
def runs():
    settings = cal.standard_settings()
    objects = cal.standard_objects()
    return {name: cal.run_calibration(name, cal.standard_sea(hs), objects, settings,
                                    settings.window, PAIRS[name], first_seed=100)
            for name, hs in cal.STANDARD_SEAS.items()}


def _validity(job):
    w = job.window
    return forecast.input_validity(w.means, w.within_by_channel, w.gaps, job.settings, w.dt)


def test_benign_sea_gives_exactly_zero_and_nothing_happens(runs):
    run = runs['benign']
    assert np.all(run.forecast == 0.0)
    assert np.all(run.outcome == 0.0)


@pytest.mark.parametrize('sea', ['marginal', 'severe'])
@pytest.mark.parametrize('event', cal.EVENTS)
def test_forecasts_are_calibrated(runs, sea, event):
    """The count of events is what the forecasts expect (within 3 sigma of the
    Poisson-binomial sum) and no reliability bin is off beyond chance (p > 0.002)."""
    p, o = runs[sea].pooled(event)
    assert p.size >= 20
    z = cal.expected_events_z(p, o)
    assert abs(z) < 3.0, (sea, event, p.sum(), o.sum())
    for b in cal.reliability(p, o):
        assert b.p_value > 0.002, (sea, event, b)


@pytest.mark.parametrize('sea', ['marginal', 'severe'])
def test_forecasts_beat_the_base_rate(runs, sea):
    """Brier skill against the observed frequency (the best constant in hindsight) is
    positive for sliding to the clearance and for WARNING, where the events are common."""
    for event in ('clearance', 'warning'):
        p, o = runs[sea].pooled(event)
        assert 0.0 < o.mean() < 1.0
        assert cal.brier_skill(p, o) > 0.1, (sea, event)


def _forecast_at(hs, members=100, seed=7, horizon=120.0):
    """The forecast after 600 s of a sea of height ``hs`` for the stocky rocker placed on
    the deck at rest now (so it cannot have overturned already); the same phases at every
    height (the record scales with ``hs``) and the same member seeds."""
    settings = cal.standard_settings(members=members, horizon=horizon, period=1e4)
    deck = deck_motion(dataclasses.replace(cal.standard_sea(hs), seed=seed), settings.window,
                       10.0)
    monitor = Monitor(cal.standard_objects()[1:2])
    fc = forecast.Forecaster(monitor, settings)
    f = deck.f
    monitor.process_batch(deck.t, f[:, 0], f[:, 1], f[:, 2], store=False)
    fc.add(deck.t, f[:, 0], f[:, 1], f[:, 2])
    assert fc.due(float(deck.t[-1]))
    job = fc.job()
    placed = Monitor(cal.standard_objects()[1:2])
    placed.process_batch(deck.t[-1:], f[-1:, 0], f[-1:, 1], f[-1:, 2], store=False)
    job.states, job.last = placed.states.copy(), placed.last_rows.copy()
    return placed, forecast.compute_forecast(job)


def test_probability_rises_with_wave_height_to_near_one():
    heights = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0)
    p = []
    for hs in heights:
        monitor, result = _forecast_at(hs)
        o = result.objects[0]
        assert result.valid, (hs, result.reason)
        p.append((o.p_overturn, o.p_warning))
    p = np.array(p)
    assert p[0, 1] == 0.0  # far below the rocking threshold: not even a WARNING
    assert np.all(np.diff(p, axis=0) >= -0.05), p  # never falls beyond member noise
    assert p[-1, 0] >= 0.95 and p[-1, 1] >= 0.97
    assert p[-1, 0] > p[3, 0] + 0.3


def test_interval_narrows_as_one_over_root_members():
    widths, ps = [], []
    for members in (100, 400):
        _, result = _forecast_at(4.5, members=members)
        o = result.objects[0]
        lo, hi = o.p_warning_interval
        widths.append(hi - lo)
        ps.append(o.p_warning)
    assert 0.1 < ps[0] < 0.9, ps
    assert widths[0] / widths[1] == pytest.approx(2.0, rel=0.15)
    assert abs(ps[0] - ps[1]) < 0.12


def _job(f, t, settings=None):
    settings = settings or cal.standard_settings(period=1e4)
    monitor = Monitor(cal.standard_objects()[:1])
    fc = forecast.Forecaster(monitor, settings)
    monitor.process_batch(t, f[:, 0], f[:, 1], f[:, 2], store=False)
    fc.add(t, f[:, 0], f[:, 1], f[:, 2])
    assert fc.due(float(t[-1]))
    return fc.job()


@pytest.mark.parametrize('seed', [1, 2, 3])
def test_a_stationary_sea_gives_a_valid_forecast(seed):
    deck = deck_motion(dataclasses.replace(cal.standard_sea(2.2), seed=seed), 600.0, 10.0)
    result = forecast.compute_forecast(_job(deck.f, deck.t))
    assert result.validity == forecast.Validity.VALID, result.reason


def test_a_growing_storm_a_gap_vibration_and_a_short_window_are_flagged():
    V = forecast.Validity
    deck = deck_motion(cal.standard_sea(2.2), 600.0, 10.0)
    g = np.array([0.0, 0.0, 9.80665])
    ramp = np.linspace(0.4, 1.6, deck.t.size)[:, None]  # the sea's amplitude x4 over 10 min
    storm = g + (deck.f - g) * ramp
    assert _validity(_job(storm, deck.t)) == V.NONSTATIONARY
    # 2 s without input at 400 s: the window restarts after it
    keep = (deck.t < 400.0) | (deck.t > 402.0)
    job = _job(deck.f[keep], deck.t[keep], cal.standard_settings(period=1e4, min_window=150.0))
    assert _validity(job) == V.INPUT_GAPS | V.WINDOW_SHORT
    assert job.window.seconds == pytest.approx(198.0, abs=1.0)
    # a 3 Hz vibration of 1 m/s^2: 0.25 s bins cannot follow it (flagged where they are the
    # only width); from a 40 Hz input the forecast takes 0.05 s bins, which do (from the
    # 10 Hz input, finer bins than 0.25 s are as wide as its sample spacing, some empty)
    def shaken(d):
        return d.f + np.column_stack([np.sin(2 * np.pi * 3.0 * d.t), 0 * d.t, 0 * d.t])
    fixed = cal.standard_settings(period=1e4, dt_min=0.25)
    assert _validity(_job(shaken(deck), deck.t, fixed)) & V.HIGH_FREQUENCY
    assert _job(shaken(deck), deck.t).window.dt == pytest.approx(0.25)
    fast = deck_motion(cal.standard_sea(2.2), 600.0, 40.0)
    adaptive = _job(shaken(fast), fast.t)
    assert adaptive.window.dt == pytest.approx(0.05)
    assert not _validity(adaptive) & V.HIGH_FREQUENCY
    assert _job(fast.f, fast.t).window.dt == pytest.approx(0.25)  # the sea alone: coarsest
    short = _job(deck.f[deck.t <= 300.0], deck.t[deck.t <= 300.0],
                 cal.standard_settings(period=1e4, min_window=200.0))
    assert _validity(short) == V.WINDOW_SHORT


def test_drawn_futures_have_the_window_s_spectrum_and_zero_crossing_period():
    """Futures of a sea state's deck channels (far enough ahead to forget the start) against
    the window they were fitted to: the variance, the zero-upcrossing period and the
    spectral peak of the roll-driven channel, and its correlation with the vertical."""
    deck = deck_motion(dataclasses.replace(cal.standard_sea(2.2), seed=21), 600.0, 10.0)
    job = _job(deck.f, deck.t)
    model = forecast.fit_deck_model(job.bins, 40)
    fut = forecast.draw_futures(model, job.bins, 2400, np.arange(40))[:, 200:]
    y, fy = job.bins[:, 1], fut[:, :, 1]

    def upcrossing_period(x):
        x = x - x.mean()
        return job.window.dt * x.size / max(1, np.count_nonzero((x[:-1] < 0) & (x[1:] >= 0)))

    def peak_period(x):
        spec = np.abs(np.fft.rfft(x - x.mean())) ** 2
        f = np.fft.rfftfreq(x.size, job.window.dt)
        k = np.convolve(spec, np.ones(9) / 9, mode='same')[1:].argmax() + 1
        return 1.0 / f[k]

    assert fy.var() == pytest.approx(y.var(), rel=0.2)
    assert np.mean([upcrossing_period(r) for r in fy]) == pytest.approx(
        upcrossing_period(y), rel=0.08)
    assert np.median([peak_period(r) for r in fy]) == pytest.approx(peak_period(y), rel=0.15)
    r_win = np.corrcoef(job.bins[:, 1], job.bins[:, 2])[0, 1]
    r_fut = np.corrcoef(fy.ravel(), fut[:, :, 2].ravel())[0, 1]
    assert r_fut == pytest.approx(r_win, abs=0.1)
