"""The core never loops forever: a bad input or a mistake in the physics freezes the object in
Mode.STALLED with a reason, and the call returns.

The mutation tests copy the core, break the agreement between a mode's event function and
its selector with a one-line change (the kind of mistake that used to hang the suite), and
check in a subprocess that the run still ends, flagged STALLED. They run the kernels as plain
Python (``NUMBA_DISABLE_JIT=1``) so a mutant costs no compile.
"""

from __future__ import annotations

import os
import pathlib
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from rocking_monitor.core import Block, Harmonic, ModelOptions, simulate
from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.block import parameter_vector
from rocking_monitor.core.kernels.integrator import advance
from rocking_monitor.core.monitor import Monitor, MonitoredObject, MonitorSettings
from rocking_monitor.core.state import initial_state

ROOT = pathlib.Path(__file__).resolve().parents[2]
BLOCK = Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)


def _advance(st, P, exc, t_end):
    out = np.zeros((64, lay.SERIES_COLS))
    evlog = np.zeros((64, lay.EVENT_COLS))
    counters = np.zeros(3, dtype=np.int64)
    status = advance(st, P, exc, t_end, out, evlog, counters, 10 ** 9)
    return status, evlog[:counters[1]]


@pytest.mark.parametrize('where', ['excitation', 'state'])
def test_non_finite_input_stalls_with_its_reason(where):
    P = parameter_vector(BLOCK, ModelOptions())
    exc = Harmonic.paper(BLOCK, A_h=3.0, Omega=10.0).vector()
    st = initial_state(P, exc)
    if where == 'excitation':
        exc[1] = np.nan
    else:
        st[lay.S_OMEGA] = np.inf
    status, events = _advance(st, P, exc, 1.0)
    assert status == 0 and st[lay.S_T] == 1.0
    assert st[lay.S_MODE] == c.STALLED and int(st[lay.S_FLAGS]) & c.F_STALLED
    assert st[lay.S_STALL_REASON] == c.STALL_NON_FINITE
    assert events[-1, lay.EV_LOG_MODE_TO] == c.STALLED
    # a stalled object stays frozen: the next call returns at once without moving it
    theta = st[lay.S_THETA]
    assert _advance(st, P, exc, 2.0)[0] == 0 and st[lay.S_T] == 2.0 and st[lay.S_THETA] == theta


def test_adaptive_step_that_cannot_succeed_stalls():
    """An error tolerance below round-off: every trial is rejected; bounded, then STALLED."""
    P = parameter_vector(BLOCK, ModelOptions(method='dop853', rtol=1e-300, atol=1e-300))
    exc = Harmonic.paper(BLOCK, A_h=3.0, Omega=10.0).vector()
    st = initial_state(P, exc, theta0=0.3 * BLOCK.psi)
    _advance(st, P, exc, 1.0)
    assert st[lay.S_MODE] == c.STALLED
    assert st[lay.S_STALL_REASON] == c.STALL_STEP_UNDERFLOW


def test_monitor_restarts_a_stalled_object_at_the_next_sample_and_counts_it():
    mon = Monitor([MonitoredObject('crate', BLOCK)], MonitorSettings(gravity_included=False))
    mon.process(0.00, 0.0, 0.0, 0.0)
    mon.process(0.01, 0.0, 0.0, 0.0)
    mon.states[0, lay.S_MODE] = c.STALLED  # as the guard leaves it
    mon.states[0, lay.S_STALL_REASON] = c.STALL_SAME_INSTANT
    mon.process(0.02, 0.0, 0.0, 0.0)
    assert mon.states[0, lay.S_MODE] == c.REST
    assert mon.counters.stalls == 1 and mon._counts[lay.CNT_STALLS] == 1
    # the history is kept: the stall shows in the flags from then on
    assert mon.states[0, lay.S_STALL_REASON] == c.STALL_SAME_INSTANT


# One-line mistakes that make a selector (or a transition) admit the mode whose event has
# just fired.
MUTANTS = {
    'slip_onset_stays_stuck': (
        'kernels/apply.py', '            mode = c.ROCK_SLIDE\n            nu, fl = slip_onset',
        '            mode = c.ROCK\n            nu, fl = slip_onset',
        "Block(1.0, 4.0, mu_s=0.28, mu_k=0.252)", 'A_h=1.6, Omega=3.0', 6.0),
    'flat_selector_never_tips': (
        'kernels/transitions.py', '    tips = tip_margin <= 0.0\n', '    tips = False\n',
        "Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)", 'A_h=3.0, Omega=10.0', 2.0),
    'flat_selector_never_slides': (
        'kernels/transitions.py', '    slides = slide_margin <= 0.0\n', '    slides = False\n',
        "Block(1.0, 4.0, mu_s=0.2, mu_k=0.15)", 'A_h=1.5, Omega=5.0', 2.0),
}


@pytest.mark.timeout(240)
@pytest.mark.parametrize('name', list(MUTANTS))
def test_a_selector_that_disagrees_with_its_event_stalls_instead_of_hanging(name, tmp_path):
    path, old, new, block, excitation, t_end = MUTANTS[name]
    package = tmp_path / 'rocking_monitor'
    shutil.copytree(ROOT / 'rocking_monitor', package,
                    ignore=shutil.ignore_patterns('__pycache__'))
    target = package / 'core' / path
    text = target.read_text()
    assert text.count(old) == 1, f'mutation site not found in {path}'
    target.write_text(text.replace(old, new))
    script = textwrap.dedent(f"""
        from rocking_monitor.core import Block, Harmonic, ModelOptions, simulate
        b = {block}
        run = simulate(b, Harmonic.paper(b, {excitation}), {t_end}, ModelOptions(step_tau=0.04))
        print(run.final.mode.name, int(run.final.flags))
    """)
    env = dict(os.environ, NUMBA_DISABLE_JIT='1', PYTHONPATH=str(tmp_path))
    proc = subprocess.run([sys.executable, '-c', script], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=200)
    assert proc.returncode == 0, proc.stderr[-2000:]
    mode, flags = proc.stdout.split()
    assert mode == 'STALLED' and int(flags) & c.F_STALLED


def test_the_unmutated_cases_do_not_stall():
    for _, _, _, block, excitation, t_end in MUTANTS.values():
        b = eval(block)  # noqa: S307 - the literal above
        kwargs = eval(f'dict({excitation})')  # noqa: S307
        run = simulate(b, Harmonic.paper(b, **kwargs), t_end, ModelOptions(step_tau=0.04))
        assert not run.final.flags & c.Flag.STALLED
        assert run.events.t.size > 0


def test_buffers_are_reserved_for_what_happens_not_for_the_options():
    """A huge burst limit reserves nothing up front (it used to ask for 2e7 rows before the
    first impact), and a run whose buffers start tiny and grow gives the same bits."""
    import importlib
    sim = importlib.import_module('rocking_monitor.core.simulate')
    block = Block(1.0, 4.0)
    exc = Harmonic.paper(block, A_h=3.0, Omega=10.0, A_v=2.5)
    wide = simulate(block, exc, 5.0, ModelOptions(max_burst_impacts=10 ** 7))
    assert wide.events.t.size > 10
    default = simulate(block, exc, 5.0)
    old = sim.INITIAL_ROWS
    sim.INITIAL_ROWS = 16
    try:
        grown = simulate(block, exc, 5.0)
    finally:
        sim.INITIAL_ROWS = old
    assert np.array_equal(grown.t, default.t) and np.array_equal(grown.theta, default.theta)
    assert np.array_equal(grown.events.t, default.events.t)


@pytest.mark.parametrize('options,kwargs,names', [
    (dict(step_tau=1e-9), dict(record_every=1), 'record_every'),
    (dict(step_tau=1e-300), {}, 'step_tau'),
    (dict(max_burst_impacts=10 ** 12), {}, 'max_burst_impacts'),
])
def test_impossible_settings_are_refused_with_a_parameter_error(options, kwargs, names):
    block = Block(1.0, 4.0)
    with pytest.raises(ValueError, match=names):
        simulate(block, Harmonic.paper(block, A_h=3.0, Omega=10.0), 10.0,
                 ModelOptions(**options), **kwargs)


@pytest.mark.parametrize('method', ['rk4', 'dop853'])
@pytest.mark.parametrize('height', [1.2, 2.0])
def test_a_zeno_point_with_the_settle_rules_off_is_named_and_stopped_soon(height, method):
    """Free rocking with Housner's law is a Zeno sequence: the impacts accumulate at a
    finite time. With both settle rules off (the tiniest zeno_eps, no burst limit) the run
    stops there as ZENO within a few dozen impacts past the physical ones (it used to run
    ~8e5 impacts and read STEP_UNDERFLOW), where the geometric series of the intervals
    says the accumulation lies."""
    block = Block(1.0, height)
    run = simulate(block, Harmonic(0.0, 1.0), 10.0,
                   ModelOptions(method=method, zeno_eps=1e-300, max_burst_impacts=10 ** 9),
                   theta0=0.5 * block.psi, record_every=10 ** 6)
    assert run.final.mode == c.Mode.STALLED
    assert run.final.stall_reason == c.StallReason.ZENO
    assert run.final.impacts < 500
    impacts = run.events.t[run.events.kind == c.EVENT_IMPACT]
    gaps = np.diff(impacts)
    k = gaps.size // 2  # small amplitudes: the intervals shrink by the restitution r
    ratio = gaps[k] / gaps[k - 1]
    accumulation = impacts[k] + gaps[k] / (1.0 - ratio)
    assert run.events.mode_to[-1] == c.Mode.STALLED
    assert run.events.t[-1] == pytest.approx(accumulation, rel=1e-6)
    settled = simulate(block, Harmonic(0.0, 1.0), 10.0, theta0=0.5 * block.psi)
    assert settled.final.mode == c.Mode.REST  # with the default rules it settles instead


DEMO_OBJECTS = [MonitoredObject(f'b{i}', Block(width, 4.0, mu_s=0.35, mu_k=0.3))
                for i, width in enumerate((1.27, 1.28, 1.3))]


def _demo_deck(t):
    """The demo's deck at times ``t`` [s]: (f, w), (m, 3) each."""
    from rocking_monitor.cli.demo import deck_motion
    both = [deck_motion(x) for x in t]
    return np.array([b[0] for b in both]), np.array([b[1] for b in both])


def _run(mon, stamps, f, w):
    _, out = mon.process_batch(stamps, *f.T, *w[:, :2].T, w_z=w[:, 2])
    return out


def _demo_deck_from(origins, seconds=10.0, rate=200.0):
    """Monitors of three blocks on the demo's deck, stamped from each of ``origins`` [s]."""
    t = np.arange(int(seconds * rate)) / rate
    f, w = _demo_deck(t)
    out = []
    for origin in origins:
        mon = Monitor(DEMO_OBJECTS)
        _run(mon, origin + t, f, w)
        out.append(mon)
    return out


EPOCH = 1797927000.0  # [s] a stamp of 2026, as the node's input carries


def test_an_epoch_stamp_does_not_stop_ordinary_rocking_as_zeno():
    """The node's time is the input's stamp, 1.8e9 s since the epoch: a Zeno guard in units
    of the time's round-off (a million ulps are 0.4 s there) stopped ordinary rocking as
    ZENO 34 times in 30 s for these three blocks. No stall now, from either origin."""
    for mon in _demo_deck_from((0.0, EPOCH)):
        assert mon.counters.stalls == 0
        assert not np.any(mon.states[:, lay.S_STALL_REASON])
        assert mon.states[:, lay.S_IMPACTS].min() > 10  # they rock


def test_the_model_runs_on_the_time_since_the_first_sample():
    """At an epoch stamp (round-off 2.4e-7 s) the model counts from the first sample's whole
    second: the deck stamped from 1.8e9 s gives the model bits of the same deck stamped from
    0 with the same differences, and each status carries its sample's own stamp. (The
    epoch's rounding of the stamps is a 1e-7 s jitter of the input, and the first block's
    stick-slip rocking is that sensitive: docs/model.md, the monitor's clock.)"""
    t = np.arange(2000) / 200.0
    f, w = _demo_deck(t)
    stamps = EPOCH + t
    at_epoch, shifted = Monitor(DEMO_OBJECTS), Monitor(DEMO_OBJECTS)
    out = _run(at_epoch, stamps, f, w)
    _run(shifted, stamps - EPOCH, f, w)
    assert at_epoch.clock_origin == EPOCH and at_epoch.t == stamps[-1]
    np.testing.assert_array_equal(at_epoch.states, shifted.states)
    np.testing.assert_array_equal(at_epoch.last_rows, shifted.last_rows)
    np.testing.assert_array_equal(out[:, :, lay.STATUS_T],
                                  np.broadcast_to(stamps[:, None], out.shape[:2]))
    assert at_epoch.states[:, lay.S_IMPACTS].min() > 10  # they rock


def test_the_clock_moves_on_after_18_hours_and_the_motion_does_not_notice():
    """The model's time stays below 2^17 s however long the node runs: past
    CLOCK_REBASE_AFTER its origin moves on by whole seconds (exact subtractions). A run whose
    deck episode starts 65530 s after its first sample (a gap between: a restart from rest)
    moves its clock 6 s into the episode, keeps every status's stamp exact, and rocks as the
    same episode does from a fresh start, to round-off."""
    dt = 2.0 ** -8  # exact stamps at both magnitudes
    t = np.arange(12 * 256) * dt
    f, w = _demo_deck(t)
    start = 65530.0
    long_run, fresh = Monitor(DEMO_OBJECTS), Monitor(DEMO_OBJECTS)
    _run(long_run, np.array([0.0]), np.array([[0.0, 0.0, 9.80665]]), np.zeros((1, 3)))
    out = _run(long_run, start + t, f, w)
    _run(fresh, start + t, f, w)
    assert c.CLOCK_REBASE_AFTER == 65536.0
    assert long_run.clock_origin == 65535.0 and fresh.clock_origin == start
    assert long_run.counters.gaps == 1
    np.testing.assert_array_equal(out[:, :, lay.STATUS_T],
                                  np.broadcast_to((start + t)[:, None], out.shape[:2]))
    assert long_run.t == fresh.t == start + t[-1]
    np.testing.assert_array_equal(long_run.states[:, lay.S_T] + 65535.0,
                                  fresh.states[:, lay.S_T] + start)
    np.testing.assert_array_equal(long_run.states[:, lay.S_IMPACTS],
                                  fresh.states[:, lay.S_IMPACTS])
    assert fresh.states[:, lay.S_IMPACTS].min() > 10
    for slot in (lay.S_THETA, lay.S_OMEGA, lay.S_U):
        np.testing.assert_allclose(long_run.states[:, slot], fresh.states[:, slot],
                                   rtol=0, atol=1e-7)
