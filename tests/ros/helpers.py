"""Shared pieces of the ROS tests: the in-process node harness and a harmonic deck record."""

import pathlib
import time

import numpy as np
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rocking_monitor_msgs.msg import RockingState
from sensor_msgs.msg import Imu

from rocking_monitor.core import Block, Harmonic
from rocking_monitor.ros.convert import seconds_to_stamp, stamp_to_seconds
from rocking_monitor.ros.deck_loop import DeckLoop
from rocking_monitor.ros.node import RockingMonitorNode

ROOT = pathlib.Path(__file__).resolve().parents[2]
PARAMS = ROOT / 'config' / 'deck_equipment.yaml'
G = 9.80665
RATE = 100.0


class Harness:
    """The node plus a deck publisher and a state listener on one executor."""

    def __init__(self, overrides=(), input_msg=Imu, cli_args=None):
        overrides = list(overrides)
        if not any(p.name == 'max_stamp_lag' for p in overrides):
            # the test records are stamped in the past (t0 = 1000 s), not by the wall clock
            overrides.append(Parameter('max_stamp_lag', Parameter.Type.DOUBLE, 0.0))
        self.node = RockingMonitorNode(parameter_overrides=overrides, cli_args=cli_args)
        self.peer = Node('test_peer')
        self.pub = self.peer.create_publisher(
            input_msg, self.node.resolved_input, QoSProfile(
                depth=100, reliability=ReliabilityPolicy.RELIABLE))
        self.states = []
        self.peer.create_subscription(RockingState, self.node.topics.states,
                                      self.states.append, 100000)
        self.ex = SingleThreadedExecutor()
        self.ex.add_node(self.node)
        self.ex.add_node(self.peer)
        # the loop the node's main spins (the deck samples taken apart from the executor);
        # the executor's turn every 1 ms, not 10: the peer, a test's reader of every state,
        # is on this executor and takes one message per subscription per turn, so at the
        # 10 ms of a node it would lag the states publisher's 100 per object (and lose them)
        self.loop = DeckLoop(self.ex, lambda: self.node.sub, service_period=0.001)
        self.spin_until(lambda: self.pub.get_subscription_count() > 0 and
                        self.node.state_pub.get_subscription_count() > 0)

    def spin_until(self, done, timeout=10.0):
        end = time.monotonic() + timeout
        while not done() and time.monotonic() < end:
            self.loop.spin_once(timeout_sec=0.01)
        return done()

    def send(self, t, f, w=(0.0, 0.0, 0.0)):
        msg = Imu()
        msg.header.stamp = seconds_to_stamp(t)
        msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = f
        msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = w
        before = self.node.monitor.counters.accepted + self.node.monitor.counters.rejected
        self.pub.publish(msg)
        self.spin_until(lambda: self.node.monitor.counters.accepted +
                        self.node.monitor.counters.rejected > before, timeout=5.0)

    def send_deck(self, n, transform=None):
        """Send ``deck_record(n)``, each sample as ``transform(a_h, a_v)`` (default: the
        specific force with gravity); returns the record ``(t, a_h, a_v)``."""
        t, a_h, a_v = deck_record(n)
        for ti, ah, av in zip(t, a_h, a_v):
            self.send(ti, transform(ah, av) if transform else (ah, 0.0, G + av))
        return t, a_h, a_v

    def close(self):
        self.ex.shutdown()
        self.node.destroy_node()
        self.peer.destroy_node()


def deck_record(n, t0=1000.0, rate=RATE):
    block = Block(1.0, 4.0)
    exc = Harmonic.paper(block, A_h=3.0, Omega=10.0, A_v=2.5)
    # Times as the node sees them: header stamps have nanosecond resolution.
    t = np.array([stamp_to_seconds(seconds_to_stamp(x)) for x in t0 + np.arange(n) / rate])
    a_h, a_v = exc(t - t0)
    # The IMU carries g + a_v; the monitor takes g off again (not exactly a_v in floats).
    return t, a_h, (G + a_v) - G


def start_node_process(*ros_args, session: bool = False):
    """The node as a separate process (``rocking-monitor node``) with the project's params;
    with ``session`` in a process group of its own (its children in it), as a service
    manager starts it."""
    import subprocess
    import sys
    args = ['--ros-args', *ros_args] if ros_args else []
    return subprocess.Popen([sys.executable, '-m', 'rocking_monitor.cli.main', 'node',
                             '--params-file', str(PARAMS), *args], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=session)


def wait_for_subscriber(pub, timeout=60.0):
    end = time.monotonic() + timeout
    while pub.get_subscription_count() == 0 and time.monotonic() < end:
        time.sleep(0.05)
    assert pub.get_subscription_count() > 0, 'node did not come up'
