"""What happens at a located event (spec §4-§7): impact, settle, slip stop, onset, overturn,
lift-off. Detection and location are in :mod:`~rocking_monitor.core.kernels.detect`."""

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.impact import apply_impact
from rocking_monitor.core.kernels.jit import kernel
from rocking_monitor.core.kernels.transitions import (
    select_flat,
    select_rock_or_rock_slide,
    slip_onset,
)


@kernel
def apply_event(j, mode, sigma, nu, th, om, v, t, burst_t, burst_n, exc, P):
    """Apply event ``j`` (``codes.EV_*``) located at time ``t`` [s] to the state.

    Returns ``(kind, mode, sigma, nu, theta, omega, v, flags, impact, significant, burst_t,
    burst_n)``: the event kind (``codes.EVENT_*``), the new mode and state, the flags to add,
    whether it was an impact and a significant one (pre-impact ``|dTheta/dtau|`` at least
    ``P_SIG_IMPACT``), and the impact burst (its first impact's time and its count; an impact
    more than ``P_BURST_WINDOW`` after the burst's first starts a new one).
    """
    flags = 0
    impact = False
    significant = False
    kind = c.EVENT_TRANSITION
    if j == lay.EV_IMPACT:
        kind = c.EVENT_IMPACT
        impact = True
        if burst_n == 0 or t - burst_t > P[lay.P_BURST_WINDOW]:
            burst_t = t
            burst_n = 0
        burst_n += 1
        significant = abs(om) / (P[lay.P_P] * P[lay.P_PSI]) >= P[lay.P_SIG_IMPACT]
        om2, v2, landed, fallback = apply_impact(sigma, om, v, P)
        th = 0.0  # the impact laws hold at theta = 0; the located residual is ~1e-12 psi
        if fallback:
            flags |= c.F_IMPACT_FALLBACK
        if landed:
            flags |= c.F_LANDED_FLAT
            om = 0.0
            v = v2
            mode, sigma, nu, fl = select_flat(v, t, exc, P)
            flags |= fl
        elif (abs(om2) / (P[lay.P_P] * P[lay.P_PSI]) < P[lay.P_ZENO]
              or burst_n > P[lay.P_MAX_BURST]):
            kind = c.EVENT_SETTLE
            flags |= c.F_ZENO_SETTLED
            burst_n = 0
            om = 0.0
            v = v2
            mode, sigma, nu, fl = select_flat(v, t, exc, P)
            flags |= fl
        else:
            sigma = -sigma
            om = om2
            v = v2
            if v2 == 0.0:
                mode, nu, fl = select_rock_or_rock_slide(sigma, th, om, t, exc, P)
                flags |= fl
            else:
                mode = c.ROCK_SLIDE
                nu = 1.0 if v2 > 0.0 else -1.0
    elif j == lay.EV_OVERTURN:
        mode = c.OVERTURNED
        flags |= c.F_OVERTURNED
    elif j == lay.EV_SLIP_STOP:
        v = 0.0
        if mode == c.SLIDE:
            mode, sigma, nu, fl = select_flat(0.0, t, exc, P)
        else:
            mode, nu, fl = select_rock_or_rock_slide(sigma, th, om, t, exc, P)
        flags |= fl
    elif j == lay.EV_MARGIN_A:
        if mode == c.REST:
            mode, sigma, nu, fl = select_flat(0.0, t, exc, P)
        else:
            mode = c.ROCK_SLIDE
            nu, fl = slip_onset(sigma, th, om, t, exc, P)
        flags |= fl
    else:
        if P[lay.P_OVERTURN] == c.OVERTURN_FLAT and abs(th) > P[lay.P_PSI]:
            mode = c.OVERTURNED
            flags |= c.F_OVERTURNED
        else:
            mode = c.LIFTOFF
            flags |= c.F_LIFTOFF
    return (kind, mode, sigma, nu, th, om, v, flags, impact, significant, burst_t, burst_n)
