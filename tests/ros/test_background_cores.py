"""The node's background processes (the recording's writer, the forecast) keep off the first
core, every thread of them, and the forecast at SCHED_IDLE (io/background.py)."""

import os
import pathlib
import time

import pytest

from rocking_monitor.io import background
from rocking_monitor.io.record_process import ProcessRecorder
from rocking_monitor.ros.forecast_worker import ForecastWorker

pytestmark = pytest.mark.timeout(120)
linux_only = pytest.mark.skipif(not hasattr(os, 'sched_getaffinity'), reason='Linux only')


def test_the_cores_left_to_the_background(monkeypatch):
    monkeypatch.setattr(os, 'sched_getaffinity', lambda pid: {2, 3, 5, 7})
    assert background.background_cores() == {3, 5, 7}  # the lowest numbered one is kept free
    monkeypatch.setattr(os, 'sched_getaffinity', lambda pid: {4})
    assert background.background_cores() is None  # one core: nothing to keep free
    assert background.keep_off_first_core() is None


def _threads_cores(pid: int) -> list[set[int]]:
    tasks = pathlib.Path(f'/proc/{pid}/task')
    return [os.sched_getaffinity(int(t.name)) for t in tasks.iterdir()]


def _wait_for(done, timeout: float = 60.0) -> bool:
    end = time.monotonic() + timeout
    while not done() and time.monotonic() < end:
        time.sleep(0.05)
    return done()


@linux_only
def test_the_forecast_process_keeps_off_the_first_core_at_idle_priority():
    expected = background.background_cores() or os.sched_getaffinity(0)
    worker = ForecastWorker()
    worker.start()
    try:
        pid = worker._proc.pid
        assert _wait_for(lambda: os.sched_getaffinity(pid) == expected), \
            (os.sched_getaffinity(pid), expected)
        def tids():
            return [int(t.name) for t in pathlib.Path(f'/proc/{pid}/task').iterdir()]

        assert _wait_for(lambda: all(os.sched_getscheduler(t) == os.SCHED_IDLE
                                     for t in tids()))
        # the threads started later (numba's, at the warm-up) keep to the same cores
        time.sleep(1.0)
        assert all(cores == expected for cores in _threads_cores(pid))
        assert all(os.sched_getscheduler(t) == os.SCHED_IDLE for t in tids())
        assert worker.threads == max(1, len(os.sched_getaffinity(0)) - 1)
    finally:
        worker.close()


@linux_only
def test_the_recording_writer_keeps_off_the_first_core(tmp_path):
    expected = background.background_cores() or os.sched_getaffinity(0)
    rec = ProcessRecorder(tmp_path / 'rec')
    try:
        assert rec.ok, rec.error
        assert all(cores == expected for cores in _threads_cores(rec._proc.pid))
    finally:
        rec.close()
