"""An object with a footprint depth in the node, over real DDS: both planes in its
RockingState, and corner rocking (both planes at once, outside the planar model) flagged in
the state, named in /diagnostics and logged."""

import math

import numpy as np
import pytest
import yaml

rclpy = pytest.importorskip('rclpy')

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rocking_monitor_msgs.msg import RockingState  # noqa: E402

from tests.ros.helpers import PARAMS, RATE, G, Harness  # noqa: E402


def _square_params(tmp_path):
    # the shipped file's objects stay (the node reads it too), and two of ours
    shipped = yaml.safe_load(PARAMS.read_text())['/**']['ros__parameters']
    doc = {'objects': ['generator', 'container', 'square', 'planar_one'],
           'generator': shipped['generator'], 'container': shipped['container'],
           'square': {'width': 1.0, 'depth': 1.0, 'height': 4.0, 'mu_s': 0.6, 'mu_k': 0.5},
           'planar_one': {'width': 1.0, 'height': 4.0, 'mu_s': 0.6, 'mu_k': 0.5}}
    path = tmp_path / 'square.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': doc}}))
    return path


@pytest.mark.timeout(120)
def test_corner_rocking_is_flagged_in_the_state_named_in_diagnostics_and_logged(
        ros, tmp_path):
    h = Harness([Parameter('diagnostics_period', value=0.2)],
                cli_args=['--ros-args', '--params-file', str(_square_params(tmp_path))])
    diags: list[DiagnosticArray] = []
    h.peer.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 100)
    logged: list[str] = []
    real = h.node.get_logger()
    try:
        h.node.get_logger = lambda: _Spy(real, logged)
        # 0.4 g at 45 deg: 0.28 g along each axis, past B/H = D/H = 0.25, under mu_s 0.6
        t = 1000.0 + np.arange(int(3 * RATE)) / RATE
        a = 0.4 * G * np.sin(2 * np.pi * 1.0 * (t - t[0])) / math.sqrt(2)
        for ti, ai in zip(t, a):
            h.send(ti, (ai, ai, G))
        h.spin_until(lambda: len(h.states) >= 4 * len(t), timeout=20.0)
        h.spin_until(lambda: any(_named(d, 'square') and _flagged(d) for d in diags),
                     timeout=5.0)
        during = [d for d in diags if _named(d, 'square') and _flagged(d)]
        # then the deck goes quiet: the block settles flat, back inside its model
        quiet = t[-1] + (1 + np.arange(int(15 * RATE))) / RATE
        for ti in quiet:
            h.send(ti, (0.0, 0.0, G))
        seen = len(diags)
        h.spin_until(lambda: len(diags) > seen + 1, timeout=5.0)
        after = _named(diags[-1], 'square')
    finally:
        h.close()
    square = [m for m in h.states if m.object_name == 'square']
    planar = [m for m in h.states if m.object_name == 'planar_one']
    rocked = [m for m in square if m.mode == RockingState.MODE_ROCK]
    assert rocked and all(m.mode_across == RockingState.MODE_ROCK and
                          m.theta_across == m.theta for m in rocked)
    assert square[-1].flags & RockingState.FLAG_CORNER_ROCKING
    # the planar object feels only its along component and is not flagged
    assert all(m.mode_across == RockingState.MODE_NOT_MODELLED and math.isnan(m.theta_across)
               and not m.flags & RockingState.FLAG_CORNER_ROCKING for m in planar)
    assert len(square) >= len(t)
    st = _named(during[-1], 'square')
    values = {kv.key: kv.value for kv in st.values}
    assert st.level == DiagnosticStatus.WARN or st.level == DiagnosticStatus.ERROR
    assert 'both planes' in st.message and values['corner_rocking'] == 'True'
    assert values['model_valid'] == 'False' and values['mode_across'] == 'ROCK'
    assert any('square' in line and 'both planes' in line for line in logged)
    assert not any('planar_one' in line and 'both planes' in line for line in logged)
    # settled: inside the model again (OK), the record that it happened kept
    values = {kv.key: kv.value for kv in after.values}
    assert after.level == DiagnosticStatus.OK, after.message
    assert values['model_valid'] == 'True' and values['corner_rocked'] == 'True'
    assert values['mode'] == 'REST' and values['mode_across'] == 'REST'
    assert square[-1].flags & RockingState.FLAG_CORNER_ROCKING


class _Spy:
    """The node's logger, keeping its warning lines."""

    def __init__(self, real, lines):
        self._real, self._lines = real, lines

    def warning(self, text, *args, **kw):
        self._lines.append(text)
        return self._real.warning(text, *args, **kw)

    def __getattr__(self, name):
        return getattr(self._real, name)


def _named(d, name):
    return next((s for s in d.status if s.hardware_id == name), None)


def _flagged(d):
    s = _named(d, 'square')
    return any(kv.key == 'corner_rocking' and kv.value == 'True' for kv in s.values)
