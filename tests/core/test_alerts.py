"""Alert annunciation (core.output_rules, kernels.alarm): a deadband and on/off delays that
tame a flapping level, never delaying CRITICAL or OVERTURNED; and the stagger of per-object
states. Checked on synthetic level sequences with known answers and on the model's own
flapping case."""

import pathlib

import numpy as np
import pytest

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.monitor import Monitor, Risk
from rocking_monitor.core.output_rules import AlertSettings, OutputRules
from rocking_monitor.io import params as table

ROOT = pathlib.Path(__file__).resolve().parents[2]
G = 9.80665
RATE = 100.0


def _objects():
    _, objects, settings = table.monitor_config(
        table.flatten(table.load_yaml(ROOT / 'config' / 'deck_equipment.yaml')))
    return objects, settings


def _rows(raw, eta=None, mode=None):
    """One object's output rows at 100 Hz with instantaneous levels ``raw`` and measures
    consistent with them (energy ratio below every threshold unless given)."""
    m = len(raw)
    rows = np.zeros((m, 1, lay.STATUS_COLS))
    rows[:, 0, lay.STATUS_T] = np.arange(m) / RATE
    rows[:, 0, lay.STATUS_RISK] = raw
    rows[:, 0, lay.STATUS_MODE] = np.where(np.asarray(raw) == Risk.REST, c.REST, c.ROCK) \
        if mode is None else mode
    rows[:, 0, lay.STATUS_ETA] = 0.1 if eta is None else eta
    return rows


def _levels(raw, settings, **kw):
    objects, _ = _objects()
    rules = OutputRules(objects[:1], 1, settings)
    out = rules.take(_rows(raw, **kw))
    return out.levels[:, 0].astype(int), out.changes


def test_a_fall_waits_the_off_delay_exactly():
    raw = [Risk.WARNING] * 100 + [Risk.ROCKING] * 400  # below from t = 1.00 s
    levels, changes = _levels(raw, AlertSettings(deadband=0.0, off_delay=2.0))
    assert levels[:300].tolist() == [Risk.WARNING] * 300       # held for 2.00 s
    assert levels[300:].tolist() == [Risk.ROCKING] * 200       # falls at t = 3.00 s
    assert [(ch.sample, ch.level, ch.previous) for ch in changes] == [
        (0, Risk.WARNING, 0), (300, Risk.ROCKING, Risk.WARNING)]


def test_a_clock_stepped_back_restarts_the_off_delay_from_there():
    """Times that go back (the monitor follows a deck clock that stepped back) start the
    hold again: kept, a fall begun at a later time would wait until the clock came back."""
    objects, _ = _objects()
    rules = OutputRules(objects[:1], 1, AlertSettings(deadband=0.0, off_delay=2.0))
    rows = _rows([Risk.WARNING] * 100 + [Risk.ROCKING] * 100)
    rows[:, 0, lay.STATUS_T] += 1000.0  # a fall begun at 1001 s ...
    first = rules.take(rows)
    assert first.levels[-1, 0] == Risk.WARNING
    back = _rows([Risk.ROCKING] * 300)  # ... then the clock at 0 s
    levels = rules.take(back).levels[:, 0]
    assert (levels[:200] == Risk.WARNING).all() and (levels[200:] == Risk.ROCKING).all()


def test_a_return_above_restarts_the_off_delay():
    raw = ([Risk.WARNING] * 10 + [Risk.ROCKING] * 150) * 3 + [Risk.ROCKING] * 300
    levels, _ = _levels(raw, AlertSettings(deadband=0.0, off_delay=2.0))
    assert (levels[:480] == Risk.WARNING).all()  # never 2 s below before the last return
    assert levels[-1] == Risk.ROCKING


def test_critical_and_overturned_are_never_delayed_a_warning_is_by_the_on_delay():
    raw = [Risk.ROCKING] * 10 + [Risk.WARNING] * 200 + [Risk.CRITICAL] * 5 + \
        [Risk.OVERTURNED] * 5
    levels, _ = _levels(raw, AlertSettings(deadband=0.0, on_delay=1.0, off_delay=0.0))
    assert levels[:110].tolist() == [Risk.ROCKING] * 110    # WARNING since t = 0.10 s ...
    assert levels[110:210].tolist() == [Risk.WARNING] * 100  # ... annunciated at t = 1.10 s
    assert levels[210:215].tolist() == [Risk.CRITICAL] * 5   # at once
    assert levels[215:].tolist() == [Risk.OVERTURNED] * 5
    # a WARNING shorter than the on-delay is never annunciated
    short, _ = _levels([Risk.ROCKING] * 10 + [Risk.WARNING] * 50 + [Risk.ROCKING] * 100,
                       AlertSettings(deadband=0.0, on_delay=1.0, off_delay=0.0))
    assert (short == Risk.ROCKING).all()


@pytest.mark.parametrize('eta,clears', [(0.47, False), (0.44, True)])
def test_the_deadband_keeps_a_level_until_the_measure_is_clearly_below(eta, clears):
    """Warning at energy ratio 0.5; a 10 % deadband clears it only below 0.45."""
    raw = [Risk.WARNING] * 10 + [Risk.ROCKING] * 100
    etas = [0.55] * 10 + [eta] * 100
    levels, _ = _levels(raw, AlertSettings(deadband=0.1, off_delay=0.0), eta=etas)
    assert levels[-1] == (Risk.ROCKING if clears else Risk.WARNING)


def test_without_deadband_and_delays_the_alerts_are_the_instantaneous_levels():
    raw = [0, 1, 3, 1, 3, 4, 3, 1, 0]
    levels, changes = _levels(raw, AlertSettings(0.0, 0.0, 0.0))
    assert levels.tolist() == raw and len(changes) == len(raw)


def test_settings_out_of_range_are_refused_by_name():
    with pytest.raises(ValueError, match='alert_deadband'):
        AlertSettings(deadband=1.0)
    with pytest.raises(ValueError, match='alert_off_delay'):
        AlertSettings(off_delay=-1.0)


def _flapping_run():
    """The issue's case: the shipped objects on the test deck (the paper's case with sliding,
    100 Hz, 10 s). Their instantaneous level changes at every half cycle."""
    from rocking_monitor.core import Block, Harmonic
    objects, settings = _objects()
    t = 1000.0 + np.arange(1000) / RATE
    a_h, a_v = Harmonic.paper(Block(1.0, 4.0), A_h=3.0, Omega=10.0, A_v=2.5)(t - 1000.0)
    _, out = Monitor(objects, settings).process_batch(t, a_h, 0.0 * a_h, G + a_v)
    return objects, out


def test_the_flapping_case_gives_a_few_alerts_and_no_rise_is_late():
    objects, out = _flapping_run()
    raw = out[:, :, lay.STATUS_RISK].astype(int)
    flips = (np.diff(raw, axis=0) != 0).sum(axis=0)
    assert (flips >= 40).all(), flips  # the case flaps: tens of changes in 10 s
    plain = OutputRules(objects, 1, AlertSettings(0.0, 0.0, 0.0)).take(out)
    assert len(plain.changes) == int(flips.sum()) + len(objects)
    rules = OutputRules(objects, 1, AlertSettings())  # the defaults
    taken = rules.take(out)
    per_object = np.bincount([ch.index for ch in taken.changes], minlength=len(objects))
    assert (per_object <= 4).all(), per_object  # first level plus at most three changes
    # with no on-delay the annunciated level is never below the instantaneous one, so a
    # rise is annunciated at the very sample it happens
    assert (taken.levels >= raw).all()
    assert taken.levels.max() >= Risk.WARNING  # and the case does reach WARNING


def test_states_are_staggered_over_the_objects():
    objects, _ = _objects()
    rows = np.zeros((12, len(objects), lay.STATUS_COLS))
    rows[:, :, lay.STATUS_T] = np.arange(12)[:, None] / RATE
    publish = OutputRules(objects, 3, AlertSettings()).take(rows).publish
    # object i at the n-th sample (from 1) when (n + i) % 3 == 0: each every third sample
    assert publish[:, 0].tolist() == [n % 3 == 0 for n in range(1, 13)]
    assert publish[:, 1].tolist() == [(n + 1) % 3 == 0 for n in range(1, 13)]
    assert (publish.sum(axis=0) == 4).all()
