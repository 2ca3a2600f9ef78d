"""The hard cases for event detection, and their fine RK4 references (shared by the tests
and ``bench/bench_core.py``, which quotes speed only for settings that pass them all)."""

from __future__ import annotations

import functools

import numpy as np

from rocking_monitor.core import Block, Harmonic, ModelOptions, Sampled, simulate

PAPER = Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)
SLIPPY = Block(1.0, 4.0, mu_s=0.28, mu_k=0.252)  # mu_s just above b/h: slips while rocking
CREEPING = Block(1.0, 4.0, mu_s=0.27, mu_k=0.243)


def _sampled_record() -> Sampled:
    t = np.arange(0.0, 20.0, 0.01)
    rng = np.random.default_rng(1)
    a_h = 1.2 * sum(rng.uniform(0.5, 1.5) * np.sin(w * t + rng.uniform(0.0, 6.0))
                    for w in (2.0, 3.1, 4.7, 7.3))
    return Sampled(t, a_h, 0.5 * np.sin(5.1 * t))


CASES = {
    # 187 impacts; the period (0.4 tau) is shorter than a 0.5 or 2.0 tau step
    'period_shorter_than_step': (PAPER, Harmonic.paper(PAPER, A_h=3.0, Omega=15.708), 20.0,
                                 {}),
    'brief_slip_onsets': (CREEPING, Harmonic.paper(CREEPING, A_h=1.6, Omega=3.0), 6.0, {}),
    'short_rock_slide_episodes': (SLIPPY, Harmonic.paper(SLIPPY, A_h=1.6, Omega=3.0), 6.0, {}),
    'chattering_settle': (PAPER.with_(restitution=0.7), Harmonic(0.0, 1.0), 8.0,
                          {'theta0': 0.3 * PAPER.psi}),
    'liftoff': (PAPER, Harmonic.paper(PAPER, A_h=0.5, Omega=5.0, A_v=1.2 / PAPER.psi), 5.0, {}),
    'overturning': (PAPER, Harmonic.paper(PAPER, A_h=4.0, Omega=2.0), 10.0, {}),
    'vertical_excitation': (PAPER, Harmonic.paper(PAPER, A_h=3.0, Omega=10.0, A_v=2.5), 5.0,
                            {}),
    'sampled_input': (PAPER, _sampled_record(), 20.0, {}),
}


@functools.cache
def fine_reference(name: str):
    block, exc, t_end, kwargs = CASES[name]
    return simulate(block, exc, t_end, ModelOptions(step_tau=0.001), **kwargs)


def sequence(run) -> list[tuple[int, int, int]]:
    e = run.events
    return list(zip(e.kind.tolist(), e.mode_from.tolist(), e.mode_to.tolist()))



def failing_cases(options: ModelOptions, t_tol: float) -> list[str]:
    """The cases where ``options`` do not give the fine run's event sequence, with event
    times within ``t_tol`` [s]."""
    failed = []
    for name, (block, exc, t_end, kwargs) in CASES.items():
        ref = fine_reference(name)
        run = simulate(block, exc, t_end, options, **kwargs)
        if sequence(run) != sequence(ref) or np.max(
                np.abs(run.events.t - ref.events.t), initial=0.0) > t_tol:
            failed.append(name)
    return failed
