"""Integer codes shared by the kernels, the Python API and the ROS messages.

Mode and flag values are mirrored as constants in ``msg/RockingState.msg``; a test parses the
message text and compares, so the two never drift apart.

The kernels keep each object's state in a flat float64 vector (``S_*`` indices) and its
parameters in another (``P_*`` indices), so a batch of objects is a 2-D array that compiled code
can loop over without Python objects.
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


class StallReason(IntEnum):
    """Why an object was frozen in ``Mode.STALLED`` (state slot ``S_STALL_REASON``)."""

    NONE = 0
    SAME_INSTANT = 1  #: more than ``MAX_SAME_INSTANT`` transitions without time advancing
    STEP_UNDERFLOW = 2  #: the adaptive step fell below round-off of the time
    NON_FINITE = 3    #: the state or the excitation turned non-finite (NaN or inf)
    ZENO = 4          #: impacts accumulating at one instant (a Zeno point) that the settle
    #                    rules (``zeno_eps``, ``max_burst_impacts``) were set not to end


# Flag bits as plain ints, for compiled code.
F_LIFTOFF = 1
F_OVERTURNED = 2
F_SLIP_DIRECTION = 4
F_ZENO_SETTLED = 8
F_ENERGY_UNDEFINED = 16
F_IMPACT_FALLBACK = 32
F_LANDED_FLAT = 64
F_STALLED = 128

STALL_SAME_INSTANT = 1
STALL_STEP_UNDERFLOW = 2
STALL_NON_FINITE = 3
STALL_ZENO = 4
# No-progress guards (D16): more transitions than this at one instant, or more rejected
# adaptive steps in a row than this, freeze the object instead of looping.
MAX_SAME_INSTANT = 16
MAX_REJECTIONS = 64
# Impacts closer together than this many units of round-off of the time are a Zeno
# sequence's tail, far below any physical time scale: MAX_SAME_INSTANT of them in a row stop
# the run as STALL_ZENO (only reached with the settle rules turned off, D5).
ZENO_RESOLUTION_ULPS = 1e6

# Event kinds in the event log.
EVENT_IMPACT = 0
EVENT_TRANSITION = 1
EVENT_SETTLE = 2

# The same mode values as plain ints, for compiled code.
REST = 0
SLIDE = 1
ROCK = 2
ROCK_SLIDE = 3
OVERTURNED = 4
LIFTOFF = 5
STALLED = 6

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

# State vector layout.
S_T = 0            # time [s]
S_THETA = 1        # rotation [rad], > 0 pivots on the left (-x) corner
S_OMEGA = 2        # theta_dot [rad/s]
S_U = 3            # base position u [m] (continuous through impacts, spec §0)
S_V = 4            # base (pivot slip) velocity u_dot [m/s]
S_MODE = 5         # Mode
S_SIGMA = 6        # pivot side: +1 left corner, -1 right corner
S_NU = 7           # slip direction: +1, -1 (0 when not slipping)
S_IMPACTS = 8      # impact count
S_SIG_IMPACTS = 9  # significant impacts (pre-impact |Theta'| >= threshold)
S_FLAGS = 10       # Flag bits
S_MAX_THETA_NORM = 11  # max |theta/psi| seen
S_MAX_ETA = 12     # max energy ratio E/E_crit seen
S_U0 = 13          # base position at the start, for the net slide u - u0 [m]
S_EVENT_T = 14     # time of the last transition or impact [s]
S_DT_NEXT = 15     # adaptive integrator: next trial step [s]
S_STEPS = 16       # integration steps taken
S_BURST_T = 17     # time of the first impact of the current impact burst [s]
S_BURST_N = 18     # impacts in the burst (within P_BURST_WINDOW of S_BURST_T)
S_MAX_SLIDE = 19   # max |u - u0| seen [m]
S_STALL_REASON = 20  # StallReason of the last stall (0: never stalled)
N_STATE = 21

# Parameter vector layout (all SI).
P_B = 0            # half width b [m]
P_H = 1            # half height h [m]
P_R = 2            # half diagonal R [m]
P_PSI = 3          # slenderness angle psi [rad]
P_G = 4            # gravity g [m/s^2]
P_P = 5            # frequency parameter p = sqrt(3 g / 4R) [rad/s]
P_MU_S = 6
P_MU_K = 7
P_MU_S_IMPACT = 8
P_MU_K_IMPACT = 9
P_ROCKING_IMPACT = 10
P_RATIO = 11       # rocking-impact ratio r (ROCKING_IMPACT_RATIO / UNDAMPED)
P_FRICTION_IMPACT = 12
P_E_CORNER = 13    # corner restitution in the impulse laws (0; e_H for the paper law)
P_OVERTURN = 14
P_THETA_OV = 15    # overturning angle [rad]
P_STEP = 16        # fixed step or maximum step [s]
P_METHOD = 17
P_RTOL = 18
P_ATOL = 19
P_ZENO = 20        # settle when |Theta'| after an impact is below this
P_SIG_IMPACT = 21  # pre-impact |Theta'| that makes an impact significant
P_MAX_BURST = 22   # settle when more impacts than this fall within P_BURST_WINDOW
P_THETA_TOL = 23   # event tolerance on theta [rad]
P_V_TOL = 24       # event tolerance on slip velocity [m/s]
P_F_TOL = 25       # event tolerance on force margins per unit mass [m/s^2]
P_BURST_WINDOW = 26  # the burst's window [s] (physical time, not the step)
P_EXC_STEPS = 27   # steps per period of the fastest harmonic excitation (the step bound)
P_ROCK_SLIDE_EQS = 28  # ROCK_SLIDE_EQS_*
N_PARAM = 29

# Event functions, in the order the stage returns them (positive while nothing happens).
EV_IMPACT = 0      # sigma theta
EV_OVERTURN = 1    # theta_ov - sigma theta
EV_SLIP_STOP = 2   # nu v
EV_MARGIN_A = 3    # friction / tipping margin of the mode [m/s^2]
EV_MARGIN_B = 4    # normal-force margin of the mode [m/s^2]
N_EVENTS = 5

# What a stage returns: the derivatives of (theta, omega, u, v), then the event values.
G_DTH = 0
G_DOM = 1
G_DU = 2
G_DV = 3
G_EV = 4           # G_EV + EV_* is that event's value
N_STAGE = G_EV + N_EVENTS

# What a step returns: the new state, the error norm, the event minima over the interior
# stages and where in the step (fraction c of dt) each was taken, and the deck at the end.
R_TH = 0
R_OM = 1
R_U = 2
R_V = 3
R_ERR = 4
R_MIN = 5          # R_MIN + EV_*: the interior minimum
R_MIN_AT = R_MIN + N_EVENTS  # R_MIN_AT + EV_*: its stage's c in [0, 1]
R_AH = R_MIN_AT + N_EVENTS
R_G = R_AH + 1
R_PHIDD = R_AH + 2
N_STEP = R_AH + 3

# Rows of the series buffer (``out``) and the event log (``evlog``).
OUT_T, OUT_THETA, OUT_OMEGA, OUT_U, OUT_V, OUT_MODE, OUT_SIGMA, OUT_NU = range(8)
OUT_COLS = 8
(EV_LOG_T, EV_LOG_KIND, EV_LOG_MODE_FROM, EV_LOG_MODE_TO, EV_LOG_THETA, EV_LOG_OMEGA_PRE,
 EV_LOG_OMEGA_POST, EV_LOG_V_PRE, EV_LOG_V_POST, EV_LOG_SIGMA) = range(10)
EVENT_COLS = 10
