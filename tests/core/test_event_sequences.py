"""No event is missed at any step size: every method and step against a fine RK4 run.

The cases cover what a long step can hide: an excitation period shorter than the step, a
brief slip onset, a short rock-slide episode, a chattering settle, lift-off, overturning,
vertical excitation and sampled input. For each, every method at every allowed step must give
the same sequence of events (kind, mode before and after) as RK4 at step 0.001, at the same
times to the method's accuracy, and the same maxima.
"""

from __future__ import annotations

import numpy as np
import pytest

from rocking_monitor.core import Block, Harmonic, ModelOptions, simulate
from rocking_monitor.core import codes as c
from tests.event_cases import CASES, PAPER, fine_reference, sequence

# (method, step_tau, event-time tolerance [s], max |theta/psi| tolerance)
SETTINGS = [('rk4', 0.004, 1e-6, 1e-8), ('rk4', 0.05, 3e-4, 2e-5)] + [
    (method, step, 1e-6, 1e-9) for method in ('dop853', 'dopri5')
    for step in (0.004, 0.05, 0.5, 2.0)]


def _options(method: str, step: float) -> ModelOptions:
    if method == 'rk4':
        return ModelOptions(step_tau=step)
    return ModelOptions(method=method, rtol=1e-10, atol=1e-12, step_tau=step)


@pytest.mark.parametrize('name', list(CASES))
@pytest.mark.parametrize('method,step,t_tol,tn_tol', SETTINGS,
                         ids=[f'{m}-{s}' for m, s, _, _ in SETTINGS])
def test_event_sequence_equals_a_fine_run(name, method, step, t_tol, tn_tol):
    block, exc, t_end, kwargs = CASES[name]
    ref = fine_reference(name)
    run = simulate(block, exc, t_end, _options(method, step), **kwargs)
    assert sequence(run) == sequence(ref)
    np.testing.assert_allclose(run.events.t, ref.events.t, rtol=0.0, atol=t_tol)
    assert run.final.mode == ref.final.mode
    assert abs(run.final.max_theta_norm - ref.final.max_theta_norm) <= tn_tol
    assert abs(run.final.max_abs_slide - ref.final.max_abs_slide) <= 1e3 * tn_tol * block.R
    # near lift-off g' -> 0 and the ratio E / E_crit grows without bound (d eta / d g' =
    # -eta / g'), so there it is held to its conditioning, relative
    eta_ref = ref.final.max_energy_ratio
    eta_tol = 1e-5 * eta_ref if ref.final.mode == c.Mode.LIFTOFF else 100 * tn_tol
    assert abs(run.final.max_energy_ratio - eta_ref) <= max(eta_tol, 100 * tn_tol)


def test_the_cases_hold_what_their_names_say():
    """Each case really contains the event it is there for (in the fine reference)."""
    kinds = {name: sequence(fine_reference(name)) for name in CASES}
    assert sum(k == (c.EVENT_IMPACT, c.ROCK, c.ROCK) for k in
               kinds['period_shorter_than_step']) > 100
    for name in ('brief_slip_onsets', 'short_rock_slide_episodes'):
        assert (c.EVENT_TRANSITION, c.ROCK, c.ROCK_SLIDE) in kinds[name]
    ev = fine_reference('short_rock_slide_episodes').events
    starts = ev.t[(ev.mode_from == c.ROCK) & (ev.mode_to == c.ROCK_SLIDE)]
    ends = ev.t[(ev.mode_from == c.ROCK_SLIDE) & (ev.mode_to == c.ROCK)]
    assert min(e - s for s, e in zip(starts, ends)) < 0.1  # an episode of tens of ms
    assert (c.EVENT_SETTLE, c.ROCK, c.REST) in kinds['chattering_settle']
    assert kinds['liftoff'][-1][2] == c.LIFTOFF
    assert kinds['overturning'][-1][2] == c.OVERTURNED
    assert fine_reference('sampled_input').final.mode == c.Mode.OVERTURNED


@pytest.mark.parametrize('seed', range(10))
def test_random_blocks_and_excitations_agree_with_a_fine_run(seed):
    """Property test: a random block under random harmonic deck motion, DOP853 at the
    longest step against fine RK4."""
    rng = np.random.default_rng(100 + seed)
    aspect = rng.uniform(0.15, 0.6)
    mu_s = rng.uniform(0.1, 0.8)
    block = Block(aspect * 2.0, 2.0, mu_s=mu_s, mu_k=mu_s * rng.uniform(0.7, 1.0))
    exc = Harmonic.paper(block, A_h=rng.uniform(0.5, 4.0), Omega=rng.uniform(1.0, 20.0),
                         A_v=rng.uniform(0.0, 1.5), Phi=rng.uniform(0.0, 6.0))
    ref = simulate(block, exc, 4.0, ModelOptions(step_tau=0.001))
    run = simulate(block, exc, 4.0, _options('dop853', 2.0))
    assert sequence(run) == sequence(ref)
    np.testing.assert_allclose(run.events.t, ref.events.t, rtol=0.0, atol=1e-5)
    assert abs(run.final.max_theta_norm - ref.final.max_theta_norm) <= 1e-7


def test_peak_inside_a_long_step_is_the_true_maximum():
    """Free rocking from rest tilted: the first peak of |theta| is theta0 itself, and the
    energy ratio is conserved, so both maxima are known in closed form whatever the step."""
    block = PAPER.with_(restitution=1.0)
    theta0 = 0.5 * block.psi
    run = simulate(block, Harmonic(0.0, 1.0), 6.0, _options('dop853', 2.0),
                   theta0=theta0)
    assert run.events.t.size > 2
    eta0 = (np.cos(block.psi - theta0) - np.cos(block.psi)) / (1.0 - np.cos(block.psi))
    assert run.final.max_theta_norm == pytest.approx(0.5, abs=1e-12)
    assert run.final.max_energy_ratio == pytest.approx(eta0, abs=1e-9)
    # started at the turning point with omega = 0: after the first impact |theta| peaks
    # again at theta0 (undamped), inside a step, and the peak is found there
    short = simulate(block, Harmonic(0.0, 1.0), 6.0, _options('dop853', 2.0),
                     theta0=0.999 * theta0)
    assert short.final.max_theta_norm == pytest.approx(0.4995, abs=1e-10)


def test_forced_peaks_match_a_fine_run_at_every_step():
    block, exc, t_end, _ = CASES['vertical_excitation']
    ref = fine_reference('vertical_excitation')
    for step in (0.05, 0.5, 2.0):
        run = simulate(block, exc, t_end, _options('dop853', step), record_every=10 ** 9)
        # the recorded series holds only event points: the maximum is not at any of them
        assert np.max(np.abs(run.theta_norm)) < run.final.max_theta_norm - 1e-4
        assert run.final.max_theta_norm == pytest.approx(ref.final.max_theta_norm, abs=1e-9)


def test_burst_settle_is_in_physical_time():
    """The impact-burst cut-off is a window of normalized time, not the step: the settle
    time is the same at every step."""
    block = PAPER.with_(restitution=0.7)
    times = []
    for step in (0.004, 0.05, 0.5, 2.0):
        run = simulate(block, Harmonic(0.0, 1.0), 8.0,
                       ModelOptions(method='dop853', rtol=1e-10, atol=1e-12, step_tau=step,
                                    zeno_eps=1e-9, max_burst_impacts=3),
                       theta0=0.3 * block.psi)
        settle = run.events.t[run.events.kind == c.EVENT_SETTLE]
        assert settle.size == 1
        times.append(settle[0])
    assert max(times) - min(times) < 1e-7


def test_rk4_step_limit_and_adaptive_step_limit_are_enforced():
    with pytest.raises(ValueError, match="step_tau must be in \\(0, 0.05\\].*dop853"):
        ModelOptions(step_tau=0.5)
    with pytest.raises(ValueError, match='step_tau must be in \\(0, 2.0\\]'):
        ModelOptions(method='dop853', step_tau=3.0)
    with pytest.raises(ValueError, match='steps_per_period'):
        ModelOptions(steps_per_period=2)


@pytest.mark.parametrize('seed', [5, 9, 12])
@pytest.mark.parametrize('step', [0.5, 2.0])
def test_energy_ratio_peak_inside_a_long_step_under_sampled_input(seed, step):
    """A record sampled every 0.4 s, DOP853 at long steps: the largest energy ratio is the
    fine run's to 1e-9 relative (the in-step peak is refined on real steps; the
    interpolant's curvature alone under-reported it by up to 4e-8 here)."""
    from rocking_monitor.core import Sampled
    rng = np.random.default_rng(seed)
    block = Block(1.0, 4.0, restitution=1.0) if seed % 2 else Block(1.0, 4.0)
    t = np.arange(0, 8.0001, 0.4)
    a_h = block.g * block.psi * rng.uniform(1.0, 1.6) * np.sin(
        2 * np.pi * t / rng.uniform(1.5, 4) + rng.uniform(0, 6)) * (t < 3)
    a_v = block.g * rng.uniform(0, 0.3) * np.sin(2 * np.pi * t / rng.uniform(1.5, 4))
    exc = Sampled(t, a_h, a_v)
    ref = simulate(block, exc, 8.0, ModelOptions(step_tau=0.0005), record_every=1000)
    run = simulate(block, exc, 8.0, _options('dop853', step), record_every=1000)
    assert sequence(run) == sequence(ref)
    assert run.final.max_energy_ratio == pytest.approx(ref.final.max_energy_ratio, rel=1e-9)
