"""ROS initialised once per test module, with the project's parameters file."""

import pytest

rclpy = pytest.importorskip('rclpy')

from tests.ros.helpers import PARAMS  # noqa: E402


@pytest.fixture(scope='module')
def ros():
    rclpy.init(args=['--ros-args', '--params-file', str(PARAMS)])
    yield
    rclpy.shutdown()
