"""At rest through a sample interval the step loop is only counted (integrator._rest_holds):
exact, because REST's margins are concave in time on a linear segment. Checked against the
full loop, which a recording run always takes, on segments from far inside REST to the edge
of its threshold (tipping, sliding, the deck's rotation, a_h through zero, g' near zero)."""

import math

import numpy as np

from rocking_monitor.core import Block, ModelOptions
from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.block import parameter_vector
from rocking_monitor.core.kernels.drivers import no_buffers, segment
from rocking_monitor.core.kernels.initial import rest_state
from rocking_monitor.core.kernels.integrator import advance

G = 9.80665


def _both(P, exc, t0, t1):
    """The state after [t0, t1] from rest: without buffers (the fast path may run) and with
    them (never)."""
    fast = rest_state(P, exc, t0)
    slow = fast.copy()
    advance(fast, P, exc, t1, *no_buffers(), 1)
    out = np.zeros((100000, lay.SERIES_COLS))
    evlog = np.zeros((1000, lay.EVENT_COLS))
    counters = np.zeros(lay.N_BUF, dtype=np.int64)
    assert advance(slow, P, exc, t1, out, evlog, counters, 1) == 0
    return fast, slow


def test_rest_counted_equals_rest_stepped_up_to_the_threshold():
    rng = np.random.default_rng(7)
    block = Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)
    P = parameter_vector(block, ModelOptions())
    k = block.width / block.height  # b/h: tipping at a_h = k g' (REST holds below it)
    stayed = moved = 0
    for _ in range(3000):
        t0 = rng.uniform(0.0, 100.0)
        t1 = t0 + rng.choice([0.001, 0.005, 0.25, 1.0])
        # amplitudes clustered at the threshold: a share of k g from 0 to 1.02
        edge = rng.choice([rng.uniform(0.0, 1.02), 1.0 - 10.0 ** rng.uniform(-12, -1)])
        a_h = rng.choice([-1.0, 1.0], 2) * edge * k * G * rng.uniform(0.5, 1.0, 2)
        a_v = rng.choice([0.0, 1.0]) * rng.uniform(-0.999 * G, 0.5 * G, 2)
        r = rng.choice([0.0, 1.0]) * rng.normal(0.0, 0.3, 2)
        exc = segment(t0, a_h[0], a_v[0], t1, a_h[1], a_v[1], r[0], r[1])
        fast, slow = _both(P, exc, t0, t1)
        np.testing.assert_array_equal(fast, slow)
        if slow[lay.S_MODE] == c.REST:
            stayed += 1
        else:
            moved += 1
    assert stayed > 1000 and moved > 300  # both sides of the threshold were met


def test_the_counted_loop_takes_the_full_loops_steps():
    block = Block(1.0, 4.0, mu_s=0.35, mu_k=0.3)
    P = parameter_vector(block, ModelOptions())
    exc = segment(1797927000.0, 0.1, 0.0, 1797927000.25, -0.1, 0.0)
    fast, slow = _both(P, exc, 1797927000.0, 1797927000.25)
    assert fast[lay.S_STEPS] == slow[lay.S_STEPS] >= math.ceil(0.25 / P[lay.P_STEP])
    assert fast[lay.S_T] == 1797927000.25 and fast[lay.S_MODE] == c.REST
