"""The registry of plate-valve friction laws: what each law is, which parameters it reads,
and what the engine and the outcome rules may assume of it.

One descriptor per law (:class:`FrictionLaw`), in :data:`LAWS`. Everything that offers a
choice of law reads it from here: :class:`mvds.FrictionModel` (its ``law`` choices and the
law-specific parameters, with units and ranges), the ``--friction`` option of every
subcommand (:func:`names`), the explorer's menu, study spec files and the docs. The engine
asks the descriptor, never the law's name:

* ``modes``: the law has stick and slip modes (event-driven: the relative velocity crossing
  zero is an event, sticking is the closed-form stick phase); otherwise it is one smooth ODE;
* ``constant_slip``: the slip torque does not depend on the relative speed (mu_d r_f F_n),
  so the integrator's fast path skips the shell speed;
* ``constant_input_rule``: the early rules at a constant input (passing the top decides
  "rotates", turning back before it on the first swing decides "cannot rotate"; theory
  manual, section 14) are valid: they need friction that does not pump energy into the
  block, which a slip torque that falls with speed does;
* ``energy_rules``: the energy seal and the top rule under vibration are valid: they need a
  constant slip torque T_d and stick-slip modes (theory manual, "the energy seal").

Adding a law: a descriptor here (its parameters as :class:`LawParameter`, its kernel
values in :meth:`FrictionLaw.kernel_values`), its slip torque in
:func:`mvds.engine.model.friction_core` (and, if it reads new numbers, their kernel fields in
:mod:`mvds.engine.layout`), and its tests. This module imports nothing compiled, so the
parameter classes and the CLI can read it without loading numba.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from ..presets import PAPER_SIMULATION

__all__ = ["LAWS", "FrictionLaw", "Law", "LawParameter", "get", "names"]


class Law(enum.IntEnum):
    """Kernel code of a friction law (the ``law`` field of the parameter vector)."""

    COULOMB = 0
    REGULARIZED = 1
    STRIBECK = 2


@dataclass(frozen=True)
class LawParameter:
    """A parameter that one friction law reads (a field of :class:`mvds.FrictionModel`).

    ``lower``/``strict``/``upper`` bound the SI value; ``default`` is in SI.
    """

    name: str
    symbol: str
    unit: str
    display: str
    lower: float
    strict: bool
    description: str
    default: float
    upper: float = math.inf


@dataclass(frozen=True)
class FrictionLaw:
    """One friction law: its name and code, its source, its parameters, and what the engine
    and the outcome rules may assume of it (module docstring).

    Parameters
    ----------
    name : str
        The name users type (``--friction NAME``, ``FrictionModel(law=NAME)``).
    code : Law
        Kernel code.
    summary : str
        One line for menus and help.
    source : str
        Where its equation comes from (paper equation or reference), and the theory-manual
        section.
    modes, constant_slip, constant_input_rule, energy_rules : bool
        What the engine may assume (module docstring).
    parameters : tuple of LawParameter
        The :class:`mvds.FrictionModel` fields only this law reads.
    """

    name: str
    code: Law
    summary: str
    source: str
    modes: bool
    constant_slip: bool
    constant_input_rule: bool
    energy_rules: bool
    parameters: tuple[LawParameter, ...] = ()

    def kernel_values(self, friction, r_eff: float) -> dict[str, float]:
        """The law-specific fields of :class:`mvds.engine.layout.KernelParams`, SI.

        Parameters
        ----------
        friction : FrictionModel
            The friction model (its law is this one).
        r_eff : float
            The radius at which the law's sliding velocity is taken, m
            (``effective_radius_factor * r_p``).

        Returns
        -------
        dict
            ``w_stiction``, ``w_dynamic`` (Eq. 31's v_s, v_d as relative angular speeds,
            rad/s), ``w_stribeck`` (rad/s), ``stribeck_exponent``, ``viscous``
            (N*m*s/rad); the fields a law does not use are 0 except the regularised
            law's, which every law carries (they were always packed).
        """
        out = {"w_stiction": friction.stiction_velocity / r_eff,
               "w_dynamic": friction.dynamic_velocity / r_eff,
               "w_stribeck": 0.0, "stribeck_exponent": 0.0, "viscous": 0.0}
        if self.code == Law.STRIBECK:
            out.update(w_stribeck=friction.stribeck_velocity / r_eff,
                       stribeck_exponent=friction.stribeck_exponent,
                       viscous=friction.viscous_friction)
        return out


_REGULARIZED_PARAMS = (
    LawParameter("stiction_velocity", "v_s", "m/s", "mm/s", 0.0, True,
                 "static friction transition velocity v_s of Eq. (31)",
                 PAPER_SIMULATION["stiction_velocity"]),
    LawParameter("dynamic_velocity", "v_d", "m/s", "mm/s", 0.0, True,
                 "dynamic friction transition velocity v_d of Eq. (31)",
                 PAPER_SIMULATION["dynamic_velocity"]),
)

_STRIBECK_PARAMS = (
    LawParameter("stribeck_velocity", "v_st", "m/s", "mm/s", 0.0, True,
                 "Stribeck velocity v_S (sliding speed at r_eff at which mu has fallen "
                 "1/e of the way from mu_s to mu_d)", 0.01),
    LawParameter("stribeck_exponent", "delta_st", "", "", 1.0, False,
                 "Stribeck exponent delta (1: exponential, 2: Gaussian decay)", 2.0,
                 upper=10.0),
    LawParameter("viscous_friction", "c_v", "N*m*s/rad", "N*m*s/rad", 0.0, False,
                 "viscous drag of the valve film, torque per rad/s of slip", 0.0),
)

#: Every friction law, by name (the first is the default).
LAWS: dict[str, FrictionLaw] = {
    law.name: law for law in (
        FrictionLaw("coulomb", Law.COULOMB,
                    "exact Coulomb friction with stiction (mu_s to stick, mu_d in slip)",
                    "Eq. (2) with stick and slip modes; theory manual section 9",
                    modes=True, constant_slip=True, constant_input_rule=True,
                    energy_rules=True),
        FrictionLaw("regularized", Law.REGULARIZED,
                    "the paper's Eq. (31): a continuous mu(v), no true sticking",
                    "Eq. (31), the cubic STEP function; theory manual section 9",
                    modes=False, constant_slip=False, constant_input_rule=True,
                    energy_rules=False, parameters=_REGULARIZED_PARAMS),
        FrictionLaw("stribeck", Law.STRIBECK,
                    "Stribeck friction with stiction and viscous drag: "
                    "mu(v) = mu_d + (mu_s - mu_d) exp(-(v/v_S)^delta), + c_v v",
                    "Stribeck curve as in Armstrong-Helouvry, Dupont and Canudas de Wit "
                    "(1994), Automatica 30(7):1083-1138, Eq. (4); theory manual section 9",
                    modes=True, constant_slip=False, constant_input_rule=False,
                    energy_rules=False, parameters=_STRIBECK_PARAMS),
    )
}


def names() -> tuple[str, ...]:
    """The law names, the default first (``--friction`` choices, menus)."""
    return tuple(LAWS)


def get(name) -> FrictionLaw:
    """The descriptor of a law by name or kernel code; an unknown law is an error.

    Parameters
    ----------
    name : str or int
        Law name (``"coulomb"``) or kernel code.

    Returns
    -------
    FrictionLaw

    Raises
    ------
    ValueError
        Naming the value and the known laws.
    """
    if isinstance(name, str):
        if name in LAWS:
            return LAWS[name]
    else:
        for law in LAWS.values():
            if law.code == name:
                return law
    raise ValueError(f"unknown friction law {name!r}; use one of "
                     + ", ".join(repr(n) for n in LAWS))
