"""Numba kernels: pure functions of arrays and scalars (no classes, no MPI).

The on-disk cache of every kernel here is keyed on the source of the whole
package, not only on the kernel's own file: Numba would otherwise keep a
kernel compiled with an old copy of a helper it inlines from another file
(``gran_contact``, ``tally``, ``geometry``).  Editing any file of this package
makes every cached kernel stale, and the next run recompiles them (once, in
the warm-up of dem2d/jit.py).
"""

import hashlib
import os

from numba.core import caching

HERE = os.path.dirname(os.path.abspath(__file__))


def _source_hash() -> str:
    digest = hashlib.sha256()
    for name in sorted(os.listdir(HERE)):
        if name.endswith(".py"):
            digest.update(name.encode())
            with open(os.path.join(HERE, name), "rb") as fh:
                digest.update(fh.read())
    return digest.hexdigest()


SOURCE_HASH = _source_hash()


class _PackageStamp:
    """Cache locator part: this package's kernels carry the package's source hash."""

    def get_source_stamp(self):
        return SOURCE_HASH

    @classmethod
    def from_function(cls, py_func, py_file):
        if os.path.dirname(os.path.abspath(py_file)) != HERE:
            return None
        return super().from_function(py_func, py_file)


class _UserDirLocator(_PackageStamp, caching.UserProvidedCacheLocator):
    """``NUMBA_CACHE_DIR`` set: the cache lives there."""


class _InTreeLocator(_PackageStamp, caching.InTreeCacheLocator):
    """Otherwise: ``__pycache__`` next to the kernels (if writable)."""


caching.CacheImpl._locator_classes[:0] = [_UserDirLocator, _InTreeLocator]
