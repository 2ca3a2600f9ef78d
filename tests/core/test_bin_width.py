"""The forecast's bin width, chosen per forecast from the input: bins of every width are exact
sums of the finest ones, and the width taken is the coarsest that holds all but
``HOLD_FRACTION`` of the input's variance, among widths the input's rate fills."""

import numpy as np
import pytest

from rocking_monitor.core import forecast
from rocking_monitor.core.forecast import window as win

SETTINGS = forecast.ForecastSettings(window=60.0, min_window=30.0, max_order=4)


def _direct_bins(t, x, origin, dt, window):
    """Bins of width ``dt`` straight from the samples (numpy, not the ring): the complete
    bins of the last ``window`` seconds before the open one, means, within-bin variance
    (mean square about the bin's mean) and counts."""
    k = np.floor((t - origin) / dt).astype(int)
    last = k[-1] - 1  # the newest bin is still open
    first = max(k[0], last - int(round(window / dt)) + 1)
    means, within, counts = [], [], []
    for j in range(first, last + 1):
        xs = x[k == j]
        means.append(xs.mean(axis=0))
        within.append(xs.var(axis=0).sum())
        counts.append(len(xs))
    return np.array(means), np.array(within), origin + (last + 0.5) * dt, np.array(counts)


def _fed(t, x, settings=SETTINGS):
    w = forecast.DeckWindow(settings, x.shape[1])
    w.add(t, x)
    return w


def test_bins_of_every_width_are_the_sample_means_of_their_span():
    rng = np.random.default_rng(3)
    t = 1000.3 + np.cumsum(rng.uniform(0.002, 0.008, 40000))  # about 200 Hz, jittered
    x = rng.normal(size=(t.size, 3)) + np.sin(0.4 * t)[:, None]
    fine = _fed(t, x).fine()
    assert fine.dt == 0.05
    for factor in win.width_factors(SETTINGS):
        got = fine.at(factor, SETTINGS.window)
        means, within, t_last, counts = _direct_bins(t, x, t[0], factor * 0.05,
                                                     SETTINGS.window)
        assert not got.gaps
        assert got.means.shape == means.shape  # the window's 60 s, complete bins only
        np.testing.assert_allclose(got.means, means, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(got.within, within, rtol=1e-7)
        assert got.t_last == pytest.approx(t_last, abs=1e-9)
        np.testing.assert_array_equal(got.count, counts)
        assert got.seconds == pytest.approx(60.0)


def test_width_ladder_runs_from_the_coarsest_to_dt_min():
    assert win.width_factors(SETTINGS) == [5, 2, 1]
    s = forecast.ForecastSettings(dt=1.0, dt_min=0.01, min_window=200.0)
    assert win.width_factors(s) == [100, 50, 20, 10, 5, 2, 1]
    assert win.width_factors(forecast.ForecastSettings(dt=0.25, dt_min=0.25)) == [1]


def test_settings_refuse_a_width_that_is_not_a_multiple_and_take_dt_when_finer():
    with pytest.raises(ValueError, match='whole multiple of dt_min'):
        forecast.ForecastSettings(dt=0.12, dt_min=0.05)
    fine = forecast.ForecastSettings(dt=0.02, min_window=200.0)
    assert fine.finest == 0.02 and win.width_factors(fine) == [1]
    import dataclasses
    assert dataclasses.replace(fine, dt=0.25).finest == 0.05  # dt_min itself is kept


def _within_and_total(t, x, dt):
    """The mean unbiased within-bin variance and the total, from the samples directly."""
    means, within, _, counts = _direct_bins(t, x, t[0], dt, SETTINGS.window)
    unbiased = np.mean(within * counts / (counts - 1.0))
    return unbiased, means.var(axis=0).sum() + unbiased


def _rule(t, x, widths=(0.25, 0.1, 0.05)):
    """The rule from the samples directly: the coarsest width whose bins leave inside them
    at most ``HOLD_FRACTION`` of the variance (or ``HOLD_FLOOR``) more than the finest."""
    finest, _ = _within_and_total(t, x, widths[-1])
    for dt in widths:
        within, total = _within_and_total(t, x, dt)
        if within - finest <= max(win.HOLD_FRACTION * total, win.HOLD_FLOOR ** 2):
            return dt


@pytest.mark.parametrize('freq, amp, noise, expect', [
    (None, 0.0, 0.01, 0.25),  # a slow sea alone: the coarsest bins hold it
    (3.0, 1.0, 0.01, 0.05),   # a strong 3 Hz vibration: 0.1 s bins lose 14 % of it, 0.05 s 4 %
    (1.0, 1.0, 0.01, 0.1),    # a 1 Hz component: 0.25 s bins lose 19 % of it, 0.1 s 3 %
    (3.0, 0.02, 0.01, 0.25),  # a vibration too weak to matter
    (None, 0.0, 0.5, 0.25),   # loud white sensor noise: inside bins of every width alike
])
def test_the_coarsest_width_that_holds_the_motion_is_taken(freq, amp, noise, expect):
    rng = np.random.default_rng(7)
    t = np.arange(0.0, 90.0, 0.002) + 5e-4  # 500 Hz, off the bin edges
    sea = 1.5 * np.sin(2 * np.pi * 0.09 * t) + 0.8 * np.sin(2 * np.pi * 0.13 * t + 1.0)
    fx = sea + (amp * np.sin(2 * np.pi * freq * t) if freq else 0.0)
    fx = fx + noise * rng.normal(size=t.size)
    x = np.column_stack([fx, 0.3 * sea, 0.01 * rng.normal(size=t.size)])
    chosen = win.choose_bins(_fed(t, x).fine(), SETTINGS)
    assert chosen.dt == pytest.approx(expect)
    assert chosen.dt == pytest.approx(_rule(t, x))


def test_an_input_slower_than_the_fine_bins_takes_the_widths_it_fills():
    """At 5 Hz, 0.05 s and 0.1 s bins are mostly empty: gaps of those widths, not of the
    input. The forecast takes 0.25 s bins, the whole window, never a window cut short."""
    t = np.arange(0.0, 90.0, 0.2) + 0.01
    x = np.column_stack([np.sin(2 * np.pi * 0.1 * t) + np.sin(2 * np.pi * 2.2 * t),
                         0 * t, 0 * t])
    chosen = win.choose_bins(_fed(t, x).fine(), SETTINGS)
    assert chosen.dt == pytest.approx(0.25)
    assert not chosen.gaps and chosen.seconds == pytest.approx(60.0)
    flags = forecast.input_validity(chosen.means, chosen.within_by_channel, chosen.gaps, SETTINGS,
                                    chosen.dt)
    assert not flags & (forecast.Validity.INPUT_GAPS | forecast.Validity.WINDOW_SHORT)


def test_a_gap_in_the_input_cuts_every_width_at_the_same_place():
    t = np.arange(0.0, 90.0, 0.01) + 0.003
    t = t[(t < 50.0) | (t > 53.0)]
    x = np.column_stack([np.sin(2 * np.pi * 0.1 * t), 0 * t, 0 * t])
    fine = _fed(t, x).fine()
    for factor in win.width_factors(SETTINGS):
        b = fine.at(factor, SETTINGS.window)
        assert b.gaps
        assert b.seconds == pytest.approx(90.0 - 53.0, abs=2 * factor * 0.05)


def test_sensor_noise_at_a_modest_rate_does_not_read_as_fast_motion():
    """At 100 Hz a 0.25 s bin holds 25 samples and a 0.05 s one 5: their biased variances
    hold white noise as sigma^2 (1 - 1/n), more in the wider bins, which read as motion
    they miss (0.05 s bins were taken for a slow sea). The unbiased ones hold sigma^2 in
    both: the coarsest width is taken."""
    rng = np.random.default_rng(11)
    t = np.arange(0.0, 90.0, 0.01) + 0.003
    sea = 0.3 * np.sin(2 * np.pi / 9.0 * t)
    x = np.column_stack([sea, 0.5 * sea, 0.2 * sea]) + 0.1 * rng.normal(size=(t.size, 3))
    chosen = win.choose_bins(_fed(t, x).fine(), SETTINGS)
    assert chosen.dt == pytest.approx(0.25)
    assert chosen.dt == pytest.approx(_rule(t, x))


def test_a_gap_only_the_finer_bins_see_keeps_the_coarse_width():
    """One empty 0.05 s bin (a 60 ms dropout) inside a 0.25 s bin: the coarse bins have no
    gap, so a finer width that would cut the window there is not taken."""
    t = np.arange(0.0, 90.0, 0.01) + 0.003
    t = t[(t < 70.045) | (t > 70.11)]
    x = np.column_stack([np.sin(2 * np.pi * 0.1 * t) + np.sin(2 * np.pi * 3.0 * t),
                         0 * t, 0 * t])
    fine = _fed(t, x).fine()
    assert fine.at(1, SETTINGS.window).gaps and not fine.at(2, SETTINGS.window).gaps
    chosen = win.choose_bins(fine, SETTINGS)
    # the 3 Hz line wants 0.05 s bins; the finest width without that gap is taken
    assert chosen.dt == pytest.approx(0.1)
    assert not chosen.gaps and chosen.seconds == pytest.approx(60.0)



def _twenty_hz(rough_std, smooth=0.0, seed=5):
    """20 Hz input (0.1 s bins the finest it fills): a slow sea of std about 1.2 m/s^2,
    white rough motion of ``rough_std`` and a smooth 1.5 Hz vibration of amplitude
    ``smooth`` on f_x."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 90.0, 0.05) + 0.0123
    sea = 1.5 * np.sin(2 * np.pi * 0.09 * t) + 0.8 * np.sin(2 * np.pi * 0.13 * t + 1.0)
    fx = sea + rough_std * rng.normal(size=t.size) + smooth * np.sin(2 * np.pi * 1.5 * t)
    x = np.column_stack([fx, 0.3 * sea, 0.3 * sea])
    return win.choose_bins(_fed(t, x).fine(), SETTINGS)


def _flags(chosen):
    return forecast.input_validity(chosen.means, chosen.within_by_channel, chosen.gaps,
                                   SETTINGS, chosen.dt, chosen.count)


@pytest.mark.parametrize('rough_std, flagged', [(0.3, True), (0.16, True), (0.08, False),
                                                (0.0, False)])
def test_rough_motion_the_bins_miss_is_flagged_from_one_percent(rough_std, flagged):
    """White motion inside the bins, which the members lack (at every width alike, so the
    coarsest is taken): 0.3 and 0.16 m/s^2 are 6 % and 1.8 % of the channel's variance
    (flagged), 0.08 m/s^2 is 0.45 %."""
    chosen = _twenty_hz(rough_std)
    n = round(chosen.dt / 0.05)
    rough, total = forecast.validity.rough_share(chosen.means, chosen.within_by_channel,
                                                 chosen.count)
    # (1 - 1/n) of the white variance sits inside n-sample bins; the rule reads it, and
    # not the sea the bins follow
    assert rough[0] == pytest.approx((1 - 1 / n) * rough_std ** 2, rel=0.15, abs=2e-4)
    assert rough[1:] == pytest.approx(0.0, abs=2e-4)
    assert bool(_flags(chosen) & forecast.Validity.HIGH_FREQUENCY) == flagged


def test_smooth_motion_the_bins_follow_is_not_rough():
    """A 1.5 Hz vibration of 1 m/s^2 leaves inside 0.1 s bins (two samples each) more than
    the rough rule's 1 % of the channel's variance, but the bins follow it (6.7 per cycle):
    what is inside them is what their slope leaves there, and the forecast is not flagged."""
    chosen = _twenty_hz(0.0, smooth=1.0)
    assert chosen.dt == pytest.approx(0.1)
    within = chosen.within_by_channel.mean(axis=0)
    assert within[0] > 0.01 * (chosen.means[:, 0].var() + within[0])
    rough, _ = forecast.validity.rough_share(chosen.means, chosen.within_by_channel,
                                             chosen.count)
    assert rough[0] < 0.2 * within[0]
    assert not _flags(chosen) & forecast.Validity.HIGH_FREQUENCY


def test_a_ramp_inside_the_bins_is_not_rough():
    """Samples of a ramp leave x'^2 d^2 (n^2 - 1) / 12 inside each bin of n: exactly what the
    bins' slope accounts for, given their counts; without them (the limit of many samples)
    a little more is taken away."""
    t = np.arange(0.0, 90.0, 0.01) + 0.003
    x = np.column_stack([0.05 * t, 0 * t, 0 * t])
    chosen = win.choose_bins(_fed(t, x).fine(), SETTINGS)
    within = chosen.within_by_channel[:, 0].mean()
    assert within > 0.0
    rough, _ = forecast.validity.rough_share(chosen.means, chosen.within_by_channel,
                                             chosen.count)
    assert abs(rough[0]) <= 1e-9 * within
    unknown, _ = forecast.validity.rough_share(chosen.means, chosen.within_by_channel)
    assert unknown[0] == 0.0


def test_rough_rates_are_not_read():
    """The rate channels (rad/s, after the three force channels) are not what the block
    feels at its crests: a rough rate leaves the forecast unflagged, a rough force does not."""
    rng = np.random.default_rng(2)
    t = np.arange(0.0, 90.0, 0.05) + 0.0123
    sea = np.sin(2 * np.pi * 0.09 * t)
    settings = forecast.ForecastSettings(window=60.0, min_window=30.0, max_order=4)
    rough = 0.3 * rng.normal(size=t.size)
    for column, flagged in ((3, False), (0, True)):
        x = np.column_stack([sea, 0.3 * sea, 0.3 * sea, 0.05 * sea, 0.05 * sea, 0.05 * sea])
        x[:, column] += rough
        chosen = win.choose_bins(_fed(t, x, settings).fine(), settings)
        flags = forecast.input_validity(chosen.means, chosen.within_by_channel, chosen.gaps,
                                        settings, chosen.dt, chosen.count)
        assert bool(flags & forecast.Validity.HIGH_FREQUENCY) == flagged
