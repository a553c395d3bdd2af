"""The one place where unit strings are parsed and quantities are formatted for people.

Everything inside mvds is a float in SI (m, kg, s, N, Pa, rad). Text typed by a person
("40 mm", "1 MPa", "7.8 g/cm^3", "120 rpm", "720 deg/s") is converted here, once.

The registry is pint's default one with a single change: the radian is a *base dimension*
``[angle]`` instead of being dimensionless. This is deliberate. With a dimensionless radian,
pint converts ``2 Hz`` silently into ``2 rad/s`` (a factor 2*pi wrong for a rotation speed) and
accepts ``"1 N*mm*s"`` for a damping coefficient whose paper unit may be per degree. With the
angle dimension, an angular speed must be written with an angle in it (``rpm``, ``rad/s``,
``deg/s``), and a frequency in Hz is converted to rad/s only by the explicit
:func:`to_angular_frequency`.
"""

from __future__ import annotations

import functools
import math
import pathlib
import re
from dataclasses import dataclass

__all__ = [
    "UnitError",
    "factor",
    "format_quantity",
    "parse",
    "parse_angular_frequency",
    "registry",
]


class UnitError(ValueError):
    """A quantity typed by a person could not be read or has the wrong dimension."""


@functools.cache
def registry():
    """The mvds pint registry (created on first use, ~0.1 s)."""
    import pint

    root = pathlib.Path(pint.__file__).parent
    text = (root / "default_en.txt").read_text(encoding="utf-8")
    const = (root / "constants_en.txt").read_text(encoding="utf-8")
    base_radian = "\nradian = [] = rad\n"
    if base_radian not in text or "@import constants_en.txt" not in text:  # pragma: no cover
        raise RuntimeError(
            f"pint {pint.__version__}: default_en.txt no longer defines the radian as "
            "'radian = [] = rad'; mvds.units must be updated"
        )
    text = text.replace(base_radian, "\nradian = [angle] = rad\n")
    text = text.replace("@import constants_en.txt", const)
    ureg = pint.UnitRegistry(None)
    ureg.load_definitions(text.splitlines())
    return ureg


@dataclass(frozen=True)
class _Kind:
    si: str  # the SI unit mvds stores
    example: str  # shown in error messages


#: SI unit strings by the unit a caller asks for; ``""`` is dimensionless.
_EXAMPLES = {
    "m": "40 mm",
    "kg/m^3": "7.8 g/cm^3",
    "Pa": "1 MPa",
    "Pa*s": "20 mPa*s",
    "N*m*s/rad": "1 N*mm*s/rad",
    "m/s^2": "9.8 m/s^2",
    "rad": "7.05 deg",
    "rad/s": "120 rpm",
    "s": "20 s",
    "N": "450 N",
    "N/m": "1e5 N/mm",
    "kg": "0.2 kg",
    "m/s": "0.01 mm/s",
    "": "0.08",
}

_NUMBER = re.compile(r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*$")


def parse(value, unit: str, name: str = "value") -> float:
    """Convert a quantity typed by a person into a float in the SI unit ``unit``.

    Parameters
    ----------
    value : str, int or float
        ``"40 mm"``, ``"120 rpm"``; a bare number is accepted only for dimensionless
        quantities (``unit=""``), because a bare ``40`` for a radius is exactly the mm/m trap.
    unit : str
        The SI unit wanted, e.g. ``"m"``, ``"rad/s"``, ``""`` for dimensionless.
    name : str
        Parameter name used in error messages.

    Returns
    -------
    float
        The value in ``unit``.

    Raises
    ------
    UnitError
        Naming ``name``, the text given and an example of what is allowed.
    """
    example = _EXAMPLES.get(unit, f"1 {unit}")
    if isinstance(value, bool):
        raise UnitError(f"{name}: {value!r} is not a quantity (e.g. {example!r})")
    if isinstance(value, int | float):
        if unit == "":
            return float(value)
        raise UnitError(
            f"{name}: {value!r} has no unit; write it with one, e.g. {example!r}"
        )
    if not isinstance(value, str):
        raise UnitError(f"{name}: {value!r} is not a quantity (e.g. {example!r})")
    text = value.strip()
    if not text:
        raise UnitError(f"{name}: empty value (e.g. {example!r})")
    if _NUMBER.match(text) and unit != "":
        raise UnitError(f"{name}: {text!r} has no unit; write it with one, e.g. {example!r}")
    import pint

    ureg = registry()
    try:
        q = ureg.Quantity(text)
    except (pint.errors.PintError, SyntaxError, TypeError, ValueError, AttributeError) as exc:
        raise UnitError(
            f"{name}: cannot read {text!r} as a quantity ({exc}); e.g. {example!r}"
        ) from None
    try:
        out = q.to(unit) if unit else q.to("dimensionless")
    except pint.errors.DimensionalityError:
        want = "dimensionless" if not unit else str(ureg.Quantity(1, unit).dimensionality)
        hint = ""
        if unit == "rad/s" and q.dimensionality == ureg.Quantity(1, "Hz").dimensionality:
            hint = " (an angular speed needs an angle: 'rpm', 'rad/s', 'deg/s')"
        raise UnitError(
            f"{name}: {text!r} has dimension {q.dimensionality}, expected {want}{hint}; "
            f"e.g. {example!r}"
        ) from None
    mag = out.magnitude
    try:
        mag = float(mag)
    except TypeError:
        raise UnitError(f"{name}: {text!r} is not a single number; e.g. {example!r}") from None
    return mag


def parse_angular_frequency(value, name: str = "frequency") -> float:
    """Parse a vibration frequency into rad/s, accepting Hz explicitly.

    ``"18 rad/s"`` -> 18.0; ``"2 Hz"`` -> 2*pi*2 = 12.566 (one cycle is 2*pi rad). The paper's
    Eqs. (33) and (35) multiply the frequency directly by t, so inside mvds B and F are angular
    frequencies in rad/s (see the theory manual, "frequency units").
    """
    if isinstance(value, str) and not _NUMBER.match(value.strip()):
        import pint

        ureg = registry()
        try:
            q = ureg.Quantity(value.strip())
        except (pint.errors.PintError, SyntaxError, TypeError, ValueError, AttributeError):
            q = None
        if q is not None and q.dimensionality == ureg.Quantity(1, "Hz").dimensionality:
            return float(q.to("Hz").magnitude) * 2.0 * math.pi
    return parse(value, "rad/s", name)


def format_quantity(value_si: float, si_unit: str, display_unit: str, digits: int = 4) -> str:
    """Format an SI float in ``display_unit`` for people, e.g. ``'40 mm'``."""
    if value_si is None or (isinstance(value_si, float) and math.isnan(value_si)):
        return "n/a"
    mag = float(value_si) * factor(si_unit, display_unit)
    return f"{mag:.{digits}g} {display_unit}".rstrip()


@functools.cache
def factor(si_unit: str, display_unit: str) -> float:
    """Multiplicative factor from ``si_unit`` to ``display_unit`` (e.g. 'm' -> 'mm' is 1000)."""
    if si_unit == display_unit:
        return 1.0
    return float(registry().Quantity(1.0, si_unit).to(display_unit).magnitude)
