"""Sweep benchmark: a paper-resolution bifurcation diagram (A_h from 1 to 10 in steps of
0.05, Omega = 10, 300 transient and 200 sampled periods per point) on 1 and 2 local worker
processes, and the speed-up. Prints figures; asserts nothing."""

import os
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from rocking_monitor.analysis.case import Case  # noqa: E402
from rocking_monitor.analysis.sweep import RunLengths, bifurcation  # noqa: E402


def main() -> None:
    values = np.round(np.arange(1.0, 10.0 + 1e-9, 0.05), 10)
    lengths = RunLengths(300, 200)
    base = Case(Omega=10.0)
    bifurcation(base, 'A_h', values[:2], RunLengths(2, 2), workers=1)  # warm the cache
    times = {}
    for workers in (1, 2):
        t0 = time.perf_counter()
        res = bifurcation(base, 'A_h', values, lengths, workers=workers)
        times[workers] = time.perf_counter() - t0
        kinds, counts = np.unique(res.labels(), return_counts=True)
        print(f'{values.size} points x {lengths.n_transient + lengths.n_sampled} periods, '
              f'{workers} worker(s): {times[workers]:.1f} s (target < 15 s); '
              + ', '.join(f'{k} x{n}' for k, n in zip(kinds, counts)))
    print(f'speed-up 1 -> 2 workers: {times[1] / times[2]:.2f}x on {os.cpu_count()} cores '
          f'(each worker process starts in about 0.6 s: imports and the numba cache)')
    long = RunLengths(1500, 500)
    for workers in (1, 2):
        t0 = time.perf_counter()
        bifurcation(base, 'A_h', values, long, workers=workers)
        times[workers] = time.perf_counter() - t0
    print(f'longer points ({long.n_transient + long.n_sampled} periods): 1 worker '
          f'{times[1]:.1f} s, 2 workers {times[2]:.1f} s, speed-up {times[1] / times[2]:.2f}x')


if __name__ == '__main__':
    main()
