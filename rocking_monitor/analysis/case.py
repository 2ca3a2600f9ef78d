"""One harmonic case in the paper's normalized units, and its runs.

A :class:`Case` names everything a run depends on: the block (``width``, ``height`` [m],
friction, restitution), the excitation in the paper's units (``A_h``, ``A_v`` multiples of
``psi g``; ``Omega`` the frequency ratio ``omega / p``; phases ``Phi`` [rad]), the model
options (impact laws, overturning criterion, ROCK_SLIDE's equations, step ``step_tau``)
and the initial state (``theta_norm0 = theta / psi`` and ``theta_norm_dot0 =
dTheta/dtau``). Cases are frozen, hashable and turn into plain dicts, so a sweep's file can
say exactly what produced it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace

from rocking_monitor.core import Block, Harmonic, ModelOptions, SimulationResult, simulate
from rocking_monitor.core.schema import DEFAULT


@dataclass(frozen=True)
class Case:
    width: float = DEFAULT['width']
    height: float = DEFAULT['height']
    mu_s: float = DEFAULT['mu_s']
    mu_k: float | None = DEFAULT['mu_k']
    mu_s_impact: float | None = DEFAULT['mu_s_impact']
    mu_k_impact: float | None = DEFAULT['mu_k_impact']
    restitution: float | str = DEFAULT['restitution']
    A_h: float = 3.0  # noqa: N815 - the paper's symbols
    Omega: float = 10.0  # noqa: N815
    A_v: float = 0.0  # noqa: N815
    Omega_v: float | None = None  # noqa: N815
    Phi: float = 0.0  # noqa: N815
    Phi_v: float | None = None  # noqa: N815
    rocking_impact: str = DEFAULT['rocking_impact']
    friction_impact: str = DEFAULT['friction_impact']
    overturning: str = DEFAULT['overturning']
    rock_slide_equations: str = 'spec'
    step_tau: float = DEFAULT['step_tau']
    theta_norm0: float = 0.0
    theta_norm_dot0: float = 0.0

    def __post_init__(self) -> None:
        self.block()
        self.options()
        self.excitation()

    def block(self) -> Block:
        return Block(self.width, self.height, mu_s=self.mu_s, mu_k=self.mu_k,
                     mu_s_impact=self.mu_s_impact, mu_k_impact=self.mu_k_impact,
                     restitution=self.restitution)

    def options(self) -> ModelOptions:
        return ModelOptions(rocking_impact=self.rocking_impact,
                            friction_impact=self.friction_impact,
                            overturning=self.overturning,
                            rock_slide_equations=self.rock_slide_equations,
                            step_tau=self.step_tau)

    def excitation(self) -> Harmonic:
        return Harmonic.paper(self.block(), A_h=self.A_h, Omega=self.Omega, A_v=self.A_v,
                              Phi=self.Phi, Omega_v=self.Omega_v, Phi_v=self.Phi_v)

    @property
    def period_tau(self) -> float:
        """Excitation period in normalized time, ``2 pi / Omega``."""
        return 2.0 * math.pi / self.Omega

    def with_(self, **changes: object) -> Case:
        """A copy with some fields changed (validated again)."""
        known = {f.name for f in fields(self)}
        unknown = sorted(set(changes) - known)
        if unknown:
            raise ValueError(f'unknown case parameter {unknown[0]!r} (accepted: '
                             f'{", ".join(sorted(known))})')
        return replace(self, **changes)

    def to_dict(self) -> dict:
        return asdict(self)


def run(case: Case, tau_end: float, record_every: int = 1) -> SimulationResult:
    """Simulate ``case`` from rest (or its initial state) at tau = 0 to ``tau_end``, with
    stroboscopic samples every excitation period."""
    block = case.block()
    if not (math.isfinite(tau_end) and tau_end > 0.0):
        raise ValueError(f'tau_end must be > 0 (got {tau_end!r})')
    return simulate(block, case.excitation(), tau_end / block.p, case.options(),
                    theta0=case.theta_norm0 * block.psi,
                    theta_dot0=case.theta_norm_dot0 * block.psi * block.p,
                    record_every=record_every)


def write_history_csv(result: SimulationResult, path) -> None:
    """The series of a run as CSV: physical (SI) and normalized columns side by side."""
    import numpy as np
    b = result.block
    cols = {'t_s': result.t, 'tau': result.tau, 'theta_rad': result.theta,
            'theta_norm': result.theta_norm, 'theta_dot_rad_s': result.theta_dot,
            'theta_norm_dot': result.theta_norm_dot, 'x_m': result.x, 'x_dot_m_s': result.x_dot,
            'u_m': result.u, 'u_dot_m_s': result.u_dot, 'net_slide_norm':
            (result.u - result.u[0]) / b.R, 'mode': result.mode}
    data = np.column_stack([np.asarray(v, dtype=float) for v in cols.values()])
    np.savetxt(path, data, delimiter=',', header=','.join(cols), comments='', fmt='%.10g')
