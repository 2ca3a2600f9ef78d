"""The compiled core against the plain scipy reference and independent closed forms."""

import math

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson
from scipy.optimize import brentq

from rocking_monitor.core import Block, Harmonic, ModelOptions, simulate
from rocking_monitor.core import codes as c
from rocking_monitor.core.block import parameter_vector
from rocking_monitor.core.kernels.dynamics import rock_forces, rock_slide_accels
from tests.reference import newton_euler, rock_reference, rock_slide_reference, slide_reference


def test_mode_accelerations_match_newton_euler_at_random_states():
    rng = np.random.default_rng(11)
    for _ in range(3000):
        block = Block(rng.uniform(0.2, 2.0), rng.uniform(0.5, 5.0), mu_s=1.2,
                      mu_k=rng.uniform(0.0, 1.0))
        P = parameter_vector(block)
        sigma, nu = rng.choice([-1.0, 1.0]), rng.choice([-1.0, 1.0])
        theta = sigma * rng.uniform(0.0, 0.5 * math.pi)
        omega = rng.normal(0.0, 2.0)
        a_h, g_eff = rng.normal(0.0, 5.0), block.g + rng.normal(0.0, 3.0)
        phi_dd = rng.choice([0.0, rng.normal(0.0, 1.0)])  # the deck's angular acceleration
        alpha, f_x, f_y = rock_forces(sigma, theta, omega, a_h, g_eff, phi_dd, P)
        z = newton_euler('rock', sigma, 0.0, theta, omega, a_h, g_eff, block, phi_dd)
        np.testing.assert_allclose([alpha, f_x, f_y], z[[2, 3, 4]], rtol=1e-9, atol=1e-9)
        alpha, u_ddot, f_y, _ = rock_slide_accels(sigma, nu, theta, omega, a_h, g_eff, phi_dd,
                                                  P)
        z = newton_euler('slide', sigma, nu, theta, omega, a_h, g_eff, block, phi_dd)
        np.testing.assert_allclose([alpha, f_y], z[[2, 4]], rtol=1e-9, atol=1e-9)
        q = block.psi - sigma * theta
        u_ref = z[0] + block.R * (math.cos(q) * z[2] + sigma * math.sin(q) * omega ** 2)
        assert u_ddot == pytest.approx(u_ref, rel=1e-9, abs=1e-9)


def test_forced_rocking_with_impacts_matches_reference():
    block = Block(1.0, 4.0)  # no sliding
    exc = Harmonic.paper(block, A_h=1.5, Omega=3.0, Phi=0.3)
    theta0 = 0.3 * block.psi
    t_end = 6.0
    ref_impacts, _ = rock_reference(block, exc, t_end, theta0)
    run = simulate(block, exc, t_end, ModelOptions(step_tau=0.002), theta0=theta0)
    imp = run.events.kind == c.EVENT_IMPACT
    assert imp.sum() == len(ref_impacts) >= 3
    np.testing.assert_allclose(run.events.t[imp], ref_impacts[:, 0], rtol=0, atol=1e-8)
    np.testing.assert_allclose(run.events.omega_post[imp], ref_impacts[:, 2], rtol=1e-7)


TIGHT_DOP853 = ModelOptions(method='dop853', rtol=1e-12, atol=1e-14, step_tau=0.5)  # long steps


@pytest.mark.parametrize('options', [None, TIGHT_DOP853])
def test_slide_phase_matches_reference(options):
    block = Block(1.0, 2.0, mu_s=0.3, mu_k=0.2)
    exc = Harmonic(a_h_amp=1.0, omega_h=2.0, a_v_amp=1.0, omega_v=3.0)
    t_stop, u_ref, _ = slide_reference(block, exc, 0.0, 1.5, 5.0)
    run = simulate(block, exc, 5.0, options, u_dot0=1.5)
    stop = run.events.t[run.events.mode_from == c.Mode.SLIDE][0]
    assert stop == pytest.approx(t_stop, abs=1e-9)
    k = np.searchsorted(run.t, stop)
    assert run.u[k] == pytest.approx(u_ref, abs=1e-9)


@pytest.mark.parametrize('options', [ModelOptions(step_tau=0.002), TIGHT_DOP853])
def test_rock_slide_phase_matches_reference(options):
    block = Block(1.0, 4.0, mu_s=0.3, mu_k=0.3)
    exc = Harmonic.paper(block, A_h=2.0, Omega=6.0, A_v=1.0)
    sigma, nu, theta0, omega0, v0 = 1.0, 1.0, 0.4 * block.psi, 0.5, 0.8
    t_ref, th_ref, om_ref, u_ref, v_ref = rock_slide_reference(
        block, exc, sigma, nu, theta0, omega0, v0, 3.0)
    run = simulate(block, exc, 3.0, options, theta0=theta0, theta_dot0=omega0, u_dot0=v0)
    assert run.mode[0] == c.Mode.ROCK_SLIDE
    first = run.events.t[0]
    assert first == pytest.approx(t_ref, abs=1e-9)
    k = np.searchsorted(run.t, first)
    np.testing.assert_allclose([run.theta[k], run.u[k]], [th_ref, u_ref], atol=1e-9)


def test_pure_sliding_matches_closed_form_stick_slip():
    """Harmonic base motion, a squat block: rest, slide, stop, re-stick or reverse."""
    block = Block(2.0, 1.0, mu_s=0.3, mu_k=0.2)
    g, A, w = block.g, 0.5 * block.g, 2.0
    exc = Harmonic(a_h_amp=A, omega_h=w)
    run = simulate(block, exc, 12.0)

    def velocity(t, t0, v0, nu):  # closed form of u'' = -A sin(w t) - nu mu_k g
        return v0 + A / w * (math.cos(w * t) - math.cos(w * t0)) - nu * block.mu_k * g * (t - t0)

    def position(t, t0, u0, v0, nu):
        return (u0 + (v0 - A / w * math.cos(w * t0)) * (t - t0)
                + A / w ** 2 * (math.sin(w * t) - math.sin(w * t0))
                - 0.5 * nu * block.mu_k * g * (t - t0) ** 2)

    # Phases from the closed form: stick until |a_h| = mu_s g, then slide until v = 0 ...
    t, u, expected = 0.0, 0.0, []
    while t < 11.0:
        t_start = brentq(lambda s: abs(A * math.sin(w * s)) - block.mu_s * g, t + 1e-9,
                         t + math.pi / (2 * w)) if abs(A * math.sin(w * t)) < block.mu_s * g \
            else t
        nu = -math.copysign(1.0, math.sin(w * t_start))
        probe = t_start + 1e-6
        while nu * velocity(probe, t_start, 0.0, nu) > 0:
            probe += 0.01
        t_stop = brentq(velocity, probe - 0.01, probe, args=(t_start, 0.0, nu))
        u = position(t_stop, t_start, u, 0.0, nu)
        expected.append((t_start, t_stop, u))
        t = t_stop
    ev = run.events
    starts = ev.t[ev.mode_to == c.Mode.SLIDE]
    stops = ev.t[ev.mode_from == c.Mode.SLIDE]
    n = min(len(expected), len(stops))
    assert n >= 4
    np.testing.assert_allclose(starts[:n], [e[0] for e in expected[:n]], atol=1e-9)
    np.testing.assert_allclose(stops[:n], [e[1] for e in expected[:n]], atol=1e-9)
    u_at_stops = [run.u[np.searchsorted(run.t, s)] for s in stops[:n]]
    np.testing.assert_allclose(u_at_stops, [e[2] for e in expected[:n]], atol=1e-9)


def test_work_energy_identity_along_rock_slide():
    """dE/dt = -a_h x' - a_v y' + f_x u' (spec §2) integrated along a rock-slide trajectory."""
    block = Block(1.0, 4.0, mu_s=0.3, mu_k=0.3)
    exc = Harmonic.paper(block, A_h=2.0, Omega=6.0, A_v=1.0)
    run = simulate(block, exc, 0.4, ModelOptions(step_tau=0.0005), theta0=0.4 * block.psi,
                   theta_dot0=0.5, u_dot0=2.5)
    keep = run.mode == c.Mode.ROCK_SLIDE
    first_change = np.argmin(keep) if not keep.all() else keep.size
    sl = slice(0, first_change)
    t, th, om, v = run.t[sl], run.theta[sl], run.theta_dot[sl], run.u_dot[sl]
    sigma = run.sigma[sl]
    P = parameter_vector(block)
    R, psi, g = block.R, block.psi, block.g
    q = psi - sigma * th
    x_dot = v - R * np.cos(q) * om
    y, y_dot = R * np.cos(q), sigma * R * np.sin(q) * om
    E = 0.5 * (x_dot ** 2 + y_dot ** 2) + R * R / 6.0 * om ** 2 + g * y
    a_h, a_v = exc(t)
    f_x = np.array([-1.0 * rock_slide_accels(s, 1.0, a, b, ah, g + av, 0.0, P)[2] * block.mu_k
                    for s, a, b, ah, av in zip(sigma, th, om, a_h, a_v)])
    power = -a_h * x_dot - a_v * y_dot + f_x * v
    work = cumulative_simpson(power, x=t, initial=0.0)
    assert t.size > 100
    np.testing.assert_allclose(E - E[0], work, rtol=0, atol=1e-9 * np.max(np.abs(E)))
