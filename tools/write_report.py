"""Regenerate docs/paper_reproduction.md at the current commit (``make report``).

Runs ``rocking-monitor analyze reproduce`` in a subprocess (default run lengths) into
``build/report``, then writes the report to ``docs/`` with a header naming the commit it was
computed at, the date, the wall time and the peak memory; the figures it shows go to
``docs/paper_figures/`` (reduced to 1000 px and 256 colours; full size in ``build/report``).
With ``--long-horizon`` (``make report LONG_HORIZON=1``) the undamped findings are judged
to ten times the transient instead of four (that study's time doubles). With
``--second-set`` (``make report SECOND_SET=1``) it runs
the reproduction again over a second set of realizations (``--member-start 24``) into
``build/report_second`` and the chaotic Fig. 3 run compiled for a generic CPU and with
another toolchain, and says in the report how the verdicts compare; the verdicts go to
``docs/paper_verdicts.json`` (``analyze compare`` checks another machine's against them).
It writes ``docs/paper_fingerprint.json`` (``tools/report_fingerprint.py``): the bits of the
runs the report rests on, which ``tests/analysis/test_report_current.py`` recomputes, so a
change that moves a result fails that test and names the figure, while a refactor that
moves none leaves the report current. The tree must be clean: a report of uncommitted code
would name a commit that did not compute it.
"""

import datetime
import json
import pathlib
import re
import resource
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]


MEMBERS = 12       # paper.Settings.members, the default ensemble (a test keeps them equal) ...
SECOND_START = 24  # ... so the second set, A_h + k x 1e-6 for 24 <= k < 36, shares no
#                    member with the first even where a borderline share doubles both
#                    (k < 24 and k < 48)
# another compiler and numpy than requirements.txt's (numba 0.68.1, LLVM 22, numpy 2.4.6)
OTHER_TOOLCHAIN = ('numba==0.61.2', 'numpy==2.2.6')
OTHER_EXTRAS = ('scipy', 'matplotlib')  # what `analyze reproduce` needs besides
OTHER_VENV = ROOT / 'build' / 'other_toolchain'

CPU_CHECK = '''
import sys, numpy as np
from rocking_monitor.analysis.case import Case, run
case = Case(A_h=3.958, Omega=15.708, rocking_impact='undamped')  # Fig. 3: chaotic
res = run(case, 2000.0, record_every=10 ** 9)
np.save(sys.argv[1], np.stack([res.strobe_theta, res.strobe_theta_dot, res.strobe_u_dot]))
'''


def cpu_targets_agree() -> tuple[bool, int]:
    """The chaotic Fig. 3 run's Poincare samples compiled for this CPU and for a generic
    x86-64 one (no AVX, no FMA; its own numba cache): bit for bit the same?"""
    import os
    import tempfile

    import numpy as np
    with tempfile.TemporaryDirectory() as tmp:
        got = []
        for name, env in (('host', {}), ('generic', {'NUMBA_CPU_NAME': 'generic',
                                                     'NUMBA_CACHE_DIR': f'{tmp}/cache'})):
            path = f'{tmp}/{name}.npy'
            subprocess.run([sys.executable, '-c', CPU_CHECK, path], cwd=ROOT, check=True,
                           env={**os.environ, **env})
            got.append(np.load(path))
    return bool(np.array_equal(got[0], got[1])), int(got[0].shape[1])


def other_toolchain_python() -> pathlib.Path | None:
    """A virtual environment with ``OTHER_TOOLCHAIN`` (made once under build/, again if an
    earlier try left it broken), or None when it cannot be installed (no package index)."""
    python = OTHER_VENV / 'bin' / 'python'
    if python.exists() and subprocess.run([str(python), '-c', 'import numba, scipy, matplotlib'],
                                          capture_output=True).returncode == 0:
        return python
    if subprocess.run([sys.executable, '-m', 'venv', '--clear', str(OTHER_VENV)]).returncode:
        return None
    if subprocess.run([str(python), '-m', 'pip', 'install', '-q', *OTHER_TOOLCHAIN,
                       *OTHER_EXTRAS]).returncode:
        return None
    return python


def other_toolchain_agrees() -> str:
    """The chaotic Fig. 3 run compiled by another numba, LLVM and numpy: the same bits?"""
    import os
    import tempfile

    import numpy as np
    python = other_toolchain_python()
    if python is None:
        return f'not checked ({", ".join(OTHER_TOOLCHAIN)} could not be installed)'
    versions = subprocess.run([str(python), '-c', 'import numba, numpy, llvmlite.binding as b; '
                               'print(numba.__version__, ".".join(map(str, '
                               'b.llvm_version_info)), numpy.__version__)'],
                              capture_output=True, text=True, check=True).stdout.split()
    with tempfile.TemporaryDirectory() as tmp:
        got = []
        for exe, env in ((sys.executable, {}),
                         (str(python), {'PYTHONPATH': str(ROOT),
                                        'NUMBA_CACHE_DIR': f'{tmp}/cache'})):
            path = f'{tmp}/{len(got)}.npy'
            subprocess.run([exe, '-c', CPU_CHECK, path], cwd=ROOT, check=True,
                           env={**os.environ, **env})
            got.append(np.load(path))
    same = bool(np.array_equal(got[0], got[1]))
    return (f'{"bit for bit the same" if same else "DIFFERENTLY"} with numba {versions[0]}, '
            f'LLVM {versions[1]} and numpy {versions[2]}')


def machines_section(first: pathlib.Path, second: pathlib.Path) -> str:
    """The report's section on what two machines would see."""
    sys.path.insert(0, str(ROOT))
    from rocking_monitor.analysis.paper import compare_verdicts
    cmp = compare_verdicts(first, second)
    diffs = cmp.lines()
    same, n = cpu_targets_agree()
    toolchain = other_toolchain_agrees()
    lines = ['## Two machines, two sets of realizations', '',
             f'The compiled core computes the chaotic Fig. 3 run ({n} Poincare samples) '
             + ('bit for bit the same' if same else 'DIFFERENTLY')
             + ' for this CPU and for a generic x86-64 target (no AVX, no FMA: numba '
             'contracts no multiply-add without fastmath), and '
             f'{toolchain} (`make other-toolchain` runs the whole reproduction with them and '
             'compares its verdicts), so machines with the same locked '
             'versions compute the same trajectories. What can differ between machines '
             '(another libm) is a round-off change, and that is what a second set of '
             f'realizations is: the whole reproduction run again with A_h + k x 1e-6 for '
             f'{SECOND_START} <= k < {SECOND_START + MEMBERS} (k < {SECOND_START + 2 * MEMBERS} '
             f'where a share near a line doubles the ensemble, the first set\'s k < '
             f'{2 * MEMBERS}: no member is in both) '
             f'(`analyze reproduce --member-start '
             f'{SECOND_START}`) gives the same verdict for {cmp.agree} of {cmp.shared} '
             'findings (`analyze compare`: the figure verdicts, the undamped findings at '
             'each run length and the sliding-chaos statements, whose sensitive runs are '
             'the set\'s realizations too; each damped sweep verdict already includes twice '
             'its transient). '
             f'Opposite verdicts (yes in one set, no in the other): {cmp.opposite}. '
             f'Differences with a share in both sets: {cmp.testable}; '
             f'{cmp.within_sampling} of them '
             f'{"is a pair" if cmp.within_sampling == 1 else "are pairs"} of shares that two '
             f'ensembles of their sizes could give for the same underlying share '
             "(Fisher's exact test, p >= 0.05 in every window: a threshold crossed by "
             'sampling, not a change).', '']
    if diffs:
        lines += ['Those that differ:', ''] + [f'* {d}' for d in diffs] + ['']
    lines += ['To check on another machine: run `rocking-monitor analyze reproduce --out '
              'DIR` there and `rocking-monitor analyze compare DIR docs/paper_verdicts.json`.',
              '', '']
    return '\n'.join(lines)


FIGURE_DIR = ROOT / 'docs' / 'paper_figures'
FIGURE_WIDTH = 1000  # [px] the report's figures in docs/, enough to read the axes
REASONS_HEAD = '## Why our results can differ'  # the section the machines paragraph precedes
IMAGE_LINK = re.compile(r'^!\[([^\]]*)\]\(([^)/]+\.png)\)$', re.MULTILINE)


def publish_figures(body: str, source: pathlib.Path, folder: pathlib.Path) -> str:
    """Copy every figure the report links to from ``source`` into ``folder`` (reduced to
    ``FIGURE_WIDTH`` and a 256-colour palette, so the repository stays small), remove the
    ones no longer linked, and point the links there."""
    from PIL import Image
    folder.mkdir(parents=True, exist_ok=True)
    names = IMAGE_LINK.findall(body)
    for old in folder.glob('*.png'):
        if old.name not in {n for _, n in names}:
            old.unlink()
    for _, name in names:
        with Image.open(source / name) as im:
            im = im.convert('RGB')
            if im.width > FIGURE_WIDTH:
                im = im.resize((FIGURE_WIDTH, round(im.height * FIGURE_WIDTH / im.width)),
                               Image.LANCZOS)
            im.quantize(256).save(folder / name, optimize=True)
    return IMAGE_LINK.sub(lambda m: f'![{m.group(1)}]({folder.name}/{m.group(2)})', body)


def main(argv: list[str]) -> int:
    second_set = '--second-set' in argv
    # the undamped findings to ten times the transient instead of four (that study x 2)
    long_horizon = ['--long-horizon'] if '--long-horizon' in argv else []
    dirty = subprocess.run(['git', 'status', '--porcelain', '--', 'rocking_monitor'],
                           cwd=ROOT, capture_output=True, text=True).stdout.strip()
    if dirty:
        print('write_report: rocking_monitor/ has uncommitted changes; commit them first:\n'
              + dirty, file=sys.stderr)
        return 2
    commit = subprocess.run(['git', 'rev-parse', 'HEAD'], cwd=ROOT, capture_output=True,
                            text=True, check=True).stdout.strip()
    out = ROOT / 'build' / 'report'
    start = time.monotonic()
    subprocess.run([sys.executable, '-m', 'rocking_monitor.cli.main', 'analyze', 'reproduce',
                    '--out', str(out), *long_horizon], cwd=ROOT, check=True)
    seconds = time.monotonic() - start
    peak_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    # the same reproduction over another set of realizations (what a second machine's
    # round-off gives), and the compiled core on a generic CPU target
    body = (out / 'report.md').read_text()
    body = publish_figures(body, out, FIGURE_DIR)
    seconds2 = None
    if second_set:
        second = ROOT / 'build' / 'report_second'
        start2 = time.monotonic()
        subprocess.run([sys.executable, '-m', 'rocking_monitor.cli.main', 'analyze',
                        'reproduce', '--member-start', str(SECOND_START), '--out',
                        str(second), *long_horizon], cwd=ROOT, check=True)
        seconds2 = time.monotonic() - start2
        body = body.replace(REASONS_HEAD, machines_section(out, second) + REASONS_HEAD, 1)
    verdicts = json.loads((out / 'verdicts.json').read_text())
    verdicts['commit'] = commit
    (ROOT / 'docs' / 'paper_verdicts.json').write_text(json.dumps(verdicts, indent=1) + '\n')
    header = (f'<!-- report-commit: {commit} -->\n'
              f'<!-- Generated by `make report` (`rocking-monitor analyze reproduce`, default '
              f'run lengths{", --long-horizon" if long_horizon else ""}) at commit '
              f'{commit[:12]} on {datetime.date.today()}: {seconds:.0f} '
              f's on this machine, peak memory {peak_mb:.0f} MB in its largest process'
              + (f' (the second set of realizations another {seconds2:.0f} s)'
                 if seconds2 is not None else '')
              + '. The figures are in docs/paper_figures/ (full size in build/report/). '
              '-->\n\n')
    (ROOT / 'docs' / 'paper_reproduction.md').write_text(header + body)
    subprocess.run([sys.executable, str(ROOT / 'tools' / 'report_fingerprint.py'), '--write'],
                   cwd=ROOT, check=True)
    print(f'wrote docs/paper_reproduction.md ({seconds:.0f} s, peak {peak_mb:.0f} MB)')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
