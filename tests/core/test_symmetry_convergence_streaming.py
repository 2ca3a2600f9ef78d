"""Mirror symmetry, fourth-order convergence, streaming == batch, parameter validation."""

import math

import numpy as np
import pytest

from rocking_monitor.core import Block, Harmonic, ModelOptions, Sampled, StreamingModel, simulate
from rocking_monitor.core import layout as lay

PAPER_BLOCK = Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)


def _record(block, A_h, Omega, A_v, t_end, rate=200.0):  # noqa: N803
    t = np.arange(0.0, t_end, 1.0 / rate)
    return Harmonic.paper(block, A_h=A_h, Omega=Omega, A_v=A_v).sampled(t)


@pytest.mark.parametrize('block,case', [
    (Block(1.0, 4.0), (3.0, 6.0, 0.0)),            # rocking with impacts
    (PAPER_BLOCK, (3.0, 10.0, 2.5)),                # rock-slide (the paper's Fig. 16 case)
    (Block(2.0, 1.0, mu_s=0.3, mu_k=0.2), (8.0, 2.0, 1.0)),  # sliding
])
def test_mirrored_excitation_gives_mirrored_response_exactly(block, case):
    record = _record(block, *case, t_end=20.0)
    run = simulate(block, record, 20.0)
    mirror = simulate(block, record.mirrored(), 20.0)
    assert run.final.impacts + abs(run.final.net_slide) > 0
    np.testing.assert_array_equal(mirror.t, run.t)
    np.testing.assert_array_equal(mirror.theta, -run.theta)
    np.testing.assert_array_equal(mirror.u, -run.u)
    np.testing.assert_array_equal(mirror.mode, run.mode)


@pytest.mark.parametrize('mode,kwargs', [
    ('rock', dict(theta0=0.5 * 0.2449786631268641)),
    ('rock_slide', dict(theta0=0.3 * 0.2449786631268641, u_dot0=4.0, theta_dot0=0.2)),
])
def test_error_falls_with_fourth_power_of_step(mode, kwargs):
    block = Block(1.0, 4.0, mu_s=0.3 if mode == 'rock_slide' else math.inf, mu_k=0.25
                  if mode == 'rock_slide' else None)
    exc = Harmonic.paper(block, A_h=0.5, Omega=2.0, A_v=0.5)
    t_end = 0.3 if mode == 'rock' else 0.2  # inside the first mode, before any event
    finals = []
    for step in (0.04, 0.02, 0.01, 0.005):
        run = simulate(block, exc, t_end, ModelOptions(step_tau=step), **kwargs)
        assert run.events.t.size == 0
        finals.append(np.array([run.final.theta, run.final.theta_dot, run.final.u]))
    reference = simulate(block, exc, t_end, ModelOptions(method='dopri5', rtol=1e-13,
                                                         atol=1e-15, step_tau=0.001), **kwargs)
    ref = np.array([reference.final.theta, reference.final.theta_dot, reference.final.u])
    errors = [np.max(np.abs(f - ref)) for f in finals]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 3.7) & (orders < 4.3)), orders


@pytest.mark.parametrize('options', [
    None,
    # adaptive: the step size is part of the state, so sample by sample still equals batch
    ModelOptions(method='dop853', rtol=1e-10, atol=1e-12, step_tau=0.5),
])
def test_streaming_equals_batch_bit_for_bit(options):
    blocks = [PAPER_BLOCK, Block(1.5, 2.0, mu_s=0.5, mu_k=0.4)]
    record = _record(PAPER_BLOCK, 3.0, 10.0, 2.5, t_end=15.0, rate=100.0)
    model = StreamingModel(blocks, options)
    for t, a_h, a_v in zip(record.t, record.a_h, record.a_v):
        model.update(t, a_h, a_v)
    for i, block in enumerate(blocks):
        batch = simulate(block, record, record.t[-1], options)
        assert model.states[i, lay.S_T] == batch.final.t
        assert model.states[i, lay.S_THETA] == batch.final.theta
        assert model.states[i, lay.S_U] == batch.final.u
        assert model.states[i, lay.S_IMPACTS] == batch.final.impacts
    assert model.state(0).impacts > 10


def test_results_depend_on_input_rate_only_through_interpolation():
    block = Block(1.0, 4.0, mu_s=0.5)
    exc = Harmonic.paper(block, A_h=2.0, Omega=3.0)
    finals = []
    for rate in (50.0, 500.0):
        t = np.arange(0.0, 3.0 + 0.5 / rate, 1.0 / rate)
        model = StreamingModel(block)
        for ti, a in zip(t, exc(t)[0]):
            model.update(ti, a)
        finals.append(model.state(0))
    exact = simulate(block, exc, 3.0)
    assert finals[1].theta == pytest.approx(exact.final.theta, abs=1e-4 * block.psi)
    assert finals[0].theta == pytest.approx(finals[1].theta, abs=2e-2 * block.psi)


def test_mass_does_not_change_results():
    exc = Harmonic.paper(PAPER_BLOCK, A_h=3.0, Omega=10.0, A_v=2.5)
    a = simulate(PAPER_BLOCK, exc, 5.0)
    b = simulate(PAPER_BLOCK.with_(mass=1234.0), exc, 5.0)
    np.testing.assert_array_equal(a.theta, b.theta)


@pytest.mark.parametrize('kwargs,words', [
    (dict(width=-1.0, height=2.0), ['width', '-1.0', '> 0']),
    (dict(width=1.0, height=math.inf), ['height', 'inf', 'finite']),
    (dict(width=1.0, height=2.0, mu_s=0.3, mu_k=0.5), ['mu_k', 'mu_s', '<=']),
    (dict(width=1.0, height=2.0, mu_s=2.0, mu_k=1.5), ['mu_k', '4/3']),
    (dict(width=1.0, height=2.0, restitution=1.5), ['restitution', '1.5', '[0, 1]']),
    (dict(width=1.0, height=2.0, restitution='bouncy'), ['restitution', 'bouncy', 'auto']),
    (dict(width=1.0, height=2.0, mu_s=float('nan')), ['mu_s', 'NaN']),
])
def test_bad_block_parameters_are_named(kwargs, words):
    with pytest.raises(ValueError) as err:
        Block(**kwargs)
    for word in words:
        assert word in str(err.value)


@pytest.mark.parametrize('kwargs,words', [
    (dict(rocking_impact='elastic'), ['rocking_impact', 'elastic', 'housner']),
    (dict(step_tau=0.0), ['step_tau']),
    (dict(zeno_eps=1e-3), ['zeno_eps', '1e-5']),
    (dict(method='euler'), ['method', 'rk4', 'dopri5']),
])
def test_bad_options_are_named(kwargs, words):
    with pytest.raises(ValueError) as err:
        ModelOptions(**kwargs)
    for word in words:
        assert word in str(err.value)


def test_bad_records_are_named():
    with pytest.raises(ValueError, match=r'a_h must be finite; sample 1'):
        Sampled(np.array([0.0, 1.0, 2.0]), np.array([0.0, np.nan, 0.0]))
    with pytest.raises(ValueError, match='strictly increasing'):
        Sampled(np.array([0.0, 1.0, 1.0]), np.zeros(3))
    model = StreamingModel(PAPER_BLOCK)
    model.update(1.0, 0.0)
    with pytest.raises(ValueError, match='must increase'):
        model.update(1.0, 0.0)
