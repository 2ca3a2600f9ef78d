"""How one deck sample excites one object: the single input rule of the monitor and of the
forecast's members.

A sample gives the deck's acceleration ``a`` [m/s^2] (gravity removed) and its rotation input
``w`` (angular velocity [rad/s] or angular acceleration [rad/s^2], as ``SET_ROTATION`` says;
zeros when off), both in the deck frame (REP-103: x forward, y to port, z up) at the sensor's
position. Three steps:

1. :func:`to_deck`: a sensor mounted rotated against the deck gives its vectors in its own
   axes; ``v_deck = R v_sensor`` with the mounting's rotation (``SET_R*``).
2. :func:`deck_alpha`: the deck's angular acceleration ``alpha`` [rad/s^2]: the input itself,
   or the backward difference of the rate between samples; then a first-order low-pass of
   time constant ``SET_ROT_TAU`` [s] (a differentiated gyro is noisy).
3. :func:`object_input`: the rigid-body transfer to where the object stands, ``r`` from the
   sensor to the object's base centre: ``a_P = a + alpha x r + omega x (omega x r)`` (the
   deck is rigid; the rate ``omega`` is known from a gyro only, so with an angular
   acceleration input the centripetal term is left out and the node says so). Then the
   object sees ``a_h`` along its rocking axis (yaw), ``a_v = a_P,z``, and the deck's angular
   acceleration about its lateral axis ``(-sin yaw, cos yaw, 0)`` in theta's sense (theta > 0
   leans to -x, the opposite of a right-handed turn about that axis): ``phi_dd = -(alpha_y
   cos yaw - alpha_x sin yaw)``. The Euler moment of the model and the transfer use the same
   ``alpha``.

The monitor (:mod:`monitor_kernel`) and each forecast member (:mod:`ensemble`) call these
functions, so a member stepping a sample does exactly what the monitor would. An object at
the sensor (``r = 0``) skips the transfer: its input is the sensor's, bit for bit.
"""

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.kernels.jit import inline_kernel, kernel


@inline_kernel
def to_deck(settings, x, y, z):
    """The sensor-axes vector ``(x, y, z)`` in deck axes (unchanged when not mounted
    rotated)."""
    if settings[lay.SET_MOUNTED] == 0.0:
        return x, y, z
    return (settings[lay.SET_R00] * x + settings[lay.SET_R01] * y + settings[lay.SET_R02] * z,
            settings[lay.SET_R10] * x + settings[lay.SET_R11] * y + settings[lay.SET_R12] * z,
            settings[lay.SET_R20] * x + settings[lay.SET_R21] * y + settings[lay.SET_R22] * z)


@inline_kernel
def deck_sample(settings, x):
    """One row ``x`` of the monitor's sample table (``SAMPLE_*``) in deck axes: ``(t, f_x,
    f_y, f_z, w_x, w_y, w_z)`` [s, m/s^2, rad/s or rad/s^2]; the rotation is zero when the
    settings read none."""
    fx, fy, fz = to_deck(settings, x[lay.SAMPLE_FX], x[lay.SAMPLE_FY], x[lay.SAMPLE_FZ])
    wx, wy, wz = 0.0, 0.0, 0.0
    if int(settings[lay.SET_ROTATION]) != c.ROTATION_OFF:
        wx, wy, wz = to_deck(settings, x[lay.SAMPLE_WX], x[lay.SAMPLE_WY], x[lay.SAMPLE_WZ])
    return x[lay.SAMPLE_T], fx, fy, fz, wx, wy, wz


@inline_kernel
def deck_alpha(settings, deck, dt, w_x, w_y, w_z, continuing):
    """The deck's angular acceleration ``(alpha_x, alpha_y, alpha_z)`` [rad/s^2] from the
    rotation input ``w`` (deck axes) at a sample ``dt`` [s] after the last one, whose input
    and result ``deck`` (DECK_COLS) holds; used when ``continuing`` (not the first sample,
    nor the first after a gap)."""
    rotation = int(settings[lay.SET_ROTATION])
    if rotation == c.ROTATION_OFF:
        return 0.0, 0.0, 0.0
    if rotation == c.ROTATION_ACCEL:
        a_x, a_y, a_z = w_x, w_y, w_z
    elif continuing:
        a_x = (w_x - deck[lay.DECK_W_X]) / dt
        a_y = (w_y - deck[lay.DECK_W_Y]) / dt
        a_z = (w_z - deck[lay.DECK_W_Z]) / dt
    else:
        return 0.0, 0.0, 0.0
    tau = settings[lay.SET_ROT_TAU]
    if continuing and tau > 0.0:
        k = dt / (tau + dt)
        a_x = deck[lay.DECK_ALPHA_X] + k * (a_x - deck[lay.DECK_ALPHA_X])
        a_y = deck[lay.DECK_ALPHA_Y] + k * (a_y - deck[lay.DECK_ALPHA_Y])
        a_z = deck[lay.DECK_ALPHA_Z] + k * (a_z - deck[lay.DECK_ALPHA_Z])
    return a_x, a_y, a_z


@inline_kernel
def remember_deck(deck, w_x, w_y, w_z, a_x, a_y, a_z):
    """Keep the sample's rotation input and angular acceleration in ``deck``."""
    deck[lay.DECK_W_X] = w_x
    deck[lay.DECK_W_Y] = w_y
    deck[lay.DECK_W_Z] = w_z
    deck[lay.DECK_ALPHA_X] = a_x
    deck[lay.DECK_ALPHA_Y] = a_y
    deck[lay.DECK_ALPHA_Z] = a_z


@kernel
def transfer(a, omega, alpha, r):
    """Acceleration [m/s^2] at ``r`` [m] from the point where it is ``a``, on a rigid body
    turning at ``omega`` [rad/s] with angular acceleration ``alpha`` [rad/s^2] (3-tuples,
    one frame): ``a + alpha x r + omega x (omega x r)``."""
    a_x, a_y, a_z = a
    w_x, w_y, w_z = omega
    al_x, al_y, al_z = alpha
    r_x, r_y, r_z = r
    wr = w_x * r_x + w_y * r_y + w_z * r_z
    ww = w_x * w_x + w_y * w_y + w_z * w_z
    return (a_x + (al_y * r_z - al_z * r_y) + (w_x * wr - r_x * ww),
            a_y + (al_z * r_x - al_x * r_z) + (w_y * wr - r_y * ww),
            a_z + (al_x * r_y - al_y * r_x) + (w_z * wr - r_z * ww))


@inline_kernel
def object_input(obj, settings, a, omega, alpha):
    """``(a_h, a_v, phi_dd)`` of the object with row ``obj`` (OBJ_COLS) from the deck's
    acceleration ``a`` [m/s^2] at the sensor, rate ``omega`` [rad/s] and angular acceleration
    ``alpha`` [rad/s^2] (3-tuples, deck axes)."""
    r_x = obj[lay.OBJ_X] - settings[lay.SET_IMU_X]
    r_y = obj[lay.OBJ_Y] - settings[lay.SET_IMU_Y]
    r_z = obj[lay.OBJ_Z] - settings[lay.SET_IMU_Z]
    if r_x != 0.0 or r_y != 0.0 or r_z != 0.0:
        a = transfer(a, omega, alpha, (r_x, r_y, r_z))
    a_x, a_y, a_z = a
    cos_y, sin_y = obj[lay.OBJ_COS], obj[lay.OBJ_SIN]
    phi_dd = 0.0
    if int(settings[lay.SET_ROTATION]) != c.ROTATION_OFF:
        phi_dd = -(alpha[1] * cos_y - alpha[0] * sin_y)
    return a_x * cos_y + a_y * sin_y, a_z, phi_dd


@inline_kernel
def remember(last, t, a_h, a_v, phi_dd):
    """Keep the sample at ``t`` [s] as the object's last (``last``, LAST_COLS)."""
    last[lay.LAST_T] = t
    last[lay.LAST_A_H] = a_h
    last[lay.LAST_A_V] = a_v
    last[lay.LAST_PHI_DD] = phi_dd
