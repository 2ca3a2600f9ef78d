"""The one place that sets the numba jit policy for every kernel.

Kernels are cached on disk (``cache=True``), never use fastmath (event location and energy
checks need IEEE arithmetic), and use numpy's error model so a division by zero gives inf/nan
instead of raising inside a kernel. ``NUMBA_DISABLE_JIT=1`` turns them into plain Python, which
lets coverage see kernel bodies.

Numba's cache checks only the source file of each function, while a cached caller embeds the
compiled code of the kernels it calls from other files. So the cache lives in a folder named
after a hash of every file of ``core`` (the kernels and the codes they read): any change
to the core starts a fresh cache.
Inside it, each source file's kernels are under its path within the package and a digest
of its content (numba's own locator names the folder after its absolute path): the same
sources installed elsewhere (a colcon install space, a second clone) load what the first
compiled, and a file that differs has a folder of its own.
The folder is under ``NUMBA_CACHE_DIR`` if set, else under the checkout's ``.numba_cache``
where the package runs from a checkout that has one (the cache ``make setup`` warms, so
``.venv/bin/rocking-monitor node`` started by hand finds it too), else under
``~/.cache/rocking_monitor``.
"""

import functools
import hashlib
import os
import pathlib
import tempfile

import numba
from numba import njit
from numba.core import caching

_PACKAGE = pathlib.Path(__file__).resolve().parents[2]  # rocking_monitor/


def _cache_dir() -> str:
    core = pathlib.Path(__file__).resolve().parents[1]  # the kernels and the codes they use
    digest = hashlib.sha1()
    for path in sorted(core.rglob('*.py')):
        digest.update(str(path.relative_to(core)).encode())
        digest.update(path.read_bytes())
    checkout = core.parents[1] / '.numba_cache'  # the one `make setup` warms, if any
    base = os.environ.get('NUMBA_CACHE_DIR') or (
        str(checkout) if checkout.is_dir() else os.path.join(
            os.path.expanduser('~'), '.cache', 'rocking_monitor'))
    for root in (base, os.path.join(tempfile.gettempdir(), 'rocking_monitor_numba')):
        folder = os.path.join(root, 'core-' + digest.hexdigest()[:16])
        try:
            os.makedirs(folder, exist_ok=True)
        except OSError:
            continue
        if os.access(folder, os.W_OK):
            return folder
    return folder


@functools.cache
def _source_digest(path: pathlib.Path) -> str:
    return hashlib.sha1(path.read_bytes()).hexdigest()[:16]


class PackageCacheLocator(caching.UserProvidedCacheLocator):
    """Numba's locator for ``numba.config.CACHE_DIR``, with the subfolder of a file of this
    package named after its path inside the package and its content, not its place on disk.

    The content is in the name because the top folder's digest covers ``core`` only: two
    installs whose ``io/cdr.py`` differ would otherwise share one index, recompile in turn
    and, in the window between reading the index and its data, one could run the other's
    code (a reviewer made it happen)."""

    @classmethod
    def get_suitable_cache_subpath(cls, py_file: str) -> str:
        path = pathlib.Path(py_file).resolve()
        try:
            inside = path.relative_to(_PACKAGE)
        except ValueError:
            return super().get_suitable_cache_subpath(py_file)
        return '-'.join(('rocking_monitor', *inside.with_suffix('').parts, _source_digest(path)))


numba.config.CACHE_DIR = _cache_dir()
if PackageCacheLocator not in caching.CacheImpl._locator_classes:
    caching.CacheImpl._locator_classes.insert(0, PackageCacheLocator)

kernel = njit(cache=True, fastmath=False, error_model='numpy', nogil=True)
"""Decorator for every compiled function of the model."""

inline_kernel = njit(cache=True, fastmath=False, error_model='numpy', nogil=True, inline='always')
"""Decorator for the small functions of the per-stage hot path (right-hand side, deck motion):
inlined at numba's level, so no call, argument passing or reference counting per stage."""

parallel_kernel = njit(cache=True, fastmath=False, error_model='numpy', nogil=True,
                       parallel=True)
"""Decorator for the ensemble kernels, whose ``prange`` loops run independent members on
numba's worker threads (each member's result depends on its index alone, so the outcome does
not depend on the number of threads)."""
