"""Alert annunciation: the risk level an operator is told, from the model's instantaneous one.

The instantaneous level of a rocking object swings with every half cycle: ``|theta/psi|``
passes zero twice a cycle and the energy ratio drops at each impact, so an object rocking near
a threshold would raise and clear WARNING several times a second. Alarm-management practice
(ISA-18.2, EEMUA 191) gives an alarm a deadband and on/off delays; here:

* a rise is annunciated once the instantaneous level has stayed above the annunciated one for
  ``on_delay`` [s] (0: at once); a rise to CRITICAL or OVERTURNED is never delayed;
* a fall is annunciated once the *clearing* level has stayed below the annunciated one for
  ``off_delay`` [s]; the clearing level is the level with every threshold (energy, theta/psi,
  clearance) lowered by the relative ``deadband``, so a measure hovering at a threshold does
  not clear it. The level falls to the clearing level.

Arrays: ``rows`` (m, n, STATUS_COLS) the monitor's output rows of accepted samples, in order;
``clear_objects`` (n, OBJ_COLS) the object rows with the lowered thresholds; ``state``
(n, ALARM_COLS) carried between calls (``ALARM_LEVEL`` -1 before the first sample); ``levels`` int8
(m, n) receives the annunciated level after each sample; ``changes`` int64 (m * n, 4) the
changes (sample, object, level, previous level; previous 0 at an object's first sample).
"""

import math

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels import monitor_kernel as k
from rocking_monitor.core.kernels.jit import inline_kernel, kernel


@inline_kernel
def _held(st, since, t, delay):
    """True once a condition that holds at ``t`` [s] has held for ``delay`` [s]; the time
    it started is kept in ``st[since]`` (NaN: not holding before). A ``t`` before it (the
    deck's clock stepped back, see ``monitor_kernel.behind_run``) starts the hold again:
    kept, it would hold an alert until the clock came back to where it had been."""
    if math.isnan(st[since]) or t < st[since]:
        st[since] = t
    return t - st[since] >= delay


@kernel
def annunciate(rows, clear_objects, on_delay, off_delay, state, levels, changes):
    """Annunciated levels of ``rows`` into ``levels``, their changes into ``changes`` (see
    the module docstring). Returns the number of changes."""
    count = 0
    for j in range(rows.shape[0]):
        for i in range(rows.shape[1]):
            row = rows[j, i]
            st = state[i]
            t = row[lay.STATUS_T]
            raw = int(row[lay.STATUS_RISK])
            level = int(st[lay.ALARM_LEVEL])
            if level < 0:
                level = raw
            elif raw > level:
                st[lay.ALARM_DOWN_SINCE] = math.nan
                if raw >= c.RISK_CRITICAL or _held(st, lay.ALARM_UP_SINCE, t, on_delay):
                    level = raw
                    st[lay.ALARM_UP_SINCE] = math.nan
            else:
                st[lay.ALARM_UP_SINCE] = math.nan
                clearing, _, _ = k.row_risk(row, clear_objects[i])
                clearing = max(clearing, raw)
                if clearing < level:
                    if _held(st, lay.ALARM_DOWN_SINCE, t, off_delay):
                        level = clearing
                        st[lay.ALARM_DOWN_SINCE] = math.nan
                else:
                    st[lay.ALARM_DOWN_SINCE] = math.nan
            before = int(st[lay.ALARM_LEVEL])
            if level != before:
                changes[count, 0] = j
                changes[count, 1] = i
                changes[count, 2] = level
                changes[count, 3] = max(before, 0)
                count += 1
            st[lay.ALARM_LEVEL] = level
            levels[j, i] = level
    return count
