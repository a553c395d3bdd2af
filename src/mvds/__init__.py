"""mvds: design and verification of the mechanical stable platform of mechanical vertical
drilling systems (after Chai et al. 2024, Front. Energy Res. 12:1426840)."""

from importlib.metadata import PackageNotFoundError, version

from . import analytic, presets, units
from .analytic import (
    THETA_STAR,
    Analysis,
    MotionState,
    alpha_c,
    alpha_c_prime,
    alpha_crit,
    alpha_l,
    analyze,
    critical_deflection_angles,
    max_deflection,
    motion_state,
    n_c,
    omega_c,
    phase_portrait,
    theta_c,
    torque_budget,
)
from .drive import ConstantSpeed, Drive
from .parameters import (
    AxialVibration,
    ContactModel,
    Design,
    FrictionModel,
    Operation,
    ParameterError,
    RangeWarning,
    SolverSettings,
    TorsionalVibration,
    table1_sample,
)

#: Names served lazily (PEP 562): the simulation layer loads the compiled engine (numba),
#: which ``mvds analyze`` and the other closed-form paths never need.
_LAZY = {"SpeedProfile": "drive", "simulate": "simulation", "simulate_many": "simulation"}


def __getattr__(name):
    """Import the simulation layer on first use of one of its names (see ``_LAZY``)."""
    if name in _LAZY:
        import importlib

        mod = importlib.import_module(f".{_LAZY[name]}", __name__)
        value = getattr(mod, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

try:
    __version__ = version("mvds")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0+unknown"

__all__ = [
    "THETA_STAR",
    "Analysis",
    "AxialVibration",
    "ConstantSpeed",
    "ContactModel",
    "Design",
    "Drive",
    "FrictionModel",
    "MotionState",
    "Operation",
    "ParameterError",
    "RangeWarning",
    "SolverSettings",
    "SpeedProfile",
    "TorsionalVibration",
    "__version__",
    "alpha_c",
    "alpha_c_prime",
    "alpha_crit",
    "alpha_l",
    "analytic",
    "analyze",
    "critical_deflection_angles",
    "max_deflection",
    "motion_state",
    "n_c",
    "omega_c",
    "phase_portrait",
    "presets",
    "simulate",
    "simulate_many",
    "table1_sample",
    "theta_c",
    "torque_budget",
    "units",
]
