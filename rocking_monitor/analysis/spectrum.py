"""Power spectral density of a response (Welch), in normalized time.

The series of a run is sampled at every integration step and at every event, so it is not
uniform; it is interpolated linearly onto a uniform grid of ``dtau`` (the paper's 0.004 by
default) over the window ``[tau_start, tau_end]`` (the paper: 3000 to 7096), then Welch's
method (Hann window, segments of ``segment_tau``, half overlap) gives the one-sided PSD of
``Theta``. Frequencies are in cycles per unit normalized time; ``Omega / (2 pi)`` is the
excitation's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.signal import welch

from rocking_monitor.analysis.case import Case, run
from rocking_monitor.core import SimulationResult


@dataclass
class Spectrum:
    """``frequency`` [cycles per unit tau], ``psd`` [Theta^2 per (cycle/tau)], the excitation
    frequency ``f_excitation`` and the window used."""

    frequency: np.ndarray
    psd: np.ndarray
    f_excitation: float
    tau_start: float
    tau_end: float

    def peak_frequency(self) -> float:
        """Frequency of the largest peak (DC excluded)."""
        i = 1 + int(np.argmax(self.psd[1:]))
        return float(self.frequency[i])

    def spectral_flatness(self, band: tuple[float, float] | None = None) -> float:
        """Geometric over arithmetic mean of the PSD in ``band`` (default: 0 to 4
        excitation frequencies): near 0 for lines (periodic), larger for broadband."""
        lo, hi = band or (0.0, 4.0 * self.f_excitation)
        sel = (self.frequency > lo) & (self.frequency <= hi) & (self.psd > 0)
        p = self.psd[sel]
        if p.size == 0:
            return math.nan
        return float(np.exp(np.mean(np.log(p))) / np.mean(p))


def response_psd(result: SimulationResult, Omega: float, tau_start: float = 3000.0,  # noqa: N803
                 tau_end: float = 7096.0, dtau: float = 0.004,
                 segment_tau: float = 512.0) -> Spectrum:
    """PSD of ``Theta = theta / psi`` over ``[tau_start, tau_end]`` of a run (see module)."""
    tau = result.tau
    if not (0.0 <= tau_start < tau_end <= tau[-1] + 1e-9):
        raise ValueError(f'window [{tau_start}, {tau_end}] must lie inside the run '
                         f'[0, {tau[-1]:.6g}] in normalized time')
    grid = np.arange(tau_start, tau_end, dtau)
    theta = np.interp(grid, tau, result.theta_norm)
    nper = min(grid.size, int(round(segment_tau / dtau)))
    f, p = welch(theta, fs=1.0 / dtau, window='hann', nperseg=nper, noverlap=nper // 2,
                 detrend='constant', scaling='density')
    return Spectrum(frequency=f, psd=p, f_excitation=Omega / (2.0 * math.pi),
                    tau_start=tau_start, tau_end=tau_end)


def case_psd(case: Case, tau_start: float = 3000.0, tau_end: float = 7096.0,
             **kw: float) -> tuple[SimulationResult, Spectrum]:
    """Run ``case`` to ``tau_end`` and take the PSD of the window."""
    result = run(case, tau_end + 1e-6)
    return result, response_psd(result, case.Omega, tau_start, tau_end, **kw)
