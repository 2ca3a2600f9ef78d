"""The node's spin loop (ros/deck_loop.py) over real DDS: every deck sample reaches the
callback once and in order, with its message info; the executor's timers, services and
other subscriptions keep their turns under a flood of samples; a subscription destroyed in
a callback, and an exception in one, behave as under the executor."""

import threading
import time

import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Int64, String

from rocking_monitor.ros.deck_loop import DeckLoop

pytestmark = pytest.mark.timeout(120)
RELIABLE = QoSProfile(depth=20000, reliability=ReliabilityPolicy.RELIABLE)


class Rig:
    """A node with a deck subscription (raw, with message info) and a peer publishing to it,
    on one executor spun by a :class:`DeckLoop`."""

    def __init__(self, name: str, with_info: bool = True, raw: bool = True):
        self.node = Node(f'deck_loop_{name}')
        self.peer = Node(f'deck_loop_{name}_peer')
        self.got: list[int] = []
        self.infos: list[dict] = []
        topic = f'/deck_loop_{name}'

        def on_raw(data, info=None):
            self.got.append(int.from_bytes(data[4:12], 'little', signed=True))
            self.infos.append(info)

        def on_typed(msg):
            self.got.append(msg.data)

        if with_info:
            callback = lambda data, info: on_raw(data, info)  # noqa: E731 (two parameters)
        elif raw:
            callback = lambda data: on_raw(data)  # noqa: E731
        else:
            callback = on_typed
        self.sub = self.node.create_subscription(Int64, topic, callback, RELIABLE, raw=raw)
        self.pub = self.peer.create_publisher(Int64, topic, RELIABLE)
        self.ex = SingleThreadedExecutor()
        self.ex.add_node(self.node)
        self.ex.add_node(self.peer)
        self.loop = DeckLoop(self.ex, lambda: self.sub)
        self.spin_until(lambda: self.pub.get_subscription_count() > 0)

    def spin_until(self, done, timeout: float = 20.0) -> bool:
        end = time.monotonic() + timeout
        while not done() and time.monotonic() < end:
            self.loop.spin_once(timeout_sec=0.01)
        return done()

    def close(self) -> None:
        self.ex.shutdown()
        self.node.destroy_node()
        self.peer.destroy_node()


@pytest.mark.parametrize('with_info,raw', [(True, True), (False, True), (False, False)])
def test_every_sample_once_in_order(ros, with_info, raw):
    rig = Rig(f'order_{int(with_info)}{int(raw)}', with_info, raw)
    try:
        n = 3000
        for k in range(n):
            rig.pub.publish(Int64(data=k))
        assert rig.spin_until(lambda: len(rig.got) >= n)
        rig.spin_until(lambda: False, timeout=0.2)  # nothing more arrives
        assert rig.got == list(range(n))
        assert rig.loop.taken > n // 2  # the loop's own path took them, not the executor
        if with_info:
            seq = [info['publication_sequence_number'] for info in rig.infos]
            assert all(b == a + 1 for a, b in zip(seq, seq[1:]))
    finally:
        rig.close()


def test_timers_services_and_other_subscriptions_keep_their_turn_under_a_flood(ros):
    rig = Rig('flood')
    fired: list[float] = []
    rig.node.create_timer(0.02, lambda: fired.append(time.monotonic()))
    echoes: list[str] = []
    rig.node.create_subscription(String, '/deck_loop_echo', lambda m: echoes.append(m.data),
                                 RELIABLE)
    echo = rig.peer.create_publisher(String, '/deck_loop_echo', RELIABLE)
    rig.spin_until(lambda: echo.get_subscription_count() > 0)
    stop = threading.Event()
    sent = [0]

    def flood():  # at most the subscription's depth: a lagging reader loses none
        while not stop.is_set() and sent[0] < RELIABLE.depth:
            rig.pub.publish(Int64(data=sent[0]))
            sent[0] += 1

    thread = threading.Thread(target=flood)
    thread.start()
    try:
        start = time.monotonic()
        for k in range(20):
            echo.publish(String(data=str(k)))
            rig.spin_until(lambda: False, timeout=0.05)
        elapsed = time.monotonic() - start
    finally:
        stop.set()
        thread.join(timeout=30)
    assert rig.spin_until(lambda: len(rig.got) >= sent[0])
    assert rig.got == list(range(sent[0]))
    assert sent[0] > 1000  # it was a flood
    # a 20 ms timer over about a second: its turns come at most SERVICE_PERIOD late
    assert len(fired) >= 0.6 * elapsed / 0.02
    assert max(b - a for a, b in zip(fired, fired[1:])) < 0.2
    assert rig.spin_until(lambda: len(echoes) == 20)
    assert echoes == [str(k) for k in range(20)]
    rig.close()


def test_parameter_service_answers_while_spinning(ros):
    from rcl_interfaces.srv import GetParameters
    rig = Rig('params')
    try:
        rig.node.declare_parameter('answer', 42)
        client = rig.peer.create_client(GetParameters, f'/{rig.node.get_name()}/get_parameters')
        assert rig.spin_until(client.service_is_ready)
        future = client.call_async(GetParameters.Request(names=['answer']))
        assert rig.spin_until(future.done, timeout=10.0)
        assert future.result().values[0].integer_value == 42
    finally:
        rig.close()


def _destroy_after(attempt: int) -> None:
    rig = Rig(f'destroy_{attempt}')
    ticks = [0]

    def destroy():
        if rig.sub is not None and len(rig.got) > attempt * 10:
            rig.node.destroy_subscription(rig.sub)
            rig.sub = None

    rig.node.create_timer(0.005, destroy)
    rig.node.create_timer(0.01, lambda: ticks.__setitem__(0, ticks[0] + 1))
    for k in range(400):
        rig.pub.publish(Int64(data=k))
    try:
        assert rig.spin_until(lambda: rig.sub is None)
        before = ticks[0]
        assert rig.spin_until(lambda: ticks[0] >= before + 5, timeout=5.0)
        assert rig.got == list(range(len(rig.got)))  # none twice, none out of order
    finally:
        rig.close()


def test_subscription_destroyed_in_a_callback_many_times(ros):
    """The node destroys its deck subscription when it stops its input; the loop then keeps
    serving the executor (timers) without an error, whenever the destruction falls."""
    for attempt in range(20):
        _destroy_after(attempt)


def test_an_exception_in_a_callback_leaves_spin_once(ros):
    rig = Rig('raises')
    try:
        def boom():
            raise RuntimeError('from the timer')
        rig.node.create_timer(0.01, boom)
        with pytest.raises(RuntimeError, match='from the timer'):
            rig.spin_until(lambda: False, timeout=5.0)
    finally:
        rig.close()


@pytest.mark.parametrize('error', [RuntimeError, 'invalid_handle'])
def test_an_exception_in_the_deck_callback_leaves_spin_once(ros, error):
    """What the deck callback raises reaches the caller, an InvalidHandle of its own too (the
    node re-raises one while ROS runs: a bug, never to be swallowed as the loop's own)."""
    from rclpy.exceptions import InvalidHandle
    rig = Rig(f'deck_raises_{error if isinstance(error, str) else error.__name__}')
    kind = InvalidHandle if error == 'invalid_handle' else error
    try:
        def boom(data, info):
            raise kind('from the deck callback')
        rig.sub = rig.node.create_subscription(Int64, '/deck_loop_raising', boom, RELIABLE,
                                               raw=True)
        pub = rig.peer.create_publisher(Int64, '/deck_loop_raising', RELIABLE)
        assert rig.spin_until(lambda: pub.get_subscription_count() > 0)
        rig.loop.service_period = 60.0  # the executor's next turn a minute away: the loop's
        rig.loop._next_service = 0.0  # own path takes the sample
        rig.loop.spin_once(timeout_sec=0.0)
        pub.publish(Int64(data=1))
        with pytest.raises(kind, match='from the deck callback'):
            rig.spin_until(lambda: False, timeout=5.0)
        assert rig.loop.taken == 1  # the loop's own path ran it
    finally:
        rig.close()
