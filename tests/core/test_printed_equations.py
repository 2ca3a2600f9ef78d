"""The paper's printed rock-slide equations (analysis only): the kernel evaluates eqs. 14/15
exactly as printed, checked against the paper's normalized formulas written out here, and
the node can never select them."""

import math

import numpy as np
import pytest

from rocking_monitor.core import Block, ModelOptions
from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.block import parameter_vector
from rocking_monitor.core.kernels.dynamics import rock_slide_accels
from rocking_monitor.core.schema import OBJECT_TABLE

BLOCK = Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)


def _params(equations: str) -> np.ndarray:
    return parameter_vector(BLOCK, ModelOptions(rock_slide_equations=equations))


def _printed_normalized(sigma, nu, Theta, dTheta, a_h, a_v, block):
    """Eqs. 12-16 as printed, in the paper's variables: ``(Theta'', X'')`` with ``'`` =
    d/dtau, ``gamma = m R^2 / I_o = 3/4`` and ``S(x_o') = nu``."""
    gamma = 0.75
    q = block.psi * (1.0 - abs(Theta))
    s, co = math.sin(q), math.cos(q)
    big_n = 1.0 + a_v / block.g - gamma * co * dTheta ** 2
    den = 1.0 + gamma * s ** 2 + gamma * sigma * nu * block.mu_k * co * s
    f1 = sigma * (s + sigma * nu * block.mu_k * co) * big_n / den
    f2 = sigma * nu * block.mu_k * co * big_n / (gamma * den)
    return -f1, -f2 - (4.0 / 3.0) * a_h / block.g


def test_printed_equations_are_eqs_14_and_15_as_the_paper_prints_them():
    rng = np.random.default_rng(14)
    P = _params('printed')
    b = BLOCK
    for _ in range(200):
        sigma, nu = rng.choice([-1.0, 1.0]), rng.choice([-1.0, 1.0])
        Theta = sigma * rng.uniform(0.0, 0.95)
        dTheta = rng.uniform(-2.0, 2.0)
        a_h, a_v = rng.uniform(-3.0, 3.0), rng.uniform(-2.0, 2.0)
        alpha, u_ddot, _, _ = rock_slide_accels(sigma, nu, Theta * b.psi,
                                                dTheta * b.psi * b.p, a_h, b.g + a_v, 0.0, P)
        want_tt, want_xx = _printed_normalized(sigma, nu, Theta, dTheta, a_h, a_v, b)
        assert alpha / (b.psi * b.p ** 2) == pytest.approx(want_tt, rel=1e-12, abs=1e-12)
        # the kernel returns the pivot's acceleration: take the block's x back out of it
        q = b.psi - sigma * Theta * b.psi
        omega = dTheta * b.psi * b.p
        x_ddot = u_ddot - b.R * (math.cos(q) * alpha + sigma * math.sin(q) * omega ** 2)
        assert x_ddot / (b.R * b.p ** 2) == pytest.approx(want_xx, rel=1e-12, abs=1e-12)


def test_the_deck_rotation_enters_the_printed_equations_as_it_enters_the_spec():
    """The paper has no deck rotation: both variants take it as the spec does, in the normal
    force (its moment about the CM, ``-R sigma s phi_dd``) and in the relative rate."""
    b = BLOCK
    sigma, nu, th, om, phi_dd = 1.0, -1.0, 0.1, 0.2, 0.3
    s, co = math.sin(b.psi - th), math.cos(b.psi - th)
    for equations, centripetal in (('printed', 1.0 / b.psi ** 2), ('printed-friction', 1.0)):
        P = _params(equations)
        still = rock_slide_accels(sigma, nu, th, om, 0.0, b.g, 0.0, P)
        turning = rock_slide_accels(sigma, nu, th, om, 0.0, b.g, phi_dd, P)
        assert still[3] == pytest.approx(b.g - b.R * co * om ** 2 * centripetal, rel=1e-12)
        assert turning[3] - still[3] == pytest.approx(-b.R * sigma * s * phi_dd, rel=1e-12)
        # alpha scales with the normal force, less the deck's own angular acceleration
        assert turning[0] + phi_dd == pytest.approx(still[0] * turning[3] / still[3],
                                                    rel=1e-12)


def test_printed_friction_changes_only_the_friction_force_by_s_theta_cos():
    P_spec, P_fric = _params('spec'), _params('printed-friction')
    b = BLOCK
    for sigma, nu, th, om, a_h in ((1.0, 1.0, 0.1, 0.3, 2.0), (-1.0, 1.0, -0.05, -0.2, -1.0),
                                   (1.0, -1.0, 0.2, 0.0, 0.5)):
        spec = rock_slide_accels(sigma, nu, th, om, a_h, b.g, 0.0, P_spec)
        fric = rock_slide_accels(sigma, nu, th, om, a_h, b.g, 0.0, P_fric)
        assert fric[0] == spec[0] and fric[2] == spec[2]  # f_1 and the normal force: spec's
        co, s = math.cos(b.psi - sigma * th), math.sin(b.psi - sigma * th)
        kin = b.R * (co * spec[0] + sigma * s * om ** 2)
        friction_spec = -(spec[1] - kin) - a_h
        friction_fric = -(fric[1] - kin) - a_h
        assert friction_fric == pytest.approx(sigma * co * friction_spec, rel=1e-12)
        # a counter-case: on the left pivot the factor is cos, not 1, so the two differ
        assert abs(friction_fric - friction_spec) > 1e-3 * abs(friction_spec)


def test_the_spec_equations_are_the_default_and_differ_from_the_printed_ones():
    assert parameter_vector(BLOCK)[lay.P_ROCK_SLIDE_EQS] == c.ROCK_SLIDE_EQS_SPEC
    b = BLOCK
    args = (1.0, 1.0, 0.1 * b.psi, 0.0, 0.0, b.g, 0.0)
    spec = rock_slide_accels(*args, _params('spec'))
    printed = rock_slide_accels(*args, _params('printed'))
    # eq. 14 lacks the overall 1/psi and has gamma = 3/4 in its denominator (spec §8): at
    # rest in ROCK_SLIDE the printed restoring acceleration is psi (1 + 3 s^2 + 3 mu s c) /
    # (4 (1 + s^2 3/4 + 3/4 mu s c)) of the spec's
    q = b.psi * 0.9
    s, co, mu = math.sin(q), math.cos(q), b.mu_k
    ratio = (b.psi * (1 + 3 * s * s + 3 * mu * s * co)
             / (4 * (1 + 0.75 * s * s + 0.75 * mu * s * co)))
    assert printed[0] / spec[0] == pytest.approx(ratio, rel=1e-12)
    assert ratio < 0.1


def test_the_node_cannot_select_them_and_a_typo_names_the_choices():
    assert 'rock_slide_equations' not in OBJECT_TABLE
    with pytest.raises(ValueError, match="rock_slide_equations must be one of spec, printed, "
                       "printed-friction.*'printd'"):
        ModelOptions(rock_slide_equations='printd')
