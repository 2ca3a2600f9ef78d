"""The deck model: a vector autoregression fitted to a window of bins (order by BIC), the
futures it draws, and the uncertainty of the sea level a finite window leaves."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rocking_monitor.core.kernels import ensemble as e

QUIET_STD = 1e-6  # [m/s^2 or rad/s] a channel below this is held at its mean
UNIT_ROOT_SLACK = 1.01  # a fit this close to the unit circle is a spectral line: pulled in
STABLE_RADIUS = 0.999   # ... to this companion radius


@dataclass(frozen=True)
class DeckModel:
    """A vector autoregression of the deck channels (see :mod:`.kernels.ensemble`)."""

    mean: np.ndarray   # (q,)
    coefs: np.ndarray  # (p, q, q)
    chol: np.ndarray   # (q, q) lower factor of the residual covariance
    order: int
    stable: bool

    @property
    def residual_cov(self) -> np.ndarray:
        return self.chol @ self.chol.T


def _lagged(y: np.ndarray, p: int, first: int) -> tuple[np.ndarray, np.ndarray]:
    """Regressors ``[y_{t-1} .. y_{t-p}]`` and targets ``y_t`` for ``t >= first``."""
    n = y.shape[0]
    z = np.hstack([y[first - 1 - j:n - 1 - j] for j in range(p)])
    return z, y[first:]


def _companion_radius(coefs: np.ndarray) -> float:
    p, q, _ = coefs.shape
    top = np.hstack(list(coefs))
    comp = np.vstack([top, np.eye(q * (p - 1), q * p)]) if p > 1 else top
    return float(np.max(np.abs(np.linalg.eigvals(comp))))


def _lower_factor(cov: np.ndarray) -> np.ndarray:
    scale = max(float(np.trace(cov)) / cov.shape[0], 1e-300)
    for jitter in (0.0, 1e-12, 1e-9, 1e-6):
        try:
            return np.linalg.cholesky(cov + jitter * scale * np.eye(cov.shape[0]))
        except np.linalg.LinAlgError:
            continue
    w, v = np.linalg.eigh(cov)
    return np.linalg.cholesky(v @ np.diag(np.maximum(w, 1e-12 * scale)) @ v.T)


def _log_det(cov: np.ndarray) -> float:
    """``log det cov`` on the eigenvalues floored at round-off of the largest: channels
    that depend on each other (f_y = c f_x, a channel with no innovation of its own) leave
    the covariance singular, and its smallest eigenvalue round-off that would pick the
    order."""
    w = np.linalg.eigvalsh(cov)
    floor = 1e-12 * max(float(w.max()), 1e-300)
    return float(np.sum(np.log(np.maximum(w, floor))))


def _best_order(y: np.ndarray, max_order: int) -> int:
    """The order of least BIC, ``log det(cov_p) + log(m) p q^2 / m`` over a common sample
    (the ``m`` targets from ``max_order`` on), the least among the stable fits if any is.

    All orders from one QR of the highest order's regressors: the lags enter in order, so
    the first ``p q`` columns of ``Q`` span order ``p``'s regressors, and its residual sum
    of squares is the highest order's plus the squares of ``Q^T y``'s rows from ``p q`` on
    (sums of squares, no difference of large numbers: a near-pure tone's residual is
    round-off of its variance). One QR instead of a least-squares fit per order: the same
    orders, a fit of 40 orders on a 20 min window of 0.25 s bins in 0.03 s instead of 0.22."""
    q = y.shape[1]
    z, target = _lagged(y, max_order, max_order)
    qz, rz = np.linalg.qr(z)
    w = qz.T @ target
    resid = target - qz @ w
    m = target.shape[0]
    tail = resid.T @ resid
    scores = np.empty(max_order)
    for p in range(max_order, 0, -1):
        block = w[p * q:(p + 1) * q]
        if p < max_order:
            tail = tail + block.T @ block
        scores[p - 1] = _log_det(tail / m) + math.log(m) * p * q * q / m
    order = None
    for p in np.argsort(scores, kind='stable') + 1:
        b = np.linalg.lstsq(rz[:p * q, :p * q], w[:p * q], rcond=None)[0]
        if _companion_radius(b.T.reshape(q, p, q).transpose(1, 0, 2)) < 1.0:
            return int(p)
        order = order or int(p)
    return order


def fit_deck_model(x: np.ndarray, max_order: int) -> DeckModel:
    """Fit ``x`` (N, q) samples at a constant spacing by least squares, the order by BIC
    (over a common sample so the orders compare, :func:`_best_order`); the best stable
    order is kept if the best is not stable. Quiet channels (std below ``QUIET_STD``) are
    held at their mean."""
    x = np.asarray(x, dtype=float)
    n, q = x.shape
    max_order = int(min(max_order, (n - 1) // 4))
    if max_order < 1:
        raise ValueError(f'the deck model needs at least 5 samples (got {n})')
    mean = x.mean(axis=0)
    active = np.flatnonzero(x.std(axis=0) > QUIET_STD)
    coefs = np.zeros((1, q, q))
    chol = np.zeros((q, q))
    if active.size == 0:
        return DeckModel(mean, coefs, chol, 1, True)
    y = x[:, active] - mean[active]
    qa = active.size
    p = _best_order(y, max_order)
    # the residual covariance of the chosen fit on all of its samples, unbiased
    z, target = _lagged(y, p, p)
    b = np.linalg.lstsq(z, target, rcond=None)[0]
    a = b.T.reshape(qa, p, qa).transpose(1, 0, 2)
    resid = target - z @ b
    cov = resid.T @ resid / max(resid.shape[0] - p * qa, 1)
    radius = _companion_radius(a)
    if 1.0 <= radius < UNIT_ROOT_SLACK:
        # a deck tone (a spectral line) is a unit root, and least squares puts it just
        # outside the circle as often as inside: scaling lag k by rho^(k+1) scales every root
        # by rho, so the tone carries on instead of growing
        rho = STABLE_RADIUS / radius
        a = a * (rho ** np.arange(1, p + 1))[:, None, None]
        radius = _companion_radius(a)
    coefs = np.zeros((p, q, q))
    coefs[np.ix_(range(p), active, active)] = a
    chol[np.ix_(active, active)] = _lower_factor(cov)
    return DeckModel(mean, coefs, chol, p, radius < 1.0)


def draw_futures(model: DeckModel, tail: np.ndarray, steps: int, seeds: np.ndarray,
                 burn: int = 0) -> np.ndarray:
    """Futures (M, steps, q) continuing ``tail`` (>= order, q), one per seed (for checks and
    plots; the ensemble kernel draws them in place)."""
    tail = np.ascontiguousarray(tail[-model.order:], dtype=float)
    return np.stack([e.draw_future(model.mean, model.coefs, model.chol, tail, steps, int(s),
                                   burn) for s in seeds])


def burn_in(model: DeckModel, dt: float) -> int:
    """Samples after which a future no longer remembers its start: ten times the slowest
    decay time of the model (from its companion matrix's largest eigenvalue), at least
    ten orders."""
    radius = _companion_radius(model.coefs)
    decay = -1.0 / math.log(radius) if 0.0 < radius < 1.0 else 0.0
    return int(min(max(10.0 * decay, 10.0 * model.order), 1e5))


def variance_dof(model: DeckModel, x: np.ndarray) -> float:
    """Effective degrees of freedom of the variance estimate of the window ``x`` (N, q) the
    ``model`` was fitted to, the smallest over the channels that move (the least certain).

    Per channel: Bartlett's formula for a window of N, ``N / sum_{|k|<N} (1 - |k|/N)
    rho_k^2``, on the autocorrelation of the model's spectrum, divided by ``var(A^2) /
    mean(A^2)^2`` of the window's squared envelope ``A^2`` (:func:`envelope_square`; 1 for a
    Gaussian). Why the model's autocorrelation: the window's own, squared and summed to N/4
    lags, adds each lag's sampling variance (about ``sum rho^2 / N``, Bartlett's), and so
    halved the degrees of freedom of a narrow-band roll (the truth set's: 62 where
    independent windows' variances spread as 111-138). Why the finite window's weights: a
    model whose memory outlasts the window (a near-spectral line) would otherwise be given
    fewer than the 2 degrees of freedom of one random amplitude. Why the envelope: a
    window's variance is its envelope's mean square, which varies from window to window as
    the envelope does: a hardening roll's less than a Gaussian's (two thirds of it in the
    truth set), a groupy or growing sea's more. The envelope's own correlation in time is
    taken as the Gaussian one. The factor is capped at 5 (a pure tone's envelope does not
    vary; it is flagged as a spectral line). Tested in ``tests/core/test_level_dof.py``."""
    n = x.shape[0]
    y = x - x.mean(axis=0)
    var = y.var(axis=0)
    loud = var > max(float(var.max()) * 1e-3, QUIET_STD ** 2)
    p, q, _ = model.coefs.shape
    cov = model.residual_cov
    # M fine against the narrowest peak a window resolves, and at least 2N so the lags up to
    # N do not wrap
    m = 1 << int(math.ceil(math.log2(min(max(8 * n, 1024), 1 << 17))))
    lags = min(n, m // 2)
    taper = 1.0 - np.arange(1, lags) / n
    # H(w) = (I - sum_k A_k e^{-i w (k+1)})^-1, the bracket the FFT of the lag polynomial;
    # channel c's spectrum is row c of H cov H^*
    poly = np.zeros((m, q, q))
    poly[0] = np.eye(q)
    poly[1:p + 1] = -model.coefs
    h = np.linalg.inv(np.fft.rfft(poly, axis=0))
    best = math.inf
    for ch in np.flatnonzero(loud):
        if cov[ch, ch] <= 0.0:
            continue
        spec = np.real(np.einsum('mi,ij,mj->m', h[:, ch], cov, np.conj(h[:, ch])))
        acov = np.fft.irfft(spec, m)[:lags]
        rho = acov[1:] / acov[0]
        gauss = n / (1.0 + 2.0 * float(np.sum(taper * rho * rho)))
        env = envelope_square(y[:, ch])
        spread = float(env.var() / env.mean() ** 2)
        best = min(best, gauss * min(1.0 / max(spread, 1e-300), 5.0))
    return best


def envelope_square(y: np.ndarray) -> np.ndarray:
    """``|y + i H[y]|^2`` of the mean-free series ``y``: its squared envelope (H the Hilbert
    transform, by FFT), whose mean is twice ``y``'s variance; for a Gaussian series of any
    bandwidth it is exponentially distributed (variance over squared mean 1)."""
    n = y.shape[0]
    spec = np.fft.fft(y)
    gain = np.zeros(n)
    gain[0] = 1.0
    gain[1:(n + 1) // 2] = 2.0
    if n % 2 == 0:
        gain[n // 2] = 1.0
    return np.abs(np.fft.ifft(spec * gain)) ** 2


def level_scales(dof: float, seeds: np.ndarray) -> np.ndarray:
    """Per-member noise multipliers ``sqrt(dof / chi2(dof))``: the sea's variance given its
    estimate from a window with ``dof`` degrees of freedom (scale-invariant prior), so a
    short window widens the spread of the members instead of trusting one estimate."""
    if not math.isfinite(dof):
        return np.ones(seeds.shape[0])
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(
        [int(v) & 0xFFFFFFFF for v in seeds[:4]] + [seeds.shape[0]])))
    return np.sqrt(dof / rng.chisquare(dof, seeds.shape[0]))
