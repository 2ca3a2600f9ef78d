"""An independent truth set for the overturning forecast (issue #25, item 5).

The forecast is judged on decks it does not model: not the project's ``analysis.seastate``
(a linear vessel driven by JONSWAP waves, Gaussian) but a vessel whose roll has quadratic
(viscous-eddy) damping, driven by a bimodal sea (a long swell and a wind sea, each a
Bretschneider spectrum) whose slope and elevation the hull feels averaged over its beam
(``BEAM``: waves shorter than the hull do not roll it), so the deck motion is non-Gaussian
and its spectrum is not an autoregression's. Each record is 30 min: the forecast sees the
first 20 min (its window) and forecasts the next 10 min; what happened is the monitor's run
over the whole record (the node's physics, default settings). Three sea states, benign to
severe; one block (B 1 m, H 4 m, mu 0.35/0.30) at the IMU.

Prints, per state, the mean forecast P(overturn) beside the observed rate with its standard
error (z), the Brier score, skill against the base rate (with its 90 % bootstrap range over
the records: a state's few events move it far) and against a forecaster that knows each
state's true rate, the Brier decomposition (reliability, resolution, uncertainty), how
often the forecast's intervals (Monte Carlo, and the sea interval) hold the state's observed
rate, and writes a reliability diagram (PNG); the forecasts' validity flags are counted (a
flagged forecast raises no alert in the node) and the bin widths the forecasts took.

``python bench/bench_truth_set.py [records per state] [out.png] [dt] [max order] [dt_min]
[beam] [workers]``: ``dt`` and ``dt_min`` [s] and the order are the deck model's
(``forecast_dt``, ``forecast_dt_min``, ``forecast_max_order``; 0.25, 0.05 and 40 by
default: each forecast takes the coarsest width that holds the input's motion; ``dt_min`` =
``dt`` fixes the width). ``beam`` [m] is the hull's (20 by default; 0 feeds the roll the
slope at one point, waves of every length: the deck this set had before 2026-12-25, with
about half of its horizontal power above 1 Hz, and its own sea states); ``workers``
processes share the records (2 by default). ``rest`` first (``bench_truth_set.py rest 40``):
the block stands at rest at each forecast's start (in the forecast and in what happened
next), in states from benign to where it overturns within 10 min nine times in ten
(``REST_STATES``); standing since the record began, such a state seldom leaves it standing
after the 20 min history.
"""

from __future__ import annotations

import math
import pathlib
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from rocking_monitor.core import Block, codes
from rocking_monitor.core.forecast import Forecaster, ForecastSettings, compute_forecast
from rocking_monitor.core.monitor import Monitor, MonitoredObject

G = 9.80665
DT = 0.01          # [s] the deck model's integration step
RATE = 20.0        # [Hz] the IMU
HISTORY = 1200.0   # [s] the forecast's window
HORIZON = 600.0    # [s]
ROLL_PERIOD = 11.0  # [s] natural roll period
ROLL_ZETA = 0.03   # linear roll damping ratio
ROLL_QUAD = 0.6    # quadratic roll damping [1/rad]: phi'' gets -ROLL_QUAD |phi'| phi'
HEIGHT = 12.0      # [m] the deck point above the roll axis
HEAVE_PERIOD = 8.0  # [s]
HEAVE_ZETA = 0.3
BEAM = 20.0        # [m] the hull's beam, over which it feels the waves' slope and elevation
# (name, swell Hs [m], swell Tp [s], wind-sea Hs [m], wind-sea Tp [s], roll gain)
# chosen by a scan of 12 records of 30 min each (block standing at 20 min: overturned within
# the next 10 min): 4.0/2.4 m 1 of 11; 5.0/3.0 m 4 of 9 (3 more within the history); 5.5/3.3
# m 3 of 4 (8 within the history). In a sea that overturns the block within 10 min most of
# the time it seldom survives the 20 min history: only the records in which it stands at the
# forecast's start are judged, so the severe state gets twice the records.
STATES = (('benign', 3.0, 13.0, 1.8, 7.0, 1.0),
          ('marginal', 4.6, 12.5, 2.75, 7.0, 1.0),
          ('severe', 5.1, 12.5, 3.05, 7.0, 1.0))
# the same with the slope at one point (beam 0; the set's states before 2026-12-25: 2.0/1.2
# m never rocked it over, 3.6/2.0 m overturned all of 8 records within 150 s)
POINT_STATES = (('benign', 2.0, 13.0, 1.2, 7.0, 1.0),
                ('marginal', 2.95, 12.5, 1.75, 7.0, 1.0),
                ('severe', 3.1, 12.5, 1.85, 7.0, 1.0))
# the block placed at rest at the forecast's start (``rest``: no record is lost to an
# overturn within the history, so states where it overturns most of the time can be judged;
# from rest the states above overturn it 0.125 and 0.23 of the time). Chosen by a scan of 16
# records per state: x1.15 of the marginal state's heights 0.44, x1.3 0.69, x1.5 0.88.
REST_STATES = (('benign', 3.0, 13.0, 1.8, 7.0, 1.0),
               ('marginal', 5.3, 12.5, 3.15, 7.0, 1.0),
               ('severe', 6.9, 12.5, 4.1, 7.0, 1.0))
RECORDS_FACTOR = {'benign': 0.5, 'marginal': 1.0, 'severe': 2.0}
REST_RECORDS_FACTOR = {'benign': 0.5, 'marginal': 1.0, 'severe': 0.5}


def bretschneider(w: np.ndarray, hs: float, tp: float) -> np.ndarray:
    """Two-parameter (Bretschneider / Pierson-Moskowitz) wave spectrum [m^2 s/rad]."""
    wp = 2.0 * math.pi / tp
    with np.errstate(divide='ignore', over='ignore', invalid='ignore'):
        s = 5.0 / 16.0 * hs ** 2 * wp ** 4 / w ** 5 * np.exp(-1.25 * (wp / w) ** 4)
    return np.where(w > 0.0, s, 0.0)


def wave_slope_and_elevation(n: int, state, rng, beam: float = BEAM
                              ) -> tuple[np.ndarray, np.ndarray]:
    """Wave slope [rad] and elevation [m] on the DT grid as the hull feels them, averaged
    over its ``beam`` [m] (a wave of number k by ``sin(k b/2) / (k b/2)``, the Froude-Krylov
    reduction of a box hull: waves shorter than the hull do not roll it), synthesized by an
    inverse FFT with Rayleigh amplitudes and random phases (one record). ``beam`` 0: the
    slope at one point, waves of every length down to the grid's."""
    _, hs1, tp1, hs2, tp2, _ = state
    freq = np.fft.rfftfreq(n, DT)
    w = 2.0 * math.pi * freq
    dw = 2.0 * math.pi / (n * DT)
    s = bretschneider(w, hs1, tp1) + bretschneider(w, hs2, tp2)
    amp = np.sqrt(2.0 * s * dw) * np.sqrt(rng.exponential(1.0, w.size))
    phase = np.exp(2j * math.pi * rng.random(w.size))
    k = w * w / G  # deep water
    felt = amp * phase * np.sinc(k * beam / (2.0 * math.pi))  # np.sinc(x) = sin(pi x)/(pi x)
    eta = np.fft.irfft(felt, n) * n / 2.0
    slope = np.fft.irfft(felt * k, n) * n / 2.0
    return slope, eta


def deck(state, rng, seconds: float, beam: float = BEAM
         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One record: times [s] at RATE and the specific force (f_x along the block's rocking
    axis, f_z up) [m/s^2] at the deck point, from the roll and heave integrated by RK4."""
    n = int(round(seconds / DT)) + 2
    slope, eta = wave_slope_and_elevation(n, state, rng, beam)
    wn = 2.0 * math.pi / ROLL_PERIOD
    wh = 2.0 * math.pi / HEAVE_PERIOD
    gain = state[5]

    def accel(phi, dphi, m):
        return -2.0 * ROLL_ZETA * wn * dphi - ROLL_QUAD * abs(dphi) * dphi - wn * wn * (
            phi - gain * m)

    phi = dphi = z = dz = 0.0
    every = int(round(1.0 / (RATE * DT)))
    out_t, out_fx, out_fz = [], [], []
    for k in range(n - 2):
        m0, m1 = slope[k], slope[k + 1]
        mh = 0.5 * (m0 + m1)
        k1p, k1v = dphi, accel(phi, dphi, m0)
        k2p, k2v = dphi + 0.5 * DT * k1v, accel(phi + 0.5 * DT * k1p, dphi + 0.5 * DT * k1v, mh)
        k3p, k3v = dphi + 0.5 * DT * k2v, accel(phi + 0.5 * DT * k2p, dphi + 0.5 * DT * k2v, mh)
        k4p, k4v = dphi + DT * k3v, accel(phi + DT * k3p, dphi + DT * k3v, m1)
        if k % every == 0:
            ddphi = k1v
            ddz = -2.0 * HEAVE_ZETA * wh * dz - wh * wh * (z - eta[k])
            out_t.append(k * DT)
            out_fx.append(G * math.sin(phi) + HEIGHT * ddphi)
            out_fz.append(G * math.cos(phi) + ddz - HEIGHT * dphi * dphi)
        phi += DT / 6.0 * (k1p + 2 * k2p + 2 * k3p + k4p)
        dphi += DT / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        ddz = -2.0 * HEAVE_ZETA * wh * dz - wh * wh * (z - eta[k])
        z += DT * dz
        dz += DT * ddz
    return np.array(out_t), np.array(out_fx), np.array(out_fz)


def _block_monitor() -> Monitor:
    """The monitor of the set's one block (B 1 m, H 4 m, mu 0.35/0.30) at the IMU."""
    return Monitor([MonitoredObject('block', Block(1.0, 4.0, mu_s=0.35, mu_k=0.3))])


def _overturned_in(rows: np.ndarray) -> bool:
    """Whether the block's mode is OVERTURNED in any of the monitor's status ``rows``."""
    return bool(np.any(rows[:, 0, 1] == codes.OVERTURNED))


def _states(beam: float) -> tuple:
    """The sea states of a hull of this ``beam`` (0: the slope at one point)."""
    return STATES if beam > 0.0 else POINT_STATES


def one_record(state, seed: int, members: int, dt: float = 0.25, max_order: int = 40,
               dt_min: float = 0.05, beam: float = BEAM, rest: bool = False
               ) -> tuple[float, tuple[float, float], tuple[float, float], bool, bool, int,
                          float]:
    """Forecast at HISTORY s from the record's first HISTORY s; and what happened next:
    ``(p, interval, sea_interval, overturned_within, overturned_before, validity,
    bin_width)`` (:func:`judge_record` on one record of ``state``)."""
    t, fx, fz = deck(state, np.random.default_rng(seed), HISTORY + HORIZON, beam)
    return judge_record(t + 1000.0, fx, fz, members, dt, max_order, dt_min, rest)


def judge_record(t: np.ndarray, fx: np.ndarray, fz: np.ndarray, members: int,
                 dt: float = 0.25, max_order: int = 40, dt_min: float = 0.05,
                 rest: bool = False, history: float = HISTORY, horizon: float = HORIZON
                 ) -> tuple[float, tuple[float, float], tuple[float, float], bool, bool, int,
                            float]:
    """The forecast at ``history`` [s] after ``t[0]`` from the deck before it (times [s],
    specific force along the rocking axis and up [m/s^2]), as ``rocking-monitor forecast
    --at history --window history`` makes it; and what the monitor then did over the rest of
    the record. ``rest``: the block stands at rest at the forecast's start (the monitor
    starts there; the forecast's window is the whole history all the same)."""
    monitor = _block_monitor()
    settings = ForecastSettings(window=history, min_window=history, horizon=horizon,
                                members=members, period=history, dt=dt, dt_min=dt_min,
                                max_order=max_order)
    fc = Forecaster(monitor, settings)
    k = int(np.searchsorted(t, t[0] + history))
    fy = np.zeros_like(fx)
    first = k if rest else 0
    monitor.process_batch(t[first:k + 1], fx[first:k + 1], fy[first:k + 1], fz[first:k + 1],
                          store=False)
    fc.add(t[:k + 1], fx[:k + 1], fy[:k + 1], fz[:k + 1])
    fc.due(float(t[k]))
    before = monitor.status[0, 1] == codes.OVERTURNED  # O_MODE
    result = compute_forecast(fc.job())
    o = result.objects[0]
    _, rows = monitor.process_batch(t[k + 1:], fx[k + 1:], fy[k + 1:], fz[k + 1:])
    within = _overturned_in(rows) and not before
    return (o.p_overturn, o.p_overturn_interval, o.p_overturn_sea_interval, within,
            bool(before), result.validity, result.bin_width)


def brier_parts(p: np.ndarray, y: np.ndarray, bins: int = 10) -> tuple[float, float, float]:
    """Murphy's decomposition of the Brier score: (reliability, resolution, uncertainty)."""
    base = y.mean()
    edges = np.linspace(0.0, 1.0, bins + 1)
    idx = np.clip(np.digitize(p, edges) - 1, 0, bins - 1)
    rel = res = 0.0
    for b in range(bins):
        sel = idx == b
        if sel.any():
            rel += sel.sum() * (p[sel].mean() - y[sel].mean()) ** 2
            res += sel.sum() * (y[sel].mean() - base) ** 2
    return rel / p.size, res / p.size, base * (1.0 - base)


def _record(args: tuple) -> tuple:
    state, seed, members, dt, max_order, dt_min, beam, rest = args
    return one_record(state, seed, members, dt, max_order, dt_min, beam, rest)


def main(records: int = 30, png: str = 'build/truth_set_reliability.png',
         members: int = 200, dt: float = 0.25, max_order: int = 40,
         dt_min: float = 0.05, beam: float = BEAM, workers: int = 2,
         rest: bool = False) -> None:
    start = time.perf_counter()
    states = REST_STATES if rest else _states(beam)
    factors = REST_RECORDS_FACTOR if rest else RECORDS_FACTOR
    print(f'beam {beam:g} m; {workers} worker processes; the block '
          + ('at rest at the forecast start' if rest else 'standing since the record began'))
    all_p, all_y, all_state = [], [], []
    print(f'{"state":>9} {"n":>3} {"observed":>9} {"mean P":>7} {"z":>6} {"Brier":>6} '
          f'{"skill*":>7} {"covers":>6} {"sea cov":>7} {"before":>6} {"flagged":>7} '
          'bin widths [s] x forecasts')
    with ProcessPoolExecutor(max_workers=workers) as pool:
        for s_index, state in enumerate(states):
            n_records = max(1, int(round(records * factors[state[0]])))
            jobs = [(state, 1000 * s_index + r, members, dt, max_order, dt_min, beam, rest)
                    for r in range(n_records)]
            p, y, intervals, seas, before, flagged, widths = [], [], [], [], 0, 0, []
            for r, (pr, (lo, hi), sea, within, was, validity, width) in enumerate(
                    pool.map(_record, jobs)):
                print(f'\r  {state[0]}: {r + 1}/{n_records}', end='', file=sys.stderr,
                      flush=True)
                if was:
                    before += 1
                    continue
                flagged += validity != 0
                widths.append(round(width, 6))
                p.append(pr)
                y.append(float(within))
                intervals.append((lo, hi))
                seas.append(sea)
            print('', file=sys.stderr)
            _state_line(state[0], p, y, intervals, seas, before, flagged, widths)
            all_p.append(np.array(p))
            all_y.append(np.array(y))
            all_state.append(np.full(len(y), s_index))
    _pooled(all_p, all_y, all_state)
    print(f'{sum(a.size for a in all_p)} forecasts in {time.perf_counter() - start:.0f} s '
          '(* skill within the state, against its observed rate)')
    _reliability_png(np.concatenate(all_p), np.concatenate(all_y), pathlib.Path(png),
                     'the block at rest at the start' if rest else 'the block standing')


def _state_line(name: str, p: list, y: list, intervals: list, seas: list, before: int,
                flagged: int, widths: list) -> None:
    p, y = np.array(p), np.array(y)
    rate = y.mean() if y.size else float('nan')
    covers = float(np.mean([lo <= rate <= hi for lo, hi in intervals])) if intervals \
        else float('nan')
    sea_covers = float(np.mean([lo <= rate <= hi for lo, hi in seas])) if seas \
        else float('nan')
    # no spread (a rate of 0 or 1): no z
    z = ((p.mean() - rate) / math.sqrt(rate * (1 - rate) / y.size) if 0.0 < rate < 1.0
         else float('nan'))
    brier = float(np.mean((p - y) ** 2))
    ref = float(np.mean((rate - y) ** 2))
    skill = 1.0 - brier / ref if ref > 0 else float('nan')
    lo, hi = _skill_range(p, y)
    print(f'{name:>9} {y.size:>3} {rate:9.3f} {p.mean():7.3f} {z:6.2f} {brier:6.3f} '
          f'{skill:7.3f} {covers:6.2f} {sea_covers:7.2f} {before:>6} {flagged:>7} '
          + ' '.join(f'{w:g}x{widths.count(w)}' for w in sorted(set(widths)))
          + (f'  (skill* 90 % bootstrap {lo:+.2f} to {hi:+.2f})' if lo == lo else ''))


def _skill_range(p: np.ndarray, y: np.ndarray, draws: int = 4000) -> tuple[float, float]:
    """The 5 and 95 % bootstrap quantiles of the within-state skill (the records
    resampled): how far so few events let the figure move."""
    if not 0.0 < y.mean() < 1.0:
        return float('nan'), float('nan')
    idx = np.random.default_rng(0).integers(0, y.size, (draws, y.size))
    yy, pp = y[idx], p[idx]
    ref = np.mean((yy.mean(axis=1, keepdims=True) - yy) ** 2, axis=1)
    ok = ref > 0
    skills = 1.0 - np.mean((pp - yy) ** 2, axis=1)[ok] / ref[ok]
    return float(np.quantile(skills, 0.05)), float(np.quantile(skills, 0.95))


def _pooled(all_p: list, all_y: list, all_state: list) -> None:
    p, y, st = np.concatenate(all_p), np.concatenate(all_y), np.concatenate(all_state)
    brier = float(np.mean((p - y) ** 2))
    base = float(np.mean((y.mean() - y) ** 2))
    oracle_p = np.array([all_y[s].mean() for s in st])
    oracle = float(np.mean((oracle_p - y) ** 2))
    rel, res, unc = brier_parts(p, y)
    print(f'pooled: Brier {brier:.4f}, skill vs base rate {1 - brier / base:.3f}, oracle '
          f'skill {1 - oracle / base:.3f}, ratio {(1 - brier / base) / (1 - oracle / base):.2f}'
          f'; reliability {rel:.4f}, resolution {res:.4f}, uncertainty {unc:.4f}')


def _reliability_png(p: np.ndarray, y: np.ndarray, path: pathlib.Path, start: str) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    edges = np.linspace(0.0, 1.0, 11)
    idx = np.clip(np.digitize(p, edges) - 1, 0, 9)
    xs, ys, ns = [], [], []
    for b in range(10):
        sel = idx == b
        if sel.any():
            xs.append(p[sel].mean())
            ys.append(y[sel].mean())
            ns.append(int(sel.sum()))
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.plot([0, 1], [0, 1], color='0.6', lw=0.8)
    ax.scatter(xs, ys, s=[20 + 4 * n for n in ns], color='C0')
    for x_, y_, n in zip(xs, ys, ns):
        ax.annotate(str(n), (x_, y_), fontsize=7, xytext=(4, 4), textcoords='offset points')
    ax.set_xlabel('forecast P(overturn within 10 min)')
    ax.set_ylabel('observed frequency')
    ax.set_title(f'reliability on the independent truth set\n({start})')
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches='tight')
    print(f'wrote {path}')


def _overturns(t: np.ndarray, fx: np.ndarray, fz: np.ndarray) -> bool:
    """Whether the block, at rest at ``t[0]``, overturns under this deck (the monitor)."""
    _, rows = _block_monitor().process_batch(t, fx, np.zeros_like(fx), fz)
    return _overturned_in(rows)


def _normal_scores(x: np.ndarray) -> np.ndarray:
    """The ranks of ``x`` as standard normal quantiles (a Gaussian with the same order)."""
    ranks = np.argsort(np.argsort(x))
    inv = np.vectorize(statistics.NormalDist().inv_cdf)
    return inv((ranks + 0.5) / x.size)


def _surrogate_record(args: tuple) -> tuple[float, float, float, float]:
    """One record of the surrogate check: what happened to the block placed at rest at the
    forecast's start, and the share of ``count`` 10 min decks drawn from the window that
    overturn it: Gaussian with the window's periodogram at the input's rate (phases
    randomised, the same for both channels so their cross-spectrum stays), the same decks as
    the means of 0.1 s bins fed every 0.1 s (what members at that width carry), and decks with
    the window's own marginal law (its normal scores randomised, mapped back through its
    sorted values: non-Gaussian like the roll, but no value beyond the window's)."""
    state, seed, count, beam = args
    t, fx, fz = deck(state, np.random.default_rng(seed), HISTORY + HORIZON, beam)
    k = int(np.searchsorted(t, t[0] + HISTORY))
    n = int(round(HORIZON * RATE))
    truth = _overturns(t[k:], fx[k:], fz[k:])
    rng = np.random.default_rng(seed + 777)
    spec = [np.fft.rfft(c[:k]) for c in (fx, fz)]
    scores = [_normal_scores(c[:k]) for c in (fx, fz)]
    spec_scores = [np.fft.rfft(c) for c in scores]
    sorted_scores = [np.sort(c) for c in scores]
    sorted_values = [np.sort(c[:k]) for c in (fx, fz)]
    tt = t[k] + np.arange(n) / RATE
    hits = np.zeros(3)
    for _ in range(count):
        phase = np.exp(2j * math.pi * rng.random(spec[0].size))
        phase[0] = 1.0
        gx, gz = (np.fft.irfft(c * phase, k)[:n] for c in spec)
        bx, bz = (c[:n // 2 * 2].reshape(-1, 2).mean(axis=1) for c in (gx, gz))
        ux, uz = (np.fft.irfft(c * phase, k)[:n] for c in spec_scores)
        mx = np.interp(ux, sorted_scores[0], sorted_values[0])
        mz = np.interp(uz, sorted_scores[1], sorted_values[1])
        hits += (_overturns(tt, gx, gz), _overturns(tt[::2][:bx.size], bx, bz),
                 _overturns(tt, mx, mz))
    return (float(truth), *(hits / count))


def surrogates(records: int = 30, beam: float = BEAM, count: int = 8,
               workers: int = 2) -> None:
    """What the block's overturning depends on, in the marginal and severe states: for
    each record, the block at rest at 20 min, what happened over the next 10 min beside the
    share of surrogate decks from the window that overturn it (see
    :func:`_surrogate_record`). No forecast is involved: it separates what the deck model's
    law (Gaussian, its bins) does from the fit."""
    states = _states(beam)
    print(f'beam {beam:g} m; {count} surrogates per record, the block at rest at 20 min')
    print(f'{"state":>9} {"n":>3} {"happened":>9} {"Gaussian":>9} {"0.1 s bins":>10} '
          f'{"marginal":>9}')
    with ProcessPoolExecutor(max_workers=workers) as pool:
        for s_index in (1, 2):
            jobs = [(states[s_index], 1000 * s_index + r, count, beam) for r in range(records)]
            rows = np.array(list(pool.map(_surrogate_record, jobs)))
            print(f'{states[s_index][0]:>9} {records:>3} ' + ' '.join(
                f'{v:>{w}.3f}' for v, w in zip(rows.mean(axis=0), (9, 9, 10, 9))))


if __name__ == '__main__':
    args = sys.argv[1:]
    rest = bool(args) and args[0] == 'rest'
    if rest:
        args = args[1:]
    if args and args[0] == 'surrogates':
        surrogates(int(args[1]) if len(args) > 1 else 30,
                   float(args[2]) if len(args) > 2 else BEAM)
        sys.exit(0)
    main(int(args[0]) if args else 30, args[1] if len(args) > 1 else
         'build/truth_set_reliability.png', dt=float(args[2]) if len(args) > 2 else 0.25,
         max_order=int(args[3]) if len(args) > 3 else 40,
         dt_min=float(args[4]) if len(args) > 4 else 0.05,
         beam=float(args[5]) if len(args) > 5 else BEAM,
         workers=int(args[6]) if len(args) > 6 else 2, rest=rest)
