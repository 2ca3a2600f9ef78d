"""``rocking-monitor forecast BAG`` and ``rocking-monitor analyze operability``: the
overturning forecast offline, from a bag or over a grid of sea states."""

from __future__ import annotations

import argparse
import csv
import math
import pathlib
import time
from typing import TYPE_CHECKING

import numpy as np

from rocking_monitor.cli.common import fail, overwrite_problem, value_range
from rocking_monitor.cli.progress import Progress

if TYPE_CHECKING:
    from rocking_monitor.core.forecast import ForecastSettings


def _flat_params(params_file: str | None, bag: pathlib.Path | None) -> dict:
    """Node parameters: the file's, else the bag's recorded ones, else the built-in
    example objects."""
    from rocking_monitor.io import params as table
    from rocking_monitor.io.replay import recorded_config
    if params_file:
        from rocking_monitor.ros.params_file import load_node_config
        return load_node_config(params_file)[0]
    if bag is not None:
        flat = recorded_config(bag)
        if flat is not None:
            return flat
    nested = {'objects': list(table.EXAMPLE_OBJECTS)}
    nested.update({name: values for name, (_, values) in table.EXAMPLE_OBJECTS.items()})
    return table.flatten(nested)


def actual_outcomes(result, horizon: float) -> np.ndarray:
    """What happened within each forecast's horizon in the replayed bag: (k, n, 3) 0/1 for
    overturn, clearance and WARNING; NaN where the bag ends, or its stamps step back, before
    the horizon."""
    from rocking_monitor.analysis.calibration import outcomes
    t = result.deck.t[result.accepted]
    clearance = np.array([o.clearance for o in result.objects])
    out = np.full((len(result.forecasts), len(result.objects), 3), math.nan)
    for j, (sample, fr) in enumerate(result.forecasts):
        ahead = t[sample:]
        # up to where the stamps step back (the monitor went on from there, restarted)
        back = np.flatnonzero(np.diff(ahead) <= 0.0)
        ahead = ahead[:back[0] + 1] if back.size else ahead
        if ahead[-1] < fr.t0 + horizon:
            continue
        stop = sample + int(np.searchsorted(ahead, fr.t0 + horizon, side='right'))
        out[j] = outcomes(result.rows[sample:stop], clearance)
    return out


OUTPUT_FILES = ('forecast.csv', 'forecast.npz', 'forecast.png')  # in --out
# the command's options and the parameters they set (an error names both)
OPTION_PARAMS = (('--horizon', 'forecast_horizon'), ('--members', 'forecast_members'),
                 ('--every', 'forecast_period'), ('--window', 'forecast_window'))


def forecast_command(args: argparse.Namespace, rest: list[str]) -> int:
    from rocking_monitor.analysis.forecast_plots import forecast_history
    from rocking_monitor.core.forecast import alertable, no_alert_reason
    from rocking_monitor.core.monitor import overturned
    from rocking_monitor.io import params as table
    from rocking_monitor.io.bag_files import BagError
    from rocking_monitor.io.replay import run_replay, stamp_text
    problem = overwrite_problem({'bag': args.bag}, [
        ('--out', pathlib.Path(args.out) / name) for name in OUTPUT_FILES])
    if problem:
        return fail('forecast', problem)
    try:
        # the file's own errors name its parameters, not the options that override them
        flat = dict(_flat_params(args.params_file, args.bag))
    except BagError as err:
        return fail('forecast', str(err))
    except table.ConfigError as err:
        where = f'{args.params_file}: ' if args.params_file else 'the bag\'s parameters: '
        return fail('forecast', where + str(err))
    try:
        flat['forecast_enabled'] = True
        for option, name in OPTION_PARAMS:
            value = getattr(args, option[2:])
            if value is not None:
                flat[name] = value
        given = flat.get('forecast_min_window', 120.0)
        if args.window is not None and isinstance(given, (int, float)):
            # a shorter window than the file's min_window is what the user asked for (a
            # value that is no number is left for the parameters' check to name)
            flat['forecast_min_window'] = min(float(given), args.window)
        progress = Progress('forecast', enabled=None if not args.quiet else False)
        start = time.perf_counter()
        result = run_replay(args.bag, flat, args.topic, on_progress=progress,
                            check_crc=not args.ignore_crc,
                            forecast_at=None if args.at is None else [args.at])
        progress.done()
    except BagError as err:
        return fail('forecast', str(err))
    except table.ConfigError as err:
        return fail('forecast', _with_options(str(err), args))
    wall = time.perf_counter() - start
    for line in input_lines(result):
        print(line)
    fs, _ = table.forecast_settings(result.node_cfg)
    if not result.forecasts:
        return fail('forecast', no_forecast_message(result, fs, args.at))
    for line in skipped_lines(result, fs):
        print(line)
    horizon = result.forecasts[0][1].horizon
    names = [o.name for o in result.objects]
    t = np.array([fr.t0 for _, fr in result.forecasts])
    p = np.array([[(o.p_overturn, o.p_clearance, o.p_warning) for o in fr.objects]
                  for _, fr in result.forecasts])
    low = np.array([[(o.p_overturn_interval[0], o.p_clearance_interval[0],
                      o.p_warning_interval[0]) for o in fr.objects]
                    for _, fr in result.forecasts])
    high = np.array([[(o.p_overturn_interval[1], o.p_clearance_interval[1],
                       o.p_warning_interval[1]) for o in fr.objects]
                     for _, fr in result.forecasts])
    sea = np.array([[(o.p_overturn_sea_interval, o.p_clearance_sea_interval,
                      o.p_warning_sea_interval) for o in fr.objects]
                    for _, fr in result.forecasts])  # (forecasts, objects, events, 2)
    actual = actual_outcomes(result, horizon)
    validity = np.array([fr.validity for _, fr in result.forecasts])
    alerts_ok = np.array([[alertable(fr, o) for o in fr.objects] for _, fr in result.forecasts])
    at_clearance = np.array([[o.already_at_clearance for o in fr.objects]
                             for _, fr in result.forecasts])
    bin_width = np.array([fr.bin_width for _, fr in result.forecasts])  # [s]
    rows = result.rows
    tt = result.deck.t[result.accepted]
    over_at = []
    for i in range(len(names)):
        hit = np.flatnonzero(overturned(rows[:, i]))
        over_at.append(float(tt[hit[0]]) if hit.size else math.nan)
    t_start = float(result.deck.t[0])
    # the objects' modes where each forecast starts: an overturned one is said so, not
    # given as "P(overturn) 1.000"
    already = np.array([[overturned(rows[sample, i]) for i in range(len(names))]
                        for sample, _ in result.forecasts])
    out = pathlib.Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        np.savez(out / 'forecast.npz', t=t - t_start, stamp=t, names=np.array(names), p=p,
                 low=low, high=high, sea_low=sea[..., 0], sea_high=sea[..., 1],
                 overturned_at_start=already, at_clearance_at_start=at_clearance,
                 alertable=alerts_ok,
                 actual=actual, validity=validity, bin_width=bin_width, horizon=horizon,
                 members=result.forecasts[0][1].members,
                 fan=_fans([fr.fan for _, fr in result.forecasts]),
                 fan_dt=np.array([fr.fan_dt for _, fr in result.forecasts]),
                 events=np.array(['overturn', 'clearance', 'warning']))
        with open(out / 'forecast.csv', 'w', newline='') as f:
            # the csv module quotes what needs it: a validity reason holds commas
            rows_out = csv.writer(f)
            rows_out.writerow(
                ['t_s', 'stamp_s', 'object', 'p_overturn', 'p_overturn_low', 'p_overturn_high',
                 'p_clearance', 'p_clearance_low', 'p_clearance_high', 'p_warning',
                 'p_warning_low', 'p_warning_high', 'p_overturn_sea_low',
                 'p_overturn_sea_high', 'p_clearance_sea_low', 'p_clearance_sea_high',
                 'p_warning_sea_low', 'p_warning_sea_high', 'valid', 'validity_reason',
                 'bin_width_s', 'overturned_at_start', 'overturned_within', 'clearance_within',
                 'warning_within', 'alertable', 'at_clearance_at_start'])
            for j, (_, fr) in enumerate(result.forecasts):
                for i, name in enumerate(names):
                    vals = [f'{v:.6g}' for e in range(3) for v in (p[j, i, e], low[j, i, e],
                                                                  high[j, i, e])]
                    vals += [f'{v:.6g}' for v in sea[j, i].ravel()]
                    seen = ['' if math.isnan(a) else str(int(a)) for a in actual[j, i]]
                    rows_out.writerow([f'{fr.t0 - t_start:.6f}', stamp_text(*fr.stamp),
                                       name, *vals,
                                       int(fr.valid), fr.reason, f'{fr.bin_width:g}',
                                       int(already[j, i]), *seen, int(alerts_ok[j, i]),
                                       int(at_clearance[j, i])])
        png = forecast_history(t - t_start, p, low, high, actual, names, horizon,
                               out / 'forecast.png', [x - t_start for x in over_at],
                               title=plot_title(args.bag.name, args.at,
                                                flat.get('forecast_period', 60.0), horizon),
                               flagged=~alerts_ok)
    except OSError as err:
        return fail('forecast', f'cannot write the output: {err}')
    print(f'{len(result.forecasts)} forecast(s) of {len(names)} object(s) over '
          f'{result.deck.t[-1] - t_start:.1f} s of deck input in {wall:.1f} s '
          '(times in s into the bag)')
    shown = range(len(result.forecasts))[-3:] if args.at is None else range(
        len(result.forecasts))
    for j in shown:
        fr = result.forecasts[j][1]
        for i, o in enumerate(fr.objects):
            lo, hi = o.p_overturn_interval
            head = f'  t {fr.t0 - t_start:.2f} s  {o.name:>12}: '
            if already[j, i]:
                print(head + 'already overturned at the forecast start')
                continue
            s_lo, s_hi = o.p_overturn_sea_interval
            clearance = ('reached before the start' if o.already_at_clearance
                         else f'{o.p_clearance:.3f}')
            why = no_alert_reason(fr, o)
            print(head + f'P(overturn within {horizon:g} s) '
                  f'{o.p_overturn:.3f} [{lo:.3f}, {hi:.3f}; with the sea level {s_lo:.3f}, '
                  f'{s_hi:.3f}]  P(clearance) {clearance}  P(WARNING) {o.p_warning:.3f}'
                  + ('' if not why else f'  ({"not valid, " if not fr.valid else ""}'
                     f'no alert: {why})'))
    print(f'wrote {out}/forecast.csv, forecast.npz, {png.name}')
    return 0 if not result.deck.problems else 3


def _with_options(message: str, args: argparse.Namespace) -> str:
    """A parameter's error with the option that set it named (``--members`` for
    ``forecast_members``)."""
    for option, name in OPTION_PARAMS:
        if getattr(args, option[2:]) is not None and name in message:
            message = message.replace(f'parameter {name}', f'{option} (parameter {name})')
    if args.window is not None:
        # --window lowers forecast_min_window to itself: its check is the window's
        message = message.replace('parameter forecast_min_window',
                                  '--window (and forecast_min_window, lowered to it)')
    return message


def input_lines(result) -> list[str]:
    """What the input lost: the bag's problems (a corrupt or truncated chunk: its messages
    were not used) and the samples the monitor rejected or the gaps it restarted at."""
    lines = [f'warning: {problem}' for problem in result.deck.problems]
    if result.not_reported:
        lines.append(f'input: {result.not_reported} of {len(result.deck)} samples not reported '
                     '(linear_acceleration_covariance[0] = -1: the sensor gave no '
                     'acceleration), not used')
    cnt = result.monitor.counters
    if cnt.rejected or cnt.gaps:
        lines.append(f'input: {cnt.accepted} samples accepted, {cnt.rejected} rejected '
                     f'(non-finite {cnt.rejected_nonfinite}, stamp {cnt.rejected_stamp}, '
                     f'implausible {cnt.rejected_implausible}), {cnt.gaps} gap(s) after '
                     'which the objects restarted from rest and the window from empty')
    if cnt.steps_back:
        lines.append(f'input: the deck stamps stepped back {cnt.steps_back} time(s) (a clock '
                     'step, or samples stamped ahead of the rest); the objects and the window '
                     'started again there')
    return lines


def _times(ts: list[float]) -> str:
    shown = ', '.join(f'{t:.1f}' for t in ts[:8])
    return shown + (f' and {len(ts) - 8} more' if len(ts) > 8 else '')


def skipped_lines(result, fs: ForecastSettings) -> list[str]:
    """The forecast instants that had no forecast because a gap (or rejected samples) had
    cut the window below ``forecast_min_window`` (of the settings ``fs``; instants while
    the input's first window fills are not listed: none can be made there)."""
    t_start = float(result.deck.t[0])
    cut = [(t - t_start, have) for t, have in result.forecast_skipped
           if t - t_start >= fs.min_window]
    if not cut:
        return []
    return [f'no forecast at {_times([t for t, _ in cut])} s: the window held only '
            f'{min(h for _, h in cut):.0f}-{max(h for _, h in cut):.0f} s of contiguous '
            f'input since a gap or rejected samples, a forecast needs forecast_min_window = '
            f'{fs.min_window:g} s']


def no_forecast_message(result, fs: ForecastSettings, at: float | None) -> str:
    """Why the replay made no forecast under the forecast settings ``fs``, in the user's
    terms."""
    span = result.deck.t[-1] - result.deck.t[0] if len(result.deck) > 1 else 0.0
    if at is not None and at > span:
        return (f'--at {at:g} s is past the bag\'s last deck sample ({span:.1f} s after its '
                'first); give a time within the bag')
    if at is not None and at < fs.min_window:
        return (f'--at {at:g} s: a forecast needs forecast_min_window = {fs.min_window:g} s '
                'of input before it; give --at between that and the bag\'s length '
                f'({span:.1f} s), or a shorter --window')
    taken = result.deck.t[result.accepted]
    if taken.size == 0:
        return (f'no forecast: none of the bag\'s {len(result.deck)} deck samples was taken '
                '(see the input lines above)')
    if at is None and fs.period > span:
        return (f'--every {fs.period:g} s is longer than the bag ({span:.1f} s): its one '
                'forecast instant is the first sample, before any input is in; give a '
                f'shorter --every, or --at')
    skipped = list(result.forecast_skipped)
    if skipped and span >= fs.min_window:
        where = f'at --at {at:g} s' if at is not None else 'anywhere in the bag'
        t_cut, have = max(skipped, key=lambda x: x[1])
        return (f'no forecast {where}: the window held only {have:.0f} s of contiguous '
                f'input ({break_before(taken, t_cut, fs, float(result.deck.t[0]))}), a '
                f'forecast needs forecast_min_window = {fs.min_window:g} s')
    return (f'no forecast: the bag holds {span:.1f} s of deck input, a forecast needs '
            f'forecast_min_window = {fs.min_window:g} s before it')


def break_before(taken: np.ndarray, t: float, fs: ForecastSettings, t_start: float) -> str:
    """Where the input taken before ``t`` [s] last broke off, in words: the longest
    stretch without a taken sample over the ``window`` before ``t`` longer than the deck
    model's bins (``fs.dt``; one with no sample cuts the window), or that samples were
    refused."""
    sel = taken[(taken > t - fs.window) & (taken <= t)]
    steps = np.diff(sel)
    if steps.size and steps.max() > fs.dt:
        k = int(np.argmax(steps))
        return (f'a gap in the input: {steps[k]:.2f} s without a sample from '
                f'{sel[k] - t_start:.2f} s into the bag, and each bin of the deck model '
                'needs one; see any input line above')
    return 'samples before it were refused: see the input lines above'


def plot_title(bag: str, at: float | None, period: float, horizon: float) -> str:
    """The forecast plot's title: one forecast at ``at`` [s into the bag], or one every
    ``period`` [s]."""
    when = f'forecast at {at:g} s' if at is not None else f'forecast every {period:g} s'
    return f'{bag}: {when}, horizon {horizon:g} s'


def _fans(fans: list[np.ndarray]) -> np.ndarray:
    """The forecasts' fans (members, objects, points) in one array, NaN past a fan's end
    (each forecast's bin width sets its points: ``fan_dt`` apart, per forecast)."""
    out = np.full((len(fans), *fans[0].shape[:2], max(f.shape[2] for f in fans)), math.nan)
    for j, f in enumerate(fans):
        out[j, :, :, :f.shape[2]] = f
    return out


def _time_in_bag(text: str) -> float:
    """``--at``: a finite time >= 0 [s after the bag's first deck sample]."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value >= 0.0):
        raise argparse.ArgumentTypeError(f'{text!r}: a time in seconds after the bag\'s '
                                         'first deck sample, finite and >= 0')
    return value


def add_forecast_parser(sub) -> None:
    fp = sub.add_parser('forecast', help='the overturning forecast from a bag',
                        description='Replay a bag through the monitor and forecast, at a '
                        'time (--at) or every --every seconds along it, the probability '
                        'that each object overturns, slides to its clearance or reaches '
                        'WARNING within the horizon; beside what then happened in the bag.')
    fp.add_argument('bag', type=pathlib.Path)
    when = fp.add_mutually_exclusive_group()
    when.add_argument('--at', type=_time_in_bag, default=None,
                      help='one forecast at the first sample at or after this time [s after '
                      'the bag\'s first deck sample; at least forecast_min_window]')
    fp.add_argument('--horizon', type=float, default=None, help='[s] (default: '
                    'forecast_horizon, 600)')
    fp.add_argument('--members', type=int, default=None, help='(default: forecast_members, '
                    '200)')
    when.add_argument('--every', type=float, default=None, help='[s] between forecasts '
                      'along the bag (default: forecast_period, 60)')
    fp.add_argument('--window', type=float, default=None, help='[s] of input the deck model '
                    'is fitted to (default: forecast_window, 600; forecast_min_window is '
                    'lowered to it where larger)')
    fp.add_argument('--params-file', help='parameters YAML (default: the bag\'s, else the '
                    'built-in example objects)')
    fp.add_argument('--topic', help='deck topic (default: the only Imu/AccelStamped topic)')
    fp.add_argument('--out', default='forecast_output', help='output folder')
    fp.add_argument('--quiet', action='store_true')
    fp.add_argument('--ignore-crc', action='store_true')
    fp.set_defaults(func=forecast_command)


def _values(text: str) -> list[float]:
    """``a,b,c`` or ``start:stop:step`` (stop included, as the sweeps read it)."""
    if ':' in text:
        return list(value_range(text))
    return [float(x) for x in text.split(',') if x.strip()]


def operability_command(args: argparse.Namespace, rest: list[str]) -> int:
    from rocking_monitor.analysis.forecast_plots import operability_chart
    from rocking_monitor.analysis.operability import operability
    from rocking_monitor.analysis.seastate import SeaState
    from rocking_monitor.io import params as table
    try:
        flat = _flat_params(args.params_file, None)
        _, objects, _ = table.monitor_config(flat)
        sea = SeaState(roll_period=args.roll_period, imu_position=tuple(args.imu_position))
        progress = Progress('operability', enabled=None if not args.quiet else False)
        start = time.perf_counter()
        op = operability(objects, _values(args.hs), _values(args.tp),
                         [math.radians(h) for h in _values(args.heading_deg)],
                         duration=args.duration, members=args.members, sea=sea,
                         rate=args.rate, workers=args.workers, scheduler=args.scheduler,
                         checkpoint=args.checkpoint, on_progress=progress)
        progress.done()
        out = pathlib.Path(args.out)
        npz = op.save(out / 'operability.npz')
        pngs = [operability_chart(op, out / f'operability_{event}.png', args.limit, event)
                for event in ('overturn', 'clearance')]
    except (ValueError, table.ConfigError) as err:
        return fail('analyze operability', str(err))
    except OSError as err:
        return fail('analyze operability', f'cannot write: {err}')
    cells = op.hs.size * op.tp.size * op.heading.size
    print(f'{cells} sea states x {op.members} records of {op.duration:g} s in '
          f'{time.perf_counter() - start:.1f} s; wrote {npz}, ' +
          ', '.join(p.name for p in pngs))
    for i, name in enumerate(op.names):
        worst = np.unravel_index(np.argmax(op.p_overturn[..., i]), op.p_overturn.shape[:3])
        print(f'  {name}: P(overturn) from {op.p_overturn[..., i].min():.2f} to '
              f'{op.p_overturn[..., i].max():.2f} (highest at Hs {op.hs[worst[0]]:g} m, '
              f'Tp {op.tp[worst[1]]:g} s, heading {math.degrees(op.heading[worst[2]]):.0f} '
              f'deg; headings {", ".join(f"{math.degrees(h):.0f}" for h in op.heading)})')
    return 0


DEFAULT_HEADINGS_DEG = '0:180:45'  # port and starboard mirror each other for a planar block


def add_operability_parser(tools) -> None:
    p = tools.add_parser('operability', help='P(overturn) over a grid of sea states: the '
                         'limiting sea-state chart')
    p.add_argument('--params-file', help='the objects (default: the built-in examples)')
    p.add_argument('--hs', default='1:5:1', help='significant wave heights [m]: a,b or '
                   'start:stop:step [1:5:1]')
    p.add_argument('--tp', default='6:14:2', help='peak periods [s] [6:14:2]')
    p.add_argument('--heading-deg', default=DEFAULT_HEADINGS_DEG,
                   help='wave directions from the bow [deg]: every heading by default, from '
                   'head (0) through beam (90) to following seas (180), since an object '
                   'that rocks fore and aft is safe in beam seas and not in head seas '
                   f'[{DEFAULT_HEADINGS_DEG}]')
    p.add_argument('--duration', type=float, default=600.0, help='exposure per record [s]')
    p.add_argument('--members', type=int, default=50, help='records per sea state [50]')
    p.add_argument('--rate', type=float, default=10.0, help='deck sample rate [Hz]')
    p.add_argument('--roll-period', type=float, default=10.0, help='vessel roll period [s]')
    p.add_argument('--imu-position', type=float, nargs=3, default=(20.0, 5.0, 8.0),
                   help='where the objects stand from the centre of rotation [m]')
    p.add_argument('--limit', type=float, default=0.05, help='outline cells whose upper '
                   '95 %% bound is below this probability')
    p.add_argument('--workers', type=int, default=None, help='local processes [all cores]')
    p.add_argument('--scheduler', default=None, help='Dask scheduler address instead')
    p.add_argument('--checkpoint', default=None, help='resume file (JSON lines)')
    p.add_argument('--quiet', action='store_true')
    p.set_defaults(func=operability_command)
