"""`make demo`'s command run N times (10 by default): are its forecasts the same in every
run, and does any raise an alert for an object that does not overturn? Prints; asserts
nothing (tests/test_readme_commands.py runs it twice and asserts).

Each run is the node, the deck IMU and a listener over DDS, stamped by the clock, as
`make demo` runs it. Per run: the forecast lines, their levels, and each object's risk at the
end (OVERTURNED or not) from the demo's summary.

``bench_demo_runs.py [N]``
"""

import pathlib
import re
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
CLI = pathlib.Path(sys.executable).with_name('rocking-monitor')


def one_run(folder: pathlib.Path) -> tuple[list[str], dict[str, str], float]:
    """The forecast lines, each object's final risk, and the run's wall time [s]."""
    start = time.monotonic()
    out = subprocess.run([str(CLI), 'demo', '--out', str(folder)], capture_output=True,
                         text=True, timeout=600, cwd=folder.parent)
    if out.returncode != 0:
        raise SystemExit(f'the demo failed ({out.returncode}): {out.stderr[-2000:]}')
    lines = out.stdout.splitlines()
    forecasts = [line for line in lines if line.startswith('forecast from')]
    risks = dict(re.findall(r'^  (\w+): impacts=.* risk (\w+)$', out.stdout, re.MULTILINE))
    return forecasts, risks, time.monotonic() - start


def main(runs: int = 10) -> None:
    print(f'make demo\'s command, {runs} runs')
    print(f'{"run":>3} {"wall s":>6} {"forecasts":>9} {"same as run 1":>13} '
          f'{"levels":>24} {"final risk per object":>30}')
    first = None
    false_alerts = 0
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(runs):
            forecasts, risks, wall = one_run(pathlib.Path(tmp) / f'demo{k}')
            first = forecasts if first is None else first
            levels = sorted({re.search(r'  level (\w+)', f)[1] for f in forecasts})
            for f in forecasts:
                name = re.search(r'\s(\w+): P\(overturn', f)[1]
                level = re.search(r'  level (\w+)', f)[1]
                if level in ('WARNING', 'CRITICAL') and risks.get(name) != 'OVERTURNED':
                    false_alerts += 1
            print(f'{k + 1:3d} {wall:6.1f} {len(forecasts):9d} {str(forecasts == first):>13} '
                  f'{",".join(levels):>24} '
                  f'{", ".join(f"{n} {r}" for n, r in risks.items()):>30}', flush=True)
    print(f'forecast alerts for an object that did not overturn: {false_alerts}')


if __name__ == '__main__':
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 10)
