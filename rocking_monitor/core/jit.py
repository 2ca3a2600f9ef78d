"""The one place that sets the numba jit policy for every kernel.

Kernels are cached on disk (``cache=True``; set ``NUMBA_CACHE_DIR`` for read-only installs),
never use fastmath (event location and energy checks need IEEE arithmetic), and use numpy's
error model so a division by zero gives inf/nan instead of raising inside a kernel.
``NUMBA_DISABLE_JIT=1`` turns them into plain Python, which lets coverage see kernel bodies.
"""

from numba import njit

kernel = njit(cache=True, fastmath=False, error_model='numpy', nogil=True)
"""Decorator for every compiled function of the model."""
