"""Design tools after the paper: studies driven by a TOML spec over many designs.

Every study has one shape (docs/user_guide.md): a spec file names parameters with ranges or
distributions, an output quantity (:data:`mvds.studies.evaluate.QUANTITIES`: the analytic
``alpha_c`` / ``alpha_crit`` or the simulated ``critical_deviation``) and what to do with it.
:mod:`.spec` parses the common parts of the spec files once; :mod:`.evaluate` computes one
output over many designs in one vectorised call (numpy for the analytic quantities, the
batched search and the map executors, local or Dask, for the simulated one). Each study lives
in its own module and returns a result object with ``to_xarray()``, ``summary()`` (the
``--json`` dict) and ``plot()``.
"""

from . import design
from .evaluate import QUANTITIES, Conditions, Evaluation, evaluate

__all__ = ["QUANTITIES", "Conditions", "Evaluation", "design", "evaluate"]
