"""Dormand-Prince 8(5,3) step (Hairer's DOP853), compiled: the high-order adaptive option.

The tableau is Hairer, Norsett and Wanner's (Solving ODEs I, sec. II.10), the one scipy's
``DOP853`` uses, to double precision. The error norm is theirs too: the 5th-order estimate
scaled by the 3rd-order one, ``|h| e5^2 / sqrt((e5^2 + 0.01 e3^2) n)`` with the per-component
scale ``atol + rtol max(|y0|, |y1|)``, so a tolerance means the same here as in scipy. A step
costs eleven new stages; the slope at its result is the integrator's end-of-step evaluation,
which the next step reuses as its first stage (twelve evaluations a step, as in scipy).
"""

import math

import numpy as np

from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.jit import kernel
from rocking_monitor.core.kernels.stages import deck_inlined as deck
from rocking_monitor.core.kernels.stages import stage_inlined as stage

_C = np.array([
    0.0, 0.05260015195876773, 0.0789002279381516, 0.1183503419072274, 0.2816496580927726,
    0.3333333333333333, 0.25, 0.3076923076923077, 0.6512820512820513, 0.6, 0.8571428571428571,
    1.0
])
_A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.05260015195876773, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.0197250569845379, 0.0591751709536137, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
     0.0],
    [0.02958758547680685, 0.0, 0.08876275643042054, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
     0.0],
    [0.2413651341592667, 0.0, -0.8845494793282861, 0.924834003261792, 0.0, 0.0, 0.0, 0.0,
     0.0, 0.0, 0.0, 0.0],
    [0.037037037037037035, 0.0, 0.0, 0.17082860872947386, 0.12546768756682242, 0.0, 0.0,
     0.0, 0.0, 0.0, 0.0, 0.0],
    [0.037109375, 0.0, 0.0, 0.17025221101954405, 0.06021653898045596, -0.017578125, 0.0,
     0.0, 0.0, 0.0, 0.0, 0.0],
    [0.03709200011850479, 0.0, 0.0, 0.17038392571223998, 0.10726203044637328,
     -0.015319437748624402, 0.008273789163814023, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.6241109587160757, 0.0, 0.0, -3.3608926294469414, -0.868219346841726,
     27.59209969944671, 20.154067550477894, -43.48988418106996, 0.0, 0.0, 0.0, 0.0],
    [0.47766253643826434, 0.0, 0.0, -2.4881146199716677, -0.590290826836843,
     21.230051448181193, 15.279233632882423, -33.28821096898486, -0.020331201708508627,
     0.0, 0.0, 0.0],
    [-0.9371424300859873, 0.0, 0.0, 5.186372428844064, 1.0914373489967295,
     -8.149787010746927, -18.52006565999696, 22.739487099350505, 2.4936055526796523,
     -3.0467644718982196, 0.0, 0.0],
    [2.273310147516538, 0.0, 0.0, -10.53449546673725, -2.0008720582248625,
     -17.9589318631188, 27.94888452941996, -2.8589982771350235, -8.87285693353063,
     12.360567175794303, 0.6433927460157636, 0.0],
])
_B = np.array([
    0.054293734116568765, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003,
    -5.801203960010585, 0.3111643669578199, -0.1521609496625161, 0.20136540080403034,
    0.04471061572777259
])
_E3 = np.array([
    -0.18980075407240762, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003,
    -5.801203960010585, -0.4226823213237919, -0.1521609496625161, 0.20136540080403034,
    0.02265179219836082
])
_E5 = np.array([
    0.01312004499419488, 0.0, 0.0, 0.0, 0.0, -1.2251564463762044, -0.4957589496572502,
    1.6643771824549864, -0.35032884874997366, 0.3341791187130175, 0.08192320648511571,
    -0.022355307863886294
])


@kernel
def _combine(K, coef, k):
    """``sum_i coef[i] K[i, k]`` over the twelve stages."""
    acc = 0.0
    for i in range(12):
        acc += coef[i] * K[i, k]
    return acc


@kernel
def dop853_step(s, dt, exc, P):
    """One DOP853 step of size ``dt`` [s] from the step start ``s`` (a ``StepStart``: the
    first slope is known). Returns the same ``layout.N_STEP`` values as ``rk4_step``: the new
    state, the scaled error norm (``<= 1`` means accept), the minimum of each event function
    over the interior stages (the last stage, at the step's end, included) and its stage's
    ``c``, and the deck at ``t + dt``."""
    mode, sigma, nu, th, om, u, v, t, k1th, k1om, k1u, k1v = s
    K = np.empty((12, 4))
    K[0, 0] = k1th
    K[0, 1] = k1om
    K[0, 2] = k1u
    K[0, 3] = k1v
    ah_1, g_1, r_1 = deck(exc, t + dt, P)
    gi = go = gs = ea = eb = math.inf
    ci = co = cs = ca = cb = 0.5
    for i in range(1, 12):
        s0 = s1 = s3 = 0.0
        for j in range(i):
            a = _A[i, j]
            if a != 0.0:
                s0 += a * K[j, 0]
                s1 += a * K[j, 1]
                s3 += a * K[j, 3]
        if _C[i] == 1.0:
            ah, g, r = ah_1, g_1, r_1
        else:
            ah, g, r = deck(exc, t + _C[i] * dt, P)
        x, y, z, w, gi_i, go_i, gs_i, ea_i, eb_i = stage(
            mode, sigma, nu, th + dt * s0, om + dt * s1, v + dt * s3, ah, g, r, P)
        K[i, 0] = x
        K[i, 1] = y
        K[i, 2] = z
        K[i, 3] = w
        # the minima and where they were taken, so a dip can be probed at its stage
        if gi_i < gi:
            gi, ci = gi_i, _C[i]
        if go_i < go:
            go, co = go_i, _C[i]
        if gs_i < gs:
            gs, cs = gs_i, _C[i]
        if ea_i < ea:
            ea, ca = ea_i, _C[i]
        if eb_i < eb:
            eb, cb = eb_i, _C[i]
    rtol = P[lay.P_RTOL]
    atol = P[lay.P_ATOL]
    th1 = th + dt * _combine(K, _B, 0)
    om1 = om + dt * _combine(K, _B, 1)
    u1 = u + dt * _combine(K, _B, 2)
    v1 = v + dt * _combine(K, _B, 3)
    e5 = 0.0
    e3 = 0.0
    for k, y0, y1 in ((0, th, th1), (1, om, om1), (2, u, u1), (3, v, v1)):
        sc = atol + rtol * max(abs(y0), abs(y1))
        e5 += (_combine(K, _E5, k) / sc) ** 2
        e3 += (_combine(K, _E3, k) / sc) ** 2
    err = 0.0
    if e5 > 0.0 or e3 > 0.0:
        err = abs(dt) * e5 / math.sqrt((e5 + 0.01 * e3) * 4.0)
    return (th1, om1, u1, v1, err, gi, go, gs, ea, eb, ci, co, cs, ca, cb, ah_1, g_1, r_1)
