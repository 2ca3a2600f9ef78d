"""The one definition of every model and object parameter: name, default, unit, range,
choices, whether it can change at run time, and what it means.

Everything else takes its defaults from here: :class:`~rocking_monitor.core.block.Block` and
:class:`~rocking_monitor.core.block.ModelOptions`, the monitor's objects and thresholds, the
offline :class:`~rocking_monitor.analysis.case.Case` and its command-line flags, and the ROS
node's declarations, descriptors, shipped parameters file and README table
(:mod:`rocking_monitor.io.params` adds the node's own parameters). Plain Python, so the core
can read it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Param:
    """One parameter: name, default, unit, accepted values, whether it can change live."""

    name: str
    default: object
    unit: str
    description: str
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()
    read_only: bool = True
    same_as: str = ''  #: -1 (ROS) / None (Python) means "the value of this parameter"

    @property
    def python_default(self) -> object:
        """The default in the Python API (``None`` where ROS writes -1 for "same as")."""
        return None if self.same_as else self.default

    def check(self, value: object, prefix: str = '') -> object:
        """The value if acceptable; else ValueError naming parameter, value and range."""
        full = prefix + self.name
        expected = type(self.default)
        if expected is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if expected is list:
            ok = isinstance(value, list) and all(isinstance(v, str) for v in value)
        else:
            ok = isinstance(value, expected) and not (expected is not bool and
                                                      isinstance(value, bool))
        if not ok:
            raise ValueError(f'parameter {full}: expected {expected.__name__} '
                             f'(got {value!r})')
        if self.choices and value not in self.choices:
            raise ValueError(f'parameter {full}: must be one of {", ".join(self.choices)} '
                             f'(got {value!r})')
        if isinstance(value, float):
            if math.isnan(value):
                raise ValueError(f'parameter {full}: must be a number, not NaN')
            if self.low is not None and value < self.low:
                raise ValueError(f'parameter {full}: must be >= {self.low} {self.unit} '
                                 f'(got {value!r})')
            if self.high is not None and value > self.high:
                raise ValueError(f'parameter {full}: must be <= {self.high} {self.unit} '
                                 f'(got {value!r})')
        return value


POSITION_LIMIT = 1000.0  # [m] positions on a deck, in the deck frame

OBJECT_PARAMS = (
    Param('width', 1.0, 'm', 'block width B', low=1e-6, high=1e3),
    Param('height', 4.0, 'm', 'block height H', low=1e-6, high=1e3),
    Param('depth', 0.0, 'm', 'footprint depth D across the rocking axis (0: not given, a '
          'planar object: the deck motion across its axis is not modelled, it neither rocks '
          'nor slides that way)', low=0.0, high=1e3),
    Param('mu_s', math.inf, '1', 'static friction coefficient (0 <= mu_k <= mu_s, mu_k < '
          '4/3; .inf: the base never slides, as Block and Case default)', low=0.0),
    Param('mu_k', -1.0, '1', 'kinetic friction coefficient (-1: same as mu_s)', low=-1.0,
          same_as='mu_s'),
    Param('mu_s_impact', -1.0, '1', 'static friction at impact (-1: same as mu_s)', low=-1.0,
          same_as='mu_s'),
    Param('mu_k_impact', -1.0, '1', 'kinetic friction at impact (-1: same as mu_k)',
          low=-1.0, same_as='mu_k'),
    Param('restitution', 'auto', '', "'auto' (Housner's impulse law) or a number in [0, 1] "
          "(theta_dot ratio at impact; 1.0 undamped)"),
    Param('yaw', 0.0, 'rad', "angle from the deck's x axis to the object's rocking axis",
          low=-math.pi, high=math.pi),
    Param('x', 0.0, 'm', "base centre's position along the deck's x axis (forward; deck "
          'frame, as imu_x)', low=-POSITION_LIMIT, high=POSITION_LIMIT),
    Param('y', 0.0, 'm', "base centre's position along the deck's y axis (to port)",
          low=-POSITION_LIMIT, high=POSITION_LIMIT),
    Param('z', 0.0, 'm', "base centre's height along the deck's z axis (up)",
          low=-POSITION_LIMIT, high=POSITION_LIMIT),
    Param('clearance', math.inf, 'm', 'sliding distance to the nearest obstacle, in any '
          "direction (with a depth: the slide vector's length; .inf: none)", low=1e-6),
    Param('warning_energy', 0.5, '1', 'energy ratio E/E_crit for WARNING', low=1e-3, high=1.0,
          read_only=False),
    Param('critical_energy', 0.9, '1', 'energy ratio E/E_crit for CRITICAL', low=1e-3,
          high=1.0, read_only=False),
    Param('warning_theta_norm', 0.5, '1', '|theta/psi| for WARNING', low=1e-3, high=1.0,
          read_only=False),
    Param('critical_theta_norm', 0.9, '1', '|theta/psi| for CRITICAL', low=1e-3, high=1.0,
          read_only=False),
    Param('rocking_impact', 'auto', '', 'pure-rocking impact law',
          choices=('auto', 'housner', 'ratio', 'undamped', 'paper')),
    Param('friction_impact', 'incremental', '', 'impact law with friction',
          choices=('incremental', 'algebraic', 'none')),
    Param('overturning', 'psi', '', 'overturning criterion', choices=('psi', 'flat')),
    Param('step_tau', 0.004, '1', 'RK4 step in normalized time tau = p t', low=1e-5,
          high=0.05),
)


OBJECT_TABLE = {p.name: p for p in OBJECT_PARAMS}
DEFAULT = {p.name: p.python_default for p in OBJECT_PARAMS}
"""Python-API default of each model and object parameter."""
