"""Closed-form checks: free-rocking quarter period, thresholds, overturning, lift-off."""

import math

import numpy as np
import pytest

from rocking_monitor.core import Block, Harmonic, ModelOptions, Sampled, simulate
from rocking_monitor.core import codes as c
from tests.reference import exact_time_to_impact

QUIET = Harmonic(0.0, 1.0)


@pytest.mark.parametrize('width,height', [(1.0, 4.0), (1.0, 1.2)])
@pytest.mark.parametrize('theta0_norm', [0.3, 0.9])
def test_time_to_first_impact_matches_energy_integral(width, height, theta0_norm):
    block = Block(width, height)
    theta0 = theta0_norm * block.psi
    run = simulate(block, QUIET, 5.0, theta0=theta0)
    t_first = run.events.t[run.events.kind == c.EVENT_IMPACT][0]
    assert t_first == pytest.approx(exact_time_to_impact(block, theta0), rel=1e-7)


def _constant(a_h, a_v=0.0, t_end=2.0):
    t = np.array([0.0, t_end])
    return Sampled(t, np.full(2, a_h), np.full(2, a_v))


@pytest.mark.parametrize('a_v_over_g', [0.0, 0.3, -0.4])
def test_rocking_threshold_when_friction_is_high(a_v_over_g):
    block = Block(1.0, 4.0, mu_s=0.5, mu_k=0.4)  # mu_s > B/H: rocks first
    g = block.g
    g_eff = g * (1 + a_v_over_g)
    below = simulate(block, _constant(0.25 * g_eff - 1e-6 * g, a_v_over_g * g), 1.0)
    above = simulate(block, _constant(0.25 * g_eff + 1e-6 * g, a_v_over_g * g), 1.0)
    assert below.final.mode == c.Mode.REST and below.final.theta == 0.0
    assert above.mode[0] == c.Mode.ROCK and above.final.theta > 0.0
    mirrored = simulate(block, _constant(-(0.25 * g_eff + 1e-6 * g), a_v_over_g * g), 1.0)
    assert mirrored.final.theta < 0.0


@pytest.mark.parametrize('a_v_over_g', [0.0, 0.3])
def test_sliding_threshold_when_friction_is_low(a_v_over_g):
    block = Block(1.0, 2.0, mu_s=0.3, mu_k=0.25)  # mu_s < B/H = 0.5: slides first
    g = block.g
    g_eff = g * (1 + a_v_over_g)
    below = simulate(block, _constant(0.3 * g_eff - 1e-6 * g, a_v_over_g * g), 1.0)
    above = simulate(block, _constant(0.3 * g_eff + 1e-6 * g, a_v_over_g * g), 1.0)
    assert below.final.mode == c.Mode.REST and below.final.u == 0.0
    assert above.mode[0] == c.Mode.SLIDE
    assert above.final.u < 0.0  # deck accelerates to +x, block slides to -x relative to it
    assert above.final.theta == 0.0


def test_ramp_crossing_of_rocking_threshold_is_located():
    block = Block(1.0, 4.0, mu_s=0.6)
    rate = 2.0  # m/s^3
    t = np.array([0.0, 3.0])
    run = simulate(block, Sampled(t, rate * t), 3.0)
    first = run.events.t[run.events.mode_to == c.Mode.ROCK][0]
    assert first == pytest.approx(0.25 * block.g / rate, abs=1e-9)


def test_sliding_block_tips_when_kinetic_friction_exceeds_aspect_ratio():
    """mu_k > b/h: a sliding block cannot stay flat (spec §3.2)."""
    block = Block(1.0, 2.0, mu_s=0.3, mu_k=0.3)
    run = simulate(block, QUIET, 0.5, u_dot0=1.0)
    assert run.mode[0] == c.Mode.SLIDE
    tipping = Block(1.0, 2.0, mu_s=0.6, mu_k=0.55)
    run = simulate(tipping, QUIET, 0.05, u_dot0=1.0)
    assert run.mode[0] == c.Mode.ROCK_SLIDE
    assert run.sigma[0] == -1.0  # tips over the leading (right) corner


@pytest.mark.parametrize('delta', [1e-6, -1e-6])
def test_free_overturning_iff_energy_ratio_above_one(delta):
    block = Block(1.0, 4.0)
    psi, p = block.psi, block.p
    theta_dot_cr = p * math.sqrt(2 * (1 - math.cos(psi)))  # eta = 1 at theta = 0 (spec §7)
    omega0 = theta_dot_cr * math.sqrt(1 + delta)
    run = simulate(block, QUIET, 20.0, theta_dot0=omega0, theta0=1e-300)
    assert (run.final.mode == c.Mode.OVERTURNED) == (delta > 0)
    assert run.energy_ratio()[1] == pytest.approx(1 + delta, abs=1e-9)


def test_liftoff_is_detected_and_state_frozen():
    block = Block(1.0, 4.0, mu_s=0.5)
    g = block.g
    t = np.array([0.0, 1.0, 2.0])
    # Deck falls faster than gravity after t = 1 s: the normal force would turn negative.
    run = simulate(block, Sampled(t, np.zeros(3), np.array([0.0, 0.0, -2.0 * g])), 2.0)
    assert run.final.mode == c.Mode.LIFTOFF
    assert run.final.flags & c.Flag.LIFTOFF
    t_lift = run.events.t[run.events.mode_to == c.Mode.LIFTOFF][0]
    assert t_lift == pytest.approx(1.5, abs=1e-9)  # g + a_v = 0 halfway


def test_rocking_liftoff_counts_as_overturning_with_flat_criterion():
    block = Block(1.0, 4.0)
    omega0 = 1.5 * block.p * math.sqrt(2 * (1 - math.cos(block.psi)))
    psi_run = simulate(block, QUIET, 4.0, theta_dot0=omega0, theta0=1e-300)
    flat_run = simulate(block, QUIET, 4.0, ModelOptions(overturning='flat'),
                        theta_dot0=omega0, theta0=1e-300)
    assert psi_run.final.mode == c.Mode.OVERTURNED
    assert abs(psi_run.final.theta) == pytest.approx(block.psi, abs=1e-9)
    assert flat_run.final.mode == c.Mode.OVERTURNED
    assert abs(flat_run.final.theta) > block.psi


TANGENT_DECKS = {
    # (block, amplitude at exactly the threshold): B/H g for rocking, mu_s g for sliding
    'rocking': (Block(1.0, 4.0, g=9.81), 9.81 * 0.25),
    'sliding': (Block(1.0, 4.0, g=9.81, mu_s=0.2, mu_k=0.2), 0.2 * 9.81),
}


@pytest.mark.parametrize('method', ['rk4', 'dopri5', 'dop853'])
@pytest.mark.parametrize('threshold', sorted(TANGENT_DECKS))
def test_a_deck_that_touches_a_threshold_leaves_the_block_at_rest(threshold, method):
    """At the peak the margin is exactly zero and turns back up: a tangency, not a
    crossing, so no event and no stall (the block used to freeze in STALLED after 16
    settle events 2e-18 s apart)."""
    block, amplitude = TANGENT_DECKS[threshold]
    run = simulate(block, Harmonic(a_h_amp=amplitude, omega_h=10.0), 5.0,
                   ModelOptions(method=method))
    assert run.final.mode == c.Mode.REST
    assert run.events.t.size == 0
    assert np.all(run.theta == 0.0) and np.all(run.u == 0.0)


@pytest.mark.parametrize('threshold', sorted(TANGENT_DECKS))
def test_a_deck_just_past_a_threshold_leaves_rest_where_the_closed_form_says(threshold):
    """The tangency rule does not swallow a real crossing: 1e-6 over the threshold leaves
    rest where A sin(w t) first equals it, t = asin(1 / (1 + 1e-6)) / w."""
    block, amplitude = TANGENT_DECKS[threshold]
    run = simulate(block, Harmonic(a_h_amp=amplitude * (1 + 1e-6), omega_h=10.0), 0.5)
    onset = run.events.t[run.events.mode_from == c.Mode.REST][0]
    assert onset == pytest.approx(math.asin(1.0 / (1.0 + 1e-6)) / 10.0, abs=1e-9)
    assert run.final.mode != c.Mode.REST or run.events.t.size > 1
