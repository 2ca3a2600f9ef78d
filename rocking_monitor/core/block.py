"""Block parameters and model options, validated on creation, and their kernel vectors.

A :class:`Block` is a uniform rigid rectangle of width ``B`` and height ``H`` [m] with
Coulomb friction; :class:`ModelOptions` holds the modelling decisions of spec §10. Both raise
``ValueError`` naming the parameter, its value and the accepted range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from rocking_monitor.core import codes as c
from rocking_monitor.core import layout as lay
from rocking_monitor.core.schema import DEFAULT

STANDARD_GRAVITY = 9.80665  # [m/s^2]
PAINLEVE_MU_LIMIT = 4.0 / 3.0  # mu_k below this keeps ROCK_SLIDE well posed (spec §3.4)


def _finite_positive(name: str, value: float) -> float:
    value = _number(name, value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f'{name} must be a finite number > 0 (got {value!r})')
    return value


def _number(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ValueError(f'{name} must be a number (got {value!r})')
    value = float(value)
    if math.isnan(value):
        raise ValueError(f'{name} must be a number, not NaN')
    return value


def _choice(name: str, value: str, accepted: tuple[str, ...]) -> str:
    if value not in accepted:
        raise ValueError(f'{name} must be one of {", ".join(accepted)} (got {value!r})')
    return value


@dataclass(frozen=True)
class Block:
    """A free-standing uniform rectangular block.

    Parameters
    ----------
    width, height:
        ``B`` and ``H`` [m], finite and > 0.
    mu_s, mu_k:
        Static and kinetic friction coefficients in contact, ``0 <= mu_k <= mu_s``; ``mu_k``
        defaults to ``mu_s``. ``inf`` disables sliding. A finite ``mu_k`` must stay below 4/3
        (Painleve, spec §3.4).
    mu_s_impact, mu_k_impact:
        Friction at impact; default to ``mu_s`` and ``mu_k``.
    restitution:
        ``'auto'``: the impulse law at the new corner (Housner's ``e_H = 1 - 1.5 sin^2 psi``
        for impacts from pure rocking); a number ``r`` in [0, 1]: ``theta_dot2 = r theta_dot1``
        with the slip velocity carried over; ``1.0`` is undamped.
    mass:
        [kg], optional; no result depends on it.
    g:
        Gravity [m/s^2], also the nominal g of the paper's normalization.
    """

    width: float
    height: float
    mu_s: float = DEFAULT['mu_s']
    mu_k: float | None = DEFAULT['mu_k']
    mu_s_impact: float | None = DEFAULT['mu_s_impact']
    mu_k_impact: float | None = DEFAULT['mu_k_impact']
    restitution: float | str = DEFAULT['restitution']
    mass: float | None = None
    g: float = STANDARD_GRAVITY

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, 'width', _finite_positive('width', self.width))
        set_(self, 'height', _finite_positive('height', self.height))
        set_(self, 'g', _finite_positive('g', self.g))
        mu_s = _number('mu_s', self.mu_s)
        mu_k = mu_s if self.mu_k is None else _number('mu_k', self.mu_k)
        for name, mu in (('mu_s', mu_s), ('mu_k', mu_k)):
            if mu < 0.0:
                raise ValueError(f'{name} must be >= 0 (got {mu!r})')
        if mu_k > mu_s:
            raise ValueError(f'mu_k must be <= mu_s (got mu_k={mu_k!r}, mu_s={mu_s!r})')
        if math.isfinite(mu_s) and mu_k >= PAINLEVE_MU_LIMIT:
            raise ValueError(f'mu_k must be < 4/3 when sliding is possible (got {mu_k!r}); '
                             'above it the rock-slide problem is ill posed (Painleve)')
        mu_si = mu_s if self.mu_s_impact is None else _number('mu_s_impact', self.mu_s_impact)
        mu_ki = mu_k if self.mu_k_impact is None else _number('mu_k_impact', self.mu_k_impact)
        if mu_si < 0.0 or mu_ki < 0.0:
            raise ValueError(f'impact friction must be >= 0 (got mu_s_impact={mu_si!r}, '
                             f'mu_k_impact={mu_ki!r})')
        if mu_ki > mu_si:
            raise ValueError(f'mu_k_impact must be <= mu_s_impact (got {mu_ki!r} > {mu_si!r})')
        set_(self, 'mu_s', mu_s)
        set_(self, 'mu_k', mu_k)
        set_(self, 'mu_s_impact', mu_si)
        set_(self, 'mu_k_impact', mu_ki)
        if isinstance(self.restitution, str):
            _choice('restitution', self.restitution, ('auto',))
        else:
            r = _number('restitution', self.restitution)
            if not 0.0 <= r <= 1.0:
                raise ValueError(f"restitution must be 'auto' or a number in [0, 1] (got {r!r})")
            set_(self, 'restitution', r)
        if self.mass is not None:
            set_(self, 'mass', _finite_positive('mass', self.mass))

    @property
    def b(self) -> float:
        """Half width [m]."""
        return 0.5 * self.width

    @property
    def h(self) -> float:
        """Half height [m]."""
        return 0.5 * self.height

    @cached_property  # frozen block: computed once (every simulate reads them many times)
    def R(self) -> float:  # noqa: N802 - the paper's symbol
        """Half diagonal, centre of mass to a corner [m]."""
        return math.hypot(self.b, self.h)

    @cached_property
    def psi(self) -> float:
        """Slenderness angle ``arctan(B/H)`` [rad]."""
        return math.atan2(self.width, self.height)

    @cached_property
    def p(self) -> float:
        """Frequency parameter ``sqrt(3 g / 4 R)`` [rad/s]; normalized time is ``tau = p t``."""
        return math.sqrt(0.75 * self.g / self.R)

    @property
    def e_housner(self) -> float:
        """Housner's angular-velocity ratio ``1 - 1.5 sin^2 psi`` (spec §5.2)."""
        return 1.0 - 1.5 * math.sin(self.psi) ** 2

    @property
    def rock_threshold(self) -> float:
        """Static rocking threshold ``|a_h| / g'`` = B/H."""
        return self.width / self.height

    def with_(self, **changes: object) -> Block:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)


ROCKING_IMPACT_LAWS = ('auto', 'housner', 'ratio', 'undamped', 'paper')
FRICTION_IMPACT_LAWS = ('incremental', 'algebraic', 'none')
OVERTURNING_CRITERIA = ('psi', 'flat')
ROCK_SLIDE_EQUATIONS = ('spec', 'printed', 'printed-friction')
METHODS = ('rk4', 'dopri5', 'dop853')
RK4_MAX_STEP_TAU = 0.05  # fixed steps: the longest that still meets the event tests
ADAPTIVE_MAX_STEP_TAU = 2.0  # adaptive: the largest step allowed (error control does the rest)
MIN_STEP_TAU = 1e-12  # shorter steps drown in the round-off of the time itself
MAX_BURST_IMPACTS = 10 ** 9  # beyond any burst a run can reach (a bound, not a setting)


@dataclass(frozen=True)
class ModelOptions:
    """Modelling decisions (spec §10) and integrator settings.

    Parameters
    ----------
    rocking_impact:
        ``'auto'`` follows ``Block.restitution``; ``'housner'`` the impulse law at the new
        corner (D2 default); ``'ratio'`` uses ``Block.restitution`` as ``r``; ``'undamped'``
        ``r = 1``; ``'paper'`` the paper's eqs. 21-31 with ``e = e_H`` (D2b).
    friction_impact:
        With the impulse law: ``'incremental'`` (Routh/Stronge, D3 default), ``'algebraic'``
        (eqs. 27-31) or ``'none'`` (no slip at impact).
    rock_slide_equations:
        ROCK_SLIDE's equations of motion: ``'spec'`` (the corrected eqs. 12-15 of spec §8,
        the only physical choice and the only one the node offers); for the study of what
        the paper computed (``analysis.paper.sliding_chaos``), ``'printed'`` (eqs. 14/15 exactly
        as printed, with eq. 16's gamma = 3/4: no overall 1/psi, no psi^2 on the centripetal
        term, the denominator 1 + gamma s^2 + ...) or ``'printed-friction'`` (the spec's
        equations with eq. 15's spurious factor ``S(Theta) cos psi(1 - |Theta|)`` on the
        friction force). Both violate the moment balance: see docs/model.md.
    overturning:
        ``'psi'``: overturned at ``|theta| >= psi`` (D6 default); ``'flat'``: at
        ``|theta| >= pi/2``, or lift-off while ``|theta| > psi``.
    method, step_tau:
        ``'rk4'`` with fixed normalized step ``step_tau`` (paper: 0.004; at most
        ``RK4_MAX_STEP_TAU``, since a fixed step has no error control); or adaptive, with
        ``rtol``/``atol`` (the same meaning as in scipy's ``solve_ivp``) and maximum step
        ``step_tau`` (at most ``ADAPTIVE_MAX_STEP_TAU``): ``'dopri5'`` (Dormand-Prince 5(4))
        or ``'dop853'`` (Hairer's 8(5,3), the one to use for tight tolerances).
    steps_per_period:
        Under harmonic deck motion no step is longer than this fraction of the fastest
        component's period, whatever ``step_tau`` says (the events inside a period are then
        always seen, D10).
    zeno_eps:
        Settle into full contact when ``|dTheta/dtau|`` after an impact is below this (D5,
        at most 1e-5).
    significant_impact:
        Pre-impact ``|dTheta/dtau|`` from which an impact counts as significant.
    max_burst_impacts, burst_window_tau:
        Settle when more than ``max_burst_impacts`` impacts fall within
        ``burst_window_tau`` of normalized time (physical time: the same for every method
        and step; the default window is the paper's step, D5).
    """

    rocking_impact: str = DEFAULT['rocking_impact']
    friction_impact: str = DEFAULT['friction_impact']
    overturning: str = DEFAULT['overturning']
    rock_slide_equations: str = 'spec'
    method: str = 'rk4'
    step_tau: float = DEFAULT['step_tau']
    rtol: float = 1e-9
    atol: float = 1e-12
    steps_per_period: int = 16
    zeno_eps: float = 1e-6
    significant_impact: float = 1e-2
    max_burst_impacts: int = 10
    burst_window_tau: float = 0.004

    def __post_init__(self) -> None:
        _choice('rocking_impact', self.rocking_impact, ROCKING_IMPACT_LAWS)
        _choice('friction_impact', self.friction_impact, FRICTION_IMPACT_LAWS)
        _choice('overturning', self.overturning, OVERTURNING_CRITERIA)
        _choice('rock_slide_equations', self.rock_slide_equations, ROCK_SLIDE_EQUATIONS)
        _choice('method', self.method, METHODS)
        step = _finite_positive('step_tau', self.step_tau)
        if step < MIN_STEP_TAU:
            raise ValueError(f'step_tau must be at least {MIN_STEP_TAU:g} (got {step!r}): a '
                             'shorter step is below the round-off of the time it is added to')
        if self.method == 'rk4' and step > RK4_MAX_STEP_TAU:
            raise ValueError(f'step_tau must be in (0, {RK4_MAX_STEP_TAU}] with the fixed-step '
                             f"method 'rk4' (got {step!r}); for longer steps use an adaptive "
                             "method ('dop853'), where step_tau is the largest step")
        if step > ADAPTIVE_MAX_STEP_TAU:
            raise ValueError(f'step_tau must be in (0, {ADAPTIVE_MAX_STEP_TAU}] (got {step!r})')
        for name in ('rtol', 'atol'):
            _finite_positive(name, getattr(self, name))
        zeno = _finite_positive('zeno_eps', self.zeno_eps)
        if zeno > 1e-5:
            raise ValueError(f'zeno_eps must be in (0, 1e-5] (got {zeno!r})')
        _finite_positive('significant_impact', self.significant_impact)
        _finite_positive('burst_window_tau', self.burst_window_tau)
        for name, low in (('max_burst_impacts', 1), ('steps_per_period', 4)):
            n = getattr(self, name)
            if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < low:
                raise ValueError(f'{name} must be an integer >= {low} (got {n!r})')
        if self.max_burst_impacts > MAX_BURST_IMPACTS:
            raise ValueError(f'max_burst_impacts must be at most {MAX_BURST_IMPACTS:g} (got '
                             f'{self.max_burst_impacts!r})')


def rocking_impact_law(block: Block, options: ModelOptions) -> str:
    """The effective pure-rocking impact law once ``'auto'`` is resolved."""
    law = options.rocking_impact
    if law == 'auto':
        if block.restitution == 'auto':
            return 'housner'
        return 'undamped' if block.restitution == 1.0 else 'ratio'
    if law == 'ratio' and block.restitution == 'auto':
        raise ValueError("rocking_impact='ratio' needs a numeric Block.restitution "
                         "(got 'auto')")
    return law


def parameter_vector(block: Block, options: ModelOptions | None = None) -> np.ndarray:
    """The kernel parameter vector (layout ``layout.P_*``) for a block and options."""
    options = options or ModelOptions()
    law = rocking_impact_law(block, options)
    P = np.zeros(lay.N_PARAM)
    P[lay.P_B] = block.b
    P[lay.P_H] = block.h
    P[lay.P_R] = block.R
    P[lay.P_PSI] = block.psi
    P[lay.P_G] = block.g
    P[lay.P_P] = block.p
    P[lay.P_MU_S] = block.mu_s
    P[lay.P_MU_K] = block.mu_k
    P[lay.P_MU_S_IMPACT] = block.mu_s_impact
    P[lay.P_MU_K_IMPACT] = block.mu_k_impact
    P[lay.P_ROCKING_IMPACT] = {
        'housner': c.ROCKING_IMPACT_HOUSNER, 'ratio': c.ROCKING_IMPACT_RATIO,
        'undamped': c.ROCKING_IMPACT_UNDAMPED, 'paper': c.ROCKING_IMPACT_PAPER}[law]
    P[lay.P_RATIO] = 1.0 if law == 'undamped' else (
        block.restitution if law == 'ratio' else block.e_housner)
    P[lay.P_FRICTION_IMPACT] = {
        'incremental': c.FRICTION_IMPACT_INCREMENTAL, 'algebraic': c.FRICTION_IMPACT_ALGEBRAIC,
        'none': c.FRICTION_IMPACT_NONE}[options.friction_impact]
    P[lay.P_E_CORNER] = block.e_housner if law == 'paper' else 0.0
    P[lay.P_OVERTURN] = c.OVERTURN_FLAT if options.overturning == 'flat' else c.OVERTURN_PSI
    P[lay.P_THETA_OV] = 0.5 * math.pi if options.overturning == 'flat' else block.psi
    P[lay.P_STEP] = options.step_tau / block.p
    P[lay.P_METHOD] = {'rk4': c.METHOD_RK4, 'dopri5': c.METHOD_DOPRI5,
                     'dop853': c.METHOD_DOP853}[options.method]
    P[lay.P_RTOL] = options.rtol
    P[lay.P_ATOL] = options.atol
    P[lay.P_ZENO] = options.zeno_eps
    P[lay.P_SIG_IMPACT] = options.significant_impact
    P[lay.P_MAX_BURST] = options.max_burst_impacts
    P[lay.P_BURST_WINDOW] = options.burst_window_tau / block.p
    P[lay.P_EXC_STEPS] = options.steps_per_period
    P[lay.P_ROCK_SLIDE_EQS] = {'spec': c.ROCK_SLIDE_EQS_SPEC, 'printed': c.ROCK_SLIDE_EQS_PRINTED,
                             'printed-friction': c.ROCK_SLIDE_EQS_PRINTED_FRICTION}[
                                 options.rock_slide_equations]
    # Event tolerances well inside the spec's |Theta| <= 1e-9 (and its velocity equivalent):
    # regula falsi gets there in a few more iterations, and a residual angle at an impact
    # would otherwise change the potential energy when the pivot switches sides.
    P[lay.P_THETA_TOL] = 1e-12 * block.psi
    P[lay.P_V_TOL] = 1e-12 * block.p * block.R
    P[lay.P_F_TOL] = 1e-12 * block.g
    return P
