"""Paper-style figures as PNG (matplotlib, no display needed).

Each function takes analysis results, draws one figure and writes it; axes are labelled
with the paper's normalized quantities and their symbols.
"""

from __future__ import annotations

import pathlib

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rocking_monitor.analysis.lyapunov import LyapunovResult  # noqa: E402
from rocking_monitor.analysis.poincare import Section  # noqa: E402
from rocking_monitor.analysis.spectrum import Spectrum  # noqa: E402
from rocking_monitor.analysis.sweep import SweepResult  # noqa: E402
from rocking_monitor.core import SimulationResult  # noqa: E402

COLOURS = {'rest': '#bbbbbb', 'periodic': '#1f77b4', 'quasi-periodic': '#2ca02c',
           'chaotic': '#d62728', 'aperiodic': '#ff7f0e', 'overturned': '#000000'}
SYMBOL = {'A_h': '$A_h$', 'A_v': '$A_v$', 'Omega': r'$\Omega$', 'mu_s': r'$\mu_s$',
          'mu_k': r'$\mu_k$'}


def envelope(x: np.ndarray, y: np.ndarray, bins: int = 4000) -> tuple[np.ndarray, np.ndarray]:
    """A long series as the minimum and maximum of each of ``bins`` runs of samples: the
    same picture as every point at any screen or print width, without drawing millions of
    them (a history of tau 7096 at the paper's step has 1.8 million). NaN gaps stay gaps."""
    n = x.size
    if n <= 2 * bins:
        return x, y
    step = n // bins
    m = (n // step) * step
    xs = x[:m].reshape(-1, step)
    ys = y[:m].reshape(-1, step)
    with np.errstate(all='ignore'):
        lo = np.nanargmin(np.where(np.isnan(ys), np.inf, ys), axis=1)
        hi = np.nanargmax(np.where(np.isnan(ys), -np.inf, ys), axis=1)
    rows = np.arange(xs.shape[0])
    first, second = np.minimum(lo, hi), np.maximum(lo, hi)
    px = np.stack([xs[rows, first], xs[rows, second]], axis=1).ravel()
    py = np.stack([ys[rows, first], ys[rows, second]], axis=1).ravel()
    return np.concatenate([px, x[m:]]), np.concatenate([py, y[m:]])


def _save(fig, path: str | pathlib.Path) -> pathlib.Path:
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches='tight')
    plt.close(fig)
    return path


MIN_SECTION_SPAN = 0.02  # [Theta, dTheta/dtau] the least span a section's axes show


def section_limits(ax, x: np.ndarray, y: np.ndarray) -> None:
    """Axes limits for a Poincare section that span at least ``MIN_SECTION_SPAN``: a
    period-1 orbit's samples agree to round-off, and autoscaling to their 1e-9 spread made
    round-off look like a cloud (chaos)."""
    for values, set_lim in ((x, ax.set_xlim), (y, ax.set_ylim)):
        v = np.asarray(values, dtype=float)
        v = v[np.isfinite(v)]
        if v.size:
            half = max(0.55 * float(np.ptp(v)), 0.5 * MIN_SECTION_SPAN)
            mid = 0.5 * (float(v.min()) + float(v.max()))
            set_lim(mid - half, mid + half)
    ax.ticklabel_format(useOffset=False, style='plain')


def time_history(result: SimulationResult, path, title: str = '',
                 tau_range: tuple[float, float] | None = None, slide: bool = False):
    """Theta (and, with ``slide``, the net slide u/R) against tau, with the SI values on
    the opposite axes (t [s] on top, theta [deg] and the slide [m] on the right)."""
    rows = 2 if slide else 1
    fig, axes = plt.subplots(rows, 1, figsize=(8, 2.6 * rows), sharex=True, squeeze=False)
    b = result.block
    tau = result.tau
    sel = slice(None) if tau_range is None else (tau >= tau_range[0]) & (tau <= tau_range[1])
    axes[0, 0].plot(*envelope(tau[sel], result.theta_norm[sel]), lw=0.6)
    axes[0, 0].set_ylabel(r'$\Theta = \theta/\psi$')
    deg = axes[0, 0].secondary_yaxis('right', functions=(
        lambda th: np.degrees(th * b.psi), lambda d: np.radians(d) / b.psi))
    deg.set_ylabel(r'$\theta$ [deg]')
    top = axes[0, 0].secondary_xaxis('top', functions=(lambda x: x / b.p, lambda t: t * b.p))
    top.set_xlabel('t [s]')
    if slide:
        axes[1, 0].plot(*envelope(tau[sel], (result.u[sel] - result.u[0]) / b.R), lw=0.8,
                        color='C2')
        axes[1, 0].set_ylabel('net slide $u/R$')
        metres = axes[1, 0].secondary_yaxis('right', functions=(lambda q: q * b.R,
                                                                lambda m: m / b.R))
        metres.set_ylabel('net slide [m]')
    axes[-1, 0].set_xlabel(r'normalized time $\tau = p t$')
    axes[0, 0].set_title(title)
    return _save(fig, path)


def psd(spectrum: Spectrum, path, title: str = '', subharmonics: tuple[int, ...] = (2, 3, 4)):
    """Log-scale PSD with the excitation frequency and its subharmonics marked."""
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.semilogy(spectrum.frequency[1:], spectrum.psd[1:], lw=0.7)
    f0 = spectrum.f_excitation
    ax.axvline(f0, color='C3', ls='--', lw=0.8, label=r'$\Omega/2\pi$')
    for k in subharmonics:
        ax.axvline(f0 / k, color='C1', ls=':', lw=0.8, label=rf'$\Omega/{k}$')
    ax.set_xlim(0, 3 * f0)
    ax.set_xlabel(r'frequency [cycles per unit $\tau$]')
    ax.set_ylabel(r'PSD of $\Theta$')
    ax.set_title(title + f'  (window tau {spectrum.tau_start:g}-{spectrum.tau_end:g})')
    ax.legend(fontsize=7, loc='upper right')
    return _save(fig, path)


def poincare(sec: Section, path, title: str = ''):
    fig, ax = plt.subplots(figsize=(5, 4.5))
    ax.plot(sec.theta_norm, sec.theta_norm_dot, ',', color='k', alpha=0.8)
    ax.plot(sec.theta_norm, sec.theta_norm_dot, '.', ms=2, color='k')
    section_limits(ax, sec.theta_norm, sec.theta_norm_dot)
    ax.set_xlabel(r'$\Theta$')
    ax.set_ylabel(r'$d\Theta/d\tau$')
    ax.set_title(title + f'  ({sec.theta_norm.size} points)')
    return _save(fig, path)


def phase_portrait(result: SimulationResult, path, title: str = '',
                   tau_range: tuple[float, float] | None = None):
    fig, ax = plt.subplots(figsize=(5, 4.5))
    tau = result.tau
    sel = slice(None) if tau_range is None else (tau >= tau_range[0]) & (tau <= tau_range[1])
    ax.plot(result.theta_norm[sel], result.theta_norm_dot[sel], lw=0.3)
    ax.set_xlabel(r'$\Theta$')
    ax.set_ylabel(r'$d\Theta/d\tau$')
    ax.set_title(title)
    return _save(fig, path)


def bifurcation(res: SweepResult, path, title: str = ''):
    """Poincare Theta against the swept parameter; overturned points leave a gap (marked),
    points reached through a chaotic transient are marked on the axis. With exponents, a
    lower panel gives the largest exponent per unit tau (every member's at the points run as
    an ensemble)."""
    (name, values), = res.axes.items()
    lam = res.lyapunov_per_period / res.base.period_tau
    with_lam = bool(np.isfinite(lam).any())
    fig, axes = plt.subplots(2 if with_lam else 1, 1, figsize=(8, 5.5 if with_lam else 4),
                             sharex=True, squeeze=False,
                             gridspec_kw={'height_ratios': [2, 1]} if with_lam else None)
    ax = axes[0, 0]
    k = res.theta_norm.shape[1]
    x = np.repeat(values, k)
    ax.plot(x, res.theta_norm.ravel(), ',', color='k')
    ax.plot(x, res.theta_norm.ravel(), '.', ms=0.8, color='k')
    over = res.overturned
    if over.any():
        ax.plot(values[over], np.zeros(over.sum()), 'x', color='C3', ms=3,
                label='overturned (gap)')
    tc = np.asarray(res.transient_chaotic, dtype=bool)
    if tc.any():
        ax.plot(values[tc], np.full(tc.sum(), 0.03), '|', color='C1', ms=6,
                transform=ax.get_xaxis_transform(), label='after a chaotic transient')
    if over.any() or tc.any():
        ax.legend(fontsize=7)
    ax.set_ylabel(r'$\Theta$ at the Poincare samples')
    ax.set_title(title)
    if with_lam:
        low = axes[1, 0]
        for m in res.members[1:]:
            sel = res.ensembled if res.ensembled is not None else np.ones(values.size, bool)
            low.plot(values[sel], (m.lyapunov_per_period / res.base.period_tau)[sel], '.',
                     ms=1.5, color='0.6')
        low.plot(values, lam, '.', ms=2.5, color='k')
        low.axhline(0.0, color='k', lw=0.5)
        low.set_ylabel(r'$\lambda_1$ per unit $\tau$')
        low.set_xlabel(SYMBOL.get(name, name))
    else:
        ax.set_xlabel(SYMBOL.get(name, name))
    return _save(fig, path)


def response_map(res: SweepResult, path, title: str = ''):
    """Response type over two parameters (the safe-region chart)."""
    (xn, xs), (yn, ys) = res.axes.items()
    kinds = list(COLOURS)
    idx = np.array([kinds.index(k) for k in res.kind]).reshape(res.shape)
    fig, ax = plt.subplots(figsize=(7, 5))
    cmap = matplotlib.colors.ListedColormap([COLOURS[k] for k in kinds])
    ax.pcolormesh(xs, ys, idx.T, cmap=cmap, vmin=-0.5, vmax=len(kinds) - 0.5, shading='nearest')
    handles = [matplotlib.patches.Patch(color=COLOURS[k], label=k) for k in kinds
               if k in set(res.kind)]
    ax.legend(handles=handles, fontsize=7, loc='upper left', bbox_to_anchor=(1.0, 1.0))
    ax.set_xlabel(SYMBOL.get(xn, xn))
    ax.set_ylabel(SYMBOL.get(yn, yn))
    ax.set_title(title)
    return _save(fig, path)


def lyapunov(res: LyapunovResult, path, title: str = '', period: float = 1.0):
    """Running estimate of the largest exponent per excitation period."""
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.plot(res.time / period, res.running * period, lw=0.8)
    ax.axhline(0.0, color='k', lw=0.5)
    ax.axhline(res.per_period, color='C3', ls='--', lw=0.8,
               label=f'{res.per_period:.3f} +- {res.stderr * period:.3f} per period')
    ax.set_xscale('log')
    ax.set_xlabel('excitation periods')
    ax.set_ylabel(r'$\lambda_1$ per period')
    ax.set_title(title)
    ax.legend(fontsize=7)
    return _save(fig, path)


def case_figure(result: SimulationResult, spectrum: Spectrum, sec: Section,
                lyap: LyapunovResult | None, path, title: str = '', period: float = 1.0,
                slide: bool = False):
    """The paper's four-panel case figure: time history, PSD, Poincare section and (here)
    the Lyapunov convergence; with ``slide`` the net slide is drawn under the rotation."""
    fig = plt.figure(figsize=(11, 7.5))
    grid = fig.add_gridspec(3, 2, height_ratios=[1, 1, 1.4])
    ax = fig.add_subplot(grid[0, :])
    ax.plot(*envelope(result.tau, result.theta_norm), lw=0.4)
    ax.set_ylabel(r'(a) $\Theta$')
    ax.set_xlabel(r'$\tau$')
    if slide:
        ax2 = ax.twinx()
        ax2.plot(*envelope(result.tau, (result.u - result.u[0]) / result.block.R), lw=0.8,
                 color='C2')
        ax2.set_ylabel('net slide $u/R$', color='C2')
    ax = fig.add_subplot(grid[1, :])
    ax.semilogy(spectrum.frequency[1:], spectrum.psd[1:], lw=0.6)
    f0 = spectrum.f_excitation
    for k, style in ((1, '--'), (2, ':'), (3, ':'), (4, ':')):
        ax.axvline(f0 / k, color='C3' if k == 1 else 'C1', ls=style, lw=0.7)
    ax.set_xlim(0, 3 * f0)
    ax.set_xlabel(r'frequency [cycles / unit $\tau$]; lines: $\Omega/2\pi$ and its '
                  r'1/2, 1/3, 1/4')
    ax.set_ylabel('(b) PSD')
    ax = fig.add_subplot(grid[2, 0])
    ax.plot(sec.theta_norm, sec.theta_norm_dot, '.', ms=1.5, color='k')
    section_limits(ax, sec.theta_norm, sec.theta_norm_dot)
    ax.set_xlabel(r'$\Theta$')
    ax.set_ylabel(r'(c) $d\Theta/d\tau$ (Poincare)')
    ax = fig.add_subplot(grid[2, 1])
    if lyap is not None and lyap.running.size > 1:
        ax.plot(lyap.time / period, lyap.running * period, lw=0.8)
        ax.axhline(0.0, color='k', lw=0.5)
        ax.set_xscale('log')
        ax.set_title(f'lambda_1 = {lyap.per_period:.3f} +- {lyap.stderr * period:.3f} / period',
                     fontsize=8)
    ax.set_xlabel('excitation periods')
    ax.set_ylabel(r'(d) $\lambda_1$ per period')
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return _save(fig, path)
