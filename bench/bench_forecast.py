"""Forecast benchmark: the cost of an update, what a coarser step does to the probabilities,
and the node's deck callback while a forecast runs.

1. Updates in-process on a marginal Gaussian sea (10 min window, the objects rocking at
   times): for 1 and 10 objects, 100-1000 members and 5-30 min horizons, the wall time of
   an update on ONE thread (what the node's forecast process gets on this 2-core machine:
   every core but one), its CPU time, and members per second per core (object-members per
   second for 10 objects); the target case (10 x 200 x 10 min) also on every core, and deck
   scale (100 x 200 x 10 min on one thread; its target: within the 60 s forecast_period).
2. The members' RK4 step: probabilities at step_tau 0.05 (the default) and 0.02 against the
   monitor's own step 0.004, on the same members: the largest difference over objects and
   events, beside the Wilson half-width.
3. The node from outside (bench_node's three processes, 10 objects at 200 Hz, 60 s): the
   input-to-output latency and the callback's p99 with the forecast off and on (a forecast
   of 10 x 200 x 10 min every 20 s of stamps once 20 s of input are in; the deck model's
   order at most 16, as 20 s of input allow), drops counted.

4. Calibration at length (``bench_forecast.py calibration [PAIRS]``, about 10 min at 60):
   pairs of history and continuation per sea state (marginal, severe; the benign sea's
   forecasts and events are all zero, tested), the forecast
   conditioned on the last seconds and not (the stationary law of the same fit), at a 2 min
   and a 30 s horizon: events expected and seen with z, Brier score, skill against the
   observed frequency, and the reliability diagram as a PNG.

Prints the tables; asserts nothing. ``bench_forecast.py quick`` runs part 1's target case
and part 3 only.
"""

import dataclasses
import os
import pathlib
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'bench'))

from rocking_monitor.analysis import calibration as cal  # noqa: E402
from rocking_monitor.analysis.seastate import deck_motion  # noqa: E402
from rocking_monitor.core import forecast  # noqa: E402
from rocking_monitor.core.block import Block  # noqa: E402
from rocking_monitor.core.kernels import ensemble  # noqa: E402
from rocking_monitor.core.monitor import Monitor, MonitoredObject  # noqa: E402


def objects(n: int) -> list[MonitoredObject]:
    """The calibration's three objects, then variations of them (widths, frictions)."""
    base = cal.standard_objects()
    out = list(base[:n])
    for i in range(len(out), n):
        b = base[i % 3]
        out.append(dataclasses.replace(b, name=f'{b.name}_{i}', block=Block(
            b.block.width * (1.0 + 0.04 * i), b.block.height, mu_s=b.block.mu_s,
            mu_k=b.block.mu_k)))
    return out


def job(n: int, members: int, horizon: float, step_tau: float = 0.05):
    settings = forecast.ForecastSettings(members=members, horizon=horizon, period=1e4,
                                         step_tau=step_tau)
    deck = deck_motion(dataclasses.replace(cal.standard_sea(2.2), seed=11), 600.0, 20.0)
    monitor = Monitor(objects(n))
    fc = forecast.Forecaster(monitor, settings)
    f = deck.f
    monitor.process_batch(deck.t, f[:, 0], f[:, 1], f[:, 2], store=False)
    fc.add(deck.t, f[:, 0], f[:, 1], f[:, 2])
    assert fc.due(float(deck.t[-1]))
    return fc.job()


def timed(j) -> tuple[float, float, forecast.ForecastResult]:
    wall, cpu = time.perf_counter(), time.process_time()
    result = forecast.compute_forecast(j)
    return time.perf_counter() - wall, time.process_time() - cpu, result


def part1(cases) -> None:
    import numba
    print('1. one update, in-process, marginal sea (Hs 2.2 m), members from the objects\' '
          'current state')
    print(f'{"objects":>7} {"members":>7} {"horizon":>8} {"threads":>7} {"wall s":>7} '
          f'{"CPU s":>7} {"obj-members/s/core":>18} {"model x real time":>17} '
          f'{"P(overturn) max":>15}')
    forecast.compute_forecast(job(1, 2, 5.0))  # compile / load the kernels
    for n, members, horizon, threads in cases:
        j = job(n, members, horizon)
        before = numba.get_num_threads()
        numba.set_num_threads(threads)
        try:
            wall, cpu, result = timed(j)
        finally:
            numba.set_num_threads(before)
        rate = n * members / max(cpu, 1e-9)
        print(f'{n:7d} {members:7d} {horizon / 60:6.0f} m {threads:7d} {wall:7.2f} {cpu:7.2f} '
              f'{rate:18.1f} {rate * horizon:17.0f} '
              f'{max(o.p_overturn for o in result.objects):15.3f}', flush=True)


def identical_outcomes(n: int = 100, futures: int = 3, horizon: float = 600.0) -> None:
    """The members' outcomes against the monitor's own step on the same samples (as
    tests/core/test_forecast_members.py does): ``n`` objects, ``futures`` deck futures of
    ``horizon`` [s] at 20 Hz, each run by the members' kernel from the monitor's state and by
    a twin monitor on the members' model step; the states compared bit for bit."""
    import copy

    from rocking_monitor.core import layout as lay
    from rocking_monitor.core.monitor import MonitorSettings
    compared = [lay.S_T, lay.S_THETA, lay.S_OMEGA, lay.S_U, lay.S_V, lay.S_MODE, lay.S_SIGMA,
                lay.S_NU, lay.S_IMPACTS, lay.S_FLAGS]
    g = 9.80665
    sea = dataclasses.replace(cal.standard_sea(2.2), seed=11)
    past = deck_motion(sea, 600.0, 20.0)
    mon = Monitor(objects(n), MonitorSettings(gravity_included=False))
    mon.process_batch(past.t, past.f[:, 0], past.f[:, 1], past.f[:, 2] - g, store=False)
    params = forecast.forecast_params(mon.params, 0.05)
    total = outcome_same = bit_same = overturned = 0
    worst = 0.0  # [rad or m] the largest difference of theta or u where not bit for bit
    for k in range(futures):
        future = deck_motion(dataclasses.replace(sea, seed=100 + k), horizon, 20.0,
                             t0=float(past.t[-1]) + 0.05)
        twin = copy.deepcopy(mon)
        twin.params = params.copy()
        a_z = future.f[:, 2] - g
        twin.process_batch(future.t, future.f[:, 0], future.f[:, 1], a_z, store=False)
        channels = np.column_stack([future.f[:, 0], future.f[:, 1], a_z, future.omega])
        t0 = float(mon.t) - mon.clock_origin
        t_first = float(future.t[0]) - mon.clock_origin
        clock = (t0, t_first, 0.05, t_first + float(future.t[-1] - future.t[0]) - t0)
        for i in range(n):
            st = mon.states[i].copy()
            res = np.zeros(lay.RES_COLS)
            ensemble.run_future(st[None], params[i][None], mon.object_rows[i][None],
                                mon.last_rows[i][None].copy(), mon.deck_row.copy(),
                                mon.settings_row, channels, clock, res, np.empty(0), 0)
            fell = twin.states[i, lay.S_MODE] == 4
            total += 1
            overturned += int(fell)
            outcome_same += int(res[lay.RES_OVERTURNED] == float(fell) and
                                st[lay.S_MODE] == twin.states[i, lay.S_MODE])
            # an overturned member stops at its overturn; the monitor's clock goes on
            cols = compared[1:] if fell else compared
            if np.array_equal(st[cols], twin.states[i, cols]):
                bit_same += 1
            else:
                worst = max(worst, float(np.max(np.abs(
                    st[[lay.S_THETA, lay.S_U]] - twin.states[i, [lay.S_THETA, lay.S_U]]))))
    print(f'   the members\' kernel against the monitor\'s step on the same samples ({n} '
          f'objects x {futures} futures of {horizon / 60:g} min): outcome (overturned, '
          f'final mode) the same in {outcome_same} of {total} ({overturned} overturned); '
          f'state bit for bit in {bit_same}, the others within {worst:.1e} in theta and u',
          flush=True)


def part2() -> None:
    print('\n2. the members\' step (10 objects x 200 members x 10 min, one thread)')
    import numba
    numba.set_num_threads(1)
    ref = None
    print(f'{"step_tau":>8} {"wall s":>7} {"max |dP|":>9} {"where":>24} {"Wilson half":>11} '
          f'{"max |d theta95|":>15} {"members differing":>17}')
    for step in (0.004, 0.02, 0.05):
        wall, _, result = timed(job(10, 200, 600.0, step))
        p = np.array([(o.p_overturn, o.p_clearance, o.p_warning) for o in result.objects])
        theta = np.array([o.theta_norm_max_p95 for o in result.objects])
        if ref is None:
            ref, ref_theta, ref_out = p, theta, result.outcomes
            print(f'{step:8.3f} {wall:7.2f} {"(reference)":>9}')
            continue
        # the integration does differ (the peaks), the members' outcomes do not
        events = [ensemble.RES_OVERTURNED, ensemble.RES_CLEARANCE, ensemble.RES_WARNING]
        differing = int(np.count_nonzero(np.any(
            (result.outcomes[:, :, events] > 0.5) != (ref_out[:, :, events] > 0.5), axis=2)))
        d = np.abs(p - ref)
        i, e = np.unravel_index(np.argmax(d), d.shape)
        half = 1.96 * np.sqrt(max(ref[i, e] * (1 - ref[i, e]), 1e-12) / 200)
        where = f'{result.objects[i].name} {("overturn", "clearance", "warning")[e]}'
        print(f'{step:8.3f} {wall:7.2f} {d.max():9.3f} {where:>24} {half:11.3f} '
              f'{np.abs(theta - ref_theta).max():15.2e} {differing:>11d} of '
              f'{result.outcomes.shape[0] * result.outcomes.shape[1]}', flush=True)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)


def part3(seconds: float = 60.0, cases=('off', 'on')) -> None:
    import bench_node
    print(f'\n3. the node from outside: 10 objects at 200 Hz for {seconds:g} s '
          '(latency input publish -> ~/state_array arrival; "cb": the deck callback)')
    print(f'{"forecast":>8} {"sent":>6} {"got":>6} {"drop":>5} {"p50 ms":>7} {"p99 ms":>7} '
          f'{"max ms":>7} {"cb p99":>6} {"cb max":>6} {"node CPU %":>10} {"diag":>5}')
    on = {'forecast_window': 20.0, 'forecast_min_window': 20.0, 'forecast_period': 20.0,
          'forecast_horizon': 600.0, 'forecast_members': 200, 'forecast_max_order': 16}
    with tempfile.TemporaryDirectory() as tmp:
        for label, extra in (('off', {'forecast_enabled': False}), ('on', on)):
            if label not in cases:
                continue
            r = bench_node.measure(pathlib.Path(tmp), 10, 200, False, extra, seconds)
            p50, p99, mx = r['lat']
            print(f'{label:>8} {r["sent"]:6d} {r["arrived"]:6d} {r["sent"] - r["arrived"]:5d} '
                  f'{p50:7.2f} {p99:7.2f} {mx:7.2f} {r["node_p99"]:6.2f} {r["node_max"]:6.2f} '
                  f'{r["cpu"]:10.1f} {("OK", "WARN", "ERROR", "STALE")[r["node_level"]]:>5}',
                  flush=True)
            if r['node_level']:
                print(f'         worst /diagnostics: {r["node_message"]}')
    print('("node CPU %" counts the node process only; the forecast runs in its own, niced)')


def part4(pairs: int = 60, out: str = 'bench_forecast_reliability.png') -> None:
    from rocking_monitor.analysis.forecast_plots import reliability_diagram
    print(f'\n4. calibration: {pairs} independent pairs per sea, 10 min history, '
          '100 members; the three standard objects; skill against the observed frequency')
    print(f'{"sea":>9} {"horizon":>7} {"conditioned":>11} {"event":>10} {"n":>4} '
          f'{"expected":>8} {"seen":>5} {"z":>6} {"Brier":>7} {"skill":>6}')
    diagrams = {}
    for name, hs in cal.STANDARD_SEAS.items():
        if name == 'benign':
            continue
        for horizon in (120.0, 30.0):
            for conditioned in (True, False):
                settings = cal.standard_settings(horizon=horizon, conditioned=conditioned)
                run = cal.run_calibration(name, cal.standard_sea(hs), cal.standard_objects(),
                                          settings, settings.window, pairs, first_seed=5000)
                for event in cal.EVENTS:
                    p, o = run.pooled(event)
                    print(f'{name:>9} {horizon:5.0f} s {str(conditioned):>11} {event:>10} '
                          f'{p.size:4d} {p.sum():8.1f} {int(o.sum()):5d} '
                          f'{cal.expected_events_z(p, o):6.2f} {cal.brier(p, o):7.4f} '
                          f'{cal.brier_skill(p, o):6.3f}', flush=True)
                    if conditioned and horizon == 120.0:
                        diagrams[f'{name}: {event}'] = cal.reliability(p, o)
    path = reliability_diagram(diagrams, out, title=f'reliability, {pairs} pairs per sea, '
                               '2 min horizon')
    print(f'wrote {path}')


def main() -> None:
    if sys.argv[1:2] == ['calibration']:
        part4(int(sys.argv[2]) if len(sys.argv) > 2 else 60)
        return
    if sys.argv[1:2] == ['node']:  # node [off|on]: part 3 alone
        part3(cases=tuple(sys.argv[2:]) or ('off', 'on'))
        return
    quick = sys.argv[1:] == ['quick']
    # the node's default case, on one thread and on every core; then deck scale (issue 28:
    # 100 objects within one forecast_period of 60 s on one thread). The members' outcomes
    # are the monitor's own step on the same samples: tests/core/test_forecast_members.py
    # (the members against a twin monitor), tests/core/test_rest_fast_path.py (the counted
    # rest interval against the full step loop, bit for bit)
    target = [(10, 200, 600.0, 1), (10, 200, 600.0, os.cpu_count() or 1), (100, 200, 600.0, 1)]
    if quick:
        part1(target)
        identical_outcomes()
    else:
        part1([(1, m, h, 1) for m in (100, 200, 1000) for h in (300.0, 600.0, 1800.0)]
              + [(10, 100, 300.0, 1), *target, (10, 200, 1800.0, 1), (10, 1000, 600.0, 1)])
        identical_outcomes()
        part2()
    part3()


if __name__ == '__main__':
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    main()
