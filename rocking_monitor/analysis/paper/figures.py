"""The paper's figures: each one's case or sweep, the impact laws it is run with and the
findings the paper states about it, each with the rule that checks it."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from rocking_monitor.analysis.case import Case
from rocking_monitor.analysis.paper import rules as r

SLIDING = dict(mu_s=0.35, mu_k=0.3)
LAWS_DAMPED = ('housner', 'paper')
LAWS_UNDAMPED = ('undamped',)


@dataclass(frozen=True)
class Statement:
    """A finding of the paper and the rule that checks it on our results."""

    text: str
    check: Callable[[dict], tuple[bool | None, str]]
    # where no law reproduces it: the model assumption or the missing information that
    # explains why, and the section or study that shows it
    if_not: str = ''


@dataclass(frozen=True)
class Figure:
    number: str
    title: str
    base: Case
    laws: tuple[str, ...]
    parameter: str | None = None      # swept parameter (bifurcation figures)
    values: tuple[float, float, float] | None = None  # start, stop, step
    statements: tuple[Statement, ...] = ()
    needs: tuple[str, ...] = ()       # other results the checks compare with ("8b/paper")


# why a finding is not reproduced, where no law reproduces it (the studies that show it)
UNDAMPED_HORIZON = ('undamped (e = 1): no attractor, so a chaotic motion goes on until it '
                    'overturns, after a time set by the start and by round-off; the paper '
                    'gives neither its start nor its run length ("Undamped findings against '
                    'the run length")')
OVERTURN_HORIZON = ('undamped: overturning is a first passage whose chance grows with the '
                    'time allowed; at our run length not every point has overturned yet '
                    '("Undamped findings against the run length")')
EXPONENT_UNIT = ('the paper states neither the exponent\'s unit nor its run length: ours is '
                 'given per unit tau, per period and per second, and the table of numbers '
                 'compares per unit tau')
NO_PERIOD_FOUR = ('from rest at phase 0 no point of the paper\'s 0.05 grid settles to a '
                  'period-4 orbit; a (1,4) window narrower than the grid step, or reached '
                  'from another start, would be missed')
CASCADE = ('our route is a period-doubling cascade (2, 4, 8) into chaos, with no '
           'quasi-periodic window of two grid points or more before it')
SLIDING_CHAOS = ('the model\'s impact with friction (Housner\'s rocking impact with the '
                 'incremental friction impulse) settles the sliding cases to periodic orbits '
                 'from rest at phase 0; other impact laws or other starts make them chaotic '
                 '("Sliding chaos")')


def _r(start, stop, step):
    return (start, stop, step)


FIGURES: tuple[Figure, ...] = (
    Figure('2', 'undamped, horizontal only', Case(Omega=15.708), LAWS_UNDAMPED, 'A_h',
           _r(1.0, 10.0, 0.05), (
               Statement('no stable periodic response; only quasi-periodic, chaotic and '
                         'overturning', r.no_periodic),
               Statement('for A_h below about 3.8 the response amplitude is below 0.1',
                         r.small_below(3.8, 0.1)),
               Statement('the maximum amplitude grows with A_h and overturning becomes more '
                         'likely (likely beyond A_h = 10)', r.grows_with_parameter),
           )),
    Figure('3', 'undamped chaotic, horizontal only', Case(A_h=3.958, Omega=15.708),
           LAWS_UNDAMPED, statements=(
               Statement('chaotic response', r.chaotic, UNDAMPED_HORIZON),
               Statement('rocking amplitude restricted to around 0.1', r.amplitude_about(
                   0.1, 0.5), UNDAMPED_HORIZON),
           )),
    Figure('4', 'undamped overturning twin of Fig. 3', Case(A_h=3.957, Omega=15.708),
           LAWS_UNDAMPED, statements=(
               Statement('overturns (A_h 3.957, Fig. 3\'s 3.958: "a unit difference in the '
                         'fifth significant figure")', r.overturns),
           )),
    Figure('5', 'undamped, vertical excitation added (caption: Omega 15.807, read as the '
           'text\'s 15.708)', Case(A_h=3.0, Omega=15.708),
           LAWS_UNDAMPED, 'A_v', _r(0.0, 3.0, 0.02), (
               Statement('A_v = 2 or higher overturns in all cases', r.overturns_above(2.0),
                         OVERTURN_HORIZON),
           )),
    Figure('6', 'undamped, stable chaotic, horizontal + vertical',
           Case(A_h=2.0, A_v=0.15, Omega=15.708), LAWS_UNDAMPED, statements=(
               Statement('stable chaotic response (strange attractor)', r.chaotic),
               Statement('largest Lyapunov exponent 1.1', r.lyapunov_is(1.1), EXPONENT_UNIT),
           )),
    Figure('7', 'undamped, overturning, horizontal + vertical',
           Case(A_h=2.0, A_v=0.35, Omega=15.708), LAWS_UNDAMPED, statements=(
               Statement('diverges, leading to overturning', r.overturns),
               Statement('largest Lyapunov exponent 0.31', r.lyapunov_is(0.31), EXPONENT_UNIT),
           )),
    Figure('8a', 'damped, horizontal only, Omega = 15.708', Case(Omega=15.708), LAWS_DAMPED,
           'A_h', _r(1.0, 10.0, 0.05), (
               Statement('periodic responses only (harmonic, 1/3 and 1/4 subharmonics)',
                         r.only_periodic),
               Statement('(1,1), (1,3) and (1,4) modes occur', r.modes_include(1, 3, 4),
                         NO_PERIOD_FOUR),
           )),
    Figure('8b', 'damped, horizontal only, Omega = 10', Case(Omega=10.0), LAWS_DAMPED, 'A_h',
           _r(1.0, 10.0, 0.05), (
               Statement('periodic responses only', r.only_periodic,
                         'a few points at the top of the range overturn from rest at phase 0'),
               Statement('(1,1), (1,3) and (1,4) modes occur', r.modes_include(1, 3, 4),
                         NO_PERIOD_FOUR),
           )),
    Figure('9a', 'damped, A_h = 3, vertical swept, Omega = 15.708', Case(Omega=15.708),
           LAWS_DAMPED, 'A_v', _r(0.0, 3.0, 0.02), (
               Statement('(1,1) -> (1,2) -> quasi-periodic -> chaotic as A_v grows',
                         r.has_mode_sequence, CASCADE),
               Statement('no overturning at Omega = 15.708', r.overturns_somewhere(False)),
           )),
    Figure('9b', 'damped, A_h = 3, vertical swept, Omega = 10', Case(Omega=10.0), LAWS_DAMPED,
           'A_v', _r(0.0, 3.0, 0.02), (
               Statement('(1,1) -> (1,2) -> quasi-periodic -> chaotic as A_v grows',
                         r.has_mode_sequence, CASCADE),
               Statement('overturning occurs at Omega = 10', r.overturns_somewhere(True)),
               Statement('bifurcation starts at A_v = 1.7', r.first_change(1.7, 0.05)),
               Statement('1/2 subharmonic turns chaotic at A_v about 2.3',
                         r.first_chaotic(2.3, 0.1)),
           )),
    Figure('10', 'damped chaotic, horizontal + vertical, no sliding',
           Case(A_h=3.0, A_v=2.5, Omega=10.0), LAWS_DAMPED, statements=(
               Statement('chaotic response', r.chaotic),
               Statement('largest Lyapunov exponent 1.04', r.lyapunov_is(1.04), EXPONENT_UNIT),
           )),
    Figure('11', 'sliding, horizontal only, Omega = 10', Case(Omega=10.0, **SLIDING),
           LAWS_DAMPED, 'A_h', _r(1.0, 10.0, 0.05), (
               Statement('chaotic for several A_h once sliding is allowed',
                         r.chaotic_somewhere, SLIDING_CHAOS),
               Statement('between A_h 3.5 and 7.7 no (1,3) mode (sliding suppresses it)',
                         r.no_period_in(3, 3.5, 7.7, without_sliding='8b')),
           ), needs=('8b',)),
    Figure('12', 'sliding, A_h = 5.2, Omega = 10', Case(A_h=5.2, Omega=10.0, **SLIDING),
           LAWS_DAMPED, statements=(
               Statement('chaotic with sliding', r.chaotic, SLIDING_CHAOS),
               Statement('without sliding the same case is a 1/3 subharmonic (1,3)',
                         r.no_slide_period('12-no-sliding', 3)),
           ), needs=('12-no-sliding',)),
    Figure('13', 'sliding, mu_s = 0.4, mu_k = 0.35, A_h = 5.2',
           Case(A_h=5.2, Omega=10.0, mu_s=0.4, mu_k=0.35), LAWS_DAMPED, statements=(
               Statement('a 1/3 subharmonic (1,3) with these friction coefficients',
                         r.period_is(3)),
           )),
    Figure('14', 'sliding, A_h = 3, vertical swept, Omega = 10', Case(Omega=10.0, **SLIDING),
           LAWS_DAMPED, 'A_v', _r(0.0, 3.0, 0.02), (
               Statement('bifurcation starts at A_v = 1.7 (as without sliding)',
                         r.first_change(1.7, 0.05)),
               Statement('the 1/2 -> chaotic transition starts near A_v = 2.0',
                         r.first_chaotic(2.0, 0.1), 'with the model\'s friction impulse sliding '
                         'delays the chaos less than the paper says (Fig. 9b: 2.32)'),
               Statement('no overturning', r.overturns_somewhere(False)),
               Statement('smaller amplitudes than without sliding (Fig. 9b)',
                         r.smaller_than('9b')),
           ), needs=('9b',)),
    Figure('15', 'sliding, A_h = 3, A_v = 2.0, Omega = 10',
           Case(A_h=3.0, A_v=2.0, Omega=10.0, **SLIDING), LAWS_DAMPED, statements=(
               Statement('chaotic (a 1/2 subharmonic without sliding)', r.chaotic, SLIDING_CHAOS),
               Statement('sliding always positive (one direction)', r.slides_one_way),
           )),
    Figure('16', 'sliding, A_h = 3, A_v = 2.5, Omega = 10 (Fig. 10 with sliding)',
           Case(A_h=3.0, A_v=2.5, Omega=10.0, **SLIDING), LAWS_DAMPED, statements=(
               Statement('chaotic response', r.chaotic, SLIDING_CHAOS),
               Statement('largest Lyapunov exponent 1.76 (up from 1.04 without sliding)',
                         r.lyapunov_is(1.76), SLIDING_CHAOS),
               Statement('sliding occurs in one direction only', r.slides_either_way),
               Statement('rocking amplitude reduced significantly compared with Fig. 10',
                         r.smaller_than('10', 0.8)),
           ), needs=('10',)),
)
HELPERS = {'12-no-sliding': Figure('12-no-sliding', 'Fig. 12 without sliding',
                                   Case(A_h=5.2, Omega=10.0), LAWS_DAMPED)}
