"""Model core: numba kernels and their Python front ends (numpy, numba and stdlib only).

Public names are re-exported here; see :mod:`rocking_monitor.core.block`,
:mod:`rocking_monitor.core.excitation`, :mod:`rocking_monitor.core.simulate` and
:mod:`rocking_monitor.core.streaming`.
"""

from rocking_monitor.core.block import Block, ModelOptions
from rocking_monitor.core.codes import Flag, Mode
from rocking_monitor.core.excitation import Harmonic, Sampled
from rocking_monitor.core.simulate import SimulationResult, simulate
from rocking_monitor.core.streaming import StreamingModel

__all__ = [
    'Block', 'ModelOptions', 'Flag', 'Mode', 'Harmonic', 'Sampled', 'SimulationResult',
    'simulate', 'StreamingModel',
]
