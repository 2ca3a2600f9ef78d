"""A forecast from its job: the deck model fitted to the job's bins, the members' futures,
every object run through each, and the probabilities with their intervals (what the
forecast worker process runs)."""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.forecast.deck_model import (
    burn_in,
    fit_deck_model,
    level_scales,
    variance_dof,
)
from rocking_monitor.core.forecast.settings import ForecastSettings
from rocking_monitor.core.forecast.validity import Validity, input_validity, validity_text
from rocking_monitor.core.forecast.window import FineBins, WindowBins, choose_bins
from rocking_monitor.core.kernels import ensemble as e

WILSON_Z = 1.959963984540054  # two-sided 95 %
MEMBER_CHUNKS = 20  # with a progress callback: the members in this many calls (same bits)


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


SEA_QUANTILES = (0.025, 0.975)  # the sea level's range the sea interval spans (95 %)
SEA_NEWTON_STEPS = 60
SEA_MAX_STEP = 2.0  # the largest change of a coefficient per Newton step (standardised)


def _expit(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-x)) if x >= 0.0 else math.exp(x) / (1.0 + math.exp(x))


@dataclass(frozen=True)
class LevelFit:
    """A logistic fit of the members' outcomes on their levels' logarithm, standardised:
    ``P = expit(a + b xc)``, ``xc = (log s - mean) / spread``; ``cov`` the covariance of
    ``(a, b)`` (the inverse Fisher information at the fit)."""

    a: float
    b: float
    mean: float
    spread: float
    xc: np.ndarray  # (M,) each member's standardised log level
    cov: np.ndarray  # (2, 2)

    def logit_at(self, log_s: float) -> tuple[float, float]:
        """The fit's logit at level ``exp(log_s)`` and its standard error."""
        x0 = (log_s - self.mean) / self.spread
        c = self.cov
        return (self.a + self.b * x0,
                math.sqrt(max(0.0, c[0, 0] + 2.0 * c[0, 1] * x0 + c[1, 1] * x0 * x0)))


def _level_fit(hits: np.ndarray, scales: np.ndarray) -> LevelFit | None:
    """Firth's penalised logistic fit of the members' outcomes ``hits`` (M,) bool on
    ``log`` of their levels ``scales`` (M,); None where the members cannot tell a slope (no
    event, every member, or one level for all).

    Why Firth's (the likelihood times the Jeffreys prior's ``|I|^(1/2)``) and not the plain
    maximum likelihood: where the members that had the event are exactly those drawn at the
    highest levels (few members, a steep probability), the plain fit has no finite answer;
    its slope runs away and the probability at the window's level collapses toward 0 (seen:
    1e-137 where 5 of 40 members reached the clearance). Firth's fit is finite for every
    table, removes the plain fit's first-order bias, and differs from it by far less than
    its Monte Carlo error elsewhere (0.003 on 200 members)."""
    n = hits.size
    k = int(np.count_nonzero(hits))
    x = np.log(np.asarray(scales, dtype=float))
    spread = float(x.std())
    if k == 0 or k == n or not spread > 1e-9:
        return None
    xc = (x - x.mean()) / spread
    y = hits.astype(float)
    a, b = math.log((k + 0.5) / (n - k + 0.5)), 0.0
    for _ in range(SEA_NEWTON_STEPS):
        p = _fitted(a, b, xc)
        wgt = p * (1.0 - p)
        cov = _inverse_information(wgt, xc)
        lever = wgt * (cov[0, 0] + 2.0 * cov[0, 1] * xc + cov[1, 1] * xc * xc)
        r = y - p + lever * (0.5 - p)  # Firth's modified score
        step = cov @ np.array([np.sum(r), np.sum(r * xc)])
        largest = float(np.abs(step).max())
        if largest > SEA_MAX_STEP:
            step *= SEA_MAX_STEP / largest
        a, b = a + float(step[0]), b + float(step[1])
        if abs(step[0]) + abs(step[1]) < 1e-10:
            break
    # FLIC (Puhr et al. 2017): the intercept refitted by plain likelihood with Firth's slope
    # held, so that the fit's mean over the members is their fraction: Firth's penalty pulls
    # a rare event's probability up by about half a member
    for _ in range(SEA_NEWTON_STEPS):
        p = _fitted(a, b, xc)
        step = (k - float(np.sum(p))) / max(float(np.sum(p * (1.0 - p))), 1e-300)
        a += max(-SEA_MAX_STEP, min(SEA_MAX_STEP, step))
        if abs(step) < 1e-12:
            break
    p = _fitted(a, b, xc)  # the covariance at the final intercept, not Firth's last step's
    return LevelFit(a, b, float(x.mean()), spread, xc, _inverse_information(p * (1.0 - p), xc))


def _fitted(a: float, b: float, xc: np.ndarray) -> np.ndarray:
    """Each member's probability ``expit(a + b xc)`` under a logistic fit."""
    return 1.0 / (1.0 + np.exp(-np.clip(a + b * xc, -30.0, 30.0)))


def _inverse_information(wgt: np.ndarray, xc: np.ndarray) -> np.ndarray:
    """The covariance of a logistic fit's ``(a, b)`` on ``xc``: the inverse of its Fisher
    information, the members' weights ``wgt`` = ``p (1 - p)`` at the fit."""
    return np.linalg.inv(np.array([[np.sum(wgt), np.sum(wgt * xc)],
                                   [np.sum(wgt * xc), np.sum(wgt * xc * xc)]]))


def level_probability(hits: np.ndarray, scales: np.ndarray) -> float:
    """The event's probability at the sea level the window shows (``s`` = 1): the members'
    logistic fit on ``log s`` (:func:`_level_fit`) there, or their fraction where they
    cannot tell a slope.

    Why not the fraction of members drawn over the level's uncertainty: that is the
    probability averaged over the levels the window allows, and the probability is convex
    in the level where events are rare and concave where they are near certain, so the
    average is flattened toward the middle, on top of the window's own error in the level,
    which flattens the same way. Measured on the independent truth set (docs/model.md): the
    fraction 0.179, 0.408 and 0.841 where 0.100, 0.400 and 0.900 happened, at the window's
    level 0.148, 0.386 and 0.868. The level's uncertainty is in the sea interval."""
    return level_estimates(hits, scales)[0]


def monte_carlo_interval(p: float, n: int, z: float = WILSON_Z) -> tuple[float, float]:
    """The Monte Carlo error of a probability ``p`` estimated from ``n`` members: Wilson's
    interval of a proportion ``p`` of ``n`` (the fit at the window's level uses every member
    and, near the middle of their levels, errs as their fraction does)."""
    lo, hi = wilson_interval(p * n, n, z)
    return float(lo), float(hi)


def sea_interval(hits: np.ndarray, scales: np.ndarray, z: float = WILSON_Z
                 ) -> tuple[float, float]:
    """A 95 % interval for the event's probability that includes what the window cannot
    tell about the sea's level, beside the members' Monte Carlo error.

    Each member's future was drawn at its own level, ``scales`` (M,): the sea's standard
    deviation over the window's estimate, drawn from that estimate's sampling law (see
    ``deck_model.level_scales``), so the members say how the probability ``P(s)`` moves with
    the level. A logistic fit of the members' outcomes ``hits`` (M,) bool on ``log s``
    gives ``P`` at the level's 2.5 and 97.5 % quantiles (of the scales drawn); the interval
    runs from the lower of the two, less the Monte Carlo error below the estimate at the
    window's level (:func:`level_probability`, :func:`monte_carlo_interval`), to the higher,
    plus the error above it, and always holds the Monte Carlo interval. (The fit's own error
    at the quantiles, on 200 members, would widen it 2.2-fold where the level is well known
    and does not matter.) Where the members cannot tell a slope (no event, every member, or
    one level for all: ``level_uncertainty`` off) it is the Monte Carlo interval. The
    spectrum's shape estimated from a finite window is not in it (docs/model.md)."""
    return level_estimates(hits, scales, z)[2]


def level_estimates(hits: np.ndarray, scales: np.ndarray, z: float = WILSON_Z
                    ) -> tuple[float, tuple[float, float], tuple[float, float]]:
    """``(p, monte_carlo, sea)`` of one event from one fit of the members: its probability
    at the window's level (:func:`level_probability`), that probability's Monte Carlo
    interval and the sea interval (:func:`sea_interval`).

    The Monte Carlo interval is Wilson's for ``p`` of the members
    (:func:`monte_carlo_interval`), widened to the fit's own 95 % interval at the window's
    level (on the logit) where that is wider: few members, or a probability that changes
    steeply with the level, pin the fit's value there less well than a fraction of as
    many members would."""
    hits = np.asarray(hits, dtype=bool)
    n = hits.size
    fit = _level_fit(hits, scales)
    if fit is None:
        p_hat = float(np.count_nonzero(hits)) / n
        mc = monte_carlo_interval(p_hat, n, z)
        return p_hat, mc, mc
    eta, se = fit.logit_at(0.0)
    p_hat = _expit(eta)
    w_lo, w_hi = monte_carlo_interval(p_hat, n, z)
    w_lo, w_hi = min(w_lo, _expit(eta - z * se)), max(w_hi, _expit(eta + z * se))
    ends = [_expit(fit.a + fit.b * float(q)) for q in np.quantile(fit.xc, SEA_QUANTILES)]
    low = min(w_lo, min(ends) - (p_hat - w_lo))
    high = max(w_hi, max(ends) + (w_hi - p_hat))
    return p_hat, (w_lo, w_hi), (max(0.0, low), min(1.0, high))


@dataclass
class ForecastJob:
    """Everything a forecast needs, copied at its instant (picklable: it can be computed in
    another process)."""

    t0: float                 # [s] the deck sample the forecast starts from
    slot: int                 # which period of stamps (seeds the members)
    settings: ForecastSettings
    fine: FineBins            # the window's deck channels at the finest bin width
    input_settings: np.ndarray  # (SET_COLS,) how the monitor reads its input
    deck: np.ndarray            # (DECK_COLS,) the deck's rotation at t0
    names: list[str]
    states: np.ndarray
    params: np.ndarray
    objects: np.ndarray
    last: np.ndarray
    stamp: tuple[int, int] = (0, 0)  # the t0 sample's header stamp (sec, nanosec)

    @cached_property
    def window(self) -> WindowBins:
        """The bins the deck model is fitted to (:func:`window.choose_bins`; computed where
        the forecast runs, not where the job is taken)."""
        return choose_bins(self.fine, self.settings)

    @property
    def bins(self) -> np.ndarray:
        """(N, q) the deck channels of :attr:`window`, oldest first."""
        return self.window.means


@dataclass(frozen=True)
class ObjectForecast:
    """One object's forecast: probabilities [1] at the sea level the window shows
    (:func:`level_probability`) with their Monte Carlo 95 % intervals, and the sea
    intervals that also hold the level's uncertainty."""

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
    # slid as far as its clearance before the forecast's start (then every member has
    # p_clearance's event: the state's own alert says so, not a probability)
    already_at_clearance: bool = False
    # 95 % intervals that also hold what the window cannot tell about the sea's level
    # (:func:`sea_interval`): wider than the Monte Carlo ones above, never narrower
    p_overturn_sea_interval: tuple[float, float] = (math.nan, math.nan)
    p_clearance_sea_interval: tuple[float, float] = (math.nan, math.nan)
    p_warning_sea_interval: tuple[float, float] = (math.nan, math.nan)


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
    bin_width: float = math.nan  # [s] the deck model's bins (chosen per forecast)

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
    rk4 = out[:, lay.P_METHOD] == c.METHOD_RK4
    out[rk4, lay.P_STEP] = np.maximum(out[rk4, lay.P_STEP], step_tau / out[rk4, lay.P_P])
    return out


def compute_forecast(job: ForecastJob,
                     on_progress: Callable[[float], None] | None = None) -> ForecastResult:
    """Fit the deck model to the job's window, draw the members and run every object.
    ``on_progress(fraction)`` is told of the members done (each member depends on its own
    seed alone, so running them in chunks gives the same result)."""
    s = job.settings
    win = job.window
    dt = win.dt
    model = fit_deck_model(win.means, s.max_order)
    validity = input_validity(win.means, win.within_by_channel, win.gaps, s, dt, win.count)
    if not model.stable:
        validity |= Validity.UNSTABLE_FIT
    tail = np.ascontiguousarray(win.means[-model.order:])
    burn = 0 if s.conditioned else burn_in(model, dt)
    t_first = win.t_last + dt
    steps = int(math.ceil((job.t0 + s.horizon - t_first) / dt)) + 1
    n = len(job.names)
    seeds = member_seeds(s.seed, win.means, s.members)
    scales = (level_scales(variance_dof(model, win.means), seeds) if s.level_uncertainty
              else np.ones(s.members))
    out = np.zeros((s.members, n, lay.RES_COLS))
    fan_every = max(1, int(round(s.fan_dt / dt)))
    fan = np.full((min(s.fan_members, s.members), n, steps // fan_every + 1), math.nan)
    params = forecast_params(job.params, s.step_tau)
    chunk = s.members if on_progress is None else max(1, -(-s.members // MEMBER_CHUNKS))
    # the members run on the monitor's clock (stamps minus its origin; both exact)
    origin = job.deck[lay.DECK_T_ORIGIN]
    clock = (job.t0 - origin, t_first - origin, dt, s.horizon)
    for a in range(0, s.members, chunk):
        b = min(a + chunk, s.members)
        e.run_ensemble((model.mean, model.coefs, model.chol, tail),
                       clock, steps, burn, seeds[a:b], scales[a:b],
                       (job.states, params, job.objects, job.last, job.deck),
                       job.input_settings, out[a:b],
                       fan[min(a, fan.shape[0]):], fan_every)
        if on_progress is not None:
            on_progress(b / s.members)
    gone = job.states[:, lay.S_MODE] == c.OVERTURNED
    slid2 = (job.states[:, lay.S_U] - job.states[:, lay.S_U0]) ** 2
    for j in range(n, job.states.shape[0]):  # an across plane overturned: its object has
        owner = int(job.objects[j, lay.OBJ_OWNER])
        gone[owner] |= gone[j]
        slid2[owner] += slid2[j]  # the slide vector's length, as the members judge it
    at_clearance = np.sqrt(slid2[:n]) >= job.objects[:n, lay.OBJ_CLEARANCE]
    objects = [_summary(name, out[:, i], gone[i], scales, bool(at_clearance[i]))
               for i, name in enumerate(job.names)]
    if any(o.stalled for o in objects):
        validity |= Validity.STALLED
    if any(o.lifted_off for o in objects):
        validity |= Validity.LIFTOFF
    return ForecastResult(t0=job.t0, horizon=s.horizon, members=s.members,
                          window_used=win.seconds, validity=int(validity),
                          order=model.order, objects=objects, outcomes=out, fan=fan,
                          fan_dt=fan_every * dt, stamp=job.stamp, bin_width=dt)


def _summary(name: str, res: np.ndarray, already_overturned: bool = False,
             scales: np.ndarray | None = None, already_at_clearance: bool = False
             ) -> ObjectForecast:
    n = res.shape[0]
    scales = np.ones(n) if scales is None else scales

    def prob(col: int) -> tuple[float, tuple[float, float], tuple[float, float]]:
        return level_estimates(res[:, col] > 0.5, scales)

    p_ov, i_ov, s_ov = prob(lay.RES_OVERTURNED)
    p_cl, i_cl, s_cl = prob(lay.RES_CLEARANCE)
    p_w, i_w, s_w = prob(lay.RES_WARNING)
    over = res[:, lay.RES_OVERTURNED] > 0.5
    tn, sl = res[:, lay.RES_MAX_THETA_NORM], res[:, lay.RES_MAX_SLIDE]
    return ObjectForecast(
        name=name, p_overturn=p_ov, p_overturn_interval=i_ov, p_clearance=p_cl,
        p_clearance_interval=i_cl, p_warning=p_w, p_warning_interval=i_w,
        theta_norm_max_median=float(np.median(tn)),
        theta_norm_max_p95=float(np.quantile(tn, 0.95)),
        slide_max_median=float(np.median(sl)), slide_max_p95=float(np.quantile(sl, 0.95)),
        time_to_overturn_mean=float(res[over, lay.RES_T_OVERTURN].mean()) if over.any()
        else math.nan,
        overturned=int(over.sum()), stalled=int(np.count_nonzero(res[:, lay.RES_STALLED])),
        lifted_off=int(np.count_nonzero(res[:, lay.RES_LIFTOFF])),
        already_overturned=bool(already_overturned),
        already_at_clearance=bool(already_at_clearance), p_overturn_sea_interval=s_ov,
        p_clearance_sea_interval=s_cl, p_warning_sea_interval=s_w)
