"""The adaptive integrators: DOP853's tableau and order, tolerances met against the scipy
reference, events located inside long steps, mirror symmetry. The energy, slide, rock-slide
and streaming tests of the fixed-step files are parametrized over DOP853 as well."""


import numpy as np
import pytest
import scipy.integrate._ivp.dop853_coefficients as hairer

from rocking_monitor.core import Block, Harmonic, ModelOptions, simulate
from rocking_monitor.core import codes as c
from rocking_monitor.core.kernels import dop853
from tests.reference import (
    exact_time_to_impact,
    rock_reference,
)

QUIET = Harmonic(0.0, 1.0)
TIGHT_DOP853 = ModelOptions(method='dop853', rtol=1e-12, atol=1e-14, step_tau=0.5)


def test_dop853_tableau_is_hairers_to_the_last_bit():
    n = hairer.N_STAGES
    np.testing.assert_array_equal(dop853._C, hairer.C[:n])
    np.testing.assert_array_equal(dop853._A, hairer.A[:n, :n])
    np.testing.assert_array_equal(dop853._B, hairer.B)
    np.testing.assert_array_equal(dop853._E3, hairer.E3[:n])
    np.testing.assert_array_equal(dop853._E5, hairer.E5[:n])
    # consistency of the tableau itself: row sums are the nodes, the weights sum to one
    np.testing.assert_allclose(dop853._A.sum(axis=1), dop853._C, atol=1e-15)
    assert dop853._B.sum() == pytest.approx(1.0, abs=1e-15)


def test_dop853_error_falls_with_eighth_power_of_step():
    """Fixed steps (a tolerance no step can fail, each a whole fraction of the run) inside one
    rocking phase, against scipy."""
    block = Block(1.0, 4.0)
    exc = Harmonic.paper(block, A_h=1.0, Omega=2.0, Phi=0.4)
    theta0, t_end = 0.6 * block.psi, 1.2 / block.p
    impacts, (t_ref, theta_ref) = rock_reference(block, exc, t_end, theta0, rtol=1e-13,
                                                 atol=1e-15)
    assert impacts.size == 0 and t_ref == t_end
    steps = np.array([0.4, 0.3, 0.2])
    errors = []
    for step in steps:
        run = simulate(block, exc, t_end, ModelOptions(method='dop853', rtol=1e6, atol=1e6,
                                                       step_tau=step, steps_per_period=4),
                       theta0=theta0)
        assert run.events.t.size == 0 and run.t.size == round(1.2 / step) + 1
        errors.append(abs(run.final.theta - theta_ref))
    orders = np.log(np.array(errors[:-1]) / errors[1:]) / np.log(steps[:-1] / steps[1:])
    assert errors[-1] > 1e-13  # still well above the reference's own error
    assert np.all((orders > 7.5) & (orders < 8.5)), (errors, orders)


@pytest.mark.parametrize('method,rtol,t_tol', [('dop853', 1e-10, 1e-8), ('dop853', 1e-7, 1e-5),
                                              ('dopri5', 1e-10, 1e-8)])
def test_adaptive_impacts_match_reference_to_the_tolerance(method, rtol, t_tol):
    block = Block(1.0, 4.0)
    exc = Harmonic.paper(block, A_h=1.5, Omega=3.0, Phi=0.3)
    theta0, t_end = 0.3 * block.psi, 8.0
    ref, _ = rock_reference(block, exc, t_end, theta0)
    run = simulate(block, exc, t_end, ModelOptions(method=method, rtol=rtol, atol=rtol * 1e-2,
                                                   step_tau=0.5), theta0=theta0)
    imp = run.events.kind == c.EVENT_IMPACT
    assert imp.sum() == len(ref) >= 5
    np.testing.assert_allclose(run.events.t[imp], ref[:, 0], rtol=0, atol=t_tol)
    np.testing.assert_allclose(run.events.omega_post[imp], ref[:, 2], rtol=100 * t_tol)
    # the long steps really were long: far fewer than RK4's default
    assert run.t.size < 0.2 * t_end * block.p / 0.004


@pytest.mark.parametrize('width,height', [(1.0, 4.0), (1.0, 1.2)])
def test_impact_inside_a_long_step_is_located_exactly(width, height):
    """Free rocking from rest: one or two DOP853 steps per quarter period, and the first
    impact still falls on the energy integral's time."""
    block = Block(width, height)
    theta0 = 0.6 * block.psi
    run = simulate(block, QUIET, 3.0, TIGHT_DOP853, theta0=theta0)
    t_first = run.events.t[run.events.kind == c.EVENT_IMPACT][0]
    assert np.count_nonzero(run.t < t_first) <= 12
    assert t_first == pytest.approx(exact_time_to_impact(block, theta0), rel=1e-10)


@pytest.mark.parametrize('method', ['dop853', 'dopri5'])
def test_adaptive_runs_are_mirror_symmetric_exactly(method):
    block = Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)
    exc = Harmonic.paper(block, A_h=3.0, Omega=10.0, A_v=2.5)
    opts = ModelOptions(method=method, rtol=1e-9, atol=1e-11, step_tau=0.2)
    run = simulate(block, exc, 10.0, opts)
    mirror = simulate(block, Harmonic.paper(block, A_h=-3.0, Omega=10.0, A_v=2.5), 10.0, opts)
    assert run.final.impacts > 5 and abs(run.final.net_slide) > 0
    np.testing.assert_array_equal(mirror.t, run.t)
    np.testing.assert_array_equal(mirror.theta, -run.theta)
    np.testing.assert_array_equal(mirror.u, -run.u)
