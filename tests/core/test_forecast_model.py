"""The forecast's pieces on known answers: Wilson intervals, the autoregression fit and its
futures, the input window, and members that start from the object's current state."""

import math

import numpy as np
import pytest

from rocking_monitor.core import Block, codes, forecast
from rocking_monitor.core import layout as lay
from rocking_monitor.core.monitor import Monitor, MonitoredObject


def test_wilson_interval_matches_the_closed_form():
    # 5 of 20: the textbook Wilson 95 % interval
    lo, hi = forecast.wilson_interval(5, 20)
    assert (float(lo), float(hi)) == pytest.approx((0.1119, 0.4687), abs=1e-4)
    # none of n: [0, z^2 / (n + z^2)]; all of n mirrored
    z2 = forecast.WILSON_Z ** 2
    lo, hi = forecast.wilson_interval(0, 50)
    assert float(lo) == 0.0 and float(hi) == pytest.approx(z2 / (50 + z2), rel=1e-12)
    lo, hi = forecast.wilson_interval(50, 50)
    assert float(hi) == 1.0 and float(lo) == pytest.approx(50 / (50 + z2), rel=1e-12)


def _simulate_var(coefs, cov, n, seed):
    """An independent simulation of a zero-mean VAR (numpy, not the kernel)."""
    rng = np.random.default_rng(seed)
    p, q, _ = coefs.shape
    noise = rng.multivariate_normal(np.zeros(q), cov, size=n + 200)
    x = np.zeros((n + 200, q))
    for t in range(p, n + 200):
        x[t] = sum(coefs[j] @ x[t - 1 - j] for j in range(p)) + noise[t]
    return x[200:]


KNOWN = np.array([[[1.2, 0.1], [-0.2, 0.6]], [[-0.5, 0.0], [0.1, -0.3]]])
KNOWN_COV = np.array([[1.0, 0.4], [0.4, 0.5]])


def test_fit_recovers_a_known_autoregression():
    x = _simulate_var(KNOWN, KNOWN_COV, 20000, seed=1) + np.array([3.0, -1.0])
    model = forecast.fit_deck_model(x, max_order=8)
    assert model.order == 2  # BIC picks the true order
    assert model.stable
    np.testing.assert_allclose(model.coefs, KNOWN, atol=0.03)
    np.testing.assert_allclose(model.residual_cov, KNOWN_COV, rtol=0.05, atol=0.02)
    np.testing.assert_allclose(model.mean, [3.0, -1.0], atol=0.1)


def _brute_force_order(y, max_order):
    """BIC order by one least-squares fit per order over the common sample (the definition
    the fit's one-QR search must reproduce), the best stable one if any is stable."""
    best = None
    for p in range(1, max_order + 1):
        z = np.hstack([y[max_order - 1 - j:y.shape[0] - 1 - j] for j in range(p)])
        target = y[max_order:]
        b = np.linalg.lstsq(z, target, rcond=None)[0]
        resid = target - z @ b
        w = np.linalg.eigvalsh(resid.T @ resid / target.shape[0])
        logdet = np.sum(np.log(np.maximum(w, 1e-12 * w.max())))
        bic = logdet + math.log(target.shape[0]) * p * y.shape[1] ** 2 / target.shape[0]
        a = b.T.reshape(y.shape[1], p, y.shape[1]).transpose(1, 0, 2)
        top = np.hstack(list(a))
        comp = np.vstack([top, np.eye(y.shape[1] * (p - 1), y.shape[1] * p)]) if p > 1 else top
        stable = np.max(np.abs(np.linalg.eigvals(comp))) < 1.0
        if best is None or (stable, -bic) > best[0]:
            best = ((stable, -bic), p)
    return best[1]


@pytest.mark.parametrize('case', ['var3', 'dependent', 'tone', 'narrow_band'])
def test_order_search_picks_what_a_fit_per_order_picks(case):
    rng = np.random.default_rng(11)
    t = np.arange(3000) * 0.25
    if case == 'var3':
        y = _simulate_var(np.concatenate([KNOWN, 0.1 * KNOWN[:1]]), KNOWN_COV, 3000, seed=5)
    elif case == 'dependent':  # f_y = c f_x: a singular covariance at every order
        x = _simulate_var(KNOWN, KNOWN_COV, 3000, seed=6)[:, :1]
        y = np.column_stack([x, -0.7 * x])
    elif case == 'tone':  # a near-pure line: residuals at round-off of the variance
        y = np.column_stack([np.sin(2 * math.pi * 0.3 * t), np.cos(2 * math.pi * 0.1 * t)])
        y += 1e-7 * rng.normal(size=y.shape)
    else:  # a lightly damped resonance fed by noise, oversampled: BIC's order is high
        y = np.zeros((t.size, 1))
        w, zeta = 2 * math.pi / 11.0 * 0.25, 0.03
        for k in range(2, t.size):
            y[k] = (2 - 2 * zeta * w - w * w) * y[k - 1] - (1 - 2 * zeta * w) * y[k - 2] \
                + rng.normal()
    y = y - y.mean(axis=0)
    for max_order in (1, 6, 30):
        assert forecast.deck_model._best_order(y, max_order) == \
            _brute_force_order(y, max_order), max_order


def test_futures_keep_variance_cross_correlation_and_condition_on_the_past():
    x = _simulate_var(KNOWN, KNOWN_COV, 20000, seed=2)
    model = forecast.fit_deck_model(x[:10000], max_order=8)
    seeds = np.arange(400)
    fut = forecast.draw_futures(model, x[:10000], 300, seeds)
    late = fut[:, 100:].reshape(-1, 2)  # far past the model's memory: the stationary law
    np.testing.assert_allclose(late.var(axis=0), x.var(axis=0), rtol=0.08)
    assert np.corrcoef(late.T)[0, 1] == pytest.approx(np.corrcoef(x.T)[0, 1], abs=0.05)
    # one step ahead the spread is the innovation's, the mean the one-step prediction
    first = fut[:, 0]
    np.testing.assert_allclose(first.std(axis=0), np.sqrt(np.diag(model.residual_cov)),
                               rtol=0.12)
    predicted = sum(model.coefs[j] @ (x[9999 - j] - model.mean) for j in range(2)) + model.mean
    np.testing.assert_allclose(first.mean(axis=0), predicted, atol=0.15)
    assert np.all(first.std(axis=0) < 0.8 * x.std(axis=0))  # sharper than stationary
    # a burn-in forgets the start: the first step then has the stationary spread
    free = forecast.draw_futures(model, x[:10000], 1, seeds, burn=forecast.burn_in(model, 0.25))
    np.testing.assert_allclose(free[:, 0].std(axis=0), x.std(axis=0), rtol=0.12)
    # a member's future depends on its seed alone
    np.testing.assert_array_equal(forecast.draw_futures(model, x[:10000], 300, seeds[7:8])[0],
                                  fut[7])


def test_quiet_channels_are_held_at_their_mean():
    x = _simulate_var(KNOWN, KNOWN_COV, 4000, seed=3)
    x3 = np.column_stack([x, np.full(4000, -0.25)])
    model = forecast.fit_deck_model(x3, max_order=6)
    fut = forecast.draw_futures(model, x3, 50, np.arange(5))
    np.testing.assert_array_equal(fut[:, :, 2], -0.25)
    assert model.order == 2


def _window(dt=0.25, window=60.0):
    settings = forecast.ForecastSettings(window=window, min_window=window / 2, dt=dt,
                                         max_order=4)
    return forecast.DeckWindow(settings, 3)


def test_window_bins_are_the_same_sample_by_sample_and_in_one_batch():
    rng = np.random.default_rng(4)
    t = np.cumsum(rng.uniform(0.005, 0.015, 9000))
    xs = rng.normal(size=(t.size, 3))
    one, batch = _window(), _window()
    for j in range(t.size):
        one.add(t[j:j + 1], xs[j:j + 1])
    batch.add(t, xs)
    b1, w1, g1 = one.recent()
    b2, w2, g2 = batch.recent()
    np.testing.assert_array_equal(b1, b2)
    np.testing.assert_array_equal(w1, w2)
    assert not g1 and not g2
    assert b1.shape[0] == 240  # the window's 60 s of 0.25 s bins
    # the last bin is the mean of its samples; bins start at the first sample
    last = math.floor((t[-1] - t[0]) / 0.25) - 1
    inside = np.floor((t - t[0]) / 0.25) == last
    np.testing.assert_allclose(b1[-1], xs[inside].mean(axis=0), rtol=1e-12)
    assert batch.last_bin_time == pytest.approx(t[0] + (last + 0.5) * 0.25)


def test_a_gap_cuts_the_window_and_is_reported():
    w = _window()
    t = np.arange(0.0, 80.0, 0.01)
    t = t[(t < 40.0) | (t > 42.0)]
    w.add(t, np.ones((t.size, 3)))
    bins, _, gaps = w.recent()
    assert gaps
    assert bins.shape[0] == pytest.approx((80.0 - 42.0) / 0.25, abs=2)
    assert np.all(bins == 1.0)


def _quiet_monitor(seconds=130.0, rate=20.0):
    block = Block(0.5, 2.0, mu_s=0.8, mu_k=0.7)
    monitor = Monitor([MonitoredObject('box', block)])
    t = np.arange(0.0, seconds, 1.0 / rate)
    rng = np.random.default_rng(5)
    noise = 1e-3 * rng.normal(size=(t.size, 2))  # a quiet deck
    fz = 9.80665 + 1e-3 * rng.normal(size=t.size)
    settings = forecast.ForecastSettings(window=120.0, min_window=120.0, horizon=30.0, members=40,
                                  period=1000.0, max_order=10)
    fc = forecast.Forecaster(monitor, settings)
    monitor.process_batch(t, noise[:, 0], noise[:, 1], fz, store=False)
    fc.add(t, noise[:, 0], noise[:, 1], fz)
    assert fc.due(float(t[-1]))
    return monitor, fc, block


@pytest.mark.parametrize('energy_ratio, overturns', [(1.05, True), (0.95, False)])
def test_members_start_from_the_current_state(energy_ratio, overturns):
    """On a quiet deck a block rocking outward from theta = psi/2 overturns exactly when its
    energy ratio exceeds 1 (no impact before it would): every member agrees."""
    monitor, fc, block = _quiet_monitor()
    psi, R, g = block.psi, block.R, 9.80665
    theta = 0.5 * psi
    # eta = (2/3 R w^2 / g + cos(psi - theta) - cos psi) / (1 - cos psi)
    w2 = (energy_ratio * (1 - math.cos(psi)) - math.cos(psi - theta) + math.cos(psi)) * (
        1.5 * g / R)
    st = monitor.states[0]
    st[lay.S_MODE], st[lay.S_THETA], st[lay.S_OMEGA] = codes.ROCK, theta, math.sqrt(w2)
    st[lay.S_SIGMA] = 1.0
    result = forecast.compute_forecast(fc.job())
    o = result.objects[0]
    assert o.p_overturn == (1.0 if overturns else 0.0)
    assert o.p_warning == 1.0  # the start is already at WARNING by energy or angle
    if overturns:
        assert 0.0 < o.time_to_overturn_mean < 5.0
        assert o.theta_norm_max_median == pytest.approx(1.0, abs=1e-6)
    else:
        assert o.theta_norm_max_p95 < 1.0
    assert result.validity == forecast.Validity.VALID, result.reason


def test_a_block_at_rest_on_a_quiet_deck_never_moves():
    monitor, fc, _ = _quiet_monitor()
    result = forecast.compute_forecast(fc.job())
    o = result.objects[0]
    assert (o.p_overturn, o.p_clearance, o.p_warning) == (0.0, 0.0, 0.0)
    assert o.theta_norm_max_p95 == 0.0 and o.slide_max_p95 == 0.0
    assert o.p_overturn_interval[0] == 0.0
    assert monitor.status[0, lay.STATUS_MODE] == codes.REST


def test_the_outcome_does_not_depend_on_the_thread_count():
    import numba
    monitor, fc, block = _quiet_monitor()
    st = monitor.states[0]
    st[lay.S_MODE], st[lay.S_THETA], st[lay.S_OMEGA] = codes.ROCK, 0.1 * block.psi, 0.3
    st[lay.S_SIGMA] = 1.0
    job = fc.job()
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = forecast.compute_forecast(job)
    finally:
        numba.set_num_threads(before)
    many = forecast.compute_forecast(job)
    np.testing.assert_array_equal(one.outcomes, many.outcomes)
    np.testing.assert_array_equal(one.fan, many.fan)


def test_settings_refuse_what_cannot_work():
    with pytest.raises(ValueError, match='members'):
        forecast.ForecastSettings(members=0)
    with pytest.raises(ValueError, match='min_window'):
        forecast.ForecastSettings(window=100.0, min_window=200.0)
    with pytest.raises(ValueError, match='step_tau'):
        forecast.ForecastSettings(step_tau=0.5)
    with pytest.raises(ValueError, match='max_order bins'):
        forecast.ForecastSettings(window=10.0, min_window=5.0, max_order=40)


def test_a_deck_tone_gives_a_stable_model_whose_futures_carry_the_tone_on():
    """A sinusoid with little noise is a unit root: the fit is pulled just inside the unit
    circle (not flagged), and the futures keep the tone's amplitude and phase."""
    rng = np.random.default_rng(6)
    t = np.arange(2000) * 0.05
    tone = 7.0 * np.sin(2 * np.pi * 3.0 * t)
    x = np.column_stack([tone + 0.05 * rng.normal(size=t.size), 0.05 * rng.normal(size=t.size)])
    model = forecast.fit_deck_model(x, max_order=10)
    assert model.stable
    fut = forecast.draw_futures(model, x, 200, np.arange(20))
    ahead = 7.0 * np.sin(2 * np.pi * 3.0 * (t[-1] + 0.05 * np.arange(1, 201)))
    err = np.abs(fut[:, :, 0] - ahead).max()
    assert err < 0.1 * 7.0


@pytest.mark.parametrize('factor', [-2.0, 1.0])
def test_dependent_channels_after_a_pause_and_a_rate_jump_still_fit(factor):
    """f_y = c f_x makes every order's residual covariance singular, so the sign of its
    determinant is round-off; with c = -2 no order used to pass and the update raised
    `TypeError: cannot unpack non-iterable NoneType` (seen after a pause and a jump from
    100 Hz to 1 kHz, which only moved where the round-off fell)."""
    s = forecast.ForecastSettings()
    w = forecast.DeckWindow(s, 3)
    rng = np.random.default_rng(0)

    def feed(t):
        fx = np.sin(2 * np.pi * 0.1 * t) + rng.normal(0, 0.1, t.size)
        w.add(t, np.column_stack([fx, factor * fx, np.zeros_like(t)]))

    feed(1000.0 + np.arange(0, 200, 0.01))   # 100 Hz
    feed(1205.0 + np.arange(0, 150, 0.001))  # a 5 s pause, then 1 kHz
    bins, _, _ = w.recent()
    model = forecast.fit_deck_model(bins, s.max_order)
    assert 1 <= model.order <= s.max_order
    assert np.all(np.isfinite(model.coefs)) and np.all(np.isfinite(model.chol))


def test_members_run_in_chunks_for_a_progress_bar_give_the_same_outcome():
    """With a progress callback the members run in chunks (so a long forecast can show
    its progress): outcomes and fan bit for bit those of one call; the fractions rise to 1."""
    monitor, fc, block = _quiet_monitor()
    st = monitor.states[0]
    st[lay.S_MODE], st[lay.S_THETA], st[lay.S_OMEGA] = codes.ROCK, 0.1 * block.psi, 0.3
    st[lay.S_SIGMA] = 1.0
    job = fc.job()
    whole = forecast.compute_forecast(job)
    told = []
    chunked = forecast.compute_forecast(job, told.append)
    np.testing.assert_array_equal(whole.outcomes, chunked.outcomes)
    np.testing.assert_array_equal(whole.fan, chunked.fan)
    assert len(told) > 2 and told == sorted(told) and told[-1] == 1.0


def _sea_forecasts(t0, seed=3, seconds=60.0, rate=20.0, period=10.0):
    """Forecasts of a rocking-prone block on an irregular deck starting at stamp ``t0``."""
    block = Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)
    monitor = Monitor([MonitoredObject('slender', block)])
    rng = np.random.default_rng(seed)
    t = t0 + np.arange(0.0, seconds, 1.0 / rate)
    x = np.cumsum(rng.normal(size=t.size)) * 0.05
    fx = 2.0 * np.sin(2 * np.pi * 0.12 * (t - t0)) + x - x.mean()
    fy = np.zeros_like(t)
    fz = 9.80665 + 0.3 * np.sin(2 * np.pi * 0.1 * (t - t0))
    settings = forecast.ForecastSettings(window=30.0, min_window=30.0, horizon=20.0,
                                         members=16, period=period, max_order=10)
    fc = forecast.Forecaster(monitor, settings)
    out = []
    for i in range(t.size):
        monitor.process_batch(t[i:i + 1], fx[i:i + 1], fy[i:i + 1], fz[i:i + 1], store=False)
        fc.add_sample(float(t[i]), float(fx[i]), float(fy[i]), float(fz[i]))
        if fc.due(float(t[i])):
            out.append(forecast.compute_forecast(fc.job()))
    return out


def test_forecast_instants_and_members_follow_the_input_not_its_absolute_stamps():
    """The same deck input stamped from another whole second (the demo run again) gives
    forecasts at the same instants of it, with the same members: the instants count from
    the first accepted sample and the bins start there (both followed absolute stamps, so
    two demo runs gave different alerts)."""
    t_a, t_b = 1_800_000_000.0, 1_800_000_123.0  # whole seconds of one binade, as the demo
    a = _sea_forecasts(t_a)
    b = _sea_forecasts(t_b)
    assert len(a) == len(b) == 3  # at 30, 40 and 50 s of input
    for fa, fb in zip(a, b):
        assert fa.t0 - t_a == fb.t0 - t_b
        np.testing.assert_array_equal(fa.outcomes, fb.outcomes)
    first = a[0].t0 - t_a
    assert first == pytest.approx(30.0, abs=0.06)


def test_every_forecast_draws_its_own_members():
    """Forecasts at the same instant of different inputs (the same --at in two bags, the
    same period of two runs) draw different members: seeds from the forecast's own input
    (they came from the period index, shared by every such forecast, so their errors were
    correlated); the same input draws the same ones (a replay)."""
    w1 = np.random.default_rng(1).normal(size=(100, 3))
    w2 = w1.copy()
    w2[50, 0] += 1e-9
    s1, s1_again, s2 = (forecast.member_seeds(0, w, 32) for w in (w1, w1.copy(), w2))
    np.testing.assert_array_equal(s1, s1_again)
    assert not np.any(s1 == s2)
    assert not np.array_equal(forecast.member_seeds(1, w1, 32), s1)


def _result_with(validity, p_overturn, already=False, lifted_off=0, stalled=0):
    o = forecast.ObjectForecast(
        name='x', p_overturn=p_overturn, p_overturn_interval=(0.0, 1.0), p_clearance=0.0,
        p_clearance_interval=(0.0, 0.1), p_warning=1.0, p_warning_interval=(0.9, 1.0),
        theta_norm_max_median=0.5, theta_norm_max_p95=1.0, slide_max_median=0.0,
        slide_max_p95=0.0, time_to_overturn_mean=5.0, overturned=int(16 * p_overturn),
        stalled=stalled, lifted_off=lifted_off, already_overturned=already)
    return forecast.ForecastResult(t0=1.0, horizon=30.0, members=16, window_used=10.0,
                                   validity=int(validity), order=3, objects=[o],
                                   outcomes=np.zeros((16, 1, 1)), fan=np.zeros((0, 1, 1)))


@pytest.mark.parametrize('validity,lifted_off,stalled', [
    (forecast.Validity.WINDOW_SHORT, 0, 0), (forecast.Validity.HIGH_FREQUENCY, 0, 0),
    (forecast.Validity.LIFTOFF, 3, 0), (forecast.Validity.STALLED, 0, 1)])
def test_a_forecast_outside_its_model_never_raises_an_alert(validity, lifted_off, stalled):
    """P(overturn) 0.77 from a forecast that is not valid, or whose members lifted off or
    stalled, is published with its figures and flags, and raises nothing (the demo said
    CRITICAL); another object's lift-off does not silence this one."""
    alerts = forecast.ForecastAlertSettings()
    valid = _result_with(forecast.Validity.VALID, 0.77)
    assert forecast.forecast_level(valid.objects[0], alerts, valid) == forecast.LEVEL_CRITICAL
    elsewhere = _result_with(forecast.Validity.LIFTOFF, 0.77)  # in another object's members
    assert forecast.forecast_level(elsewhere.objects[0], alerts, elsewhere) == \
        forecast.LEVEL_CRITICAL
    flagged = _result_with(validity, 0.77, lifted_off=lifted_off, stalled=stalled)
    assert forecast.forecast_level(flagged.objects[0], alerts, flagged) == forecast.LEVEL_REST
    levels = forecast.ForecastLevels(1, alerts)
    assert levels.update(flagged) == [(0, forecast.LEVEL_REST, forecast.LEVEL_REST)]
    assert 'no alert' in forecast.forecast_reason(flagged.objects[0], flagged, alerts)


def test_an_object_already_overturned_is_reported_as_such():
    alerts = forecast.ForecastAlertSettings()
    r = _result_with(forecast.Validity.VALID, 1.0, already=True)
    assert forecast.forecast_level(r.objects[0], alerts, r) == forecast.LEVEL_OVERTURNED
    assert 'already overturned' in forecast.forecast_reason(r.objects[0], r, alerts)
    monitor, fc, block = _quiet_monitor()
    monitor.states[0][lay.S_MODE] = codes.OVERTURNED
    result = forecast.compute_forecast(fc.job())
    assert result.objects[0].already_overturned


@pytest.mark.parametrize('slid, at_clearance', [(0.55, True), (0.45, False)])
def test_an_object_already_at_its_clearance_is_reported_as_such(slid, at_clearance):
    """A block that slid as far as its clearance (0.5 m) before the forecast: every member
    has the event, and the forecast says it happened, not 'P(slide reaches clearance) 1.00'
    (a probe found P(clearance) 1.000 at every forecast for a slide of the past)."""
    alerts = forecast.ForecastAlertSettings()
    monitor, fc, block = _quiet_monitor()
    monitor.states[0][lay.S_U] = monitor.states[0][lay.S_U0] - slid  # either direction
    job = fc.job()
    job.objects[0, lay.OBJ_CLEARANCE] = 0.5  # [m]
    result = forecast.compute_forecast(job)
    o = result.objects[0]
    assert o.already_at_clearance == at_clearance
    assert o.p_clearance == (1.0 if at_clearance else 0.0)
    reason = forecast.forecast_reason(o, result, alerts)
    assert ('slid as far as its clearance before the forecast start' in reason) == at_clearance
    assert ('P(slide reaches clearance)' in reason) is False


def test_a_tone_is_flagged_as_a_line_spectrum_and_a_sea_is_not():
    """A deck that is one spectral line (a test tone with 7 % of its power as noise, as
    the demo's deck) is not a sea the deck model continues: LINE_SPECTRUM, not valid, no
    alert. Irregular seas, narrow swells included, are not flagged."""
    from rocking_monitor.analysis.seastate import SeaState, deck_motion
    t = np.arange(0.0, 600.0, 0.25)
    rng = np.random.default_rng(1)
    tone = np.column_stack([np.sin(2 * np.pi * 0.137 * t) + 0.2 * rng.normal(size=t.size),
                            1e-4 * rng.normal(size=t.size), 0.5 * np.sin(2 * np.pi * 0.137 * t)])
    assert forecast.line_share(tone[:, [0, 2]]).min() > 0.9
    settings = _quiet_monitor()[1].job().settings
    flags = forecast.input_validity(tone, np.zeros_like(tone), False, settings, 0.25)
    assert flags & forecast.Validity.LINE_SPECTRUM
    for sea in (SeaState(hs=3.0, tp=9.0, random_amplitudes=True, seed=4),
                SeaState(hs=2.0, tp=16.0, gamma=20.0, heading=math.pi / 2, components=1024,
                         random_amplitudes=True, seed=2)):
        d = deck_motion(sea, 600.0, 4.0)
        x = np.column_stack([d.f[:, 0], d.f[:, 1], d.f[:, 2] - 9.80665])
        assert forecast.line_share(x).max() < 0.6
        assert not forecast.input_validity(x, np.zeros_like(x), False, settings,
                                           0.25) & forecast.Validity.LINE_SPECTRUM
