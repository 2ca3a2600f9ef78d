"""Where the node's background processes (the recording's writer, the forecast) run: on
every core they may use but the first, so one core is never theirs.

Why: at low priority (nice, SCHED_IDLE) they still ran on whatever core was free, the deck
callback's too between two samples, and the callback then woke onto a core they had just
held. Measured from outside (``bench/bench_node.py``, 100 objects at 200 Hz with recording
and the forecast, 40 s): p99 end to end 7.0 ms with the forecast on any core, 4.2 ms with
it kept off the first.
"""

from __future__ import annotations

import os
from collections.abc import Callable


def background_cores() -> set[int] | None:
    """The cores a background process keeps to: all this process may use but the lowest
    numbered; None where there is only one (or the platform cannot say)."""
    try:
        cores = os.sched_getaffinity(0)
    except AttributeError:  # not Linux
        return None
    if len(cores) < 2:
        return None
    return set(cores) - {min(cores)}


def threads_of_this_process() -> list[int]:
    """The ids of this process's threads (Linux; [0], the calling thread, elsewhere)."""
    try:
        return [int(tid) for tid in os.listdir('/proc/self/task')]
    except OSError:
        return [0]


def set_for_every_thread(set_one: Callable[[int], object]) -> None:
    """``set_one(tid)`` for the calling thread first (0: the threads it starts inherit it;
    its OSError is raised), then for every thread this process has (a spawned child has
    one besides its main thread before its target runs), skipping one that ended since
    it was listed."""
    set_one(0)
    for tid in threads_of_this_process():
        try:
            set_one(tid)
        except OSError:
            pass


def keep_off_first_core() -> set[int] | None:
    """Restrict this process to :func:`background_cores`: every thread it has and those it
    starts from now on. Returns the cores, or None where nothing was changed."""
    cores = background_cores()
    if cores is None:
        return None
    try:
        set_for_every_thread(lambda tid: os.sched_setaffinity(tid, cores))
    except OSError:
        return None
    return cores
