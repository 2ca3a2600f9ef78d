"""``rocking-monitor replay`` and ``rocking-monitor seastate``: bags in, bags out."""

from __future__ import annotations

import argparse
import math
import pathlib
import sys
import time

from rocking_monitor.cli.common import fail, overwrite_problem
from rocking_monitor.cli.progress import Progress


def replay_command(args: argparse.Namespace, rest: list[str]) -> int:
    from rocking_monitor.io import params as table
    from rocking_monitor.io.bag_files import BagError
    from rocking_monitor.io.bag_read import describe, list_topics, read_deck
    from rocking_monitor.io.replay import replay, summary_lines
    if not args.list and not args.republish:
        problem = overwrite_problem({'bag': args.bag}, [('--out', args.out),
                                                        ('--csv', args.csv),
                                                        ('--rrd', args.rrd)])
        if problem:
            return fail('replay', problem)
    try:
        if args.list:
            topics, problems = list_topics(args.bag, not args.ignore_crc, verify=True)
            print(f'{args.bag}: {describe(topics)}')
            for p in problems:
                print(f'warning: {p}')
            return 0 if not problems else 3
        flat = None
        if args.params_file:
            from rocking_monitor.ros.params_file import load_node_config
            flat = load_node_config(args.params_file)[0]
        if args.republish:
            return _republish(args, read_deck(args.bag, args.topic, keep_raw=True,
                                              check_crc=not args.ignore_crc))
        progress = Progress('replay', enabled=None if not args.quiet else False)
        start = time.perf_counter()
        result = replay(args.bag, args.out, flat, args.topic, args.csv, on_progress=progress,
                        check_crc=not args.ignore_crc)
        progress.done()
        wall = time.perf_counter() - start
    except (BagError, table.ConfigError) as err:
        # the recorder names the node's parameter; here the output is --out's
        return fail('replay', str(err).replace('choose another record_path',
                                               'choose another --out'))
    except OSError as err:
        return fail('replay', f'cannot write the output: {err}')
    for line in summary_lines(result):
        print(line)
    span = float(result.deck.t[-1] - result.deck.t[0]) if len(result.deck) > 1 else 0.0
    speed = f', {span / wall:.0f}x real time' if wall > 0 and span > 0 else ''
    print(f'wrote {args.out} ({result.states_published} states of {len(result.objects)} '
          f'objects, {result.alerts} alerts) in {wall:.2f} s{speed}')
    if args.csv:
        print(f'wrote {args.csv}')
    if args.rrd:
        from rocking_monitor.viz.recording import replay_to_rrd
        replay_to_rrd(result, args.rrd)
        print(f'wrote {args.rrd}')
    return 0 if not result.deck.problems else 3


def _republish(args: argparse.Namespace, deck) -> int:
    from rocking_monitor.ros.bag_player import play
    if args.clock is not None and not (args.clock > 0.0 and math.isfinite(args.clock)):
        return fail('replay', f'--clock must be a rate > 0 Hz (got {args.clock!r}); leave it '
                    'out for no /clock')
    progress = Progress('republish', enabled=None if not args.quiet else False)
    try:
        sent = play(deck, args.to_topic or deck.topic, rate=args.rate, on_progress=progress,
                    qos=args.qos.replace('-', '_'), start_offset=args.start_offset,
                    loops=0 if args.loop else 1,
                    clock_hz=0.0 if args.clock is None else args.clock)
    except ValueError as err:
        progress.done()
        print(f'rocking-monitor replay: {err}', file=sys.stderr)
        return 2
    progress.done()
    print(f'republished {sent} of {len(deck)} messages on {args.to_topic or deck.topic}')
    return 0


def seastate_command(args: argparse.Namespace, rest: list[str]) -> int:
    from rocking_monitor.analysis.seastate import SeaState, deck_motion
    from rocking_monitor.io.deck_bag import write_imu_bag
    try:
        sea = SeaState(hs=args.hs, tp=args.tp, heading=math.radians(args.heading_deg),
                       roll_period=args.roll_period, seed=args.seed)
        motion = deck_motion(sea, args.duration, args.rate, t0=args.start)
    except ValueError as err:
        return fail('seastate', str(err))
    meta = {'sea_state': repr(sea), 'duration_s': str(args.duration), 'rate_hz': str(args.rate)}
    progress = Progress('seastate')
    try:
        path = write_imu_bag(args.out, motion, topic=args.topic, metadata=meta,
                             on_progress=lambda x: progress('writing', x))
    except OSError as err:
        return fail('seastate', str(err))
    progress.done()
    roll = max(abs(motion.roll.min()), abs(motion.roll.max()))
    print(f'wrote {path}: {motion.t.size} Imu messages on {args.topic} at {args.rate:g} Hz; '
          f'max roll {math.degrees(roll):.1f} deg, max |f_x| {abs(motion.f[:, 0]).max():.2f}, '
          f'max |f_y| {abs(motion.f[:, 1]).max():.2f} m/s^2')
    return 0


def view_command(args: argparse.Namespace, rest: list[str]) -> int:
    from rocking_monitor.io import params as table
    from rocking_monitor.io.bag_files import BagError
    from rocking_monitor.viz.recording import bag_to_rrd, objects_of
    problem = overwrite_problem({'bag': args.bag, '--deck': args.deck}, [('--out', args.out)])
    if problem:
        return fail('view', problem)
    try:
        objects, settings = objects_of(args.bag, args.params_file)
        path, problems = bag_to_rrd(args.bag, args.out, objects, settings, deck_bag=args.deck,
                                    check_crc=not args.ignore_crc)
    except (BagError, table.ConfigError) as err:
        return fail('view', str(err))
    except OSError as err:
        return fail('view', f'cannot write {args.out}: {err}')
    for p in problems:
        print(f'warning: {p}')
    print(f'wrote {path}: open it with `rerun {path}`')
    if args.spawn:
        import subprocess
        subprocess.Popen([sys.executable, '-m', 'rerun', str(path)])
    return 0 if not problems else 3


def add_parsers(sub) -> None:
    vw = sub.add_parser('view', help='turn a recording into the Rerun views',
                        description='Read the RockingState messages of a recording (the '
                        'node\'s or a replay\'s output) and write the default Rerun views.')
    vw.add_argument('bag', type=pathlib.Path)
    vw.add_argument('--out', default='view.rrd', help='.rrd file to write [view.rrd]')
    vw.add_argument('--params-file', help='parameters YAML (default: the one in the bag)')
    vw.add_argument('--deck', help='bag with the deck topic, when the recording has none '
                    '(a replay\'s output: give the replayed bag)')
    vw.add_argument('--spawn', action='store_true', help='open a Rerun viewer on the file')
    vw.add_argument('--ignore-crc', action='store_true', help='use chunks whose CRC does not '
                    'match (they are still reported)')
    vw.set_defaults(func=view_command)
    rp = sub.add_parser('replay', help='run the monitor over a recorded bag',
                        description='Replay a bag (MCAP file or rosbag2 folder) through the '
                        'monitor, as fast as possible, or republish its deck topic.')
    rp.add_argument('bag', type=pathlib.Path)
    rp.add_argument('--params-file', help='parameters YAML (default: the one recorded in the '
                    'bag)')
    rp.add_argument('--topic', help='deck topic (default: the only Imu/AccelStamped topic)')
    rp.add_argument('--out', default='replay.mcap', help='output MCAP [replay.mcap]')
    rp.add_argument('--csv', help='also write the states as CSV')
    rp.add_argument('--rrd', help='also write a Rerun recording')
    rp.add_argument('--list', action='store_true', help='list the topics and exit')
    rp.add_argument('--republish', action='store_true',
                    help='publish the deck topic over ROS 2 at the recorded rate instead')
    rp.add_argument('--to-topic', help='topic to republish on (default: the recorded one)')
    rp.add_argument('--rate', '--speed', dest='rate', type=float, default=1.0,
                    help='republish rate factor, as ros2 bag play --rate [1]')
    rp.add_argument('--qos', choices=('reliable', 'best-effort'), default='reliable',
                    help='republish QoS reliability [reliable: heard by any subscriber]')
    rp.add_argument('--start-offset', type=float, default=0.0,
                    help='republish from this many seconds into the bag [0]')
    rp.add_argument('--loop', action='store_true', help='republish until Ctrl-C')
    rp.add_argument('--clock', type=float, nargs='?', const=40.0, default=None,
                    metavar='HZ', help='also publish /clock with the bag time (default 40 Hz, '
                    'as ros2 bag play --clock)')
    rp.add_argument('--quiet', action='store_true', help='no progress bar')
    rp.add_argument('--ignore-crc', action='store_true', help='use chunks whose CRC does not '
                    'match (forensic work; they are still reported)')
    rp.set_defaults(func=replay_command)
    ss = sub.add_parser('seastate', help='write a deck IMU bag for a sea state',
                        description='JONSWAP waves through a simple vessel response, as a '
                        'deck IMU (specific force incl. gravity, roll and pitch) bag.')
    ss.add_argument('--out', default='seastate.mcap')
    ss.add_argument('--hs', type=float, default=3.0, help='significant wave height [m]')
    ss.add_argument('--tp', type=float, default=9.0, help='peak period [s]')
    ss.add_argument('--heading-deg', type=float, default=60.0,
                    help='wave direction from the bow [deg] (0 head, 90 beam seas)')
    ss.add_argument('--roll-period', type=float, default=10.0, help='vessel roll period [s]')
    ss.add_argument('--duration', type=float, default=600.0, help='[s]')
    ss.add_argument('--rate', type=float, default=100.0, help='IMU rate [Hz]')
    ss.add_argument('--start', type=float, default=1_800_000_000.0, help='first stamp [s]')
    ss.add_argument('--topic', default='/imu/data')
    ss.add_argument('--seed', type=int, default=1)
    ss.set_defaults(func=seastate_command)
