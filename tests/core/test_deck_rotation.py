"""The deck's angular acceleration (spec §9, D15): the Euler moment in the rocking equations
(checked against Newton-Euler in test_against_reference), the tipping threshold it moves,
and the monitor's gyro path."""

import math

import numpy as np
import pytest

from rocking_monitor.core import Block, Sampled, StreamingModel, simulate
from rocking_monitor.core.codes import Mode
from rocking_monitor.core.monitor import Monitor, MonitoredObject, MonitorSettings

G = 9.80665


def _threshold(block):
    """|phi_dd| that tips a block at rest on a level deck with no other motion: the ROCK
    equation at theta = 0, I_o theta'' = -m g R sin(psi) - I_o phi_dd, changes sign."""
    return 3.0 * block.g * math.sin(block.psi) / (4.0 * block.R)


@pytest.mark.parametrize('sign', [1.0, -1.0])
def test_angular_acceleration_tips_the_block_at_its_threshold(sign):
    block = Block(1.0, 4.0)
    t = np.array([0.0, 0.5])
    for factor, moves in ((0.99, False), (1.01, True)):
        r = sign * factor * _threshold(block)
        run = simulate(block, Sampled(t, np.zeros(2), np.zeros(2), np.full(2, r)), 0.5)
        assert (run.final.max_theta_norm > 0.0) == moves
        if moves:
            # a deck turning counter-clockwise (theta's sense) leaves the block behind:
            # it leans the other way
            assert np.sign(run.theta[-1]) == -sign
            assert run.final.mode in (Mode.ROCK, Mode.ROCK_SLIDE)


def test_angular_acceleration_and_tilt_add_up_at_the_threshold():
    # a static tilt below the rocking threshold plus an angular acceleration that makes up the
    # difference: a_tip = a_h - 4 R phi_dd / (3 cos psi) reaches (b/h) g
    block = Block(1.0, 4.0)
    a_h = 0.6 * block.rock_threshold * block.g
    need = (a_h - block.rock_threshold * block.g) * 3.0 * math.cos(block.psi) / (4.0 * block.R)
    t = np.array([0.0, 0.5])
    for factor, moves in ((0.98, False), (1.02, True)):
        run = simulate(block, Sampled(t, np.full(2, a_h), np.zeros(2),
                                      np.full(2, factor * need)), 0.5)
        assert (run.final.max_theta_norm > 0.0) == moves


def test_rotation_off_ignores_the_gyro():
    obj = [MonitoredObject('tall', Block(1.0, 4.0, mu_s=0.35, mu_k=0.3))]
    t = 10.0 + np.arange(200) / 100.0
    fx = 2.0 * np.sin(8.0 * t)
    a, b = Monitor(obj), Monitor(obj)
    a.process_batch(t, fx, 0 * t, G + 0 * t)
    b.process_batch(t, fx, 0 * t, G + 0 * t, 0.3 * np.sin(t), 0.5 * np.cos(t))
    np.testing.assert_array_equal(a.states, b.states)


@pytest.mark.parametrize('yaw', [0.0, 0.7])
def test_gyro_rates_are_differentiated_into_the_model(yaw):
    """The monitor's gyro path equals the streaming model fed the backward-difference angular
    acceleration of the deck's rate, about the object's lateral axis (no filter)."""
    block = Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)
    obj = [MonitoredObject('tall', block, yaw=yaw)]
    t = 10.0 + np.arange(300) / 100.0
    fx, fy = 3.0 * np.sin(6.0 * t), 1.5 * np.cos(5.0 * t)
    wx, wy = 0.05 * np.sin(2.0 * t), 0.08 * np.sin(3.0 * t + 0.4)
    mon = Monitor(obj, MonitorSettings(deck_rotation='gyro', rotation_filter=0.0))
    mon.process_batch(t, fx, fy, G + 0 * t, wx, wy)
    alpha_x, alpha_y = (np.concatenate([[0.0], np.diff(w) / np.diff(t)]) for w in (wx, wy))
    phi_dd = -(alpha_y * math.cos(yaw) - alpha_x * math.sin(yaw))  # theta's sense
    model = StreamingModel(block)
    clock = t - mon.clock_origin  # the monitor's model runs on the time since its origin
    for k in range(t.size):
        model.update(clock[k], fx[k] * math.cos(yaw) + fy[k] * math.sin(yaw), 0.0, phi_dd[k])
    np.testing.assert_array_equal(mon.states, model.states)
    assert abs(mon.states[0, 1]) > 0.0


def test_angular_acceleration_input_and_its_filter():
    block = Block(1.0, 4.0)
    obj = [MonitoredObject('tall', block)]
    t = 10.0 + np.arange(40) / 100.0
    alpha_y = np.where(np.arange(t.size) < 5, 0.0, -1.5 * _threshold(block))  # a step
    # (about +y: theta's sense is about -y)
    raw = Monitor(obj, MonitorSettings(deck_rotation='angular_accel', rotation_filter=0.0))
    raw.process_batch(t, 0 * t, 0 * t, G + 0 * t, 0 * t, alpha_y)
    # phi_dd = -alpha_y > 0 in theta's sense: the block is left behind and leans to +x
    assert raw.statuses[0].theta < 0.0 and raw.statuses[0].mode == Mode.ROCK
    filtered = Monitor(obj, MonitorSettings(deck_rotation='angular_accel',
                                            rotation_filter=0.2))
    filtered.process_batch(t, 0 * t, 0 * t, G + 0 * t, 0 * t, alpha_y)
    # the low-pass delays the onset, so the filtered block has turned less
    assert 0.0 < abs(filtered.statuses[0].theta) < abs(raw.statuses[0].theta)
    with pytest.raises(ValueError, match='deck_rotation must be one of off, gyro'):
        MonitorSettings(deck_rotation='on')
