"""Every array layout of the compiled kernels, in one place.

The kernels keep each object's state, its parameters, the deck's excitation and every result
in flat float64 vectors and tables, so a batch of objects is a 2-D array that compiled code
loops over without Python objects. A slot's index is named here once, with its unit; each
prefix has one meaning:

=============  ==============================================================================
``S_``         a model state vector (``N_STATE``)
``P_``         a model parameter vector (``N_PARAM``), SI
``EXC_``       an excitation vector (``EXC_LEN``): harmonic or one linear segment of samples
``EV_``        the event functions, in the order a stage returns them (``N_EVENTS``)
``G_``         what a stage returns (``N_STAGE``)
``R_``         what a step returns (``N_STEP``)
``SERIES_``    a row of the integrator's time series (``SERIES_COLS``)
``EV_LOG_``    a row of the event log (``EVENT_COLS``)
``BUF_``       the buffer fill counters of a run (``N_BUF``)
``STROBE_``    a row of stroboscopic samples (``STROBE_COLS``)
``OBJ_``       a monitored object's row (``OBJ_COLS``): yaw, thresholds, clearance
``SET_``       the monitor's input settings (``SET_COLS``)
``LAST_``      an object's last accepted sample (``LAST_COLS``)
``DECK_``      the deck stream at the last accepted sample: rotation, clock origin
``CNT_``       the monitor's sample counters (``N_COUNTERS``, int64)
``STATUS_``    an object's status after a sample (``STATUS_COLS``): the monitor's output row
``ALARM_``     an object's annunciation state (``ALARM_COLS``)
``RES_``       a forecast member's outcome for one object (``RES_COLS``)
``CH_``        a deck channel of the forecast's futures
=============  ==============================================================================

Codes stored in these slots (modes, flags, risk levels, options) are in
:mod:`rocking_monitor.core.codes`.
"""

# State vector.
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

# Parameter vector (all SI).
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

# Excitation vector: EXC_KIND, then the slots of that kind. The deck's horizontal acceleration
# a_h and vertical acceleration a_v [m/s^2] along the object's axes, and its angular
# acceleration in theta's sense r [rad/s^2] (spec §9).
EXC_KIND = 0
EXC_HARMONIC = 0.0  # a = A sin(w t + phi) [m/s^2, rad/s, rad] per channel
EXC_SEGMENT = 1.0   # linear between two samples at t0 and t1 [s]
EXC_A_H, EXC_W_H, EXC_PHI_H, EXC_A_V, EXC_W_V, EXC_PHI_V, EXC_A_R, EXC_W_R, EXC_PHI_R = range(
    1, 10)
EXC_T0, EXC_AH0, EXC_AV0, EXC_T1, EXC_AH1, EXC_AV1, EXC_R0, EXC_R1 = range(1, 9)
EXC_LEN = 10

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

# A run's buffers: the time series (``out``), the event log (``evlog``) and the stroboscopic
# samples, and how many rows of each are filled (``counters``, int64).
SERIES_T, SERIES_THETA, SERIES_OMEGA, SERIES_U, SERIES_V, SERIES_MODE, SERIES_SIGMA, \
    SERIES_NU = range(8)
SERIES_COLS = 8
(EV_LOG_T, EV_LOG_KIND, EV_LOG_MODE_FROM, EV_LOG_MODE_TO, EV_LOG_THETA, EV_LOG_OMEGA_PRE,
 EV_LOG_OMEGA_POST, EV_LOG_V_PRE, EV_LOG_V_POST, EV_LOG_SIGMA) = range(10)
EVENT_COLS = 10
BUF_SERIES, BUF_EVENTS, BUF_STROBE = range(3)
N_BUF = 3
STROBE_T, STROBE_THETA, STROBE_OMEGA, STROBE_U, STROBE_V = range(5)
STROBE_COLS = 5

# The streaming monitor (``monitor_kernel``). Positions are in the deck frame (REP-103: x
# forward, y to port, z up) [m]. A row is one vertical plane of an object: the cosine and sine
# of the plane's yaw, the risk thresholds (energy ratio and |theta/psi| [1]), the clearance [m]
# and the position of the base centre; then the pairing of an object with a footprint depth
# (its along plane is row i < n, its across plane a row j >= n, turned +90 deg): OBJ_ACROSS is
# j in row i, OBJ_OWNER is i in row j (-1 where none), and OBJ_MU_* the block's friction
# coefficients [1], which the kernel shares out between the two planes (docs/model.md).
(OBJ_COS, OBJ_SIN, OBJ_WARN_ETA, OBJ_CRIT_ETA, OBJ_WARN_TN, OBJ_CRIT_TN, OBJ_CLEARANCE, OBJ_X,
 OBJ_Y, OBJ_Z, OBJ_ACROSS, OBJ_OWNER, OBJ_MU_S, OBJ_MU_K, OBJ_MU_S_IMPACT,
 OBJ_MU_K_IMPACT) = range(16)
OBJ_COLS = 16
# A deck sample as the sensor gives it (sensor axes): time [s], the acceleration or specific
# force [m/s^2], and the rotation input (rate [rad/s] or angular acceleration [rad/s^2], as
# SET_ROTATION says; zeros when off).
SAMPLE_T, SAMPLE_FX, SAMPLE_FY, SAMPLE_FZ, SAMPLE_WX, SAMPLE_WY, SAMPLE_WZ = range(7)
SAMPLE_COLS = 7
# How the input is read: gravity included (1/0), g [m/s^2], the longest gap [s], the
# plausibility limit [m/s^2], the rotation input (ROTATION_*) and its low-pass constant [s];
# where the sensor is (its position [m]) and how it is mounted: SET_MOUNTED 1 when its axes
# are rotated against the deck's, by the rotation matrix SET_R00..SET_R22 (row-major, sensor
# to deck: v_deck = R v_sensor).
(SET_GRAVITY_INCLUDED, SET_G, SET_MAX_GAP, SET_MAX_ACCEL, SET_ROTATION, SET_ROT_TAU, SET_IMU_X,
 SET_IMU_Y, SET_IMU_Z, SET_MOUNTED, SET_R00, SET_R01, SET_R02, SET_R10, SET_R11, SET_R12,
 SET_R20, SET_R21, SET_R22) = range(19)
SET_COLS = 19
# An object's last accepted sample: time [s] (NaN before the first), a_h, a_v [m/s^2] and the
# deck's angular acceleration about its lateral axis in theta's sense [rad/s^2].
LAST_T, LAST_A_H, LAST_A_V, LAST_PHI_DD = range(4)
LAST_COLS = 4
# The deck stream at the last accepted sample: its rotation (deck axes; the rotation input as
# read, rate [rad/s] or angular acceleration [rad/s^2], and the angular acceleration used
# [rad/s^2], differentiated and low-passed) and the clock's origin [s]: the model's time
# (S_T, LAST_T, ...) is the stamp minus DECK_T_ORIGIN, a whole number of seconds (see
# monitor_kernel), so the model never integrates at an epoch stamp's round-off. Then the run of
# samples stamped behind the last accepted one: its first and its last stamp (model time [s];
# NaN when none is under way), by which the monitor tells a clock that stepped back.
(DECK_W_X, DECK_W_Y, DECK_W_Z, DECK_ALPHA_X, DECK_ALPHA_Y, DECK_ALPHA_Z, DECK_T_ORIGIN,
 DECK_BEHIND_FIRST, DECK_BEHIND_LAST) = range(9)
DECK_COLS = 9
(CNT_ACCEPTED, CNT_NONFINITE, CNT_STAMP, CNT_IMPLAUSIBLE, CNT_GAPS, CNT_STALLS,
 CNT_STEPS_BACK) = range(7)
N_COUNTERS = 7
# An object's status after a sample: time [s], Mode, Risk, Why, Flag bits, theta [rad],
# theta_dot [rad/s], theta/psi [1], the centre's x [m] and x_dot [m/s], the net slide [m], the
# pivot's slip velocity [m/s], the energy ratio [1], the maxima of |theta/psi|, energy ratio
# and |slide| [m] (of the slide vector's length with a depth), the impact counts, and the
# deck's a_h, a_v [m/s^2] along the object. Then the across plane: which plane governs the
# risk (PLANE_*), its Mode (codes.ACROSS_NOT_MODELLED without a depth, its floats then NaN),
# theta [rad], theta_dot [rad/s], theta/psi [1], net slide [m], slip velocity [m/s], energy
# ratio and largest |theta/psi| [1].
(STATUS_T, STATUS_MODE, STATUS_RISK, STATUS_REASON, STATUS_FLAGS, STATUS_THETA,
 STATUS_THETA_DOT, STATUS_THETA_NORM, STATUS_X, STATUS_X_DOT, STATUS_NET_SLIDE, STATUS_SLIP_V,
 STATUS_ETA, STATUS_MAX_THETA_NORM, STATUS_MAX_ETA, STATUS_MAX_SLIDE, STATUS_IMPACTS,
 STATUS_SIG_IMPACTS, STATUS_A_H, STATUS_A_V, STATUS_PLANE, STATUS_MODE_ACROSS,
 STATUS_THETA_ACROSS, STATUS_THETA_DOT_ACROSS, STATUS_THETA_NORM_ACROSS,
 STATUS_NET_SLIDE_ACROSS, STATUS_SLIP_V_ACROSS, STATUS_ETA_ACROSS,
 STATUS_MAX_THETA_NORM_ACROSS) = range(29)
STATUS_COLS = 29
# The across plane's columns, each with the along plane's column it mirrors.
ACROSS_OF = ((STATUS_MODE_ACROSS, STATUS_MODE), (STATUS_THETA_ACROSS, STATUS_THETA),
             (STATUS_THETA_DOT_ACROSS, STATUS_THETA_DOT),
             (STATUS_THETA_NORM_ACROSS, STATUS_THETA_NORM),
             (STATUS_NET_SLIDE_ACROSS, STATUS_NET_SLIDE), (STATUS_SLIP_V_ACROSS, STATUS_SLIP_V),
             (STATUS_ETA_ACROSS, STATUS_ETA),
             (STATUS_MAX_THETA_NORM_ACROSS, STATUS_MAX_THETA_NORM))
# Annunciation: the level told (-1 before the first sample) and since when [s] a rise or a
# fall has been pending (NaN: none).
ALARM_LEVEL, ALARM_UP_SINCE, ALARM_DOWN_SINCE = range(3)
ALARM_COLS = 3

# The forecast's ensemble (``ensemble``): a member's outcome per object (1.0/0.0 flags, the
# time to overturning [s] from the forecast's start, maxima over the horizon).
(RES_OVERTURNED, RES_T_OVERTURN, RES_MAX_THETA_NORM, RES_MAX_SLIDE, RES_CLEARANCE,
 RES_WARNING, RES_STALLED, RES_LIFTOFF) = range(8)
RES_COLS = 8
# A future sample's channels: f_x, f_y [m/s^2] (deck axes), a_z without gravity [m/s^2], then,
# when the deck's rotation is used, w_x, w_y, w_z (deck axes) as the monitor reads them.
CH_FX, CH_FY, CH_AZ, CH_WX, CH_WY, CH_WZ = range(6)
