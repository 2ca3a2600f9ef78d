"""Ensemble forecast of overturning and sliding from the recent deck motion.

How a forecast is made (the choices and their reasons are in ``docs/model.md``):

1. The accepted deck samples are averaged into bins of ``dt`` [s] (the deck's wave-frequency
   motion; a bin mean is a boxcar anti-alias filter): channels ``f_x``, ``f_y`` [m/s^2] in
   deck axes, ``a_z`` without gravity [m/s^2], and the deck's ``w_x``, ``w_y`` when the
   monitor uses the deck's rotation.
2. A vector autoregression of order chosen by BIC is fitted by least squares to the last
   ``window`` seconds of bins (:func:`fit_deck_model`). Run forward from the last bins with
   noise drawn from its residual covariance, it gives futures drawn from the Gaussian law of
   the future given the past: the cross-correlations between channels are kept, and short
   horizons are sharper than the stationary statistics.
3. Every object is run from its current state (mode, angle, rates, slide, pivot) through
   each of ``members`` futures (:func:`rocking_monitor.core.kernels.ensemble.run_ensemble`,
   members in parallel on numba's threads).
4. Probabilities are member fractions with Wilson 95 % intervals.

Everything is decided by the sample stamps (bins, forecast instants, seeds), so a replay of a
recording reproduces the live forecasts bit for bit.
"""

from __future__ import annotations

import bisect
import hashlib
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import IntFlag

import numpy as np

from rocking_monitor.core import codes as c
from rocking_monitor.core.kernels import ensemble as e
from rocking_monitor.core.kernels import monitor_kernel as k
from rocking_monitor.core.monitor import Monitor

WILSON_Z = 1.959963984540054  # two-sided 95 %
NONSTATIONARY_RATIO = 2.5  # variance of one half of the window over the other's
HIGH_FREQUENCY_FRACTION = 0.2  # within-bin variance over the total that the bins miss
HIGH_FREQUENCY_FLOOR = 0.1  # [m/s^2] within-bin std below this cannot matter (0.01 g)
QUIET_STD = 1e-6  # [m/s^2 or rad/s] a channel below this is held at its mean
UNIT_ROOT_SLACK = 1.01  # a fit this close to the unit circle is a spectral line: pulled in
STABLE_RADIUS = 0.999   # ... to this companion radius


class Validity(IntFlag):
    """Why a forecast may not mean what it says (``RiskForecast.validity``)."""

    VALID = 0
    WINDOW_SHORT = 1     #: fewer than ``window`` seconds of contiguous input
    INPUT_GAPS = 2       #: a gap in the input inside the window (the stretch after it used)
    NONSTATIONARY = 4    #: the two halves of the window differ in variance by > 2.5 times
    UNSTABLE_FIT = 8     #: no stable autoregression fits the window
    HIGH_FREQUENCY = 16  #: > 20 % of the input's variance (and > 0.1 m/s^2) is faster than
    #: the bins resolve
    STALLED = 32         #: the solver stalled in some members (counted as not overturned)
    LIFTOFF = 64         #: the deck threw an object off its base in some members (outside
    #: the model; counted as WARNING and above, not as overturned)
    LINE_SPECTRUM = 128  #: a moving channel's variance sits in one spectral line (a test
    #: tone, machinery vibration): a deterministic motion, not a sea the model continues


VALIDITY_TEXT = {
    Validity.WINDOW_SHORT: 'window not yet full',
    Validity.INPUT_GAPS: 'input gaps in the window',
    Validity.NONSTATIONARY: 'non-stationary input (the window halves differ in variance)',
    Validity.UNSTABLE_FIT: 'no stable deck model fits the window',
    Validity.HIGH_FREQUENCY: 'input has strong motion faster than the forecast resolves',
    Validity.STALLED: 'the solver stalled in some members',
    Validity.LIFTOFF: 'lift-off in some members (outside the model)',
    Validity.LINE_SPECTRUM: 'the input is a spectral line (a tone, not a sea the deck model '
                            'can continue)',
}


def validity_text(flags: int) -> str:
    """The validity bits in words, joined by '; ' ('' when valid)."""
    return '; '.join(text for bit, text in VALIDITY_TEXT.items() if flags & bit)


@dataclass(frozen=True)
class ForecastSettings:
    """What a forecast covers and how it is computed (SI units)."""

    window: float = 600.0      # [s] deck input the deck model is fitted to
    min_window: float = 120.0  # [s] no forecast from less (flagged WINDOW_SHORT below window)
    horizon: float = 600.0     # [s] how far ahead
    members: int = 200         # futures drawn
    period: float = 60.0       # [s] a forecast at the first sample of each period of stamps
    dt: float = 0.25           # [s] bin width of the deck model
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

    def __post_init__(self) -> None:
        def positive(name: str, high: float) -> None:
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0.0 < v <= high):
                raise ValueError(f'forecast {name} must be in (0, {high:g}] (got {v!r})')
        for name, high in (('window', 86400.0), ('min_window', 86400.0),
                           ('horizon', 86400.0), ('period', 86400.0), ('dt', 10.0),
                           ('step_tau', 0.05), ('fan_dt', 3600.0)):
            positive(name, high)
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


# -- the deck model ------------------------------------------------------------------------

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


def fit_deck_model(x: np.ndarray, max_order: int) -> DeckModel:
    """Fit ``x`` (N, q) samples at a constant spacing by least squares, the order by BIC
    (over a common sample so the orders compare); the highest stable order is kept if the
    best is not stable. Quiet channels (std below ``QUIET_STD``) are held at their mean."""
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
    best = None
    for p in range(1, max_order + 1):
        z, target = _lagged(y, p, max_order)
        b, *_ = np.linalg.lstsq(z, target, rcond=None)
        resid = target - z @ b
        cov = resid.T @ resid / resid.shape[0]
        sign, logdet = np.linalg.slogdet(cov)
        if sign <= 0:
            # channels that depend on each other (f_y = c f_x, a channel with no innovation
            # of its own) leave the covariance singular and slogdet's sign to round-off:
            # compare such fits on the eigenvalues floored at round-off of the largest
            w = np.linalg.eigvalsh(cov)
            floor = 1e-12 * max(float(w.max()), 1e-300)
            logdet = float(np.sum(np.log(np.maximum(w, floor))))
        bic = logdet + math.log(resid.shape[0]) * p * qa * qa / resid.shape[0]
        a = b.T.reshape(qa, p, qa).transpose(1, 0, 2)  # a[k] multiplies y_{t-1-k}
        stable = _companion_radius(a) < 1.0
        key = (stable, -bic)
        if best is None or key > best[0]:
            best = (key, p, a, resid)
    _, p, a, resid = best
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


def variance_dof(x: np.ndarray) -> float:
    """Effective degrees of freedom of the variance estimate of ``x`` (N, q): Bartlett's
    ``N / (1 + 2 sum_k rho_k^2)`` for each channel (lags up to N/4), the smallest over the
    channels that move (the least certain one)."""
    n = x.shape[0]
    y = x - x.mean(axis=0)
    var = y.var(axis=0)
    loud = var > max(float(var.max()) * 1e-3, QUIET_STD ** 2)
    best = math.inf
    size = 1 << int(math.ceil(math.log2(2 * n)))
    for ch in np.flatnonzero(loud):
        spec = np.fft.rfft(y[:, ch], size)
        acov = np.fft.irfft(spec * np.conj(spec), size)[:n // 4] / n
        rho = acov[1:] / acov[0]
        best = min(best, n / (1.0 + 2.0 * float(np.sum(rho * rho))))
    return best


def level_scales(dof: float, seeds: np.ndarray) -> np.ndarray:
    """Per-member noise multipliers ``sqrt(dof / chi2(dof))``: the sea's variance given its
    estimate from a window with ``dof`` degrees of freedom (scale-invariant prior), so a
    short window widens the spread of the members instead of trusting one estimate."""
    if not math.isfinite(dof):
        return np.ones(seeds.shape[0])
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(
        [int(v) & 0xFFFFFFFF for v in seeds[:4]] + [seeds.shape[0]])))
    return np.sqrt(dof / rng.chisquare(dof, seeds.shape[0]))


def wilson_interval(successes: np.ndarray | int, n: int,
                    z: float = WILSON_Z) -> tuple[np.ndarray, np.ndarray]:
    """Wilson score interval ``(low, high)`` of a binomial proportion ``successes / n``."""
    p = np.asarray(successes, dtype=float) / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * np.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / denom
    # exactly 0 (1) when no (every) member has the event, not a round-off away from it
    low = np.where(p <= 0.0, 0.0, np.clip(centre - half, 0.0, 1.0))
    high = np.where(p >= 1.0, 1.0, np.clip(centre + half, 0.0, 1.0))
    return low, high


# -- the input window ----------------------------------------------------------------------

class DeckWindow:
    """Bin means of the accepted deck samples over the last ``window`` seconds (a ring)."""

    def __init__(self, settings: ForecastSettings, channels: int) -> None:
        self.dt = settings.dt
        self.channels = channels
        rows = int(math.ceil(settings.window / settings.dt)) + 2
        self._acc = np.zeros(2 * channels + 2)
        self._bins = np.full((rows, channels + 1), math.nan)
        self._index = np.full(rows, -1, dtype=np.int64)
        self._head = np.zeros(1, dtype=np.int64)
        self._wanted = int(round(settings.window / settings.dt))
        self.origin: float | None = None  # [s] the first sample's stamp: bins start there

    def add(self, ts: np.ndarray, xs: np.ndarray) -> None:
        """Samples ``ts`` (m,) [s] and their channels ``xs`` (m, q)."""
        if self.origin is None:
            if ts.shape[0] == 0:
                return
            self.origin = float(ts[0])
        e.bin_samples(ts, xs, self.dt, self.origin, self._acc, self._bins, self._index,
                      self._head)

    def recent(self) -> tuple[np.ndarray, np.ndarray, bool]:
        """``(bins, within_var, gaps)``: the closed bins since the last gap (oldest first,
        at most ``window`` seconds), the within-bin variance summed over channels, and
        whether a gap cut the window short."""
        closed = int(self._head[0])
        rows = self._bins.shape[0]
        take = min(closed, self._wanted, rows)
        order = [(closed - take + j) % rows for j in range(take)]
        bins = self._bins[order]
        bad = np.flatnonzero(np.isnan(bins[:, 0]))
        gaps = bad.size > 0
        if gaps:
            bins = bins[bad[-1] + 1:]
        return bins[:, :self.channels].copy(), bins[:, self.channels].copy(), gaps

    @property
    def last_bin_time(self) -> float:
        """Centre [s] of the newest closed bin."""
        closed = int(self._head[0])
        row = (closed - 1) % self._bins.shape[0]
        return (self.origin or 0.0) + (float(self._index[row]) + 0.5) * self.dt


# -- a forecast's input and result ---------------------------------------------------------

@dataclass
class ForecastJob:
    """Everything a forecast needs, copied at its instant (picklable: it can be computed in
    another process)."""

    t0: float                 # [s] the deck sample the forecast starts from
    slot: int                 # which period of stamps (seeds the members)
    settings: ForecastSettings
    bins: np.ndarray          # (N, q) deck channels, oldest first
    within_var: np.ndarray    # (N,)
    t_last_bin: float         # [s] centre of the newest bin
    gaps: bool
    rotation: int             # monitor_kernel.ROTATION_*
    names: list[str]
    states: np.ndarray
    params: np.ndarray
    objects: np.ndarray
    last: np.ndarray
    stamp: tuple[int, int] = (0, 0)  # the t0 sample's header stamp (sec, nanosec)


@dataclass(frozen=True)
class ObjectForecast:
    """One object's forecast (probabilities [1] with Wilson 95 % intervals)."""

    name: str
    p_overturn: float
    p_overturn_interval: tuple[float, float]
    p_clearance: float
    p_clearance_interval: tuple[float, float]
    p_warning: float
    p_warning_interval: tuple[float, float]
    theta_norm_max_median: float
    theta_norm_max_p95: float
    slide_max_median: float  # [m]
    slide_max_p95: float     # [m]
    time_to_overturn_mean: float  # [s] after t0 among members that overturn; NaN if none
    overturned: int               # members that overturned
    stalled: int                  # members the solver froze
    lifted_off: int               # members thrown off the base (outside the model)
    already_overturned: bool = False  # overturned before the forecast's start


@dataclass
class ForecastResult:
    """A forecast at ``t0`` for every object."""

    t0: float
    horizon: float
    members: int
    window_used: float        # [s] of input the deck model was fitted to
    validity: int             # Validity bits
    order: int                # the deck model's autoregression order
    objects: list[ObjectForecast]
    outcomes: np.ndarray = field(repr=False)  # (M, n, RES_COLS)
    fan: np.ndarray = field(repr=False)       # (F, n, L) theta/psi every fan_dt
    fan_dt: float = 1.0
    stamp: tuple[int, int] = (0, 0)  # the t0 sample's header stamp (sec, nanosec)

    @property
    def valid(self) -> bool:
        return self.validity & ~(Validity.STALLED | Validity.LIFTOFF) == 0

    @property
    def reason(self) -> str:
        return validity_text(self.validity)


def member_seeds(seed: int, window: np.ndarray, members: int) -> np.ndarray:
    """Per-member seeds (uint32 values) from the settings' seed and the forecast's own
    input, the deck ``window`` (bins) it is fitted to: every forecast draws its own futures
    (drawn per period index, every forecast in the same slot of any run shared its members
    and level draws, and so its errors), while the same input gives the same members (a
    replay, or the demo run again). The objects of one forecast share each member's future:
    they stand on the same deck in the same sea."""
    digest = hashlib.sha256(np.ascontiguousarray(window, dtype=float).tobytes()).digest()
    words = [int.from_bytes(digest[i:i + 4], 'little') for i in range(0, 16, 4)]
    return np.random.SeedSequence([int(seed) & 0xFFFFFFFF, *words]
                                  ).generate_state(members).astype(np.int64)


def forecast_params(params: np.ndarray, step_tau: float) -> np.ndarray:
    """The objects' parameters with the fixed RK4 step no finer than ``step_tau``."""
    out = params.copy()
    rk4 = out[:, c.P_METHOD] == c.METHOD_RK4
    out[rk4, c.P_STEP] = np.maximum(out[rk4, c.P_STEP], step_tau / out[rk4, c.P_P])
    return out


def _input_validity(job: ForecastJob) -> int:
    s = job.settings
    flags = Validity.VALID
    if job.bins.shape[0] * s.dt < s.window - 2.0 * s.dt:
        flags |= Validity.WINDOW_SHORT
    if job.gaps:
        flags |= Validity.INPUT_GAPS
    var = job.bins.var(axis=0)
    half = job.bins.shape[0] // 2
    v1, v2 = job.bins[:half].var(axis=0), job.bins[half:].var(axis=0)
    loud = var > max(float(var.max()) * 1e-3, QUIET_STD ** 2)
    ratio = np.maximum(v1[loud], v2[loud]) / np.maximum(np.minimum(v1[loud], v2[loud]), 1e-300)
    if ratio.size and float(ratio.max()) > NONSTATIONARY_RATIO:
        flags |= Validity.NONSTATIONARY
    within = float(job.within_var.mean())
    if within > max(HIGH_FREQUENCY_FRACTION * float(var.sum()), HIGH_FREQUENCY_FLOOR ** 2):
        flags |= Validity.HIGH_FREQUENCY
    if np.any(loud) and line_share(job.bins[:, loud]).max() >= LINE_SHARE:
        flags |= Validity.LINE_SPECTRUM
    return int(flags)


LINE_SHARE = 0.8  # a channel with this share of its variance in one line is a tone
LINE_HALF_WIDTH = 2  # [periodogram bins] either side of the peak: a Hann window's main lobe


def line_share(x: np.ndarray) -> np.ndarray:
    """Per channel of ``x`` (N, q), the share of its variance within ``LINE_HALF_WIDTH``
    periodogram bins of its highest peak (Hann window, mean removed): 1 for a pure tone,
    0.92 for a tone with 7 % of its power as white noise, 0.85 at 15 % (below the line from
    about 20 %, where the deck model has an innovation to learn); at most 0.55 for the project's
    JONSWAP seas (Hs 1-6 m, Tp 6-14 s, gamma 1-7, every heading) and 0.43 for narrow swells
    (gamma 10-20, Tp 12-20 s), 600 s windows of 0.25 s bins (docs/model.md)."""
    x = x - x.mean(axis=0)
    power = np.abs(np.fft.rfft(x * np.hanning(x.shape[0])[:, None], axis=0)) ** 2
    power[0] = 0.0
    total = power.sum(axis=0)
    peak = np.argmax(power, axis=0)
    out = np.zeros(x.shape[1])
    for j in range(x.shape[1]):
        lo, hi = max(0, peak[j] - LINE_HALF_WIDTH), peak[j] + LINE_HALF_WIDTH + 1
        out[j] = power[lo:hi, j].sum() / total[j] if total[j] > 0.0 else 0.0
    return out


MEMBER_CHUNKS = 20  # with a progress callback: the members in this many calls (same bits)


def compute_forecast(job: ForecastJob,
                     on_progress: Callable[[float], None] | None = None) -> ForecastResult:
    """Fit the deck model to the job's window, draw the members and run every object.
    ``on_progress(fraction)`` is told of the members done (each member depends on its own
    seed alone, so running them in chunks gives the same result)."""
    s = job.settings
    model = fit_deck_model(job.bins, s.max_order)
    validity = _input_validity(job)
    if not model.stable:
        validity |= Validity.UNSTABLE_FIT
    tail = np.ascontiguousarray(job.bins[-model.order:])
    burn = 0 if s.conditioned else burn_in(model, s.dt)
    t_first = job.t_last_bin + s.dt
    steps = int(math.ceil((job.t0 + s.horizon - t_first) / s.dt)) + 1
    n = job.states.shape[0]
    seeds = member_seeds(s.seed, job.bins, s.members)
    scales = (level_scales(variance_dof(job.bins), seeds) if s.level_uncertainty
              else np.ones(s.members))
    out = np.zeros((s.members, n, e.RES_COLS))
    fan_every = max(1, int(round(s.fan_dt / s.dt)))
    fan = np.full((min(s.fan_members, s.members), n, steps // fan_every + 1), math.nan)
    params = forecast_params(job.params, s.step_tau)
    chunk = s.members if on_progress is None else max(1, -(-s.members // MEMBER_CHUNKS))
    for a in range(0, s.members, chunk):
        b = min(a + chunk, s.members)
        e.run_ensemble(model.mean, model.coefs, model.chol, tail, t_first, s.dt, steps, burn,
                       seeds[a:b], scales[a:b], job.states, params, job.objects, job.last,
                       job.t0, s.horizon, job.rotation, out[a:b], fan[min(a, fan.shape[0]):],
                       fan_every)
        if on_progress is not None:
            on_progress(b / s.members)
    objects = [_summary(name, out[:, i], job.states[i, c.S_MODE] == c.OVERTURNED)
               for i, name in enumerate(job.names)]
    if any(o.stalled for o in objects):
        validity |= Validity.STALLED
    if any(o.lifted_off for o in objects):
        validity |= Validity.LIFTOFF
    return ForecastResult(t0=job.t0, horizon=s.horizon, members=s.members,
                          window_used=job.bins.shape[0] * s.dt, validity=int(validity),
                          order=model.order, objects=objects, outcomes=out, fan=fan,
                          fan_dt=fan_every * s.dt, stamp=job.stamp)


def _summary(name: str, res: np.ndarray, already_overturned: bool = False
             ) -> ObjectForecast:
    n = res.shape[0]

    def prob(col: int) -> tuple[float, tuple[float, float]]:
        hits = int(np.count_nonzero(res[:, col] > 0.5))
        lo, hi = wilson_interval(hits, n)
        return hits / n, (float(lo), float(hi))

    p_ov, i_ov = prob(e.RES_OVERTURNED)
    p_cl, i_cl = prob(e.RES_CLEARANCE)
    p_w, i_w = prob(e.RES_WARNING)
    over = res[:, e.RES_OVERTURNED] > 0.5
    tn, sl = res[:, e.RES_MAX_THETA_NORM], res[:, e.RES_MAX_SLIDE]
    return ObjectForecast(
        name=name, p_overturn=p_ov, p_overturn_interval=i_ov, p_clearance=p_cl,
        p_clearance_interval=i_cl, p_warning=p_w, p_warning_interval=i_w,
        theta_norm_max_median=float(np.median(tn)),
        theta_norm_max_p95=float(np.quantile(tn, 0.95)),
        slide_max_median=float(np.median(sl)), slide_max_p95=float(np.quantile(sl, 0.95)),
        time_to_overturn_mean=float(res[over, e.RES_T_OVERTURN].mean()) if over.any()
        else math.nan,
        overturned=int(over.sum()), stalled=int(np.count_nonzero(res[:, e.RES_STALLED])),
        lifted_off=int(np.count_nonzero(res[:, e.RES_LIFTOFF])),
        already_overturned=bool(already_overturned))


# -- the forecaster beside a monitor -------------------------------------------------------

class Forecaster:
    """Collects a monitor's accepted samples and says when a forecast is due.

    Feed it every accepted sample (:meth:`add`, in the monitor's units: specific force when
    ``gravity_included``); at each sample ask :meth:`due` and, when it says so, take a
    :meth:`job` before the next sample changes the monitor. The instants are the first
    accepted sample of each ``period`` counted from the first accepted sample, once
    ``min_window`` of input is there.
    """

    def __init__(self, monitor: Monitor, settings: ForecastSettings | None = None,
                 at: list[float] | None = None) -> None:
        self.monitor = monitor
        # explicit instants [s] instead of one per period: the first accepted sample at or
        # after each (offline forecasts at chosen times)
        self._at = None if at is None else sorted(float(x) for x in at)
        self.settings = settings or ForecastSettings()
        ms = monitor.settings
        self.rotation = k.ROTATION_OFF if ms.deck_rotation == 'off' else (
            k.ROTATION_RATE if ms.deck_rotation == 'gyro' else k.ROTATION_ACCEL)
        self.channels = 3 if self.rotation == k.ROTATION_OFF else 5
        self._g = ms.g if ms.gravity_included else 0.0
        self.window = DeckWindow(self.settings, self.channels)
        self._slot: int | None = None
        self._one = np.zeros((1, self.channels))
        self._t = np.zeros(1)

    def add(self, t: np.ndarray, f_x: np.ndarray, f_y: np.ndarray, f_z: np.ndarray,
            w_x: np.ndarray | None = None, w_y: np.ndarray | None = None) -> None:
        """Accepted samples (arrays of one length) in stamp order."""
        cols = [f_x, f_y, np.asarray(f_z) - self._g]
        if self.channels == 5:
            cols += [w_x, w_y]
        xs = np.ascontiguousarray(np.column_stack(cols), dtype=float)
        self.window.add(np.ascontiguousarray(t, dtype=float), xs)

    def add_sample(self, t: float, f_x: float, f_y: float, f_z: float, w_x: float = 0.0,
                   w_y: float = 0.0) -> None:
        """One accepted sample, without allocation (the live node's path)."""
        one = self._one
        one[0, 0], one[0, 1], one[0, 2] = f_x, f_y, f_z - self._g
        if self.channels == 5:
            one[0, 3], one[0, 4] = w_x, w_y
        self._t[0] = t
        self.window.add(self._t, one)

    def due(self, t: float) -> bool:
        """Whether a forecast starts at the accepted sample stamped ``t`` [s] (call after
        :meth:`add` of that sample and its monitor step)."""
        slot = self._slot_of(t)
        if slot == self._slot:
            return False
        self._slot = slot
        if slot < 0 and self._at is not None:  # before the first instant asked for
            return False
        bins, _, _ = self.window.recent()
        return bins.shape[0] * self.settings.dt >= self.settings.min_window

    def next_candidate(self, t: np.ndarray) -> int:
        """Index of the first stamp in ``t`` [s] in another period than the last forecast
        instant's (where :meth:`due` may say yes), or -1."""
        if self._slot is None:
            return 0 if t.size else -1
        if self._at is None:
            slots = np.floor(self._since_first(t, float(t[0])) / self.settings.period)
        else:
            slots = np.searchsorted(np.asarray(self._at), t, side='right') - 1.0
        hits = np.flatnonzero(slots != self._slot)
        return int(hits[0]) if hits.size else -1

    def _slot_of(self, t: float) -> int:
        """The period of stamps ``t`` falls in (or the index of the last explicit instant
        at or before it; -1 before the first)."""
        if self._at is None:
            return math.floor(self._since_first(t, t) / self.settings.period)
        return bisect.bisect_right(self._at, t) - 1

    def _since_first(self, t, before):
        """[s] since the first accepted sample (``before`` stands for it until one came):
        periods count from there, not from absolute stamps, so two runs of the same input
        forecast at the same instants of it."""
        return t - (self.window.origin if self.window.origin is not None else before)

    def job(self, stamp: tuple[int, int] = (0, 0)) -> ForecastJob:
        """The forecast's input now (copies: the monitor may go on); ``stamp`` the header
        stamp of the sample it starts from."""
        bins, within, gaps = self.window.recent()
        m = self.monitor
        return ForecastJob(
            t0=float(m.t), slot=int(self._slot), settings=self.settings, bins=bins,
            within_var=within, t_last_bin=self.window.last_bin_time, gaps=gaps,
            rotation=self.rotation, names=[o.name for o in m.objects],
            states=m.states.copy(), params=m.params.copy(), objects=m.object_rows.copy(),
            last=m.last_rows.copy(), stamp=(int(stamp[0]), int(stamp[1])))


# -- forecast levels and their alerts ------------------------------------------------------

# the Risk / RiskAlert LEVEL_* values
LEVEL_REST, LEVEL_WARNING, LEVEL_CRITICAL, LEVEL_OVERTURNED = 0, 3, 4, 5


@dataclass(frozen=True)
class ForecastAlertSettings:
    """When a forecast raises an alert (probabilities [1])."""

    alert_probability: float = 0.1     # P(overturn) or P(clearance) for WARNING
    critical_probability: float = 0.5  # P(overturn) for CRITICAL

    def __post_init__(self) -> None:
        if not 0.0 < self.alert_probability <= self.critical_probability <= 1.0:
            raise ValueError(f'forecast probabilities must satisfy 0 < alert_probability '
                             f'({self.alert_probability}) <= critical_probability '
                             f'({self.critical_probability}) <= 1')


def alertable(result: ForecastResult, o: ObjectForecast) -> bool:
    """Whether object ``o``'s forecast may raise an alert: the forecast is valid and every
    one of the object's members stayed inside the model (none lifted off or stalled). Any
    other is published with its figures and flags, and holds the object at LEVEL_REST: a
    forecast the model cannot make is never an alarm (the demo's first forecast, with
    lift-off in members, said CRITICAL for a block that never overturns)."""
    return result.valid and o.lifted_off == 0 and o.stalled == 0


def no_alert_reason(result: ForecastResult, o: ObjectForecast) -> str:
    """Why :func:`alertable` says no ('' when it says yes)."""
    why = [] if result.valid else [result.reason]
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
