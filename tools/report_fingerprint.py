"""The behaviour the paper report rests on, as bits: one hash per figure and impact law.

``docs/paper_reproduction.md`` is current while the code computes what it computed, not
while no file under ``core/`` or ``analysis/`` changed. So ``make report`` writes
``docs/paper_fingerprint.json``: for every figure of the reproduction (``paper.FIGURES`` and
its helpers) and each impact law it is judged under, the SHA-256 of short runs of exactly
the kinds the report is made of:

* a single case: its Poincare samples, its event log (times, kinds, modes) and its final
  state over ``CASE_PERIODS`` periods, and the exponent estimator over ``LYAPUNOV_PERIODS``;
* a sweep: ``sweep.run_point`` (the run, the section, the classification, the transient)
  at the first, middle and last point of its grid over a short window.

Chaotic and event-rich runs amplify any change of a step, an event time or a rule's
round-off into different bits within tens of periods, so a change that moves a result
changes its figure's hash, and a refactor that changes no result leaves every hash (and
so the report) current. ``tests/analysis/test_report_current.py`` recomputes them (a few
seconds) and names each figure whose hash moved.

``python tools/report_fingerprint.py`` prints the fingerprint; ``--write`` writes it.
"""

from __future__ import annotations

import hashlib
import json
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
FINGERPRINT = ROOT / 'docs' / 'paper_fingerprint.json'
CASE_PERIODS = 150
LYAPUNOV_PERIODS = 30
SWEEP_LENGTHS = {'n_transient': 40, 'n_sampled': 12, 'n_lyapunov': 0, 'doubled': True,
                 'exponent_everywhere': False}


def _digest(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(np.asarray(a, dtype=float)).tobytes())
    return h.hexdigest()


def _record_arrays(rec: dict) -> list:
    """The numbers of a sweep point's record in a fixed order (nested records included)."""
    out = []
    for key in sorted(rec):
        value = rec[key]
        if isinstance(value, dict):
            out += _record_arrays(value)
        elif isinstance(value, (int, float, bool, np.number, np.ndarray, list, tuple)):
            out.append(np.asarray(value, dtype=float).ravel())
        elif isinstance(value, str):
            out.append(np.frombuffer(value.encode(), dtype=np.uint8))
    return out


def case_hash(case) -> str:
    from rocking_monitor.analysis.case import run
    from rocking_monitor.analysis.lyapunov import rocking_lyapunov
    res = run(case, CASE_PERIODS * case.period_tau + 1e-6, record_every=10 ** 9)
    ev = res.events
    f = res.final
    lyap = rocking_lyapunov(case, LYAPUNOV_PERIODS, n_transient=20)
    return _digest(res.strobe_theta, res.strobe_theta_dot, res.strobe_u, res.strobe_u_dot,
                   ev.t, ev.kind, ev.mode_from, ev.mode_to, ev.omega_post,
                   [f.t, f.theta, f.theta_dot, f.u, f.u_dot, float(f.mode)],
                   [lyap.per_time, lyap.per_period, lyap.stderr])


def sweep_hash(fig, case) -> str:
    from rocking_monitor.analysis.sweep import run_point
    start, stop, step = fig.values
    n = int(round((stop - start) / step))
    values = [start, start + (n // 2) * step, stop]
    arrays = []
    for value in values:
        rec = run_point(case.with_(**{fig.parameter: value}).to_dict(), SWEEP_LENGTHS)
        arrays += _record_arrays(rec)
    return _digest(*arrays)


def fingerprint() -> dict[str, str]:
    """``{'<figure> <law>': sha256}`` for every figure and law of the reproduction."""
    sys.path.insert(0, str(ROOT))
    from rocking_monitor.analysis.paper import FIGURES, HELPERS
    out = {}
    for fig in (*FIGURES, *HELPERS.values()):
        for law in fig.laws:
            case = fig.base.with_(rocking_impact=law)
            key = f'{fig.number} {law}'
            out[key] = sweep_hash(fig, case) if fig.parameter else case_hash(case)
    return out


def main(argv: list[str]) -> int:
    got = fingerprint()
    if '--write' in argv:
        FINGERPRINT.write_text(json.dumps(got, indent=1, sort_keys=True) + '\n')
        print(f'wrote {FINGERPRINT.relative_to(ROOT)} ({len(got)} figure/law hashes)')
    else:
        print(json.dumps(got, indent=1, sort_keys=True))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
