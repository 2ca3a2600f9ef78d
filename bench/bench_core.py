"""Model-core benchmark. Prints figures; asserts nothing.

* RK4 steps per second per core in each mode: the bare step (a compiled loop over
  ``rk4_step`` at a fixed state of that mode), and whole trajectories through the event-
  locating integrator (ROCK forced, SLIDE, the paper's Fig. 16 case with every mode), beside
  a plain-C RK4 loop of the ROCK case compiled by this bench (``cc -O3``, no event location)
  in the same run, and the ratio;
* the cost of one streaming sample;
* the same trajectory with the scipy reference (tests/reference.py, DOP853) at equal
  accuracy, and the ratio, for the core's RK4 at several steps and its own DOP853 at several
  tolerances;
* start-up (import + first simulation) with a warm numba cache, and a cold compile.
"""

import ctypes
import math
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from rocking_monitor.core import Block, Harmonic, ModelOptions, StreamingModel, simulate  # noqa: E402
from rocking_monitor.core import codes as c  # noqa: E402
from rocking_monitor.core.block import parameter_vector  # noqa: E402
from rocking_monitor.core.kernels.jit import kernel  # noqa: E402
from rocking_monitor.core.kernels.records import StepStart  # noqa: E402
from rocking_monitor.core.kernels.steppers import rk4_step  # noqa: E402
from tests.event_cases import CASES, failing_cases  # noqa: E402
from tests.reference import rock_reference  # noqa: E402


@kernel
def _bare_steps(mode, n, P, exc, dt):
    th, om, u, v = 0.01, 0.02, 0.0, 0.0
    if mode == c.SLIDE or mode == c.ROCK_SLIDE:
        v = 0.3
    if mode == c.REST or mode == c.SLIDE:
        th, om = 0.0, 0.0
    acc = 0.0
    t = 0.0
    for _ in range(n):
        # restart from the same state each step so the mode stays valid; k1 from the last
        r = rk4_step(StepStart(mode, 1.0, 1.0, th, om, u, v, t, om, 0.1, v, -0.1), dt, exc, P)
        acc += r[0] + r[3]
        t += dt
    return acc


def bare_rates(block):
    P = parameter_vector(block, ModelOptions())
    exc = Harmonic.paper(block, A_h=3.0, Omega=10.0, A_v=2.5).vector()
    dt = 0.004 / block.p
    out = {}
    for name, mode in (('REST', c.REST), ('SLIDE', c.SLIDE), ('ROCK', c.ROCK),
                       ('ROCK_SLIDE', c.ROCK_SLIDE)):
        _bare_steps(mode, 10, P, exc, dt)
        n = 5_000_000
        t0 = time.perf_counter()
        _bare_steps(mode, n, P, exc, dt)
        out[name] = n / (time.perf_counter() - t0)
    return out


C_LOOP = r"""
#include <math.h>
/* Plain RK4 of pure rocking under harmonic deck motion (the model's ROCK equations, spec
   3.3), impacts as a sign flip of the pivot with the rocking-impact ratio: no event
   location, no peaks, no margins. Returns a checksum so the loop is not optimized away. */
static inline double accel(double sigma, double th, double t, const double *k) {
    /* k: R, psi, g, A_h, w_h, A_v, w_v */
    double q = k[1] - sigma * th;
    double a_h = k[3] * sin(k[4] * t), g_eff = k[2] + k[5] * sin(k[6] * t);
    return -0.75 / k[0] * (sigma * g_eff * sin(q) - a_h * cos(q));
}
double rock_loop(long n, double dt, const double *k, double ratio) {
    double th = 0.01, om = 0.0, t = 0.0, sigma = 1.0, acc = 0.0;
    for (long i = 0; i < n; i++) {
        double a1 = accel(sigma, th, t, k);
        double th2 = th + 0.5 * dt * om, om2 = om + 0.5 * dt * a1;
        double a2 = accel(sigma, th2, t + 0.5 * dt, k);
        double th3 = th + 0.5 * dt * om2, om3 = om + 0.5 * dt * a2;
        double a3 = accel(sigma, th3, t + 0.5 * dt, k);
        double th4 = th + dt * om3, om4 = om + dt * a3;
        double a4 = accel(sigma, th4, t + dt, k);
        double th_new = th + dt / 6.0 * (om + 2.0 * om2 + 2.0 * om3 + om4);
        om += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        if (sigma * th_new < 0.0) { sigma = -sigma; om *= ratio; }
        th = th_new;
        t += dt;
        acc += th;
    }
    return acc;
}
"""


def c_loop_rate(block, case) -> float:
    """Steps per second of :data:`C_LOOP`, compiled here with ``cc -O3`` (NaN without a C
    compiler), on the ROCK case's block and deck motion at the model's step."""
    cc = shutil.which('cc') or shutil.which('gcc')
    if cc is None:
        return math.nan
    with tempfile.TemporaryDirectory() as tmp:
        src, lib = pathlib.Path(tmp) / 'loop.c', pathlib.Path(tmp) / 'loop.so'
        src.write_text(C_LOOP)
        subprocess.run([cc, '-O3', '-shared', '-fPIC', str(src), '-o', str(lib), '-lm'],
                       check=True, capture_output=True)
        so = ctypes.CDLL(str(lib))
        so.rock_loop.restype = ctypes.c_double
        so.rock_loop.argtypes = [ctypes.c_long, ctypes.c_double,
                                 ctypes.POINTER(ctypes.c_double), ctypes.c_double]
        exc = Harmonic.paper(block, **case)
        k = (ctypes.c_double * 7)(block.R, block.psi, block.g, exc.a_h_amp, exc.omega_h,
                                  exc.a_v_amp, exc.omega_v)
        dt = 0.004 / block.p
        ratio = 1.0 - 1.5 * math.sin(block.psi) ** 2
        n = 20_000_000
        best, _ = _best_time(lambda: so.rock_loop(n, dt, k, ratio), 3)
        return n / best


def _best_time(fn, repeats):
    """Shortest of ``repeats`` wall times of ``fn()`` [s] and its last result (the shortest
    is the least disturbed by other work on the machine)."""
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    return best, result


def trajectory_rate(block, exc, t_end):
    simulate(block, exc, 0.1)
    best, run = _best_time(lambda: simulate(block, exc, t_end, record_every=10 ** 9), 3)
    return (t_end / (0.004 / block.p)) / best, run


def _scipy_time_at(runs, err):
    """scipy's time [s] for impact-time error ``err``: interpolated in log(error) between the
    two runs (rtol, time, error) that bracket it; the loosest run's time above them all, None
    below them all."""
    if err >= runs[0][2]:
        return runs[0][1]
    for (_, t0, e0), (_, t1, e1) in zip(runs, runs[1:]):
        if e0 >= err >= e1:
            w = math.log(e0 / err) / math.log(e0 / e1)
            return t0 + w * (t1 - t0)
    return None


def scipy_ratio():
    """Impact times of 30 s of forced rocking against a tight DOP853 solution: scipy's
    solve_ivp on the reference equations (tests/reference.py) at several tolerances, and the
    compiled core with RK4 at several steps and with its own DOP853 at several tolerances.
    Each core run is compared with scipy's time at the same error, interpolated between the
    scipy runs on either side of it."""
    block = Block(1.0, 4.0)
    exc = Harmonic.paper(block, A_h=1.5, Omega=3.0, Phi=0.3)
    t_end, th0 = 30.0, 0.3 * block.psi
    truth, _ = rock_reference(block, exc, t_end, th0, rtol=2.5e-14, atol=1e-16)  # scipy's floor

    def error(times):
        m = min(times.size, truth.shape[0])
        return float(np.max(np.abs(times[:m] - truth[:m, 0]))) if m == truth.shape[0] \
            else math.inf

    scipy_runs = []
    for rtol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13):
        t_ref, (ref, _) = _best_time(
            lambda rtol=rtol: rock_reference(block, exc, t_end, th0, rtol=rtol,
                                             atol=rtol * 1e-2), 3)
        scipy_runs.append((rtol, t_ref, error(ref[:, 0])))
    print(f'scipy comparison: {t_end:g} s of forced rocking, {truth.shape[0]} impacts, '
          f'impact times against scipy DOP853 at rtol 2.5e-14')
    for rtol, t_ref, err in scipy_runs:
        print(f'   scipy DOP853 rtol {rtol:.0e}: {t_ref * 1e3:8.1f} ms, error {err:.1e} s')
    core_runs = [(f'RK4 step {step:5.3f}', ModelOptions(step_tau=step), 3e-4)
                 for step in (0.004, 0.008, 0.016, 0.032)]
    core_runs += [(f'DOP853 rtol {rtol:.0e} max step {step:g}', ModelOptions(
        method='dop853', rtol=rtol, atol=rtol * 1e-2, step_tau=step), 1e-6)
        for rtol in (1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12) for step in (0.5, 2.0)]
    print('   a setting is quoted only if it finds the same events as fine RK4 (step 0.001), '
          'at the same times (RK4 3e-4 s, DOP853 1e-6 s), on every case of '
          'tests/event_cases.py:')
    print('     ' + ', '.join(CASES))
    ratios = {}
    for name, opts, t_tol in core_runs:
        failed = failing_cases(opts, t_tol)
        if failed:
            print(f'   core {name}: not quoted, misses the fine run on {", ".join(failed)}')
            continue
        simulate(block, exc, 1.0, opts, theta0=th0)
        t_core, run = _best_time(lambda opts=opts: simulate(
            block, exc, t_end, opts, theta0=th0, record_every=10 ** 9), 30)
        err = error(run.events.t[run.events.kind == c.EVENT_IMPACT])
        t_ref = _scipy_time_at(scipy_runs, err)
        if t_ref is None:
            pair = 'more accurate than every scipy run; ratio vs the tightest ' \
                   f'{scipy_runs[-1][1] / t_core:.0f}x'
        else:
            ratios.setdefault(name.split()[0], []).append(t_ref / t_core)
            pair = f'scipy at that error {t_ref * 1e3:6.1f} ms: ratio {t_ref / t_core:4.0f}x'
        print(f'   core {name}: {t_core * 1e3:6.3f} ms, error {err:.1e} s; {pair}')
    for method, values in ratios.items():
        print(f'   at equal accuracy the core with {method} is {min(values):.0f}x to '
              f'{max(values):.0f}x faster than scipy (target >= 300x)')


def startup():
    code = ('import time; t=time.perf_counter(); import rocking_monitor.core as c; '
            'b=c.Block(1.0,4.0); c.simulate(b, c.Harmonic.paper(b, A_h=1.0, Omega=3.0), 0.1); '
            'print(time.perf_counter()-t)')
    warm = float(subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                                check=True).stdout)
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=tmp)
        cold = float(subprocess.run([sys.executable, '-c', code], capture_output=True,
                                    text=True, check=True, env=env).stdout)
    print(f'start-up (import + first simulation): warm numba cache {warm:.2f} s, cold '
          f'(compiling every kernel) {cold:.1f} s')


def main():
    block = Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)
    print('bare RK4 step (compiled loop over rk4_step, state of that mode):')
    for name, rate in bare_rates(block).items():
        print(f'   {name:10s} {rate / 1e6:6.2f} M steps/s  (target >= 8 in ROCK_SLIDE)')
    print('whole trajectories through the event-locating integrator (2000 tau):')
    cases = {
        'ROCK (no sliding, forced)': (Block(1.0, 4.0), dict(A_h=1.5, Omega=3.0)),
        'SLIDE (mu 0.1/0.08)': (Block(1.0, 4.0, mu_s=0.1, mu_k=0.08), dict(A_h=1.0,
                                                                          Omega=3.0)),
        'paper Fig. 16 (rock, slide, rock-slide)': (block, dict(A_h=3.0, Omega=10.0,
                                                                A_v=2.5)),
    }
    rates = {}
    for name, (b, case) in cases.items():
        rate, run = trajectory_rate(b, Harmonic.paper(b, **case), 2000.0 / b.p)
        rates[name] = rate
        print(f'   {name:42s} {rate / 1e6:6.2f} M steps/s  (final {run.final.mode.name}, '
              f'impacts {run.final.impacts})')
    b, case = cases['ROCK (no sliding, forced)']
    c_rate = c_loop_rate(b, case)
    ratio = rates['ROCK (no sliding, forced)'] / c_rate
    print(f'   {"plain-C RK4 loop, the ROCK case (cc -O3)":42s} {c_rate / 1e6:6.2f} M steps/s  '
          f'(no events; the event-exact trajectory at {ratio:.2f}x of it, target >= 0.5)')
    for n_objects in (1, 10):
        model = StreamingModel([block] * n_objects)
        t = np.arange(0, 200.0, 0.01)
        a = 3.0 * block.psi * block.g * np.sin(10 * block.p * t)
        model.update(t[0], a[0])
        model.update(t[1], a[1])  # loads the kernel
        t0 = time.perf_counter()
        for ti, ai in zip(t[2:], a[2:]):
            model.update(ti, ai, 0.0)
        per = (time.perf_counter() - t0) / (t.size - 2)
        print(f'streaming (StreamingModel.update from Python): {per * 1e6:.1f} us per 100 Hz '
              f'sample for {n_objects} object(s) ({per * 1e6 / n_objects:.2f} us per '
              f'object-sample)')
    scipy_ratio()
    startup()


if __name__ == '__main__':
    main()
