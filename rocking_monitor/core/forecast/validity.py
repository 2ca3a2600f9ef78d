"""Whether a forecast's input fits the deck model: the validity flags and their texts, and
the checks of a window of bins (short, gaps, not stationary, energy the bins miss, a
spectral line)."""

from __future__ import annotations

from enum import IntFlag

import numpy as np

from rocking_monitor.core.forecast.deck_model import QUIET_STD
from rocking_monitor.core.forecast.settings import ForecastSettings

NONSTATIONARY_RATIO = 2.5  # variance of one half of the window over the other's
# A force channel whose bins miss more than this share of its variance as rough motion
# (inside the bins, beyond what their own slope accounts for) is faster than the forecast
# resolves: the members lack it, and the monitor's block, whose rocking starts the instant
# the horizontal force crosses its threshold, feels it at each crest. A white rough part of
# std e sigma lifts the highest of the ~40 samples about a crest at 20 Hz by about 2 e sigma
# (2.2 for 40 white samples; 1.5-1.7 simulated on a 10 s crest with e = 0.1; more at higher
# rates), which for a threshold 3 sigma out changes the rate of crests that cross it about
# exp(3 x 2 e)-fold: at 1 % of the variance (e = 0.1), up to twice. (Measured on the truth
# set's point-slope deck, 35 % inside 0.1 s bins: the block fed Gaussian decks of the window
# overturned 0.50 of the time, fed their 0.1 s bin means 0.19, docs/model.md.)
HIGH_FREQUENCY_FRACTION = 0.01
HIGH_FREQUENCY_FLOOR = 0.05  # [m/s^2] a rough std below this (crests 0.1 m/s^2) cannot matter
FORCE_CHANNELS = 3  # f_x, f_y, a_z [m/s^2] come first; the rate channels are not read
LINE_SHARE = 0.8  # a channel with this share of its variance in one line is a tone
LINE_HALF_WIDTH = 2  # [periodogram bins] either side of the peak: a Hann window's main lobe


class Validity(IntFlag):
    """Why a forecast may not mean what it says (``RiskForecast.validity``)."""

    VALID = 0
    WINDOW_SHORT = 1     #: fewer than ``window`` seconds of contiguous input
    INPUT_GAPS = 2       #: a gap in the input inside the window (the stretch after it used)
    NONSTATIONARY = 4    #: the two halves of the window differ in variance by > 2.5 times
    UNSTABLE_FIT = 8     #: no stable autoregression fits the window
    HIGH_FREQUENCY = 16  #: a force channel has > 1 % of its variance (and > 0.05 m/s^2) as
    #: motion faster than the bins resolve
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


def rough_share(bins: np.ndarray, within_by_channel: np.ndarray,
                count: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Per channel, the variance the bins miss as rough motion and the channel's total
    ``(rough, total)`` [(m/s^2)^2]: the mean within-bin variance less what the bins' own
    slope leaves inside a bin, never below 0. A motion smooth over a bin, slope x', sampled
    n times at spacing d leaves x'^2 d^2 (n^2 - 1) / 12 inside it, and consecutive bin means
    differ by x' n d: so (1 - 1/n^2) / 12 of the mean square of their differences (``count``
    (N,) the samples per bin; without it, the limit of many samples, 1 / 12). Smooth motion
    that the bins follow (a 3 Hz vibration in 0.05 s bins) is not rough; white noise, or
    motion faster than the bins (the same vibration in 0.25 s bins), is."""
    within = within_by_channel.mean(axis=0)
    if bins.shape[0] < 2:
        return within, bins.var(axis=0) + within
    share = 1.0 if count is None else float(np.mean(1.0 - 1.0 / np.maximum(count, 1.0) ** 2))
    slope = share * np.mean(np.diff(bins, axis=0) ** 2, axis=0) / 12.0
    return np.maximum(within - slope, 0.0), bins.var(axis=0) + within


def input_validity(bins: np.ndarray, within_by_channel: np.ndarray, gaps: bool,
                   s: ForecastSettings, dt: float | None = None,
                   count: np.ndarray | None = None) -> int:
    """The :class:`Validity` bits of a forecast's input: ``bins`` (N, q) the window's bin
    means, oldest first, ``within_by_channel`` (N, q) their within-bin variance
    [(m/s^2)^2], ``gaps`` whether a gap cut the window short, ``dt`` [s] the bins' width
    (``s.dt`` when not given), ``count`` (N,) the samples per bin (:func:`rough_share`)."""
    flags = Validity.VALID
    dt = s.dt if dt is None else dt
    if bins.shape[0] * dt < s.window - 2.0 * max(dt, s.dt):
        flags |= Validity.WINDOW_SHORT
    if gaps:
        flags |= Validity.INPUT_GAPS
    var = bins.var(axis=0)
    half = bins.shape[0] // 2
    v1, v2 = bins[:half].var(axis=0), bins[half:].var(axis=0)
    loud = var > max(float(var.max()) * 1e-3, QUIET_STD ** 2)
    ratio = np.maximum(v1[loud], v2[loud]) / np.maximum(np.minimum(v1[loud], v2[loud]), 1e-300)
    if ratio.size and float(ratio.max()) > NONSTATIONARY_RATIO:
        flags |= Validity.NONSTATIONARY
    rough, total = rough_share(bins, within_by_channel, count)
    rough, total = rough[:FORCE_CHANNELS], total[:FORCE_CHANNELS]
    if np.any(rough > np.maximum(HIGH_FREQUENCY_FRACTION * total, HIGH_FREQUENCY_FLOOR ** 2)):
        flags |= Validity.HIGH_FREQUENCY
    if np.any(loud) and line_share(bins[:, loud]).max() >= LINE_SHARE:
        flags |= Validity.LINE_SPECTRUM
    return int(flags)
