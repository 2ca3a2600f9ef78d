"""The one contract between the monitor's output rows and ``RockingState``'s fields.

Every field of ``msg/RockingState.msg`` after ``header`` and ``object_name``, in the message's
order, with its ROS type and the output column (``monitor_kernel.O_*``) that fills it. The CDR
encoder and decoder (:mod:`rocking_monitor.io.cdr`), the rclpy conversion
(:mod:`rocking_monitor.ros.convert`), the replay's CSV and the Rerun views all walk this
table; a test checks it against the message definition, so a field added to the message and
not here (or in another order) fails the suite instead of shifting every value after it.
"""

from rocking_monitor.core import layout as lay

# (field name in RockingState.msg, ROS type, output column)
STATE_FIELDS: tuple[tuple[str, str, int], ...] = (
    ('mode', 'uint8', lay.STATUS_MODE),
    ('risk_level', 'uint8', lay.STATUS_RISK),
    ('flags', 'uint32', lay.STATUS_FLAGS),
    ('theta', 'float64', lay.STATUS_THETA),
    ('theta_dot', 'float64', lay.STATUS_THETA_DOT),
    ('theta_norm', 'float64', lay.STATUS_THETA_NORM),
    ('x', 'float64', lay.STATUS_X),
    ('x_dot', 'float64', lay.STATUS_X_DOT),
    ('net_slide', 'float64', lay.STATUS_NET_SLIDE),
    ('slip_velocity', 'float64', lay.STATUS_SLIP_V),
    ('energy_ratio', 'float64', lay.STATUS_ETA),
    ('max_theta_norm', 'float64', lay.STATUS_MAX_THETA_NORM),
    ('max_energy_ratio', 'float64', lay.STATUS_MAX_ETA),
    ('max_abs_slide', 'float64', lay.STATUS_MAX_SLIDE),
    ('impact_count', 'uint32', lay.STATUS_IMPACTS),
    ('significant_impact_count', 'uint32', lay.STATUS_SIG_IMPACTS),
    ('governing_plane', 'uint8', lay.STATUS_PLANE),
    ('mode_across', 'uint8', lay.STATUS_MODE_ACROSS),
    ('theta_across', 'float64', lay.STATUS_THETA_ACROSS),
    ('theta_dot_across', 'float64', lay.STATUS_THETA_DOT_ACROSS),
    ('theta_norm_across', 'float64', lay.STATUS_THETA_NORM_ACROSS),
    ('net_slide_across', 'float64', lay.STATUS_NET_SLIDE_ACROSS),
    ('slip_velocity_across', 'float64', lay.STATUS_SLIP_V_ACROSS),
    ('energy_ratio_across', 'float64', lay.STATUS_ETA_ACROSS),
    ('max_theta_norm_across', 'float64', lay.STATUS_MAX_THETA_NORM_ACROSS),
)

FIELD_NAMES = tuple(name for name, _, _ in STATE_FIELDS)
# Recordings made before the second plane end after significant_impact_count: the fields
# after it are read as absent (NaN) there, so old bags still open.
PLANAR_FIELDS = FIELD_NAMES.index('significant_impact_count') + 1
FIELD_COLUMN = {name: col for name, _, col in STATE_FIELDS}
FLOAT_FIELDS = tuple(name for name, kind, _ in STATE_FIELDS if kind == 'float64')
TYPE_SIZE = {'uint8': 1, 'uint32': 4, 'float64': 8}
