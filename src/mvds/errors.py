"""The errors a user can cause, in one hierarchy.

Every failure caused by what a user typed or named (a value, a file, a store, a scheduler
address) is an :class:`MvdsError`: the CLI prints its message as one line and exits with
status 2. Anything else that escapes is an internal bug and keeps its traceback.
"""

from __future__ import annotations

__all__ = ["CLIError", "MvdsError", "ParameterError", "RunError"]


class MvdsError(Exception):
    """Base class of the user-facing errors (one line at the CLI, exit status 2)."""


class RunError(MvdsError, RuntimeError):
    """A run could not be carried out for a reason outside the parameters (an unreachable or
    lost Dask scheduler, a damaged store); the message says what to do."""


class ParameterError(MvdsError, ValueError):
    """A parameter value is not allowed (non-physical, unknown name, wrong dimension).

    Re-exported by :mod:`mvds.parameters`, where most of them are raised.
    """


class CLIError(MvdsError):
    """Bad input at the command line (an option's form): printed as one line, exit status 2."""
