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


# Flag bits as plain ints, for compiled code.
F_LIFTOFF = 1
F_OVERTURNED = 2
F_SLIP_DIRECTION = 4
F_ZENO_SETTLED = 8
F_ENERGY_UNDEFINED = 16
F_IMPACT_FALLBACK = 32
F_LANDED_FLAT = 64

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

# Option codes (spec §10).
ROCKING_IMPACT_HOUSNER = 0   # D2 default: impulse law at the new corner (Housner for pure rocking)
ROCKING_IMPACT_RATIO = 1     # theta_dot2 = r theta_dot1, slip velocity carried over
ROCKING_IMPACT_UNDAMPED = 2  # r = 1 (§5.5)
ROCKING_IMPACT_PAPER = 3     # D2b: the paper's eqs. 21-31 with e = e_H (eq. 26)

FRICTION_IMPACT_INCREMENTAL = 0  # D3 default: Routh/Stronge incremental impulse
FRICTION_IMPACT_ALGEBRAIC = 1    # eqs. 27-31 in the W-matrix form
FRICTION_IMPACT_NONE = 2         # no slip at impact: the corner stops dead (plastic Housner)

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
S_BURST_N = 18     # impacts in the burst (within one step length of S_BURST_T)
N_STATE = 19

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
P_MAX_IMPACTS_STEP = 22  # settle when more impacts than this fall in one step
P_THETA_TOL = 23   # event tolerance on theta [rad]
P_V_TOL = 24       # event tolerance on slip velocity [m/s]
P_F_TOL = 25       # event tolerance on force margins per unit mass [m/s^2]
N_PARAM = 26
