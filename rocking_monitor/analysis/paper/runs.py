"""Running a figure: a single case as an ensemble of realizations (its history, spectrum,
section and exponent from one trajectory each), or a sweep as a bifurcation diagram."""

from __future__ import annotations

import math
import pathlib
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from rocking_monitor.analysis import plots
from rocking_monitor.analysis.case import Case, run
from rocking_monitor.analysis.lyapunov import LyapunovResult, rocking_lyapunov
from rocking_monitor.analysis.paper.figures import LAWS_UNDAMPED, Figure
from rocking_monitor.analysis.poincare import (
    classify,
    overturn_tau,
    section_of,
)
from rocking_monitor.analysis.spectrum import response_psd
from rocking_monitor.analysis.sweep import (
    RunLengths,
    SweepResult,
    bifurcation,
    check_ensemble,
    extend_members,
    realization,
)
from rocking_monitor.analysis.transient import Transient, transient_of
from rocking_monitor.analysis.transient import label as transient_label


@dataclass
class CaseRun:
    """What a single-case figure computes."""

    section: object
    classification: object
    lyapunov: LyapunovResult
    max_theta_norm: float
    net_slide_min: float
    net_slide_final: float
    overturned: bool
    spectral_flatness: float
    members: list[CaseRun] = field(default_factory=list)  # the ensemble, this run first
    transient: Transient | None = None  # before the final state (None: it never settles)
    net_slide_max: float = math.nan     # [R] the largest net slide along the run

    @property
    def label(self) -> str:
        """The response type, prefixed by a chaotic transient when one came first."""
        return transient_label(self.classification, self.transient)


@dataclass
class Outcome:
    figure: Figure
    law: str
    result: SweepResult | CaseRun
    png: pathlib.Path
    checks: list[tuple[str, bool | None, str]] = field(default_factory=list)
    doubled_checks: list[tuple[str, bool | None, str]] = field(default_factory=list)
    transient_checks: list[tuple[str, bool | None, str]] = field(default_factory=list)
    #                   ^ a sweep's verdicts after its transient alone, before convergence


@dataclass(frozen=True)
class Settings:
    """Run lengths: bifurcation points, single cases (the PSD window is the paper's)."""

    # damped sweeps: an exponent wherever it decides the class (not at a periodic orbit
    # reached to 1e-5), and the classes after twice the transient too (convergence)
    sweep: RunLengths = RunLengths(600, 100, 200, doubled=True, exponent_everywhere=False)
    # undamped ones: judged at this horizon, with no doubled transient. With e = 1 there is
    # no attractor to converge to, so a verdict that changes when the run doubles is a
    # statement about the horizon, not a transient too short; analysis/horizon.py judges
    # those findings at four run lengths instead (issue #16, item 5)
    sweep_undamped: RunLengths = RunLengths(300, 100, 200, exponent_everywhere=False)
    step_scale: int = 1          # take every n-th swept value (1: the paper's resolution)
    tau_end: float = 7096.0
    psd_start: float = 3000.0
    lyapunov_periods: int = 3000
    workers: int | None = None
    members: int = 12            # ensemble of a case or of a sweep's points in chaotic
    #                              windows: A_h + k * member_shift, k < members
    member_shift: float = 1e-6   # [psi g] a round-off-scale change of the amplitude
    member_start: int = 0        # first k: another start is another set of realizations
    extend_borderline: bool = True  # a verdict on a share near a line: members x 2
    # the undamped findings against the run length (analysis/paper/horizon.py): judged
    # after these multiples of sweep_undamped's transient (LONG_HORIZON: to ten times it,
    # which doubles the study's cost: `make report LONG_HORIZON=1`)
    horizon_factors: tuple[float, ...] = (0.5, 1.0, 2.0, 4.0)

    def __post_init__(self) -> None:
        check_ensemble(self.members, self.member_shift, self.member_start)
        if not self.horizon_factors or any(not (isinstance(f, (int, float)) and f > 0)
                                           for f in self.horizon_factors):
            raise ValueError('horizon_factors must be positive multiples of the transient '
                             f'(got {self.horizon_factors!r})')
        for name in ('step_scale', 'lyapunov_periods'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f'{name} must be an integer >= 1 (got {value!r})')

    def lengths_for(self, law: str) -> RunLengths:
        """The sweep run lengths for an impact law (undamped or damped)."""
        return self.sweep_undamped if law in LAWS_UNDAMPED else self.sweep


def case_run(case: Case, settings: Settings, record_every: int = 1):
    """One member: the run and everything the rules read from it (see ``run_case``)."""
    # one trajectory feeds everything: the history, its spectrum, the section and the
    # overturn are this run; the exponent's reference is this run too, bit for bit
    # (lyapunov._Pair steps like the run), so only its perturbation is a second trajectory
    res = run(case, settings.tau_end + 1e-6, record_every=record_every)
    t_over = overturn_tau(res)
    # an overturned block's series ends there: take the spectrum of what came before
    end = min(settings.tau_end, float(res.tau[-1]), t_over if res.overturned else math.inf)
    start = settings.psd_start if end == settings.tau_end else max(
        0.0, end - (settings.tau_end - settings.psd_start))
    spec = response_psd(res, case.Omega, start, end)
    T = case.period_tau
    n_tr = int(settings.psd_start / T)
    sec = section_of(res, case, n_tr, max(int((settings.tau_end - settings.psd_start) / T), 1))
    lyap = rocking_lyapunov(case, settings.lyapunov_periods, n_transient=n_tr)
    cls = classify(sec, lyap.per_time if not sec.overturned else None,
                   lyapunov_stderr=lyap.stderr if math.isfinite(lyap.stderr) else 0.0)
    transient = transient_of(res, case, cls)
    net = (res.u - res.u[0]) / res.block.R
    return res, spec, CaseRun(
        section=sec, classification=cls, lyapunov=lyap,
        max_theta_norm=float(np.max(np.abs(sec.theta_norm))) if sec.theta_norm.size
        else math.nan, net_slide_min=float(net.min()), net_slide_final=float(net[-1]),
        overturned=res.overturned, spectral_flatness=spec.spectral_flatness(),
        transient=transient, net_slide_max=float(net.max()))


def run_member(args: tuple) -> CaseRun:
    case, settings = args
    # the history at every 10th step is enough for the slide's minimum; the trajectory is
    # the same whatever is recorded
    return case_run(case, settings, record_every=10)[2]


def members_of(case: Case, settings: Settings) -> list[Case]:
    """The ensemble of a single case: ``A_h + k * member_shift`` for ``member_start <= k
    < member_start + members`` (by default the case itself first): realizations as close
    as round-off, which a chaotic case tells apart within tens of periods."""
    start = settings.member_start
    return [realization(case, k, settings.member_shift)
            for k in range(start, start + max(1, settings.members))]


def run_members(cases: list[Case], settings: Settings,
                meanwhile: Callable[[], object] | None = None) -> tuple[list[CaseRun], object]:
    """``run_member`` of each case, on ``settings.workers`` processes, and ``meanwhile()``
    in this process while they run (its result second; None without it)."""
    import concurrent.futures as cf
    import os
    workers = min(len(cases), settings.workers or os.cpu_count() or 1)
    if workers <= 1:
        return [run_member((m, settings)) for m in cases], meanwhile and meanwhile()
    # the members are submitted (the workers forked from a small parent) before this
    # process runs ``meanwhile``, so no core waits while it does
    with cf.ProcessPoolExecutor(workers) as pool:
        futures = [pool.submit(run_member, (m, settings)) for m in cases]
        here = meanwhile() if meanwhile is not None else None
        return [f.result() for f in futures], here


def run_case(fig: Figure, law: str, settings: Settings, out: pathlib.Path) -> Outcome:
    case = fig.base.with_(rocking_impact=law)
    first, *others = members_of(case, settings)
    rest, (res, spec, run_) = run_members(others, settings,
                                          meanwhile=lambda: case_run(first, settings))
    run_.members = [run_] + rest
    T = case.period_tau
    png = plots.case_figure(res, spec, run_.section, run_.lyapunov,
                            out / f'fig{fig.number}_{law}.png',
                            title=f'Fig. {fig.number} ({law} impact law): {fig.title}; '
                                  f'{run_.label}', period=T,
                            slide=math.isfinite(case.mu_s))
    return Outcome(fig, law, run_, png)


def run_sweep(fig: Figure, law: str, settings: Settings, out: pathlib.Path,
              on_progress=None) -> Outcome:
    start, stop, step = fig.values
    values = np.round(np.arange(start, stop + 1e-9, step * settings.step_scale), 10)
    res = bifurcation(fig.base.with_(rocking_impact=law), fig.parameter, values,
                      settings.lengths_for(law), workers=settings.workers,
                      on_progress=on_progress,
                      members=settings.members, member_shift=settings.member_shift,
                      member_start=settings.member_start)
    res.save(out / f'fig{fig.number}_{law}.npz')
    png = plots.bifurcation(res, out / f'fig{fig.number}_{law}.png',
                            title=f'Fig. {fig.number} ({law} impact law): {fig.title}')
    return Outcome(fig, law, res, png)


def extend_outcome(o: Outcome, settings: Settings) -> None:
    """Add ``settings.members`` realizations to an outcome's ensemble, the next ones of its
    set (``k`` from ``member_start`` + the members it has)."""
    res = o.result
    if isinstance(res, SweepResult):
        extend_members(res, settings.members, workers=settings.workers)
        return
    case = o.figure.base.with_(rocking_impact=o.law)
    more = replace(settings, member_start=settings.member_start + len(res.members))
    res.members = list(res.members) + run_members(members_of(case, more), more)[0]
