"""The sea-state generator: spectrum scaling, the wave height it produces, how heading moves
the deck, and the specific force a deck IMU would read."""

import math

import numpy as np
import pytest

from rocking_monitor.analysis.seastate import SeaState, deck_motion, jonswap

G = 9.80665


def test_jonswap_is_scaled_to_the_significant_wave_height():
    w = np.linspace(0.2, 4.0, 4000)
    for hs, tp in ((1.0, 6.0), (4.0, 11.0)):
        s = jonswap(w, hs, tp)
        assert 4.0 * math.sqrt(np.trapezoid(s, w)) == pytest.approx(hs, rel=1e-12)
        assert w[np.argmax(s)] == pytest.approx(2 * math.pi / tp, rel=0.01)


def test_heave_of_a_stiff_vessel_has_the_significant_wave_height():
    # a heave period far below the waves' makes the vessel follow the surface
    sea = SeaState(hs=2.0, tp=8.0, heave_period=0.05, components=512, seed=3)
    m = deck_motion(sea, 3600.0, 4.0)
    assert 4.0 * m.heave.std() == pytest.approx(2.0, rel=0.06)


def test_beam_seas_roll_and_head_seas_pitch():
    beam = deck_motion(SeaState(heading=math.pi / 2), 600.0, 10.0)
    head = deck_motion(SeaState(heading=0.0), 600.0, 10.0)
    assert np.abs(beam.pitch).max() < 1e-12 < np.abs(beam.roll).max()
    assert np.abs(head.roll).max() < 1e-12 < np.abs(head.pitch).max()
    assert beam.roll.std() > 3 * head.roll.std()


def test_imu_reads_gravity_tilted_by_the_deck_attitude():
    # beam seas, IMU at the roll centre: f_y = g sin(roll) + sway and Euler terms vanish
    sea = SeaState(heading=math.pi / 2, imu_position=(0.0, 0.0, 0.0))
    m = deck_motion(sea, 300.0, 20.0)
    assert np.abs(m.f[:, 0]).max() < 1e-9
    norm = np.linalg.norm(m.f, axis=1)
    # with rotation only about x, |f| is |a + g z| for any attitude
    assert norm.mean() == pytest.approx(G, rel=0.01)
    tilt = np.arctan2(m.f[:, 1], m.f[:, 2])
    corr = np.corrcoef(tilt, m.roll)[0, 1]
    assert corr > 0.95
    calm = deck_motion(SeaState(hs=1e-6), 10.0, 10.0)
    np.testing.assert_allclose(calm.f, np.tile([0.0, 0.0, G], (calm.t.size, 1)), atol=1e-5)


@pytest.mark.parametrize('field, value', [('hs', -1.0), ('tp', 0.0), ('components', 3),
                                          ('roll_damping', math.nan)])
def test_bad_sea_state_is_named(field, value):
    with pytest.raises(ValueError, match=field):
        SeaState(**{field: value})
