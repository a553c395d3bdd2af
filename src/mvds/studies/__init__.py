"""Design tools after the paper: studies driven by a TOML spec over many designs.

Every study has one shape (docs/user_guide.md): a spec file names parameters with ranges or
distributions, an output quantity (:data:`mvds.studies.evaluate.QUANTITIES`: the analytic
``alpha_c`` / ``alpha_crit`` or the simulated ``critical_deviation``) and what to do with it.
:mod:`.spec` parses the common parts of the spec files once; :mod:`.evaluate` computes one
output over many designs in one vectorised call (numpy for the analytic quantities, the
batched search and the map executors, local or Dask, for the simulated one). Each study lives
in its own module and returns a result object with ``to_xarray()``, ``summary()`` (the
``--json`` dict) and ``plot()``.

One protocol registers the study subcommands: each module in :data:`COMMANDS` has
``register(subparsers) -> ArgumentParser``, which adds its subcommand, its options (the
shared ones from :func:`mvds.studies._output.add_spec_arguments`) and its ``func``; the CLI
calls :func:`register_all`. Friction is set in a spec by the ``[friction]`` table
(``[output.friction]`` in the sensitivity and uncertainty specs), read by
:func:`mvds.studies.spec.friction_table`.
"""

import importlib

from . import design
from .evaluate import QUANTITIES, Conditions, Evaluation, evaluate

__all__ = ["COMMANDS", "QUANTITIES", "Conditions", "Evaluation", "design", "evaluate",
           "register_all"]

#: The study subcommands, in the order ``mvds --help`` lists them (module names).
COMMANDS = ("design", "startup", "sensitivity", "uncertainty")


def register_all(subparsers) -> None:
    """Add every study subcommand of :data:`COMMANDS` to the ``mvds`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        ``ArgumentParser.add_subparsers()`` of the ``mvds`` parser.
    """
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name}").register(subparsers)
