"""The whole reproduction with another compiler and numpy (``make other-toolchain``).

Installs ``write_report.OTHER_TOOLCHAIN`` (another numba, its LLVM, and another numpy) into
build/other_toolchain once, runs ``analyze reproduce`` with it into
build/report_other_toolchain, and compares its verdicts with the committed ones
(``docs/paper_verdicts.json``): the exit status is ``analyze compare``'s (0: the same).
"""

import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from write_report import OTHER_TOOLCHAIN, OTHER_VENV, ROOT, other_toolchain_python  # noqa: E402


def main() -> int:
    python = other_toolchain_python()
    if python is None:
        print(f'other-toolchain: could not install {", ".join(OTHER_TOOLCHAIN)} into '
              f'{OTHER_VENV}', file=sys.stderr)
        return 2
    out = ROOT / 'build' / 'report_other_toolchain'
    env = {**os.environ, 'PYTHONPATH': str(ROOT),
           'NUMBA_CACHE_DIR': str(OTHER_VENV / 'numba_cache')}
    subprocess.run([str(python), '-m', 'rocking_monitor.cli.main', 'analyze', 'reproduce',
                    '--out', str(out)], cwd=ROOT, env=env, check=True)
    return subprocess.run([sys.executable, '-m', 'rocking_monitor.cli.main', 'analyze',
                           'compare', str(out), str(ROOT / 'docs' / 'paper_verdicts.json')],
                          cwd=ROOT).returncode


if __name__ == '__main__':
    sys.exit(main())
