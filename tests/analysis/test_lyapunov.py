"""Largest Lyapunov exponent: the generic method on systems with known exponents, and the
rocking flow against the Floquet multiplier of its periodic orbit and against chaos."""

import math

import numpy as np
import pytest
from numba import njit

from rocking_monitor.analysis.case import Case
from rocking_monitor.analysis.lyapunov import benettin, rocking_lyapunov
from rocking_monitor.analysis.poincare import PERIODIC, classify, section
from rocking_monitor.core import simulate


@njit(cache=True)
def _lorenz_steps(s, n, dt):
    for _ in range(n):
        k = np.empty((4, 3))
        y = s.copy()
        for j in range(4):
            if j > 0:
                y = s + (0.5 if j < 3 else 1.0) * dt * k[j - 1]
            k[j, 0] = 10.0 * (y[1] - y[0])
            k[j, 1] = y[0] * (28.0 - y[2]) - y[1]
            k[j, 2] = y[0] * y[1] - (8.0 / 3.0) * y[2]
        s += dt / 6.0 * (k[0] + 2 * k[1] + 2 * k[2] + k[3])


class _Flow:
    def __init__(self, steps, x0, d0, interval, n_sub):
        self.steps, self.d0, self.interval, self.n_sub = steps, d0, interval, n_sub
        self.ref = np.array(x0, dtype=float)
        self.steps(self.ref, 2000, interval / n_sub)  # onto the attractor
        self.pert = self.ref + d0 / math.sqrt(len(x0))

    def step(self):
        self.steps(self.ref, self.n_sub, self.interval / self.n_sub)
        self.steps(self.pert, self.n_sub, self.interval / self.n_sub)
        return self.interval

    def separation(self):
        return float(np.linalg.norm(self.pert - self.ref))

    def rescale(self, d):
        self.pert = self.ref + (self.pert - self.ref) * (self.d0 / d)
        return True


def test_lorenz_exponent_is_the_published_one():
    # Lorenz (sigma 10, rho 28, beta 8/3): lambda_1 = 0.9056 (Sprott, Chaos and Time-Series
    # Analysis, 2003)
    f = _Flow(_lorenz_steps, [1.0, 1.0, 1.0], 1e-8, 0.5, 50)
    res = benettin(f.step, f.separation, f.rescale, 4000, 1e-8)
    assert res.per_time == pytest.approx(0.9056, abs=max(0.04, 3 * res.stderr))
    assert res.stderr < 0.05


@njit(cache=True)
def _forced_oscillator(s, n, dt):
    # x'' + x = cos(sqrt(2) t): a quasi-periodic response (state x, v, t)
    for _ in range(n):
        x, v, t = s[0], s[1], s[2]
        k1x, k1v = v, -x + math.cos(math.sqrt(2.0) * t)
        k2x, k2v = v + 0.5 * dt * k1v, -(x + 0.5 * dt * k1x) + math.cos(
            math.sqrt(2.0) * (t + 0.5 * dt))
        k3x, k3v = v + 0.5 * dt * k2v, -(x + 0.5 * dt * k2x) + math.cos(
            math.sqrt(2.0) * (t + 0.5 * dt))
        k4x, k4v = v + dt * k3v, -(x + dt * k3x) + math.cos(math.sqrt(2.0) * (t + dt))
        s[0] = x + dt / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x)
        s[1] = v + dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        s[2] = t + dt


def test_quasi_periodic_flow_has_zero_exponent():
    f = _Flow(_forced_oscillator, [0.0, 0.0, 0.0], 1e-8, 1.0, 20)
    f.pert[2] = f.ref[2]  # time is not a state direction
    res = benettin(f.step, f.separation, f.rescale, 3000, 1e-8)
    assert abs(res.per_time) < 0.005


PERIODIC_CASE = Case(A_h=3.0, Omega=15.708)       # damped, (1,1)
CHAOTIC_CASE = Case(A_h=3.0, A_v=2.5, Omega=10.0)  # the paper's Fig. 10, Housner's law


def _floquet_exponent(case):
    """ln of the largest Floquet multiplier of the (1,1) orbit, by central differences of
    the stroboscopic map at its fixed point: an estimate independent of the two-trajectory
    method."""
    sec = section(case, 400, 2)
    assert classify(sec).kind == PERIODIC
    block, exc, opts = case.block(), case.excitation(), case.options()
    T = 2 * math.pi / exc.omega_h
    t0 = sec.tau[-1] / block.p
    x0 = np.array([sec.theta_norm[-1], sec.theta_norm_dot[-1]])
    scale = np.array([block.psi, block.psi * block.p])

    def strobe_map(x):
        r = simulate(block, exc, t0 + T, opts, t0=t0, theta0=x[0] * scale[0],
                     theta_dot0=x[1] * scale[1], record_every=10 ** 9)
        return np.array([r.final.theta_norm, r.final.theta_norm_dot])

    assert np.allclose(strobe_map(x0), x0, atol=1e-7)
    h = 1e-6
    J = np.column_stack([(strobe_map(x0 + h * e) - strobe_map(x0 - h * e)) / (2 * h)
                         for e in np.eye(2)])
    return math.log(max(abs(np.linalg.eigvals(J))))


def test_periodic_rocking_exponent_equals_its_floquet_multiplier():
    res = rocking_lyapunov(PERIODIC_CASE, 3000, n_transient=400)
    floquet = _floquet_exponent(PERIODIC_CASE)
    assert floquet < -0.05
    assert res.per_period == pytest.approx(floquet, rel=0.02, abs=3 * res.stderr *
                                           PERIODIC_CASE.period_tau)


def test_chaotic_rocking_has_a_positive_exponent_independent_of_d0():
    a = rocking_lyapunov(CHAOTIC_CASE, 4000, d0=1e-8)
    b = rocking_lyapunov(CHAOTIC_CASE, 4000, d0=1e-7)
    assert a.per_period > 0.2 and a.stderr * CHAOTIC_CASE.period_tau < 0.05
    assert a.per_period == pytest.approx(b.per_period, abs=0.05)
    sec = section(CHAOTIC_CASE, 300, 300)
    assert classify(sec, a.per_time, lyapunov_stderr=a.stderr).kind == 'chaotic'
