"""Impact laws at theta = 0 (spec §5), compiled.

At impact the block rotates about corner O (side ``sigma1``) with ``omega1`` (``sigma1 omega1 <
0``) while O slips with ``v1``. The new corner O' is hit with velocity ``(v_t0, v_n0) = (v1,
2 sigma1 b omega1)``. An impulse ``P = (P_t, P_n)`` per unit mass at O' changes that velocity by
``W P`` (Delassus matrix, §5.1) and the rotation rate by ``3 (sigma1 b P_n + h P_t) / R^2``.

Every law returns ``(omega2, v2, landed_flat, fallback)``: the post-impact rotation rate
[rad/s] and slip velocity of the new pivot O' [m/s]; ``landed_flat`` when the old corner could
not lift (then ``omega2 = 0`` and ``v2`` is the flat block's horizontal velocity, §5.2);
``fallback`` when the algebraic law had no self-consistent branch and the incremental law was
used instead.
"""

import math

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.jit import kernel


@kernel
def delassus(sigma1, P):
    """Inverse-inertia matrix entries ``(W_tt, W_tn, W_nn)`` per unit mass at O' (§5.1)."""
    psi = P[lay.P_PSI]
    s = math.sin(psi)
    co = math.cos(psi)
    return 1.0 + 3.0 * co * co, 3.0 * sigma1 * s * co, 1.0 + 3.0 * s * s


@kernel
def _rotation_change(sigma1, p_t, p_n, P):
    R = P[lay.P_R]
    return 3.0 * (sigma1 * P[lay.P_B] * p_n + P[lay.P_H] * p_t) / (R * R)


@kernel
def impact_no_slip(sigma1, omega1, v1, P):
    """Plastic impact that stops O' dead: ``P = -W^-1 v0`` (Housner for ``v1 = 0``)."""
    w_tt, w_tn, w_nn = delassus(sigma1, P)
    v_t0 = v1
    v_n0 = 2.0 * sigma1 * P[lay.P_B] * omega1
    det = w_tt * w_nn - w_tn * w_tn
    p_t = -(w_nn * v_t0 - w_tn * v_n0) / det
    p_n = -(-w_tn * v_t0 + w_tt * v_n0) / det
    return omega1 + _rotation_change(sigma1, p_t, p_n, P), 0.0


@kernel
def impact_incremental(sigma1, omega1, v1, P):
    """Routh/Stronge incremental impulse with Coulomb friction, plastic corner (§5.3).

    The velocity of O' is piecewise linear in the normal impulse: it slips with
    ``dP_t = -nu mu_k dP_n`` until its slip stops, then sticks if ``|W_tn / W_tt| <= mu_s`` or
    reverses; compression ends at ``v_n = 0``.
    """
    w_tt, w_tn, w_nn = delassus(sigma1, P)
    mu_s = P[lay.P_MU_S_IMPACT]
    mu_k = P[lay.P_MU_K_IMPACT]
    v_t = v1
    v_n = 2.0 * sigma1 * P[lay.P_B] * omega1
    p_t = 0.0
    p_n = 0.0
    for _ in range(4):
        if v_t == 0.0:
            ratio = w_tn / w_tt
            if abs(ratio) <= mu_s:
                dp_n = -v_n * w_tt / (w_tt * w_nn - w_tn * w_tn)
                p_n += dp_n
                p_t -= ratio * dp_n
                v_n = 0.0
                break
            nu = 1.0 if w_tn > 0.0 else -1.0
        else:
            nu = 1.0 if v_t > 0.0 else -1.0
        dv_t = w_tn - nu * mu_k * w_tt
        dv_n = w_nn - nu * mu_k * w_tn
        dp_end = -v_n / dv_n
        if v_t != 0.0 and nu * dv_t < 0.0:
            dp_stop = -v_t / dv_t
            if dp_stop < dp_end:
                p_n += dp_stop
                p_t -= nu * mu_k * dp_stop
                v_n += dv_n * dp_stop
                v_t = 0.0
                continue
        p_n += dp_end
        p_t -= nu * mu_k * dp_end
        v_t += dv_t * dp_end
        v_n = 0.0
        break
    return omega1 + _rotation_change(sigma1, p_t, p_n, P), v_t


@kernel
def impact_algebraic(sigma1, omega1, v1, e_c, P):
    """The paper's eqs. 21-31 in W-matrix form, with corner restitution ``e_c``.

    Stick if the impulse that brings O' to ``(0, -e_c v_n0)`` satisfies ``|P_t| <= mu_s P_n``
    (eq. 27 with its inequality the right way round). Otherwise slip with ``P_t = -nu' mu_k P_n``
    where ``nu'`` must equal the sign of the post-impact slip velocity (eqs. 28-31). Returns
    ``(omega2, v2, consistent)``; ``consistent`` is False when no slip branch is
    self-consistent.
    """
    w_tt, w_tn, w_nn = delassus(sigma1, P)
    mu_s = P[lay.P_MU_S_IMPACT]
    mu_k = P[lay.P_MU_K_IMPACT]
    v_t0 = v1
    v_n0 = 2.0 * sigma1 * P[lay.P_B] * omega1
    target_n = -(1.0 + e_c) * v_n0
    det = w_tt * w_nn - w_tn * w_tn
    p_t = (w_nn * (-v_t0) - w_tn * target_n) / det
    p_n = (-w_tn * (-v_t0) + w_tt * target_n) / det
    if p_n > 0.0 and abs(p_t) <= mu_s * p_n:
        return omega1 + _rotation_change(sigma1, p_t, p_n, P), 0.0, True
    found = 0
    best_omega = 0.0
    best_v = 0.0
    for nu in (1.0, -1.0):
        pn = target_n / (w_nn - nu * mu_k * w_tn)
        pt = -nu * mu_k * pn
        v_t2 = v_t0 + w_tt * pt + w_tn * pn
        if pn > 0.0 and v_t2 * nu > 0.0:
            found += 1
            best_omega = omega1 + _rotation_change(sigma1, pt, pn, P)
            best_v = v_t2
    if found == 1:
        return best_omega, best_v, True
    return 0.0, 0.0, False


@kernel
def apply_impact(sigma1, omega1, v1, P):
    """Post-impact ``(omega2, v2, landed_flat, fallback)`` for the configured law (D2, D3)."""
    law = P[lay.P_ROCKING_IMPACT]
    fallback = False
    if law == c.ROCKING_IMPACT_RATIO or law == c.ROCKING_IMPACT_UNDAMPED:
        omega2 = P[lay.P_RATIO] * omega1
        v2 = v1
    elif law == c.ROCKING_IMPACT_PAPER:
        omega2, v2, ok = impact_algebraic(sigma1, omega1, v1, P[lay.P_E_CORNER], P)
        if not ok:
            omega2, v2 = impact_incremental(sigma1, omega1, v1, P)
            fallback = True
    else:
        friction = P[lay.P_FRICTION_IMPACT]
        if friction == c.FRICTION_IMPACT_NONE or P[lay.P_MU_S_IMPACT] == math.inf:
            omega2, v2 = impact_no_slip(sigma1, omega1, v1, P)
        elif friction == c.FRICTION_IMPACT_ALGEBRAIC:
            omega2, v2, ok = impact_algebraic(sigma1, omega1, v1, 0.0, P)
            if not ok:
                omega2, v2 = impact_incremental(sigma1, omega1, v1, P)
                fallback = True
        else:
            omega2, v2 = impact_incremental(sigma1, omega1, v1, P)
    if omega2 * omega1 > 0.0 or omega1 == 0.0:
        return omega2, v2, False, fallback
    # The old corner cannot lift: the block lands flat (§5.2, D14).
    x_dot1 = v1 - P[lay.P_H] * omega1
    y_dot1 = sigma1 * P[lay.P_B] * omega1
    mu = P[lay.P_MU_K_IMPACT]
    cut = abs(x_dot1) if mu == math.inf else min(abs(x_dot1), mu * abs(y_dot1))
    x_dot2 = x_dot1 - math.copysign(cut, x_dot1)
    return 0.0, x_dot2, True, fallback
