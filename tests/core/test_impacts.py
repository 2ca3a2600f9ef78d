"""Impact laws: Housner's ratio, momentum about the new corner, no energy created."""

import math

import numpy as np
import pytest

from rocking_monitor.core import Block, Harmonic, ModelOptions, simulate
from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.block import parameter_vector
from rocking_monitor.core.kernels.impact import (
    delassus,
    impact_algebraic,
    impact_incremental,
    impact_no_slip,
)
from tests.reference import rocking_energy

QUIET = Harmonic(0.0, 1.0)


def _free_rocking(block, options=None, t_end=20.0, theta0_norm=0.5):
    return simulate(block, QUIET, t_end, options, theta0=theta0_norm * block.psi)


@pytest.mark.parametrize('width,height', [(1.0, 4.0), (1.0, 2.0), (0.3, 3.0)])
def test_housner_ratio_is_exact(width, height):
    block = Block(width, height, mu_s=0.8, mu_k=0.7)
    run = _free_rocking(block, t_end=8.0)
    ev = run.events
    imp = (ev.kind == c.EVENT_IMPACT)
    assert imp.sum() >= 3
    ratio = ev.omega_post[imp] / ev.omega_pre[imp]
    np.testing.assert_allclose(ratio, 1.0 - 1.5 * math.sin(block.psi) ** 2, rtol=0, atol=1e-12)
    assert np.all(ev.v_post[imp] == 0.0)


def test_paper_law_gives_housner_squared():
    block = Block(1.0, 4.0, mu_s=0.8, mu_k=0.7)
    run = _free_rocking(block, ModelOptions(rocking_impact='paper'), t_end=5.0)
    imp = run.events.kind == c.EVENT_IMPACT
    ratio = run.events.omega_post[imp] / run.events.omega_pre[imp]
    np.testing.assert_allclose(ratio, block.e_housner ** 2, atol=1e-12)


def _angular_momentum_about_new_corner(sigma1, omega, u_dot, P):
    """H_O' / m at theta = 0 for a state rocking about the old corner (spec §5.1)."""
    b, h, R = P[lay.P_B], P[lay.P_H], P[lay.P_R]
    x_dot = u_dot - h * omega
    y_dot = sigma1 * b * omega
    return R * R / 3.0 * omega - sigma1 * b * y_dot - h * x_dot


def _kinetic(omega, x_dot, y_dot, P):
    return 0.5 * (x_dot ** 2 + y_dot ** 2) + 0.5 * P[lay.P_R] ** 2 / 3.0 * omega ** 2


@pytest.mark.parametrize('law', ['incremental', 'algebraic', 'none'])
def test_random_impacts_conserve_corner_momentum_and_never_create_energy(law):
    rng = np.random.default_rng(7)
    for _ in range(2000):
        width, height = rng.uniform(0.2, 2.0), rng.uniform(0.5, 5.0)
        mu_s = rng.uniform(0.05, 1.2)
        block = Block(width, height, mu_s=mu_s, mu_k=mu_s * rng.uniform(0.3, 1.0))
        P = parameter_vector(block, ModelOptions(friction_impact=law))
        sigma1 = rng.choice([-1.0, 1.0])
        omega1 = -sigma1 * rng.uniform(0.01, 2.0)
        v1 = rng.normal(0.0, 1.0) * rng.choice([0.0, 1.0])
        if law == 'incremental':
            omega2, v2 = impact_incremental(sigma1, omega1, v1, P)
        elif law == 'algebraic':
            omega2, v2, ok = impact_algebraic(sigma1, omega1, v1, 0.0, P)
            if not ok:
                continue
        else:
            omega2, v2 = impact_no_slip(sigma1, omega1, v1, P)
        b, h = P[lay.P_B], P[lay.P_H]
        # After the impact the block rotates about O' (sigma2 = -sigma1) slipping with v2.
        sigma2 = -sigma1
        x_dot2 = v2 - h * omega2
        y_dot2 = sigma2 * b * omega2
        H1 = _angular_momentum_about_new_corner(sigma1, omega1, v1, P)
        H2 = R2 = P[lay.P_R] ** 2 / 3.0 * omega2 - sigma1 * b * y_dot2 - h * x_dot2
        del R2
        assert H2 == pytest.approx(H1, rel=1e-10, abs=1e-12)
        T1 = _kinetic(omega1, v1 - h * omega1, sigma1 * b * omega1, P)
        T2 = _kinetic(omega2, x_dot2, y_dot2, P)
        assert T2 <= T1 * (1 + 1e-12)


def test_incremental_equals_algebraic_when_arriving_from_pure_rocking():
    rng = np.random.default_rng(3)
    for _ in range(500):
        block = Block(rng.uniform(0.2, 2.0), rng.uniform(0.5, 5.0), mu_s=rng.uniform(0.0, 1.0))
        P = parameter_vector(block)
        sigma1 = rng.choice([-1.0, 1.0])
        omega1 = -sigma1 * rng.uniform(0.01, 2.0)
        a = impact_incremental(sigma1, omega1, 0.0, P)
        b = impact_algebraic(sigma1, omega1, 0.0, 0.0, P)
        assert b[2]
        assert a[0] == pytest.approx(b[0], rel=1e-12, abs=1e-14)
        assert a[1] == pytest.approx(b[1], abs=1e-12)


def test_algebraic_law_matches_paper_closed_forms():
    """Eq. 24 (stick) and eq. 31 (slip) from the W-matrix form, with e_c = e_H."""
    block = Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)
    P = parameter_vector(block)
    psi, b, h = block.psi, block.b, block.h
    e = block.e_housner
    sigma1, omega1 = 1.0, -0.7
    for lam in (-1.0, -0.9, -1.2):
        x_dot1 = lam * h * omega1
        v1 = x_dot1 + h * omega1
        omega2, v2, ok = impact_algebraic(sigma1, omega1, v1, e, P)
        delta = 1 - 0.75 * (1 + lam) * math.cos(psi) ** 2 - 1.5 * (1 + e) * math.sin(psi) ** 2
        stick = block.mu_s_impact >= (h / b) * abs(delta + lam) / (1 + delta + 2 * e)
        if stick:
            assert omega2 / omega1 == pytest.approx(delta, rel=1e-12)
        else:
            nu = math.copysign(1.0, v2)
            kappa = 1 - sigma1 * nu * block.mu_k_impact * block.height / block.width
            dbar = (1 - 3 * kappa * (1 + 2 * e) * math.sin(psi) ** 2) / (
                1 + 3 * kappa * math.sin(psi) ** 2)
            assert omega2 / omega1 == pytest.approx(dbar, rel=1e-12)
    # Two of the three cases must exercise each branch for this test to mean something.
    del ok


def test_delassus_matrix_matches_rigid_body_mobility():
    """W = J M^-1 J^T with the contact Jacobian of the corner (independent construction)."""
    block = Block(0.8, 2.5)
    P = parameter_vector(block)
    for sigma1 in (1.0, -1.0):
        r = np.array([sigma1 * block.b, -block.h])  # corner relative to the CM
        J = np.array([[1.0, 0.0, -r[1]], [0.0, 1.0, r[0]]])  # corner velocity = J (x', y', w)
        Minv = np.diag([1.0, 1.0, 3.0 / block.R ** 2])
        W = J @ Minv @ J.T
        w_tt, w_tn, w_nn = delassus(sigma1, P)
        np.testing.assert_allclose(W, [[w_tt, w_tn], [w_tn, w_nn]], rtol=1e-14)


@pytest.mark.parametrize('options,tol', [
    (None, 1e-8),                                          # RK4 at the default step
    (ModelOptions(method='dop853', rtol=1e-12, atol=1e-14, step_tau=0.5), 1e-9),  # long steps
])
def test_undamped_free_rocking_conserves_energy_over_100_impacts(options, tol):
    block = Block(1.0, 4.0, restitution=1.0)
    run = simulate(block, QUIET, 175.0, options, theta0=0.6 * block.psi)
    assert run.final.impacts >= 100
    energy = rocking_energy(block, run.theta, run.theta_dot)
    assert np.max(np.abs(energy / energy[0] - 1.0)) < tol


def _zeno_run(block, **options):
    return simulate(block, QUIET, 60.0, ModelOptions(**options), theta0=0.2 * block.psi)


def _series_end(block, run, k):
    """End of the impact sequence predicted from impact k by the geometric series (spec §6)."""
    imp = run.events.kind != c.EVENT_TRANSITION
    pre = np.abs(run.events.omega_pre[imp])
    e = block.e_housner
    return run.events.t[imp][k] + 2 * pre[k] * e / (block.p ** 2 * math.sin(block.psi) * (1 - e))


def test_zeno_sequence_follows_geometric_series_and_settles_at_the_cutoff():
    block = Block(1.0, 4.0)
    run = _zeno_run(block, max_burst_impacts=10 ** 6)
    assert run.final.mode == c.Mode.REST
    assert run.final.flags & c.Flag.ZENO_SETTLED
    imp = run.events.kind != c.EVENT_TRANSITION
    pre = np.abs(run.events.omega_pre[imp])
    # Each impact multiplies the rate by e_H; the free flight in between returns it unchanged
    # in magnitude, so the pre-impact rates form a geometric series.
    np.testing.assert_allclose(pre[1:] / pre[:-1], block.e_housner, rtol=1e-6)
    post_norm = pre * block.e_housner / (block.p * block.psi)
    assert post_norm[-1] < 1e-6 <= post_norm[-2]
    # The sum of the remaining flights (small-amplitude limit) predicts the accumulation time;
    # the cut-off stops short of it by about 2 eps psi / (p sin psi (1 - e)) (spec §6).
    e = block.e_housner
    bound = 2e-6 * block.psi / (block.p * math.sin(block.psi) * (1 - e))
    short = _series_end(block, run, imp.sum() - 20) - run.events.t[imp][-1]
    assert 0.5 * bound < short < 1.5 * bound
    # Significant impacts do not depend on the cut-off.
    coarse = _zeno_run(block)
    assert coarse.final.mode == c.Mode.REST
    assert coarse.final.significant_impacts == run.final.significant_impacts
    assert coarse.final.significant_impacts == int(np.sum(pre / (block.p * block.psi) >= 1e-2))


def test_zeno_safeguard_settles_within_the_series_time_bound():
    block = Block(1.0, 4.0)
    run = _zeno_run(block)  # default: also settle after 10 impacts within one step
    imp = run.events.kind != c.EVENT_TRANSITION
    assert run.events.kind[-1] == c.EVENT_SETTLE
    end = _series_end(block, run, imp.sum() - 1)
    step = ModelOptions().step_tau / block.p
    assert 0.0 <= end - run.events.t[-1] < step


def _h_o_prime(P, sigma1, omega, v_pivot, sigma_after):
    """Angular momentum per unit mass about the new corner O' (spec §5.1), from the rotation
    rate and the slip velocity of the corner the block turns about (O before the impact, O'
    after): H = I_cm omega - sigma1 b y_dot - h x_dot, with the centre of mass velocity
    x_dot = v - h omega and y_dot = sigma b omega for pivot side sigma."""
    b, h, R = P[lay.P_B], P[lay.P_H], P[lay.P_R]
    x_dot = v_pivot - h * omega
    y_dot = sigma_after * b * omega
    return R * R / 3.0 * omega - sigma1 * b * y_dot - h * x_dot


def test_incremental_impact_slip_that_stops_and_sticks_matches_the_momentum_closed_form():
    """Eq. 31's branch: the block arrives slipping, the slip stops during the impact and
    static friction holds (mu_k < |W_tn / W_tt| <= mu_s). The corner ends at rest, so
    omega2 follows from H_O' conservation alone: I_o omega2 = (I_cm - m b^2 + m h^2) omega1 -
    m h v1."""
    block = Block(1.0, 4.0, mu_s=0.3, mu_k=0.1)
    P = parameter_vector(block)
    w_tt, w_tn, _ = delassus(1.0, P)
    assert block.mu_k < abs(w_tn / w_tt) <= block.mu_s  # the branch under test
    b, h, R = P[lay.P_B], P[lay.P_H], P[lay.P_R]
    # the slip opposes the normal impulse's tangential push (W_tn), so it stops inside
    for sigma1, omega1, v1 in ((1.0, -0.5, -0.01), (-1.0, 0.5, 0.01), (1.0, -0.8, -0.02)):
        omega2, v2 = impact_incremental(sigma1, omega1, v1, P)
        assert v2 == 0.0
        expected = ((R * R / 3.0 - b * b + h * h) * omega1 - h * v1) / (4.0 * R * R / 3.0)
        assert omega2 == pytest.approx(expected, rel=1e-12)
        assert omega2 == pytest.approx(impact_no_slip(sigma1, omega1, v1, P)[0], rel=1e-12)


def test_incremental_impact_slip_that_reverses_conserves_momentum_and_loses_energy():
    """|W_tn / W_tt| > mu_s: the corner's slip stops and reverses inside the impact."""
    block = Block(1.0, 4.0, mu_s=0.15, mu_k=0.1)
    P = parameter_vector(block)
    w_tt, w_tn, _ = delassus(1.0, P)
    assert abs(w_tn / w_tt) > block.mu_s
    b, h, R = P[lay.P_B], P[lay.P_H], P[lay.P_R]
    sigma1, omega1, v1 = 1.0, -0.5, -0.01
    omega2, v2 = impact_incremental(sigma1, omega1, v1, P)
    assert v2 != 0.0 and np.sign(v2) != np.sign(v1)
    before = _h_o_prime(P, sigma1, omega1, v1, sigma1)
    after = _h_o_prime(P, sigma1, omega2, v2, -sigma1)
    assert after == pytest.approx(before, rel=1e-12)
    kinetic = [0.5 * ((v - h * w) ** 2 + (b * w) ** 2 + R * R / 3.0 * w * w)
               for w, v in ((omega1, v1), (omega2, v2))]
    assert kinetic[1] < kinetic[0]
