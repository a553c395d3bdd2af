"""The errors a user can cause, in one hierarchy.

Every failure caused by what a user typed or named (a value, a file, a store, a scheduler
address) is an :class:`MvdsError`: the CLI prints its message as one line and exits with
status 2. Anything else that escapes is an internal bug and keeps its traceback.
"""

from __future__ import annotations

__all__ = ["CLIError", "MvdsError", "ParameterError", "RunError", "name_of"]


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


def name_of(value):
    """``value`` when it is a string, else None: a name to look up in a table of allowed
    names, so that a list or a table where a spec file wants a name (``quantity = []``) is
    refused by the lookup's own message instead of a ``TypeError`` (unhashable).

    Parameters
    ----------
    value : object
        What the user gave.

    Returns
    -------
    str or None
    """
    return value if isinstance(value, str) else None
