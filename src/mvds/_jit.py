"""numba's ``njit`` for mvds, with an on-disk cache that cannot go stale across modules.

numba keys a cached function on its *own* source file only. The engine inlines functions
across modules (:func:`mvds.engine.model.accel` into the integrator, the shell input of
:mod:`mvds.dynamics.excitation` into the rules), so after an edit of ``model.py`` alone the
cached kernel would still hold the old torques and give silently wrong results (a developer
editing an installed tree, or a ``git pull`` that touches one file, hits it).

Importing this module puts a cache locator in front of numba's own ones. For the source
files of the compiled modules of mvds (:data:`JIT_MODULES`) it stamps every cache entry with
one hash of all of them, so a change to any one invalidates all their entries (they are
recompiled once); other code keeps numba's usual locators. Every compiled module of mvds
imports ``njit`` from here, so the locator is in place before the first decoration.
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

from numba import njit
from numba.core import caching

__all__ = ["COMPILE_SECONDS", "JIT_MODULES", "cache_is_warm", "installed", "njit",
           "source_stamp"]

_ROOT = Path(__file__).resolve().parent
#: The modules with compiled (cached) functions, relative to the package.
JIT_MODULES = ("drillstring/wave.py", "dynamics/contact.py", "dynamics/excitation.py",
               "dynamics/friction.py", "engine/kernel.py", "engine/layout.py",
               "engine/model.py", "engine/reference.py", "engine/rules.py")


@functools.lru_cache(maxsize=1)
def source_stamp() -> str:
    """SHA-256 over the sources of :data:`JIT_MODULES` (computed once a process).

    Returns
    -------
    str
        Hex digest.
    """
    h = hashlib.sha256()
    for rel in JIT_MODULES:
        h.update(rel.encode())
        h.update((_ROOT / rel).read_bytes())
    return h.hexdigest()


def _ours(py_file) -> bool:
    try:
        return Path(py_file).resolve().relative_to(_ROOT).as_posix() in JIT_MODULES
    except (ValueError, OSError):
        return False


def _locator(base):
    """A subclass of numba's locator ``base`` that takes only mvds's compiled modules and
    stamps them with :func:`source_stamp`."""

    class _Package(base):
        def get_source_stamp(self):
            return ("mvds", source_stamp())

        @classmethod
        def from_function(cls, py_func, py_file):
            if not _ours(py_file):
                return None
            return super().from_function(py_func, py_file)

    _Package.__name__ = _Package.__qualname__ = f"Mvds{base.__name__.lstrip('_')}"
    return _Package


def _numba_name(name):
    """numba's caching class ``name`` (public since numba 0.61, underscored before)."""
    return getattr(caching, name, None) or getattr(caching, "_" + name, None)


def installed() -> bool:
    """True when the package-wide cache stamp is in force (tests check it: numba could
    rename what this relies on).

    Returns
    -------
    bool
    """
    impl = _numba_name("CacheImpl")
    return impl is not None and any(getattr(c, "__name__", "").startswith("Mvds")
                                    for c in impl._locator_classes)


#: Compile time of the engine on a cold cache, as measured on the reference machine (2 cores;
#: the first ``mvds critical`` after ``pip install``), s: what the notice announces.
COMPILE_SECONDS = 30


def cache_is_warm(dispatchers) -> bool | None:
    """True if numba's on-disk cache holds a compiled version of every dispatcher for the
    current sources (the package stamp), False if one must be compiled, None if numba's
    cache could not be asked (then nothing is announced).

    Parameters
    ----------
    dispatchers : iterable
        numba dispatchers (functions decorated with :func:`njit` ``cache=True``).

    Returns
    -------
    bool or None
    """
    try:
        return all(bool(d._cache._cache_file._load_index()) for d in dispatchers)
    except Exception:  # numba's private cache API changed: do not guess
        return None


def _install():
    impl = _numba_name("CacheImpl")
    bases = [_numba_name(n) for n in ("UserProvidedCacheLocator", "InTreeCacheLocator",
                                      "UserWideCacheLocator")]
    if installed() or impl is None or None in bases:
        return
    impl._locator_classes = [_locator(b) for b in bases] + list(impl._locator_classes)


_install()
