"""Integer codes shared by the kernels, the Python API and the ROS messages.

Mode and flag values are mirrored as constants in ``msg/RockingState.msg``; a test parses the
message text and compares, so the two never drift apart.

Compiled code reads each enum through plain-int copies (``F_*``, ``REST``..., ``RISK_*``,
``WHY_*``); every copy is taken from its enum here, so the two cannot drift apart. The array
layouts that hold these codes are in :mod:`rocking_monitor.core.layout`.
"""

from enum import IntEnum, IntFlag


class Mode(IntEnum):
    """Contact mode of a block (spec §3)."""

    REST = 0        #: full contact, stuck
    SLIDE = 1       #: full contact, Coulomb sliding, theta = 0
    ROCK = 2        #: rotating about one bottom corner, corner stuck
    ROCK_SLIDE = 3  #: rotating about one bottom corner, corner slipping
    OVERTURNED = 4  #: absorbing: the overturning criterion was met
    LIFTOFF = 5     #: absorbing: the normal force would turn negative (outside the model)
    STALLED = 6     #: frozen: the solver could not advance (see ``S_STALL_REASON``)


class Flag(IntFlag):
    """Bit flags accumulated in a state (never cleared by the integrator)."""

    NONE = 0
    LIFTOFF = 1            #: normal force reached zero; state frozen there (spec §3.5, D8)
    OVERTURNED = 2         #: overturning criterion met (spec §7, D6)
    SLIP_DIRECTION = 4     #: slip onset with an acceleration against the slip direction (§4)
    ZENO_SETTLED = 8       #: an impact sequence was cut off into full contact (§6, D5)
    ENERGY_UNDEFINED = 16  #: effective gravity g' <= 0, energy ratio undefined (§7)
    IMPACT_FALLBACK = 32   #: algebraic impact law found no consistent branch; incremental used
    LANDED_FLAT = 64       #: an impact landed flat (old corner could not lift, §5.2, D14)
    STALLED = 128          #: the solver could not advance; the object was frozen (D16)
    CORNER_ROCKING = 256   #: both vertical planes rocked at once: outside the planar model


class StallReason(IntEnum):
    """Why an object was frozen in ``Mode.STALLED`` (state slot ``S_STALL_REASON``)."""

    NONE = 0
    SAME_INSTANT = 1  #: more than ``MAX_SAME_INSTANT`` transitions without time advancing
    STEP_UNDERFLOW = 2  #: the adaptive step fell below round-off of the time
    NON_FINITE = 3    #: the state or the excitation turned non-finite (NaN or inf)
    ZENO = 4          #: impacts accumulating at one instant (a Zeno point) that the settle
    #                    rules (``zeno_eps``, ``max_burst_impacts``) were set not to end


# Flag bits as plain ints, for compiled code.
F_LIFTOFF = Flag.LIFTOFF.value
F_OVERTURNED = Flag.OVERTURNED.value
F_SLIP_DIRECTION = Flag.SLIP_DIRECTION.value
F_ZENO_SETTLED = Flag.ZENO_SETTLED.value
F_ENERGY_UNDEFINED = Flag.ENERGY_UNDEFINED.value
F_IMPACT_FALLBACK = Flag.IMPACT_FALLBACK.value
F_LANDED_FLAT = Flag.LANDED_FLAT.value
F_STALLED = Flag.STALLED.value
F_CORNER_ROCKING = Flag.CORNER_ROCKING.value

STALL_SAME_INSTANT = StallReason.SAME_INSTANT.value
STALL_STEP_UNDERFLOW = StallReason.STEP_UNDERFLOW.value
STALL_NON_FINITE = StallReason.NON_FINITE.value
STALL_ZENO = StallReason.ZENO.value
# No-progress guards (D16): more transitions than this at one instant, or more rejected
# adaptive steps in a row than this, freeze the object instead of looping.
MAX_SAME_INSTANT = 16
MAX_REJECTIONS = 64
# Impacts closer together than ZENO_INTERVAL (in the model's time unit), or than
# ZENO_RESOLUTION_ULPS units of round-off of the time where that is coarser, are a Zeno
# sequence's tail, far below any physical time scale: MAX_SAME_INSTANT of them in a row stop
# the run as STALL_ZENO (only reached with the settle rules turned off, D5). The round-off
# alone is no such scale at an epoch stamp: at t = 1.8e9 a million ulps are 0.4, and the
# monitor stopped ordinary rocking as ZENO there.
ZENO_INTERVAL = 1e-9
ZENO_RESOLUTION_ULPS = 64.0
# The monitor's clock counts from its first sample and moves its origin on by whole seconds
# once its time passes this [s] (2^16 s, 18 h): the model's time stays below 2^17 s, where its
# round-off is 1.5e-11 s, however long the node runs.
CLOCK_REBASE_AFTER = 65536.0

# Event kinds in the event log.
EVENT_IMPACT = 0
EVENT_TRANSITION = 1
EVENT_SETTLE = 2

# The same mode values as plain ints, for compiled code.
REST = Mode.REST.value
SLIDE = Mode.SLIDE.value
ROCK = Mode.ROCK.value
ROCK_SLIDE = Mode.ROCK_SLIDE.value
OVERTURNED = Mode.OVERTURNED.value
LIFTOFF = Mode.LIFTOFF.value
STALLED = Mode.STALLED.value
# The across plane's mode of an object without a footprint depth (``STATUS_MODE_ACROSS``;
# ``RockingState.MODE_NOT_MODELLED``).
ACROSS_NOT_MODELLED = 255
# Which vertical plane governs an object's risk (``STATUS_PLANE``; ``RockingState.PLANE_*``).
PLANE_ALONG, PLANE_ACROSS = 0, 1


class Risk(IntEnum):
    """Risk level of an object (mirrored in ``msg/RockingState.msg``)."""

    REST = 0
    ROCKING = 1
    SLIDING = 2
    WARNING = 3
    CRITICAL = 4
    OVERTURNED = 5


RISK_REST = Risk.REST.value
RISK_ROCKING = Risk.ROCKING.value
RISK_SLIDING = Risk.SLIDING.value
RISK_WARNING = Risk.WARNING.value
RISK_CRITICAL = Risk.CRITICAL.value
RISK_OVERTURNED = Risk.OVERTURNED.value


class Why(IntEnum):
    """Why an object is at its risk level (the level in brackets; texts in
    ``monitor.REASON_TEXT``)."""

    REST = 0          #: (REST)
    ROCKING = 1       #: (ROCKING)
    SLIDING = 2       #: (SLIDING)
    WARN_ETA = 3      #: energy ratio over the warning threshold (WARNING)
    WARN_THETA = 4    #: |theta/psi| over the warning threshold (WARNING)
    CLEARANCE = 5     #: slid as far as the clearance (WARNING)
    CRIT_ETA = 6      #: energy ratio over the critical threshold (CRITICAL)
    CRIT_THETA = 7    #: |theta/psi| over the critical threshold (CRITICAL)
    LIFTOFF = 8       #: lift-off, outside the model (CRITICAL)
    OVERTURNED = 9    #: (OVERTURNED)
    STALLED = 10      #: the solver could not advance (WARNING)


WHY_REST = Why.REST.value
WHY_ROCKING = Why.ROCKING.value
WHY_SLIDING = Why.SLIDING.value
WHY_WARN_ETA = Why.WARN_ETA.value
WHY_WARN_THETA = Why.WARN_THETA.value
WHY_CLEARANCE = Why.CLEARANCE.value
WHY_CRIT_ETA = Why.CRIT_ETA.value
WHY_CRIT_THETA = Why.CRIT_THETA.value
WHY_LIFTOFF = Why.LIFTOFF.value
WHY_OVERTURNED = Why.OVERTURNED.value
WHY_STALLED = Why.STALLED.value

# What the monitor made of a sample (its ``verdict``).
ACCEPTED = 0
REJECT_NONFINITE = 1
REJECT_STAMP = 2
REJECT_IMPLAUSIBLE = 3
ACCEPTED_AFTER_GAP = 4  # accepted; the objects restarted from rest here

# How the monitor reads the deck's rotation (``layout.SET_ROTATION``): the w columns are off,
# the angular velocity (a gyro, differentiated) or the angular acceleration.
ROTATION_OFF, ROTATION_RATE, ROTATION_ACCEL = 0, 1, 2

# Option codes (spec §10).
ROCKING_IMPACT_HOUSNER = 0   # D2 default: impulse law at the new corner (Housner for pure rocking)
ROCKING_IMPACT_RATIO = 1     # theta_dot2 = r theta_dot1, slip velocity carried over
ROCKING_IMPACT_UNDAMPED = 2  # r = 1 (§5.5)
ROCKING_IMPACT_PAPER = 3     # D2b: the paper's eqs. 21-31 with e = e_H (eq. 26)

FRICTION_IMPACT_INCREMENTAL = 0  # D3 default: Routh/Stronge incremental impulse
FRICTION_IMPACT_ALGEBRAIC = 1    # eqs. 27-31 in the W-matrix form
FRICTION_IMPACT_NONE = 2         # no slip at impact: the corner stops dead (plastic Housner)

# ROCK_SLIDE's equations (analysis only: the node's schema never offers anything but the spec's)
ROCK_SLIDE_EQS_SPEC = 0              # spec §8: the corrected eqs. 12-15
ROCK_SLIDE_EQS_PRINTED = 1           # the paper's eqs. 14/15 as printed, gamma = 3/4 (eq. 16)
ROCK_SLIDE_EQS_PRINTED_FRICTION = 2  # the spec's, with eq. 15's friction factor S(Theta) cos

OVERTURN_PSI = 0   # D6 default: |theta| >= psi
OVERTURN_FLAT = 1  # |theta| >= pi/2, or lift-off while |theta| > psi

METHOD_RK4 = 0
METHOD_DOPRI5 = 1
METHOD_DOP853 = 2
