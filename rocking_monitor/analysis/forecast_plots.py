"""Figures of the forecast as PNG (matplotlib, no display needed): probabilities over a bag
beside what happened, the reliability diagram, and the operability chart."""

from __future__ import annotations

import math
import pathlib
from collections.abc import Sequence

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rocking_monitor.analysis.calibration import ReliabilityBin  # noqa: E402
from rocking_monitor.analysis.operability import Operability  # noqa: E402

EVENT_LABELS = ('P(overturn)', 'P(clearance)', 'P(WARNING)')
EVENT_COLOURS = ('#c81414', '#3cb478', '#f0b428')


def _save(fig, path: str | pathlib.Path) -> pathlib.Path:
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def forecast_history(t: np.ndarray, p: np.ndarray, low: np.ndarray, high: np.ndarray,
                     actual: np.ndarray, names: Sequence[str], horizon: float,
                     path: str | pathlib.Path, overturned_at: Sequence[float] = (),
                     title: str = '', flagged: np.ndarray | None = None) -> pathlib.Path:
    """Per object, the forecast probabilities ``p`` (k, n, 3) with Wilson bands over the
    forecast times ``t`` (k,) [s], and as markers what happened within each horizon
    (``actual``: 0/1, NaN when the bag ended first); a line where the object overturned.
    ``flagged`` (k, n) bool: forecasts that may raise no alert (not valid, or members
    outside the model), drawn hollow on a grey band."""
    n = len(names)
    flagged = np.zeros((len(t), n), dtype=bool) if flagged is None else np.asarray(flagged)
    half = 0.5 * _spacing(t) if flagged.any() else 0.0  # [s] a flagged forecast's band
    fig, axes = plt.subplots(n, 1, figsize=(10, 2.6 * n + 0.6), sharex=True, squeeze=False)
    for i, (ax, name) in enumerate(zip(axes[:, 0], names)):
        bad = flagged[:, i]
        for tf in t[bad]:
            ax.axvspan(tf - half, tf + half, color='0.85', lw=0)
        for e, (label, colour) in enumerate(zip(EVENT_LABELS, EVENT_COLOURS)):
            ax.fill_between(t, low[:, i, e], high[:, i, e], color=colour, alpha=0.2, lw=0)
            ax.plot(t, p[:, i, e], '-o', ms=3, color=colour, label=label)
            ax.plot(t[bad], p[bad, i, e], 'o', ms=6, mfc='white', mec=colour, ls='none',
                    label='flagged: no alert' if e == 0 and bad.any() else None)
            seen = np.isfinite(actual[:, i, e])
            ax.plot(t[seen], actual[seen, i, e] * (1.04 + 0.03 * e), 'v', color=colour,
                    ms=5, ls='none', label=f'{label[2:-1]} happened' if e == 0 else None)
        if i < len(overturned_at) and math.isfinite(overturned_at[i]):
            ax.axvline(overturned_at[i], color='k', lw=1)
            ax.text(overturned_at[i], 0.5, ' overturned', fontsize=8)
        ax.set_ylim(-0.03, 1.15)
        ax.set_ylabel(f'{name}\nprobability')
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc='upper left', fontsize=7, ncol=4)
    axes[-1, 0].set_xlabel('forecast time [s]; markers at 1: the event happened within '
                           f'{horizon:g} s, at 0: it did not')
    fig.suptitle(title or f'forecast over the bag (horizon {horizon:g} s)')
    fig.tight_layout()
    return _save(fig, path)


def _spacing(t: np.ndarray) -> float:
    """[s] the width of a forecast's grey band: the smallest spacing of the forecast
    times, or 2 % of the axis for a single one."""
    gaps = np.diff(np.sort(t))
    gaps = gaps[gaps > 0]
    return float(gaps.min()) if gaps.size else max(1.0, 0.02 * abs(float(t[0])))


def reliability_diagram(bins: dict[str, list[ReliabilityBin]], path: str | pathlib.Path,
                        title: str = '') -> pathlib.Path:
    """Observed frequency against mean forecast per bin (Wilson intervals), one panel per
    event; the diagonal is perfect calibration, marker area the number of forecasts."""
    fig, axes = plt.subplots(1, len(bins), figsize=(4.2 * len(bins), 4.2), squeeze=False)
    for ax, (event, rows) in zip(axes[0], bins.items()):
        ax.plot([0, 1], [0, 1], 'k--', lw=0.8)
        if rows:
            x = np.array([b.mean_forecast for b in rows])
            y = np.array([b.observed for b in rows])
            lo = np.array([b.observed_interval[0] for b in rows])
            hi = np.array([b.observed_interval[1] for b in rows])
            ax.errorbar(x, y, yerr=[y - lo, hi - y], fmt='none', ecolor='#555555', capsize=3)
            ax.scatter(x, y, s=[20 + 4 * b.count for b in rows], zorder=3)
            for b in rows:
                ax.annotate(str(b.count), (b.mean_forecast, b.observed), fontsize=7,
                            xytext=(4, -10), textcoords='offset points')
        ax.set_xlim(-0.02, 1.02)
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel('forecast probability (bin mean)')
        ax.set_ylabel('observed frequency')
        ax.set_title(event)
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def operability_chart(op: Operability, path: str | pathlib.Path, limit: float = 0.05,
                      event: str = 'overturn') -> pathlib.Path:
    """P(event within the duration) over (Tp, Hs), one row per object and one column per
    heading; each cell shows the probability and its Wilson interval, and cells whose
    upper bound is below ``limit`` are outlined: operable with that confidence."""
    counts = op.overturned if event == 'overturn' else op.clearance
    p = counts / op.members
    lo, hi = op.interval(counts)
    n, c = len(op.names), op.heading.size
    fig, axes = plt.subplots(n, c, figsize=(max(6.5, 1.3 * op.tp.size * c + 2.5),
                                            max(2.4, 0.8 * op.hs.size) * n + 1.2),
                             squeeze=False, constrained_layout=True)
    image = None
    for i, name in enumerate(op.names):
        for j in range(c):
            ax = axes[i, j]
            grid = p[:, :, j, i]
            image = ax.imshow(grid, origin='lower', cmap='RdYlGn_r', vmin=0.0, vmax=1.0,
                              aspect='auto')
            for a in range(op.hs.size):
                for b in range(op.tp.size):
                    ax.text(b, a, f'{grid[a, b]:.2f}\n[{lo[a, b, j, i]:.2f}, '
                            f'{hi[a, b, j, i]:.2f}]', ha='center', va='center', fontsize=7)
                    if hi[a, b, j, i] < limit:
                        ax.add_patch(plt.Rectangle((b - 0.5, a - 0.5), 1, 1, fill=False,
                                                   ec='#1f3fbf', lw=2.5))
            ax.set_xticks(range(op.tp.size), [f'{v:g}' for v in op.tp])
            ax.set_yticks(range(op.hs.size), [f'{v:g}' for v in op.hs])
            ax.set_xlabel('Tp [s]')
            ax.set_ylabel('Hs [m]')
            ax.set_title(f'{name}, heading {math.degrees(op.heading[j]):.0f} deg', fontsize=9)
    fig.colorbar(image, ax=axes, shrink=0.8,
                 label=f'P({event} within {op.duration:g} s), {op.members} records per cell')
    fig.suptitle(f'operability: P({event}) per sea state\noutlined: below {limit:g} with 95 % '
                 'confidence', fontsize=10)
    return _save(fig, path)
