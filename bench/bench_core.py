"""Model-core benchmark: steps per second per mode, cost of one streaming sample, start-up,
and the scipy reference on the same trajectory (ratio). Prints figures; asserts nothing."""

import pathlib
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from rocking_monitor.core import Block, Harmonic, ModelOptions, StreamingModel, simulate  # noqa: E402
from rocking_monitor.core import codes as c  # noqa: E402
from tests.reference import rock_reference  # noqa: E402


def steps_per_second(block, exc, t_end, **kw):
    simulate(block, exc, 0.1, **kw)
    t0 = time.perf_counter()
    run = simulate(block, exc, t_end, record_every=10 ** 9, **kw)
    dt = time.perf_counter() - t0
    steps = int((t_end) / (0.004 / block.p))
    return steps / dt, run


def main():
    cases = {
        'ROCK (no sliding, forced)': (Block(1.0, 4.0), dict(A_h=1.5, Omega=3.0)),
        'paper Fig. 16 (rock, slide, rock-slide)': (Block(1.0, 4.0, mu_s=0.35, mu_k=0.3),
                                                   dict(A_h=3.0, Omega=10.0, A_v=2.5)),
    }
    for name, (block, case) in cases.items():
        exc = Harmonic.paper(block, **case)
        rate, run = steps_per_second(block, exc, 2000.0 / block.p)
        print(f'{name:45s} {rate / 1e6:6.2f} M steps/s  (final mode {run.final.mode.name}, '
              f'impacts {run.final.impacts})')

    model = StreamingModel([Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)] * 10)
    t = np.arange(0, 200.0, 0.01)
    a = 3.0 * 0.245 * 9.81 * np.sin(10 * 1.89 * t)
    model.update(t[0], a[0])
    t0 = time.perf_counter()
    for ti, ai in zip(t[1:], a[1:]):
        model.update(ti, ai, 0.0)
    per = (time.perf_counter() - t0) / (t.size - 1)
    print(f'streaming: {per * 1e6:.1f} us per 100 Hz sample for 10 objects '
          f'({per * 1e5:.2f} us per object-sample)')

    block = Block(1.0, 4.0)
    exc = Harmonic.paper(block, A_h=1.5, Omega=3.0, Phi=0.3)
    t0 = time.perf_counter()
    ref, _ = rock_reference(block, exc, 6.0, 0.3 * block.psi)
    t_ref = time.perf_counter() - t0
    simulate(block, exc, 6.0, ModelOptions(step_tau=0.002), theta0=0.3 * block.psi)
    t0 = time.perf_counter()
    for _ in range(20):
        run = simulate(block, exc, 6.0, ModelOptions(step_tau=0.002), theta0=0.3 * block.psi)
    t_core = (time.perf_counter() - t0) / 20
    err = np.max(np.abs(run.events.t[run.events.kind == c.EVENT_IMPACT] - ref[:, 0]))
    print(f'scipy reference (DOP853, rtol 1e-12): {t_ref * 1e3:.1f} ms; compiled core at '
          f'step 0.002: {t_core * 1e3:.3f} ms; ratio {t_ref / t_core:.0f}x; impact-time '
          f'difference {err:.1e} s')

    code = ('import time; t=time.perf_counter(); import rocking_monitor.core as c; '
            'b=c.Block(1.0,4.0); c.simulate(b, c.Harmonic.paper(b, A_h=1.0, Omega=3.0), 0.1); '
            'print(time.perf_counter()-t)')
    warm = float(subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                                check=True).stdout)
    print(f'start-up (import + first simulation, warm numba cache): {warm:.2f} s')


if __name__ == '__main__':
    main()
