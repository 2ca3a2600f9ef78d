"""Named records the kernels pass instead of long lists of scalars.

Numba compiles a namedtuple to a plain struct of its fields, so a record costs nothing over
the scalars it bundles (no allocation, no reference counting) and a call reads as what it
means.
"""

from collections import namedtuple

#: Where a step starts: the contact (``mode`` a ``codes`` mode, pivot side ``sigma`` and slip
#: direction ``nu``), the state ``th`` [rad], ``om`` [rad/s], ``u`` [m], ``v`` [m/s] at time
#: ``t`` [s], and its derivatives there (the step's first stage): ``k1th`` [rad/s], ``k1om``
#: [rad/s^2], ``k1u`` [m/s], ``k1v`` [m/s^2].
StepStart = namedtuple('StepStart', ('mode', 'sigma', 'nu', 'th', 'om', 'u', 'v', 't', 'k1th',
                                     'k1om', 'k1u', 'k1v'))
