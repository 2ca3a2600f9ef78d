"""The compiled side of the core: numba kernels on plain floats and arrays (SI units).

Everything in this folder is ``@kernel`` code (see :mod:`.jit`) or the constants it reads;
the Python front ends (:mod:`rocking_monitor.core.simulate`, ``streaming``, ``monitor``) call
into it. Layout of state, parameter and result vectors: :mod:`rocking_monitor.core.codes`.
"""
