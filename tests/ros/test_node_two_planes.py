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
    doc = {'objects': ['generator', 'container', 'square', 'flat'],
           'generator': shipped['generator'], 'container': shipped['container'],
           'square': {'width': 1.0, 'depth': 1.0, 'height': 4.0, 'mu_s': 0.6, 'mu_k': 0.5},
           'flat': {'width': 1.0, 'height': 4.0, 'mu_s': 0.6, 'mu_k': 0.5}}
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
    finally:
        h.close()
    square = [m for m in h.states if m.object_name == 'square']
    flat = [m for m in h.states if m.object_name == 'flat']
    assert len(square) == len(t)
    rocked = [m for m in square if m.mode == RockingState.MODE_ROCK]
    assert rocked and all(m.mode_across == RockingState.MODE_ROCK and
                          m.theta_across == m.theta for m in rocked)
    assert square[-1].flags & RockingState.FLAG_CORNER_ROCKING
    # the planar object feels only its along component and is not flagged
    assert all(m.mode_across == RockingState.MODE_NOT_MODELLED and math.isnan(m.theta_across)
               and not m.flags & RockingState.FLAG_CORNER_ROCKING for m in flat)
    st = next(_named(d, 'square') for d in reversed(diags) if _named(d, 'square'))
    values = {kv.key: kv.value for kv in st.values}
    assert st.level == DiagnosticStatus.WARN or st.level == DiagnosticStatus.ERROR
    assert 'both planes' in st.message and values['corner_rocking'] == 'True'
    assert values['model_valid'] == 'False' and values['mode_across'] in ('ROCK', 'REST')
    assert sum('square' in line and 'both planes' in line for line in logged) == 1
    assert not any('flat' in line and 'both planes' in line for line in logged)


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
