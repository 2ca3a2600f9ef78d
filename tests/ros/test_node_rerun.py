"""The node's live Rerun views (rerun_mode save): every sample reaches the recording, with
the values the node published, while the deck callback only queues them."""

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy')

from rclpy.parameter import Parameter  # noqa: E402

from tests.ros.helpers import G, Harness, deck_record  # noqa: E402
from tests.viz.rrd import components, scalars  # noqa: E402


def test_live_views_hold_every_published_state(ros, tmp_path):
    path = tmp_path / 'live.rrd'
    h = Harness([Parameter('rerun_mode', Parameter.Type.STRING, 'save'),
                 Parameter('rerun_path', Parameter.Type.STRING, str(path))])
    try:
        t, a_h, a_v = deck_record(300)
        for ti, ah, av in zip(t, a_h, a_v):
            h.send(ti, (ah, 0.0, G + av))
        h.spin_until(lambda: len(h.states) >= 600)
    finally:
        h.close()
    got = components(path)
    for name in ('generator', 'container'):
        published = [m.theta_norm for m in h.states if m.object_name == name]
        logged = scalars(got[f'/{name}/theta_norm']).ravel()
        np.testing.assert_array_equal(logged, published)
        assert np.allclose(got[f'/{name}/theta_norm']['deck_time'], t - t[0], atol=1e-6)
        assert len(got[f'/{name}/poincare']['deck_time']) >= 5
        assert 40 <= len(got[f'/{name}/block']['deck_time']) <= 61  # 3 s at 20 Hz
