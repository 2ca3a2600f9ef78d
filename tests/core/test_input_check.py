"""The input check judged again while the input runs: an IMU that turns to g units or upside
down after the first window is named, and named no more when it is right again; a heaving
deck's vertical acceleration is no false alarm in the later windows."""

import math

import numpy as np

from rocking_monitor.core.input_check import InputCheck

G = 9.80665


def _feed(check, t, f):
    return [check.add(ti, *fi) for ti, fi in zip(t, f)]


def test_a_later_fault_is_named_and_cleared_when_right_again():
    rate, check = 50.0, InputCheck(repeat=20.0)
    t = np.arange(0.0, 110.0, 1.0 / rate)
    f = np.column_stack([0.5 * np.sin(t), np.zeros_like(t), np.full_like(t, G)])
    late = (t >= 5.0) & (t < 60.0)
    f[late] /= G  # the driver restarts in g units
    seen = _feed(check, t, f)
    assert seen[int(2.5 * rate)] == ''           # the first window (0-2 s): fine
    assert seen[int(23.0 * rate)]                 # 2-22 s, partly in g: a problem
    assert 'g units' in seen[int(43.0 * rate)]    # 22-42 s: named
    assert seen[-1] == ''                         # 82-102 s: right again
    # once only (no repeat): the first window's verdict stays
    once = InputCheck()
    assert _feed(once, t, f)[-1] == '' and once.problem == ''


def test_a_heaving_deck_is_no_false_alarm_in_the_later_windows():
    """A 0.3 g heave of 8 s period (severe for a vessel's deck), with roll: over 10 min of
    20 s windows the check stays quiet; in windows of 2 s it would not be far from its
    30 % margin (up to 12 % of g off)."""
    rate, check = 20.0, InputCheck(repeat=20.0)
    t = np.arange(0.0, 600.0, 1.0 / rate)
    heave = 0.3 * G * np.sin(2 * math.pi * t / 8.0 + 0.4)
    f = np.column_stack([2.0 * np.sin(2 * math.pi * t / 11.0), np.zeros_like(t), G + heave])
    assert set(_feed(check, t, f)[int(3 * rate):]) == {''}
