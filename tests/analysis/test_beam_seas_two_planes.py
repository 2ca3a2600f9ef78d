"""The case issue #24 was filed for, on the project's sea model: a cabinet facing forward in
beam seas. The roll tips it across its depth; as a planar object (no depth) the monitor sees
none of it and reports REST, with its depth it sees the rocking, the risk and the plane."""

import math

import numpy as np

from rocking_monitor.analysis.seastate import SeaState, deck_motion
from rocking_monitor.core import Block
from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.monitor import Monitor, MonitoredObject


def test_a_cabinet_in_beam_seas_rocks_across_its_depth_and_only_a_depth_shows_it():
    deck = deck_motion(SeaState(hs=5.0, tp=10.0, heading=math.radians(90.0), seed=4,
                                imu_position=(0.0, 0.0, 8.0)), 120.0, 50.0)
    cabinet = Block(2.0, 2.0, mu_s=0.8, mu_k=0.7)   # wide along x, 0.5 m deep across
    planar = Monitor([MonitoredObject('cabinet', cabinet)])
    deep = Monitor([MonitoredObject('cabinet', cabinet, depth=0.5)])
    f = deck.f
    along = np.abs(f[:, 0]).max() / f[:, 2].min()
    across = np.abs(f[:, 1]).max() / f[:, 2].min()
    assert along < 0.5 * 0.25 < 0.25 < across          # beam seas: the deck tilts across
    _, flat = planar.process_batch(deck.t, *f.T)
    _, both = deep.process_batch(deck.t, *f.T)
    assert (flat[:, 0, lay.STATUS_MODE] == c.REST).all()
    assert (flat[:, 0, lay.STATUS_RISK] == c.RISK_REST).all()
    rocked = both[:, 0, lay.STATUS_MODE_ACROSS] == c.ROCK
    assert rocked.any() and (both[:, 0, lay.STATUS_MODE] == c.REST).all()
    assert np.nanmax(np.abs(both[:, 0, lay.STATUS_THETA_NORM_ACROSS])) > 0.05
    assert (both[rocked, 0, lay.STATUS_RISK] >= c.RISK_ROCKING).all()
    worst = int(np.argmax(both[:, 0, lay.STATUS_RISK]))
    assert both[worst, 0, lay.STATUS_PLANE] == c.PLANE_ACROSS
