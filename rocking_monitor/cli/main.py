"""``rocking-monitor``: one command, several subcommands. ``rocking-monitor --help``."""

from __future__ import annotations

import argparse
import os
import sys


def _node(args: argparse.Namespace, rest: list[str]) -> int:
    from rocking_monitor.ros.node import main
    ros_args = rest
    if args.params_file:
        ros_args = ['--ros-args', '--params-file', args.params_file] + rest
    return main(ros_args)


def _demo(args: argparse.Namespace, rest: list[str]) -> int:
    from rocking_monitor.cli.demo import run_demo
    return run_demo(duration=args.duration, out_dir=args.out, params_file=args.params_file,
                    rate=args.rate)


def _simulate(args: argparse.Namespace, rest: list[str]) -> int:
    import json

    import numpy as np

    from rocking_monitor.cli.analyze import plane_width
    from rocking_monitor.core import Block, Harmonic, ModelOptions, simulate
    try:
        restitution = args.restitution if args.restitution == 'auto' else float(
            args.restitution)
        block = Block(plane_width(args), args.height, mu_s=args.mu_s, mu_k=args.mu_k,
                      restitution=restitution)
        exc = Harmonic.paper(block, A_h=args.A_h, Omega=args.Omega, A_v=args.A_v)
        run = simulate(block, exc, args.tau_end / block.p,
                       ModelOptions(rocking_impact=args.impact_law))
    except ValueError as err:
        print(f'rocking-monitor simulate: {err}', file=sys.stderr)
        return 2
    f = run.final
    summary = {'mode': f.mode.name, 'impacts': f.impacts, 'max_theta_norm': f.max_theta_norm,
               'net_slide_m': f.net_slide, 'overturned': run.overturned}
    if args.json:
        out = {'summary': summary, 'tau': run.tau.tolist(), 'theta_norm': run.theta_norm.tolist(),
               'u': run.u.tolist(), 'mode': run.mode.tolist(),
               'events': {'t': run.events.t.tolist(), 'kind': run.events.kind.tolist()},
               'poincare': {'theta_norm': run.strobe_theta_norm.tolist(),
                            'theta_norm_dot': run.strobe_theta_norm_dot.tolist()}}
        json.dump(out, sys.stdout)
    else:
        for k, v in summary.items():
            print(f'{k:>16}: {v}')
        print(f'{"poincare points":>16}: {np.size(run.strobe_t)}')
    return 0


def _params(args: argparse.Namespace, rest: list[str]) -> int:
    from rocking_monitor.io import params as table
    try:
        from rocking_monitor.ros.params_file import load_node_config
        _, node, objects, _ = load_node_config(args.file)
    except table.ConfigError as err:
        print(f'rocking-monitor params: {err}', file=sys.stderr)
        return 2
    print(f'{args.file}: OK, {len(objects)} object(s)')
    for o in objects:
        b = o.block
        print(f'  {o.name}: B={b.width} m H={b.height} m mu_s={b.mu_s} mu_k={b.mu_k} '
              f'psi={b.psi:.4f} rad yaw={o.yaw:.4f} rad clearance={o.clearance} m')
    return 0


def _make_msgs_pkg(args: argparse.Namespace, rest: list[str]) -> int:
    from rocking_monitor.io.msgs_pkg import write_package
    try:
        print(write_package(args.dest))
    except OSError as err:
        print(f'rocking-monitor make-msgs-pkg: cannot write the package under {args.dest}: '
              f'{err.strerror or err} (give a writable folder, e.g. <workspace>/src)',
              file=sys.stderr)
        return 2
    return 0


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='rocking-monitor', description=(
        'Rock/slide monitoring of free-standing objects on a moving deck.'))
    sub = p.add_subparsers(dest='command', required=True)
    node = sub.add_parser('node', help='run the ROS 2 monitor node',
                          description='Run the node; extra arguments go to ROS (--ros-args ...).')
    node.add_argument('--params-file', help='ROS 2 parameters YAML (see config/)')
    node.set_defaults(func=_node)
    demo = sub.add_parser('demo', help='the node on synthetic harmonic deck motion')
    demo.add_argument('--duration', type=float, default=20.0, help='deck time to run [s]')
    demo.add_argument('--rate', type=float, default=100.0, help='deck IMU rate [Hz]')
    demo.add_argument('--out', default='demo_output', help='folder for the recordings')
    demo.add_argument('--params-file', default=None, help='parameters YAML (default: built-in)')
    demo.set_defaults(func=_demo)
    sim = sub.add_parser('simulate', help='one harmonic case in the paper\'s units')
    # the case's flags and defaults are analyze's, which are Case's (one default each)
    from rocking_monitor.cli.analyze import add_case_arguments
    add_case_arguments(sim, ('width', 'height', 'mu_s', 'mu_k', 'restitution', 'A_h', 'A_v',
                             'Omega'))
    sim.add_argument('--tau-end', type=float, default=200.0, help='normalized duration')
    from rocking_monitor.core.block import ROCKING_IMPACT_LAWS
    sim.add_argument('--impact-law', default='auto', choices=ROCKING_IMPACT_LAWS,
                     help="the pure-rocking impact law ('ratio' takes --restitution)")
    sim.add_argument('--json', action='store_true', help='print series, events and summary')
    sim.set_defaults(func=_simulate)
    prm = sub.add_parser('params', help='check a parameters file')
    prm.add_argument('file')
    prm.set_defaults(func=_params)
    from rocking_monitor.cli import analyze, bags
    from rocking_monitor.cli.forecast import add_forecast_parser
    bags.add_parsers(sub)
    add_forecast_parser(sub)
    analyze.add_parsers(sub)
    mk = sub.add_parser('make-msgs-pkg', help='write rocking_monitor_msgs for colcon')
    mk.add_argument('dest', help='folder (e.g. <workspace>/src)')
    mk.set_defaults(func=_make_msgs_pkg)
    return p


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] in ('node', 'demo'):
        from rocking_monitor import stop_signals
        stop_signals.install()  # before the heavy imports: a Ctrl-C at start-up stops cleanly
        known, rest = parser().parse_known_args(argv)
    else:
        known, rest = parser().parse_args(argv), []
    try:
        return int(known.func(known, rest) or 0)
    except BrokenPipeError:
        # the reader went away (`simulate --json | head`): what it took is all it wanted;
        # point stdout at nothing so the interpreter's final flush does not fail again
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == '__main__':
    sys.exit(main())
