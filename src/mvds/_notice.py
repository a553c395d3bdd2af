"""A hook called once per process just before the compiled engine first runs (pure Python:
no numba import). The CLI and the explorer register one that announces, when numba's cache
is cold, that the engine is being compiled (:func:`mvds._jit.cache_is_warm`); library calls
stay silent unless they register one.
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = ["engine_cold", "first_run", "on_first_run"]

_state: dict = {"hook": None, "done": False}


def on_first_run(hook: Callable[[], None] | None) -> None:
    """Register ``hook`` (called with no arguments before the engine's first run in this
    process; None: no hook).

    Parameters
    ----------
    hook : callable or None
        The hook.
    """
    _state["hook"] = hook
    _state["done"] = False


def engine_cold() -> bool:
    """True when the engine's entry point (:func:`mvds.engine.kernel.run_range`, which
    runs single simulations and the shares of ``run_rows``) is not in numba's cache: the
    next run compiles it (about :data:`mvds._jit.COMPILE_SECONDS`). What the CLI's notice,
    the explorer and ``mvds selftest`` ask (this imports numba).

    Returns
    -------
    bool
        False also when numba's cache cannot be asked (nothing is announced then).
    """
    from . import _jit
    from .engine import kernel

    return _jit.cache_is_warm((kernel.run_range,)) is False


def first_run() -> None:
    """Call the registered hook, the first time only (the engine's call sites call this)."""
    if _state["done"]:
        return
    _state["done"] = True
    if _state["hook"] is not None:
        _state["hook"]()
