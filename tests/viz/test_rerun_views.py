"""Rerun views written to .rrd and read back with Rerun's own reader: every view's entities,
their sample counts and values, the Poincare section against the model's stroboscopic
samples, and the block's geometry."""

import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from rocking_monitor.analysis.seastate import DeckMotion
from rocking_monitor.core import Block, Harmonic, simulate
from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.state import cm_position
from rocking_monitor.io.deck_bag import write_imu_bag
from rocking_monitor.io.replay import run_replay
from rocking_monitor.viz.block_shape import centre_of_mass, outline
from rocking_monitor.viz.recording import open_stream, replay_to_rrd
from rocking_monitor.viz.rerun_log import (
    MODE_COLOURS,
    MODE_NAMES,
    RISK_NAMES,
    Y_UP,
    log_simulation,
)
from tests.viz.rrd import components, points, scalars

G = 9.80665


@pytest.mark.parametrize('theta, sigma', [(0.2, 1.0), (-0.15, -1.0), (0.0, 1.0)])
def test_block_outline_is_the_rotated_rectangle_about_its_pivot(theta, sigma):
    block = Block(1.0, 4.0)
    shape = outline(theta, sigma, 0.3, block.width, block.height)
    sides = np.linalg.norm(np.diff(shape, axis=0), axis=1)
    np.testing.assert_allclose(sides, [1.0, 4.0, 1.0, 4.0], atol=1e-12)
    assert shape[0].tolist() == [0.3 - sigma * 0.5, 0.0]    # the pivot stays on the deck
    assert np.all(shape[:, 1] >= -1e-12)                     # nothing below the deck
    x, _ = cm_position(theta, 0.0, 0.3, 0.0, sigma, block)
    assert centre_of_mass(theta, sigma, 0.3, 1.0, 4.0)[0] == pytest.approx(x, abs=1e-12)
    if theta > 0:  # theta > 0 leans to -x
        assert shape[2:4, 0].mean() < 0.3


def _harmonic_bag(tmp_path, rate=500.0, seconds=30.0):
    block = Block(1.0, 4.0)
    exc = Harmonic.paper(block, A_h=3.0, Omega=15.708)
    t = 1000.0 + np.arange(int(seconds * rate) + 1) / rate
    a_h, _ = exc(t - t[0])
    motion = DeckMotion(t=t, f=np.stack([a_h, 0 * t, G + 0 * t], axis=1),
                        omega=np.zeros((t.size, 3)), roll=0 * t, pitch=0 * t, heave=0 * t)
    return block, exc, write_imu_bag(tmp_path / 'deck.mcap', motion)


def _flat(name='tall'):
    return {'objects': [name], f'{name}.width': 1.0, f'{name}.height': 4.0,
            f'{name}.mu_s': math.inf}


def test_replay_views_have_every_entity_and_the_poincare_section_of_the_model(tmp_path):
    block, exc, bag = _harmonic_bag(tmp_path)
    result = run_replay(bag, _flat())
    rrd = replay_to_rrd(result, tmp_path / 'replay.rrd', draw_rate=5.0)
    got = components(rrd)
    n = result.accepted.size
    for entity in ('theta_norm', 'net_slide', 'deck', 'phase/path'):
        assert len(got[f'/tall/{entity}']['deck_time']) == n, entity
    # mode and risk: every sample in the series of its own mode and of its own level,
    # each named and coloured apart (they were two numbers in one colour)
    for kind, names in (('mode', MODE_NAMES), ('risk', RISK_NAMES)):
        series = {e.rsplit('/', 1)[1]: scalars(v) for e, v in got.items()
                  if e.startswith(f'/tall/{kind}/')}
        assert sum(v.size for v in series.values()) == n, kind
        assert set(series) <= set(names.values())
        for label, values in series.items():
            value = next(v for v, nm in names.items() if nm == label)
            assert np.all(values == value), (kind, label)
    assert len(set(MODE_COLOURS.values())) == len(MODE_COLOURS)
    modes = {e.rsplit('/', 1)[1] for e in got if e.startswith('/tall/mode/')}
    assert 'ROCK' in modes
    np.testing.assert_array_equal(scalars(got['/tall/theta_norm'])[:, 0] if scalars(
        got['/tall/theta_norm']).ndim > 1 else scalars(got['/tall/theta_norm']),
        result.rows[:, 0, 1 + 6])  # STATUS_THETA_NORM
    assert 140 <= len(got['/tall/block']['deck_time']) <= 151   # 30 s at 5 Hz
    events = got['/tall/events']['TextLog:text']
    assert any('impact' in str(e) for e in events) and any('->' in str(e) for e in events)
    # Poincare: one point per period at the upward zero crossings of a_h, i.e. the model's
    # stroboscopic samples t = k T for this phase-0 harmonic deck
    pts = points(got['/tall/poincare']) * [1.0, Y_UP]
    ref = simulate(block, exc, 30.0, strobe_period=exc.period)
    k = min(len(pts), ref.strobe_t.size)
    assert abs(len(pts) - ref.strobe_t.size) <= 1
    np.testing.assert_allclose(pts[-10:, 0], ref.strobe_theta_norm[k - 10:k], atol=2e-4)
    np.testing.assert_allclose(pts[-10:, 1], ref.strobe_theta_norm_dot[k - 10:k], atol=2e-3)


def test_simulation_views_hold_the_model_strobe_samples_exactly(tmp_path):
    block = Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)
    exc = Harmonic.paper(block, A_h=3.0, Omega=10.0, A_v=2.5)
    res = simulate(block, exc, 60.0, strobe_period=exc.period)
    rec, _ = open_stream('test', ['block'], 'save', tmp_path / 'sim.rrd')
    log_simulation(rec, res)
    rec.flush()
    del rec
    got = components(tmp_path / 'sim.rrd')
    pts = points(got['/block/poincare'])  # Rerun stores 2-D positions as float32
    np.testing.assert_array_equal(pts[:, 0], res.strobe_theta_norm.astype(np.float32))
    np.testing.assert_array_equal(pts[:, 1], (Y_UP * res.strobe_theta_norm_dot).astype(
        np.float32))
    impacts = [e for e in got['/block/events']['TextLog:text'] if 'impact' in str(e)]
    assert len(impacts) == int(np.count_nonzero(res.events.impacts))
    assert len(got['/block/theta_norm']['deck_time']) == res.t.size


def test_view_command_turns_a_node_recording_into_the_views(tmp_path):
    from rocking_monitor.io.replay import replay
    block, exc, bag = _harmonic_bag(tmp_path, rate=100.0, seconds=10.0)
    replay(bag, tmp_path / 'out.mcap', _flat('box'))
    res = subprocess.run([sys.executable, '-m', 'rocking_monitor.cli.main', 'view',
                          str(tmp_path / 'out.mcap'), '--deck', str(bag), '--out',
                          str(tmp_path / 'view.rrd')], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    got = components(tmp_path / 'view.rrd')
    assert len(got['/box/theta_norm']['deck_time']) == 1001
    assert len(got['/box/poincare']['deck_time']) == pytest.approx(
        10.0 / exc.period, abs=1.5)
    assert math.isfinite(scalars(got['/box/deck']).max())


def test_serve_mode_offers_a_grpc_address():
    rec, target = open_stream('test_serve', ['box'], 'serve')
    try:
        assert target.startswith('rerun+http://') and target.endswith('/proxy')
    finally:
        rec.disconnect()
    with pytest.raises(ValueError, match='rerun mode must be one of save, spawn, serve'):
        open_stream('x', ['box'], 'stream')


def test_the_deck_plan_shows_every_object_where_it_stands_in_its_risk_colour(tmp_path):
    """The top view read back: one footprint per object, a square of its width turned by
    its yaw, centred at its (x, y) with the plan's y up, in the colour of its risk level."""
    from rocking_monitor.viz.rerun_log import RISK_COLOURS
    _, _, bag = _harmonic_bag(tmp_path, seconds=10.0)
    flat = {'objects': ['tall', 'wide'], 'deck_rotation': 'gyro', 'imu_x': 1.0,
            'tall.width': 1.0, 'tall.height': 4.0, 'tall.x': 12.0, 'tall.y': 3.0,
            'tall.yaw': 0.5, 'wide.width': 2.0, 'wide.height': 2.0, 'wide.x': -8.0}
    result = run_replay(bag, flat)
    got = components(replay_to_rrd(result, tmp_path / 'plan.rrd', draw_rate=5.0))
    plan = got['/deck_plan/objects']
    last = [np.asarray(s, dtype=float) for s in plan['LineStrips2D:strips'][-1]]
    for strip, (x, y, w, yaw) in zip(last, ((12.0, 3.0, 1.0, 0.5), (-8.0, 0.0, 2.0, 0.0))):
        np.testing.assert_allclose(strip[:4].mean(axis=0), (x, Y_UP * y), atol=1e-5)
        np.testing.assert_allclose(np.linalg.norm(np.diff(strip, axis=0), axis=1), w, rtol=1e-6)
        edge = strip[1] - strip[0]  # the first edge runs back along the rocking axis (-x)
        turn = math.atan2(Y_UP * edge[1], edge[0]) - (yaw + math.pi)
        assert math.remainder(turn, 2.0 * math.pi) == pytest.approx(0.0, abs=1e-6)  # float32
    colours = plan['LineStrips2D:colors'][-1]
    packed = [(c >> 24 & 255, c >> 16 & 255, c >> 8 & 255) for c in colours]
    assert packed == [RISK_COLOURS[int(v)] for v in result.rows[-1, :, lay.STATUS_RISK]]


def test_a_recording_from_before_the_second_plane_opens_in_view(tmp_path):
    """A bag written before RockingState had its across-plane fields (tests/data/planar_era,
    by an earlier rocking_monitor) still turns into the views, with its recorded values."""
    from rocking_monitor.io.bag_read import read_states
    bag = pathlib.Path(__file__).parents[1] / 'data' / 'planar_era' / 'states.mcap'
    states, problems = read_states(bag)
    gen = states['generator']
    assert problems == [] and len(gen.t) == 1001
    assert np.isnan(gen.field('theta_across')).all()
    assert (gen.field('mode_across') == c.ACROSS_NOT_MODELLED).all()
    assert np.isfinite(gen.field('theta_norm')).all() and abs(gen.field('theta_norm')).max() >= 1.0
    res = subprocess.run([sys.executable, '-m', 'rocking_monitor.cli.main', 'view', str(bag),
                          '--out', str(tmp_path / 'old.rrd')], capture_output=True, text=True,
                         timeout=120)
    # 3: done, with a problem told: the replay's output holds no deck topic
    assert res.returncode == 3 and 'no deck acceleration' in res.stdout + res.stderr, res.stderr
    got = components(tmp_path / 'old.rrd')
    np.testing.assert_allclose(scalars(got['/generator/theta_norm']).ravel(),
                               gen.field('theta_norm'), rtol=1e-6)


def test_the_3d_deck_draws_each_box_with_both_tilts_about_its_pivot_edges(tmp_path):
    """The 3-D deck read back: each object's box (width x depth x height) where its rows put
    it: its centre is the 2-D outline's centre of mass in the plane that tilts (the along
    plane's outline for a tilt along, the across plane's, of width = depth, for a tilt
    across), turned into the deck by the object's yaw, and its up axis leans the same way."""
    from rocking_monitor.core import Block
    from rocking_monitor.core.monitor import MonitoredObject
    from rocking_monitor.viz.recording import _rows_to_rrd
    objects = [MonitoredObject('a', Block(1.0, 4.0), depth=2.0, position=(3.0, 1.0, 0.5)),
               MonitoredObject('b', Block(1.0, 3.0), depth=1.5, yaw=math.pi / 2),
               MonitoredObject('c', Block(2.0, 2.0))]
    rows = np.zeros((2, 3, lay.STATUS_COLS))
    rows[:, :, lay.STATUS_MODE_ACROSS] = c.REST
    rows[:, 2, lay.STATUS_THETA_ACROSS:] = math.nan          # c is planar
    rows[:, 2, lay.STATUS_MODE_ACROSS] = c.ACROSS_NOT_MODELLED
    rows[1, 0, [lay.STATUS_THETA, lay.STATUS_NET_SLIDE]] = 0.2, 0.3
    rows[1, 1, [lay.STATUS_THETA_ACROSS, lay.STATUS_NET_SLIDE_ACROSS]] = -0.15, 0.1
    _rows_to_rrd('test_3d', tmp_path / 'd3.rrd', objects, np.array([0.0, 1.0]), rows, 100.0)
    boxes = components(tmp_path / 'd3.rrd')['/deck_3d/objects']
    centres = np.asarray(boxes['Boxes3D:centers'][-1], float)
    half = np.asarray(boxes['Boxes3D:half_sizes'][-1], float)
    quats = np.asarray(boxes['Boxes3D:quaternions'][-1], float)
    np.testing.assert_allclose(half, [[0.5, 1.0, 2.0], [0.5, 0.75, 1.5], [1.0, 1.0, 1.0]])
    # a: tilted along (+0.2 leans to -x) about its -x edge; its outline in the x-z plane
    cm = outline(0.2, 1.0, 0.3, 1.0, 4.0)[:4].mean(axis=0)
    np.testing.assert_allclose(centres[0], (3.0 + cm[0], 1.0, 0.5 + cm[1]), atol=1e-5)
    # b: tilted across (-0.15 leans to +y) about its +y edge; yaw 90 deg: its y is the deck -x
    cm = outline(-0.15, -1.0, 0.1, 1.5, 3.0)[:4].mean(axis=0)
    np.testing.assert_allclose(centres[1], (-cm[0], 0.0, cm[1]), atol=1e-5)
    np.testing.assert_allclose(centres[2], (0.0, 0.0, 1.0), atol=1e-6)   # c stands flat

    def up(q):
        x, y, z, w = q
        return np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
    np.testing.assert_allclose(up(quats[0]), (-math.sin(0.2), 0.0, math.cos(0.2)), atol=1e-6)
    np.testing.assert_allclose(up(quats[1]), (-math.sin(0.15), 0.0, math.cos(0.15)), atol=1e-6)
    np.testing.assert_allclose(up(quats[2]), (0.0, 0.0, 1.0), atol=1e-6)
    across = components(tmp_path / 'd3.rrd')['/a/theta_norm/across']
    assert len(across['deck_time']) == 2
    assert '/c/theta_norm/across' not in components(tmp_path / 'd3.rrd')
