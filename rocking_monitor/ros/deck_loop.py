"""The node's spin loop: the deck subscription waited on alone, everything else through the
executor a hundred times a second.

rclpy's executor rebuilds its wait set from every entity of the node (the parameter services,
the timers, the event handlers) at each turn: measured with py-spy at 10 objects and 1 kHz,
that turn cost more of the node's core than the deck callback itself (about 60 % of its busy
time), and it ran once per deck sample. Here the deck samples are taken straight from rcl
in a wait set that holds only their subscription, each handed to the same callback the
executor would call (message and message info), and the executor serves the timers, the
services and the other subscriptions when ``service_period`` has passed. A deck sample may
also be taken by the executor in its turn: the same callback, in the order rcl gives them.
"""

from __future__ import annotations

import inspect
import time
from collections.abc import Callable

from rclpy.exceptions import InvalidHandle
from rclpy.executors import Executor, ShutdownException, TimeoutException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.subscription import Subscription

SERVICE_PERIOD = 0.01  # [s] between the executor's turns: timers at most this late
MAX_TAKEN = 64  # deck samples taken in a row before the executor's turn is looked at
MAX_SERVED = 1000  # executor callbacks in one turn (a node's own turn holds a handful)


class DeckLoop:
    """Spins ``executor`` with ``subscription()`` (the deck's, or None once stopped) taken
    apart: :meth:`spin_once` waits at most ``timeout_sec`` [s]."""

    def __init__(self, executor: Executor, subscription: Callable[[], Subscription | None],
                 service_period: float = SERVICE_PERIOD) -> None:
        self.executor = executor
        self.subscription = subscription
        self.service_period = service_period
        self._wait_set = _rclpy.WaitSet(1, 0, 0, 0, 0, 0, executor.context.handle)
        self._next_service = 0.0  # [s, monotonic]
        self.taken = 0  #: deck samples taken here (not by the executor)

    def spin_once(self, timeout_sec: float) -> None:
        """One unit of work, as the executor's ``spin_once``: the executor's turn if it is
        due, or else a wait of up to ``timeout_sec`` (at most until the next turn) for deck
        samples, each handed to the callback."""
        now = time.monotonic()
        if now >= self._next_service:
            self._next_service = now + self.service_period
            self._serve()
            return
        sub = self.subscription()
        if sub is None:
            self.executor.spin_once(timeout_sec=min(timeout_sec, self.service_period))
            return
        wait = max(0.0, min(timeout_sec, self._next_service - now))
        try:
            with sub.handle, self.executor.context.handle:
                self._wait_set.clear_entities()
                self._wait_set.add_subscription(sub.handle)
                self._wait_set.wait(int(wait * 1e9))
        except InvalidHandle:
            return  # destroyed while we waited: the node stopped its input
        self._take(sub)

    def _take(self, sub: Subscription) -> None:
        """Up to :data:`MAX_TAKEN` samples to the callback; what the callback raises (an
        InvalidHandle of its own included) leaves :meth:`spin_once`, as under the executor."""
        for _ in range(MAX_TAKEN):
            try:
                with sub.handle:
                    taken = sub.handle.take_message(sub.msg_type, sub.raw)
            except InvalidHandle:
                return  # the subscription was destroyed
            if taken is None:
                return
            self.taken += 1
            if sub._callback_type is Subscription.CallbackType.MessageOnly:
                done = sub.callback(taken[0])
            else:
                done = sub.callback(*taken)
            if done is not None and inspect.isawaitable(done):
                raise TypeError('the deck callback must be a plain function: DeckLoop does '
                                'not await a coroutine')
            if time.monotonic() >= self._next_service:
                return

    def _serve(self) -> None:
        """The executor's turn: every callback ready now (timers, services, events, other
        subscriptions), at most :data:`MAX_SERVED`; exceptions raised as spin_once would."""
        for _ in range(MAX_SERVED):
            try:
                handler, _, _ = self.executor.wait_for_ready_callbacks(timeout_sec=0.0)
            except (TimeoutException, ShutdownException):
                return
            handler()
            if handler.exception() is not None:
                raise handler.exception()
            handler.result()
