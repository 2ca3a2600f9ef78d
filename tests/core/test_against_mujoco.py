"""The two-plane model against MuJoCo, a 3-D rigid-body engine that knows nothing of planes
(tests/mujoco_box.py): first the reference itself (its contact gives theory's rocking and
sliding thresholds), then a grid of footprints, directions and amplitudes (overturn verdicts
agree or the monitor flagged the cell; rocking onsets within 2 ms) and slides (the slide
vector within 5 %). The whole grid, harmonic and irregular, is bench/bench_mujoco_check.py."""

import math

import numpy as np
import pytest

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from tests.mujoco_box import G, box_on_deck, compare, crossing, monitor_on_deck

RATE = 1000.0


def _ramp(direction, rate_g_per_s, seconds, t0=0.0):
    t = np.arange(0.0, seconds, 1.0 / RATE)
    a = rate_g_per_s * G * np.clip(t - t0, 0.0, None)
    return t, np.stack([a * math.cos(direction), a * math.sin(direction), 0 * a], 1)


def _rocking_from_rest(t_c, t_end, b, h, ramp):
    """The spec's rocking equation (§3.3, pivot stuck), integrated by scipy from rest at the
    instant ``t_c`` [s] the ramp ``a = ramp t`` reaches theory's threshold B/H g."""
    from scipy.integrate import solve_ivp
    R, psi = math.hypot(b, h), math.atan2(b, h)

    def rhs(t, y):
        th, om = y
        return om, -0.75 / R * (G * math.sin(psi - th) - ramp * t * math.cos(psi - th))
    sol = solve_ivp(rhs, (t_c, t_end), (0.0, 0.0), rtol=1e-10, atol=1e-14, dense_output=True)
    return sol.sol


@pytest.mark.timeout(120)
def test_the_reference_rocks_at_b_over_h_and_slides_at_mu_as_theory_says():
    """A slow ramp of deck acceleration (0.1 g/s). MuJoCo's box tilts as the rigid block's
    rocking equation says once the ramp passes B/H g (scipy's integration of spec §3.3 from
    that instant: the tilt reaches 1e-4, 1e-3 and 1e-2 rad within 2 ms of it, i.e. the
    threshold within 0.1 %); and it slides as a rigid Coulomb block does once the
    acceleration's size reaches mu g in any direction (the cone is elliptic, not a pyramid;
    the slide passes 1 mm, 1 cm and 10 cm within 15 ms of the closed form, the threshold
    within 0.5 %), against the acceleration: the reference's contact is stiff enough to judge
    thresholds by."""
    ramp = 0.1 * G
    t, acc = _ramp(0.0, 0.1, 3.0)
    box = box_on_deck(0.5, 1.0, 2.0, 0.8, t, acc)
    theory = _rocking_from_rest(0.25 * G / ramp, 3.0, 0.25, 1.0, ramp)
    fine = np.linspace(2.5, 3.0, 50001)
    th = theory(fine)[0]
    for level in (1e-4, 1e-3, 1e-2):
        assert crossing(t, box.theta, level) == pytest.approx(crossing(fine, th, level),
                                                              abs=0.002)
    for direction in (0.0, math.radians(30.0), math.radians(45.0)):
        t, acc = _ramp(direction, 0.1, 4.0)
        box = box_on_deck(2.0, 2.0, 1.0, 0.3, t, acc)
        # rigid Coulomb from t_s = mu g / ramp: |u| = ramp (t - t_s)^3 / 6, any direction
        length = np.hypot(*box.slide.T)
        for level in (1e-3, 1e-2, 1e-1):
            exact = 0.3 * G / ramp + (6.0 * level / ramp) ** (1.0 / 3.0)
            assert crossing(t, length, level) == pytest.approx(exact, abs=0.015)
        u = box.slide[-1]
        assert math.atan2(-u[1], -u[0]) == pytest.approx(direction, abs=0.01)


CELLS = [(bh, dh, deg, level) for bh, dh in ((0.25, 0.25), (0.25, 1.0))
         for deg in (0.0, 30.0, 45.0) for level in (1.3, 2.5)]


@pytest.mark.timeout(300)
def test_overturn_verdicts_and_rocking_onsets_agree_with_the_3d_engine():
    height, mu = 2.0, 0.8
    t = np.arange(0.0, 6.0, 1.0 / RATE)
    agree, flagged_disagree = 0, 0
    for bh, dh, deg, level in CELLS:
        a = level * bh * G * np.sin(2 * np.pi * t)
        rad = math.radians(deg)
        acc = np.stack([a * math.cos(rad), a * math.sin(rad), 0 * a], 1)
        v = compare(bh * height, dh * height, height, mu, t, acc)
        if v.agree:
            agree += 1
        else:
            assert v.flagged, (bh, dh, deg, level)   # a disagreement only where flagged
            flagged_disagree += 1
        assert math.isfinite(v.onset) == math.isfinite(v.onset_3d), (bh, dh, deg, level)
        if math.isfinite(v.onset):
            assert abs(v.onset - v.onset_3d) < 0.002, (bh, dh, deg, level)
    assert agree >= 0.95 * len(CELLS) - flagged_disagree
    assert agree >= len(CELLS) - 1


@pytest.mark.timeout(120)
@pytest.mark.parametrize('name', ['straight', 'turning', 'two tones'])
def test_the_slide_vector_is_the_3d_engine_s_within_5_percent(name):
    t = np.arange(0.0, 4.0, 1.0 / RATE)
    acc = {'straight': np.stack([0.5 * G * math.cos(0.52) * np.sin(2 * np.pi * t),
                                 0.5 * G * math.sin(0.52) * np.sin(2 * np.pi * t), 0 * t], 1),
           'turning': np.stack([0.5 * G * np.cos(np.pi * t), 0.5 * G * np.sin(np.pi * t),
                                0 * t], 1),
           'two tones': np.stack([0.45 * G * np.sin(2 * np.pi * 0.7 * t),
                                  0.4 * G * np.sin(2 * np.pi * 1.1 * t + 1.0),
                                  0.1 * G * np.sin(2 * np.pi * 0.5 * t)], 1)}[name]
    rows = monitor_on_deck(2.0, 2.0, 1.0, 0.3, t, acc)
    box = box_on_deck(2.0, 2.0, 1.0, 0.3, t, acc)
    ours = rows[:, [lay.STATUS_NET_SLIDE, lay.STATUS_NET_SLIDE_ACROSS]]
    peak = np.hypot(*box.slide.T).max()
    assert peak > 0.05
    assert np.hypot(*(ours - box.slide).T).max() < 0.05 * peak


@pytest.mark.timeout(120)
def test_a_square_footprint_at_45_degrees_is_where_the_planar_model_ends():
    """Corner rocking: MuJoCo's square box under a 45 deg excitation tilts alike in both
    planes until its first impact, then wobbles (the symmetric motion does not last), which
    no pair of planar models can follow: the monitor flags it from the first sample both
    planes rock."""
    t = np.arange(0.0, 3.0, 1.0 / RATE)
    a = 0.4 * G * np.sin(2 * np.pi * t) / math.sqrt(2)
    acc = np.stack([a, a, 0 * a], 1)
    box = box_on_deck(0.5, 0.5, 2.0, 0.8, t, acc)
    rows = monitor_on_deck(0.5, 0.5, 2.0, 0.8, t, acc)
    first = t < 0.55
    assert np.abs(box.theta[first]).max() > 2e-3
    np.testing.assert_allclose(box.theta[first], box.theta_across[first],
                               atol=0.01 * np.abs(box.theta[first]).max())
    later = np.abs(box.theta - box.theta_across)
    assert later.max() > 0.2 * np.abs(box.theta).max()
    rocking = rows[:, lay.STATUS_MODE] == c.ROCK
    flagged = (rows[:, lay.STATUS_FLAGS].astype(int) & c.F_CORNER_ROCKING) != 0
    assert flagged[int(np.argmax(rocking)):].all()
