"""The true maxima of |theta| and of the energy ratio inside a step (dense output).

A maximum inside a long step is first placed by the step's Hermite interpolant (theta from
its values, rates and accelerations at both ends; the energy ratio from its values and rates),
then taken from a real step to that place, corrected by the parabola through the probe
(``q + q'^2 / (2 |q''|)``), so the reported peak is exact to well inside the integration
tolerance whatever the step. Only a maximum that would raise the running maximum is probed.
The net slide needs no search: ``u`` turns only where the slip velocity is zero, which is an
event (slip stop) or a mode without slip.
"""

import math

from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.detect import cubic_extremum
from rocking_monitor.core.kernels.dynamics import energy_ratio_and_rate, g_eff_rate
from rocking_monitor.core.kernels.jit import kernel
from rocking_monitor.core.kernels.locate import hermite_coefficients, hermite_root
from rocking_monitor.core.kernels.stages import stage
from rocking_monitor.core.kernels.steppers import step

PEAK_ITERATIONS = 4  # secant steps on the energy ratio's rate (each a real step)


@kernel
def eta_and_rate(theta, omega, alpha, g_eff, t, exc, P):
    """Energy ratio and its time derivative [1/s] at a rocking state."""
    psi = P[lay.P_PSI]
    return energy_ratio_and_rate(theta, omega, alpha, g_eff, g_eff_rate(exc, t), P[lay.P_R], psi,
                                 math.cos(psi))


@kernel
def theta_peak(start, dt, end, exc, P, max_tn):
    """Running maximum of ``|theta| / psi`` with the peak inside the rocking step of size
    ``dt`` from ``start`` (a ``StepStart``) to ``end`` ``(th1, om1, al1)`` (if ``|theta|``
    turns there and would beat ``max_tn``)."""
    sigma, th, om, al = start.sigma, start.th, start.om, start.k1om
    th1, om1, al1 = end
    if not (sigma * om > 0.0 and sigma * om1 <= 0.0):
        return max_tn
    psi = P[lay.P_PSI]
    t_peak = hermite_root(0.0, sigma * om, sigma * al, math.nan, dt, sigma * om1, sigma * al1,
                          math.nan, 0.0)
    s = t_peak / dt
    k0, k1, k2, k3, k4, k5 = hermite_coefficients(dt, sigma * th, sigma * om, sigma * al,
                                                  sigma * th1, sigma * om1, sigma * al1)
    estimate = k0 + s * (k1 + s * (k2 + s * (k3 + s * (k4 + s * k5))))
    if estimate / psi <= max_tn or not (0.0 < t_peak < dt):
        return max_tn
    r = step(start, t_peak, exc, P)
    e = stage(start.mode, sigma, start.nu, r[lay.R_TH], r[lay.R_OM], r[lay.R_V], r[lay.R_AH],
              r[lay.R_G], r[lay.R_PHIDD], P)
    q = sigma * r[lay.R_TH]
    dq = sigma * r[lay.R_OM]
    ddq = sigma * e[lay.G_DOM]
    peak = q + dq * dq / (2.0 * -ddq) if ddq < 0.0 else q
    return max(max_tn, peak / psi)


@kernel
def eta_peak(start, dt, ends, exc, P, max_eta):
    """Running maximum of the energy ratio with the peak inside the step of size ``dt`` from
    ``start`` (a ``StepStart``), given the ratio and its rate at both ends ``(eta0, deta0,
    eta1, deta1)`` (if the ratio turns there and would beat ``max_eta``)."""
    eta0, deta0, eta1, deta1 = ends
    if not (deta0 > 0.0 and deta1 < 0.0) or math.isnan(eta0) or math.isnan(eta1):
        return max_eta
    s, estimate, curv = cubic_extremum(eta0, deta0 * dt, eta1, deta1 * dt, True)
    if s < 0.0 or estimate <= max_eta:
        return max_eta
    # the rate's zero by secant steps on real steps from the step's start, the interpolant's
    # curvature only as the first slope: its error at long steps under-reported the peak
    t_a = s * dt
    eta_a, deta_a = _eta_probe(start, t_a, exc, P)
    ddeta = curv / (dt * dt)
    for _ in range(PEAK_ITERATIONS):
        if not ddeta < 0.0 or deta_a == 0.0:
            break
        t_b = min(max(t_a - deta_a / ddeta, 0.0), dt)
        if t_b == t_a:
            break
        eta_b, deta_b = _eta_probe(start, t_b, exc, P)
        slope = (deta_b - deta_a) / (t_b - t_a)
        if eta_b >= eta_a or deta_b * deta_b < deta_a * deta_a:
            t_a, eta_a, deta_a = t_b, eta_b, deta_b
        if slope < 0.0:
            ddeta = slope
        if deta_a * deta_a <= 2e-15 * -ddeta * max(1.0, abs(eta_a)):
            break
    peak = eta_a + deta_a * deta_a / (2.0 * -ddeta) if ddeta < 0.0 else eta_a
    if math.isnan(peak):
        return max_eta
    return max(max_eta, peak)


@kernel
def _eta_probe(start, dt, exc, P):
    """The energy ratio and its rate [1/s] after a real step of ``dt`` from ``start``."""
    r = step(start, dt, exc, P)
    e = stage(start.mode, start.sigma, start.nu, r[lay.R_TH], r[lay.R_OM], r[lay.R_V],
              r[lay.R_AH], r[lay.R_G], r[lay.R_PHIDD], P)
    return eta_and_rate(r[lay.R_TH], r[lay.R_OM], e[lay.G_DOM], r[lay.R_G], start.t + dt, exc,
                        P)
