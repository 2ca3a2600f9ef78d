"""/diagnostics with many objects and a fast deck is built a part per deck sample (so no
sample waits for the whole message), and goes out whole: every object once, in order, with
what a build at once says; one the deck leaves unfinished goes out at the next tick."""

import time

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter

from rocking_monitor.ros import node as node_module
from tests.ros.helpers import PARAMS, G, Harness

pytestmark = pytest.mark.timeout(180)
N_OBJECTS = 3 * node_module.DIAG_CHUNK + 5  # four parts


def _many_objects(tmp_path):
    """A parameters file with N_OBJECTS objects (the project's two and copies of them)."""
    p = yaml.safe_load(PARAMS.read_text())['/**']['ros__parameters']
    names = ['generator', 'container'] + [f'obj{i}' for i in range(N_OBJECTS - 2)]
    doc = {'objects': names, 'generator': p['generator'], 'container': p['container']}
    for i, name in enumerate(names[2:]):
        doc[name] = dict(p['generator'], width=1.0 + 0.01 * i)
    path = tmp_path / 'many.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': doc}}))
    return names, path


def _deck_at_rest(h, seconds, t0):
    """Samples at rest as fast as the node takes them for ``seconds`` [s] of wall time;
    returns the next stamp and whether a diagnostics message was ever seen half-built."""
    end = time.monotonic() + seconds
    t, in_parts = t0, False
    while time.monotonic() < end:
        h.send(t, (0.0, 0.0, G))
        in_parts |= h.node._diag_build is not None
        t += 0.001
    return t, in_parts


def test_many_objects_are_reported_whole_after_a_build_in_parts(ros, tmp_path):
    names, path = _many_objects(tmp_path)
    h = Harness([Parameter('diagnostics_period', value=0.25)],
                cli_args=['--ros-args', '--params-file', str(path)])
    diags: list[DiagnosticArray] = []
    late: list[float] = []  # [s] from each message's stamp (its first part) to its arrival

    def heard(d):
        diags.append(d)
        late.append(time.time() - (d.header.stamp.sec + d.header.stamp.nanosec * 1e-9))

    h.peer.create_subscription(DiagnosticArray, '/diagnostics', heard, 1000)
    try:
        t, in_parts = _deck_at_rest(h, 2.0, 1000.0)
        h.spin_until(lambda: False, timeout=0.1)
        assert in_parts  # the deck was fast enough for the message to be built per sample
        assert len(diags) >= 4
        # built over the next few samples, not left to the next tick (0.25 s)
        assert max(late[1:]) < node_module.DIAG_SPREAD + 0.05, late
        for d in diags[1:]:
            objects = [s.hardware_id for s in d.status[1:1 + len(names)]]
            assert objects == names  # each object once, in order
            assert len(d.status) == len(names) + 2  # the input's status and the forecast's
        # at rest nothing changes between the parts: what a build at once says
        once = h.node.diagnostics()
        for a, b in zip(diags[-1].status[1:-1], once.status[1:-1]):
            assert (a.level, a.message, a.values) == (b.level, b.message, b.values)

        # the deck stops while a message is half-built: it goes out at the next tick
        while h.node._diag_build is None:
            h.send(t, (0.0, 0.0, G))
            t += 0.001
        before = len(diags)
        assert h.spin_until(lambda: len(diags) >= before + 2, timeout=5.0)
        for d in diags[before:before + 2]:
            assert [s.hardware_id for s in d.status[1:1 + len(names)]] == names
    finally:
        h.close()


def test_a_few_objects_are_reported_at_once(ros):
    h = Harness()
    try:
        _, in_parts = _deck_at_rest(h, 1.5, 1000.0)
        assert not in_parts  # two objects: one part, built in the tick
    finally:
        h.close()
