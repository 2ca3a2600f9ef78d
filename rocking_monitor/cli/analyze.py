"""``rocking-monitor analyze ...``: the offline analysis tools from the command line."""

from __future__ import annotations

import argparse
import math
import pathlib
import sys
import time

import numpy as np

from rocking_monitor.cli.common import value_range
from rocking_monitor.cli.progress import Progress

# The command-line case: field, type and meaning; defaults are Case's own (one each).
CASE_HELP = (('width', float, 'block width B [m]'),
             ('height', float, 'block height H [m]'),
             ('mu_s', float, 'static friction (inf: no sliding)'),
             ('mu_k', float, 'kinetic friction (default: mu_s)'),
             ('A_h', float, 'horizontal amplitude [multiples of psi g]'),
             ('A_v', float, 'vertical amplitude [multiples of psi g]'),
             ('Omega', float, 'frequency ratio omega / p'),
             ('Phi', float, 'phase [rad]'),
             ('restitution', str, "'auto' or a number in [0, 1]"),
             ('rocking_impact', str, 'auto | housner | ratio | undamped | paper'),
             ('friction_impact', str, 'incremental | algebraic | none'),
             ('rock_slide_equations', str, "spec | printed | printed-friction (the paper's "
              'printed eqs. 14/15, not physical: docs/model.md)'),
             ('step_tau', float, 'RK4 step in tau'),
             ('theta_norm0', float, 'initial Theta'),
             ('theta_norm_dot0', float, 'initial dTheta/dtau'))


def _case_defaults() -> dict:
    import dataclasses

    from rocking_monitor.analysis.case import Case
    return {f.name: f.default for f in dataclasses.fields(Case)}


CASE_FIELDS = tuple((name, kind, _case_defaults()[name], text) for name, kind, text in CASE_HELP)


def add_case_arguments(p: argparse.ArgumentParser, names=None) -> None:
    """The case's flags (``--A-h``, ``--mu-s``, ...) with Case's defaults, and the plane:
    ``--plane across --depth D`` runs the plane across an object's axis, the planar block of
    width D (docs/model.md, "Two planes")."""
    g = p.add_argument_group('case (the paper\'s normalized units)')
    for name, kind, default, text in CASE_FIELDS:
        if names is None or name in names:
            g.add_argument('--' + name.replace('_', '-'), dest=name, type=kind,
                           default=default, help=f'{text} [{default}]')
    g.add_argument('--depth', type=float, default=0.0,
                   help="the object's footprint depth D [m] across its axis [0: planar]")
    g.add_argument('--plane', choices=('along', 'across'), default='along',
                   help='the vertical plane to run: along the object\'s axis (width B) or '
                        'across it (width D, the excitation across) [along]')


def plane_width(args: argparse.Namespace) -> float:
    """The width [m] of the plane ``args`` asks for (ValueError naming the flags when the
    plane across has no depth)."""
    if args.plane == 'along':
        return args.width
    if not (math.isfinite(args.depth) and args.depth > 0.0):
        raise ValueError(f'--plane across needs the footprint depth: --depth D > 0 m (got '
                         f'{args.depth!r})')
    return args.depth


def _add_case(p: argparse.ArgumentParser) -> None:
    add_case_arguments(p)


def _case(args: argparse.Namespace):
    from rocking_monitor.analysis.case import Case
    values = {name: getattr(args, name) for name, *_ in CASE_FIELDS}
    values['width'] = plane_width(args)
    if values['restitution'] != 'auto':
        try:
            values['restitution'] = float(values['restitution'])
        except ValueError:
            raise ValueError(f"restitution must be 'auto' or a number in [0, 1] (got "
                             f"{values['restitution']!r})") from None
    return Case(**values)


def _history(args, case):
    from rocking_monitor.analysis import plots
    from rocking_monitor.analysis.case import run, write_history_csv
    from rocking_monitor.viz import rerun_log
    res = run(case, args.tau_end)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_history_csv(res, out / 'history.csv')
    plots.time_history(res, out / 'history.png', title=_title(case),
                       slide=math.isfinite(case.mu_s))
    plots.phase_portrait(res, out / 'phase.png', title=_title(case))
    if args.rrd:
        _to_rerun(args.rrd, lambda rec: rerun_log.log_simulation(rec, res, 'block'),
                  ['block'])
    f = res.final
    print(f'final {f.mode.name}, max |Theta| {f.max_theta_norm:.4f}, impacts {f.impacts}, '
          f'net slide {f.net_slide:.4f} m; wrote {out}/history.csv, history.png, phase.png')
    return res


def _psd(args, case):
    from rocking_monitor.analysis import plots
    from rocking_monitor.analysis.spectrum import case_psd
    _, spec = case_psd(case, args.tau_start, args.tau_stop)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    plots.psd(spec, out / 'psd.png', title=_title(case))
    np.savetxt(out / 'psd.csv', np.column_stack([spec.frequency, spec.psd]), delimiter=',',
               header='frequency_per_tau,psd', comments='')
    print(f'peak at {spec.peak_frequency():.4f} cycles/tau (excitation '
          f'{spec.f_excitation:.4f}); spectral flatness {spec.spectral_flatness():.3g}; wrote '
          f'{out}/psd.png, psd.csv')


def _poincare(args, case):
    from rocking_monitor.analysis import plots
    from rocking_monitor.analysis.lyapunov import rocking_lyapunov
    from rocking_monitor.analysis.poincare import classify, section
    sec = section(case, args.transient, args.sampled)
    lam, err = None, 0.0
    if args.lyapunov:
        lyap = rocking_lyapunov(case, args.lyapunov, args.transient)
        lam, err = lyap.per_time, lyap.stderr if math.isfinite(lyap.stderr) else 0.0
    cls = classify(sec, lam, lyapunov_stderr=err)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    plots.poincare(sec, out / 'poincare.png', title=f'{_title(case)}: {cls.label}')
    np.savetxt(out / 'poincare.csv', np.column_stack([sec.tau, sec.theta_norm,
                                                      sec.theta_norm_dot]),
               delimiter=',', header='tau,theta_norm,theta_norm_dot', comments='')
    print(f'{cls.label}' + (f' (lambda_1 {lam:.4f} per period)' if lam is not None else '')
          + f'; {sec.theta_norm.size} points; wrote {out}/poincare.png, poincare.csv')
    return sec


def _lyapunov(args, case):
    from rocking_monitor.analysis import plots
    from rocking_monitor.analysis.lyapunov import rocking_lyapunov
    res = rocking_lyapunov(case, args.periods, args.transient, args.d0)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    plots.lyapunov(res, out / 'lyapunov.png', title=_title(case), period=case.period_tau)
    print(f'lambda_1 = {res.per_time:.4f} +- {res.stderr:.4f} per unit tau = '
          f'{res.per_period:.4f} per excitation period ({res.running.size} renormalizations, '
          f'{res.skipped} skipped); wrote {out}/lyapunov.png')


def _sweep(args, case):
    from rocking_monitor.analysis import plots
    from rocking_monitor.analysis.sweep import RunLengths, sweep
    from rocking_monitor.viz import rerun_log
    axes = {args.param: value_range(args.values)}
    if args.command == 'map':
        axes[args.param2] = value_range(args.values2)
    lengths = RunLengths(args.transient, args.sampled, args.lyapunov)
    progress = Progress(args.command, enabled=None if not args.quiet else False)
    start = time.perf_counter()
    res = sweep(case, axes, lengths, workers=args.workers, scheduler=args.scheduler,
                checkpoint=args.checkpoint, on_progress=progress)
    progress.done()
    out = pathlib.Path(args.out)
    npz = res.save(out / f'{args.command}.npz')
    png = (plots.bifurcation if args.command == 'bifurcation' else plots.response_map)(
        res, out / f'{args.command}.png', title=_title(case, axes))
    if args.command == 'bifurcation' and args.rrd:  # only bifurcation takes --rrd
        _to_rerun(args.rrd, lambda rec: rerun_log.log_bifurcation(rec, res), [])
    kinds, counts = np.unique(res.labels(), return_counts=True)
    print(f'{res.kind.size} points in {time.perf_counter() - start:.1f} s: ' +
          ', '.join(f'{k} x{n}' for k, n in zip(kinds, counts)) + f'; wrote {npz}, {png}')


def _reproduce(args, case):
    from rocking_monitor.analysis.paper import Settings, reproduce
    from rocking_monitor.analysis.paper.horizon import LONG_HORIZON
    from rocking_monitor.analysis.sweep import RunLengths
    # the defaults are Settings' own (an exponent wherever it decides a sweep point's
    # class, the doubled transient, the ensembles); --full lengthens every run
    default = Settings()
    full = dict(sweep=RunLengths(1200, 300, 1000, True, False),
                sweep_undamped=RunLengths(500, 300, 1000, exponent_everywhere=False)
                ) if args.full else {}
    settings = Settings(**full,
                        step_scale=1 if args.full else args.step_scale,
                        lyapunov_periods=10000 if args.full else default.lyapunov_periods,
                        workers=args.workers, members=args.members,
                        member_start=args.member_start,
                        extend_borderline=not args.fixed_members,
                        **({'horizon_factors': LONG_HORIZON} if args.long_horizon else {}))
    progress = Progress('reproduce', enabled=None if not args.quiet else False)
    report = reproduce(args.out, settings, tuple(args.only) if args.only else None,
                       on_progress=progress)
    progress.done()
    print(f'wrote {report} and the figures beside it')


def _to_rerun(path: str, log, names: list[str]) -> None:
    import rerun as rr

    from rocking_monitor.viz.rerun_log import blueprint
    rec = rr.RecordingStream('rocking_monitor_analysis')
    rec.save(path, default_blueprint=blueprint(names) if names else None)
    log(rec)
    rec.flush()
    print(f'wrote {path}')


def _title(case, swept: dict | None = None) -> str:
    """A plot title naming the case; a swept parameter shows its range, not its base
    value (which no point of the sweep has)."""
    swept = swept or {}

    def value(name):
        if name in swept:
            xs = np.asarray(swept[name], dtype=float)
            return f'{xs.min():g}..{xs.max():g} (swept)'
        return f'{getattr(case, name)}'

    slide = '' if not math.isfinite(case.mu_s) and 'mu_s' not in swept else (
        f', mu_s {value("mu_s")}, mu_k {value("mu_k")}')
    return (f'B {value("width")} m, H {value("height")} m, A_h {value("A_h")}, A_v '
            f'{value("A_v")}, Omega {value("Omega")}{slide}, impact law '
            f'{case.rocking_impact}')


def _compare(args, case) -> int:
    from rocking_monitor.analysis.paper import compare_verdicts
    cmp = compare_verdicts(args.first, args.second)
    for line in cmp.lines():
        print(line)
    print(f'{cmp.agree} of {cmp.shared} shared verdicts agree'
          + (f'; of the {len(cmp.differ)} that differ, {cmp.opposite} opposite (yes against '
             f'no), {cmp.within_sampling} within the sampling of their shares'
             if cmp.differ else '')
          + (f'; {len(cmp.missing)} findings in one only' if cmp.missing else ''))
    return 1 if cmp.differ or cmp.missing else 0


RUNNERS = {'history': _history, 'psd': _psd, 'poincare': _poincare, 'lyapunov': _lyapunov,
           'bifurcation': _sweep, 'map': _sweep, 'reproduce': _reproduce,
           'compare': _compare}


def analyze_command(args: argparse.Namespace, rest: list[str]) -> int:
    try:
        case = _case(args) if args.command not in ('reproduce', 'compare') else None
        rc = RUNNERS[args.command](args, case)
        if args.command == 'compare':  # the one tool whose answer is its exit status
            return rc
    except ValueError as err:
        print(f'rocking-monitor analyze {args.command}: {err}', file=sys.stderr)
        return 2
    except OSError as err:
        print(f'rocking-monitor analyze {args.command}: cannot write: {err}', file=sys.stderr)
        return 2
    return 0


def add_parsers(sub) -> None:
    an = sub.add_parser('analyze', help='offline analysis: histories, spectra, Poincare, '
                        'Lyapunov, sweeps, the paper\'s figures')
    tools = an.add_subparsers(dest='command', required=True)
    p = tools.add_parser('history', help='time history of one case (CSV and plots)')
    _add_case(p)
    p.add_argument('--tau-end', type=float, default=200.0)
    p = tools.add_parser('psd', help='power spectral density (Welch) of Theta')
    _add_case(p)
    p.add_argument('--tau-start', type=float, default=3000.0)
    p.add_argument('--tau-stop', type=float, default=7096.0)
    p = tools.add_parser('poincare', help='stroboscopic Poincare section and classification')
    _add_case(p)
    p.add_argument('--transient', type=int, default=500, help='periods dropped')
    p.add_argument('--sampled', type=int, default=1000, help='periods sampled')
    p.add_argument('--lyapunov', type=int, default=0, help='periods for the exponent (0: no)')
    p = tools.add_parser('lyapunov', help='largest Lyapunov exponent, with convergence plot')
    _add_case(p)
    p.add_argument('--periods', type=int, default=5000)
    p.add_argument('--transient', type=int, default=500)
    p.add_argument('--d0', type=float, default=1e-8, help='renormalized separation')
    for name, text in (('bifurcation', 'bifurcation diagram over one parameter'),
                       ('map', 'response-type map over two parameters')):
        p = tools.add_parser(name, help=text)
        _add_case(p)
        p.add_argument('--param', default='A_h', help='swept case field [A_h]')
        p.add_argument('--values', default='1:10:0.05', help='start:stop:step')
        if name == 'map':
            p.add_argument('--param2', default='Omega')
            p.add_argument('--values2', default='5:15:1')
        p.add_argument('--transient', type=int, default=300)
        p.add_argument('--sampled', type=int, default=100)
        p.add_argument('--lyapunov', type=int, default=0 if name == 'bifurcation' else 300,
                       help='periods for each point\'s exponent (0: none)')
        p.add_argument('--workers', type=int, default=None, help='local processes [all cores]')
        p.add_argument('--scheduler', default=None, help='Dask scheduler address instead')
        p.add_argument('--checkpoint', default=None, help='resume file (JSON lines)')
        p.add_argument('--quiet', action='store_true')
    p = tools.add_parser('reproduce', help='the paper\'s figures 2-16 and a report')
    p.add_argument('--full', action='store_true', help='paper resolution, longer runs')
    p.add_argument('--step-scale', type=int, default=1, help='use every n-th swept value')
    p.add_argument('--only', nargs='*', help='figure numbers, e.g. 8b 16; sliding: the '
                   'sliding-chaos study; horizon: the undamped findings against run '
                   'length')
    p.add_argument('--workers', type=int, default=None)
    p.add_argument('--members', type=int, default=12, help='realizations per case and per '
                   'sweep point in a chaotic window [12]')
    p.add_argument('--member-start', type=int, default=0, help='first realization k '
                   '(A_h + k x 1e-6); another start is another set of realizations, as a '
                   'second machine\'s round-off would give [0]')
    p.add_argument('--long-horizon', action='store_true', help='judge the undamped findings '
                   'against the run length to ten times the transient (instead of four; '
                   'doubles that study\'s time)')
    p.add_argument('--fixed-members', action='store_true', help='never add members where '
                   'a share lies near a verdict line (by default those are judged again '
                   'on twice the members)')
    p.add_argument('--quiet', action='store_true')
    p = tools.add_parser('compare', help='the verdicts of two reproductions (exit 1 when '
                         'any differs)')
    p.add_argument('first', help='a reproduction\'s folder or its verdicts.json')
    p.add_argument('second', help='another one')
    from rocking_monitor.cli.forecast import add_operability_parser
    add_operability_parser(tools)
    for name, parser_ in tools.choices.items():
        parser_.add_argument('--out', default='analysis_output', help='output folder')
        if name in ('history', 'bifurcation'):
            parser_.add_argument('--rrd', help='also send the result to this Rerun file')
    an.set_defaults(func=analyze_command)
