"""The degrees of freedom of the sea level a window leaves (deck_model.variance_dof): how
much a window's variance varies from window to window, judged against a closed form (a
Gaussian AR(2) narrow-band process, Bartlett's formula on its exact autocorrelation) and
against the spread of the variances of independent windows of non-Gaussian processes (a
hardening one, compressed through tanh, and a groupy one, its level modulated)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rocking_monitor.core.forecast.deck_model import (
    envelope_square,
    fit_deck_model,
    variance_dof,
)

pytestmark = pytest.mark.timeout(120)

RADIUS, PERIOD, N, WINDOWS = 0.99, 40.0, 4800, 160  # poles, [samples], samples, windows


def _narrow_band(rng: np.random.Generator) -> np.ndarray:
    """(N, WINDOWS) independent windows of a Gaussian AR(2) with poles RADIUS e^{+-i th}."""
    th = 2.0 * math.pi / PERIOD
    a1, a2 = 2.0 * RADIUS * math.cos(th), -RADIUS * RADIUS
    burn = 3000
    noise = rng.standard_normal((N + burn, WINDOWS))
    x1 = np.zeros(WINDOWS)
    x2 = np.zeros(WINDOWS)
    out = np.empty((N, WINDOWS))
    for t in range(N + burn):
        x = a1 * x1 + a2 * x2 + noise[t]
        x2, x1 = x1, x
        if t >= burn:
            out[t - burn] = x
    return out / out.std()


def _bartlett_dof() -> float:
    """``N / sum_k rho_k^2`` on the AR(2)'s exact autocorrelation
    ``rho_k = r^k (cos k th + c sin k th)``, ``c = (1 - r^2) / (1 + r^2) cot th``."""
    th = 2.0 * math.pi / PERIOD
    k = np.arange(20000)
    c = (1.0 - RADIUS ** 2) / (1.0 + RADIUS ** 2) / math.tan(th)
    rho = RADIUS ** k * (np.cos(k * th) + c * np.sin(k * th))
    return N / (1.0 + 2.0 * float(np.sum(rho[1:] ** 2)))


def _estimates(y: np.ndarray) -> np.ndarray:
    return np.array([variance_dof(fit_deck_model(y[:, j:j + 1], 8), y[:, j:j + 1])
                     for j in range(y.shape[1])])


def _spread_dof(y: np.ndarray) -> float:
    """The degrees of freedom the windows' variances show: ``2 / var(log s^2)``."""
    return 2.0 / float(np.var(np.log(y.var(axis=0))))


@pytest.fixture(scope='module')
def windows() -> np.ndarray:
    return _narrow_band(np.random.default_rng(1))


def test_gaussian_narrow_band_matches_bartlett_on_the_exact_autocorrelation(windows):
    truth = _bartlett_dof()
    est = _estimates(windows)
    assert abs(est.mean() / truth - 1.0) < 0.15, (est.mean(), truth)
    # the window's own autocorrelations summed to N/4 lags carry each lag's sampling noise
    # and give far fewer (what the forecast took before)
    y = windows[:, 0] - windows[:, 0].mean()
    acov = np.correlate(y, y, 'full')[N - 1:N - 1 + N // 4] / N
    raw = N / (1.0 + 2.0 * float(np.sum((acov[1:] / acov[0]) ** 2)))
    assert raw < 0.8 * truth


@pytest.mark.parametrize('name', ['hardening', 'groupy'])
def test_non_gaussian_follows_the_spread_of_independent_windows(windows, name):
    rng = np.random.default_rng(2)
    if name == 'hardening':  # kurtosis about 2.1: its variance varies less than a Gaussian's
        y = 2.0 * np.tanh(windows / 2.0)
    else:  # a level that wanders over a third of the window: kurtosis about 4
        phase = rng.random(WINDOWS)
        y = windows * np.exp(0.5 * np.sin(2.0 * math.pi * (np.arange(N)[:, None] / 1500.0
                                                           + phase)))
    spread = _spread_dof(y)  # +-11 % (160 windows)
    est = _estimates(y).mean()
    gaussian = _bartlett_dof()
    assert abs(est / spread - 1.0) < 0.3, (est, spread)
    # and the Gaussian value would be far off
    assert abs(gaussian / spread - 1.0) > 0.35, (gaussian, spread)


def test_envelope_of_a_gaussian_is_exponential(windows):
    env = envelope_square(windows[:, 0] - windows[:, 0].mean())
    # (to the Nyquist bin, which has no quadrature partner)
    assert env.mean() == pytest.approx(2.0 * windows[:, 0].var(), rel=1e-6)
    ratio = np.array([envelope_square(w - w.mean()).var() / envelope_square(w - w.mean())
                      .mean() ** 2 for w in windows.T[:40]])
    assert abs(ratio.mean() - 1.0) < 0.1
    # a pure tone's envelope is constant
    t = np.arange(N)
    assert envelope_square(np.cos(2.0 * math.pi * t / 40.0)).std() < 1e-9


def test_quiet_channels_are_left_out_and_white_noise_has_n():
    rng = np.random.default_rng(3)
    x = np.column_stack([rng.standard_normal(N), np.zeros(N)])
    model = fit_deck_model(x, 4)
    assert variance_dof(model, x) == pytest.approx(N, rel=0.1)
