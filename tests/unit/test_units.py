"""units.py: the one place text with units becomes SI."""

import math

import pytest

from mvds import units


@pytest.mark.parametrize(
    ("text", "unit", "expected"),
    [
        ("40 mm", "m", 0.040),
        ("1 MPa", "Pa", 1e6),
        ("7.8 g/cm^3", "kg/m^3", 7800.0),
        ("7.8e-6 kg/mm^3", "kg/m^3", 7800.0),  # the paper's Table 2 unit
        ("120 rpm", "rad/s", 4 * math.pi),
        ("720 deg/s", "rad/s", 4 * math.pi),
        ("3.14 rad/s", "rad/s", 3.14),
        ("7.05 deg", "rad", math.radians(7.05)),
        ("1 N*mm*s/rad", "N*m*s/rad", 1e-3),
        ("1 N*mm*s/deg", "N*m*s/rad", 1e-3 * 180 / math.pi),
        ("30 mPa*s", "Pa*s", 0.03),
        ("9.8 m/s^2", "m/s^2", 9.8),
        ("0.08", "", 0.08),
    ],
)
def test_parse_converts_to_si(text, unit, expected):
    assert units.parse(text, unit) == pytest.approx(expected, rel=1e-12)


def test_dimensionless_accepts_numbers():
    assert units.parse(0.1, "") == 0.1


@pytest.mark.parametrize(
    ("text", "unit", "fragment"),
    [
        ("40 kg", "m", r"expected \[length\]"),
        ("40", "m", "has no unit"),
        (40, "m", "has no unit"),
        ("2 Hz", "rad/s", "needs an angle"),  # 2 Hz is not 2 rad/s
        ("1 N*mm*s", "N*m*s/rad", "expected"),  # damping per radian or per degree: say which
        ("forty mm", "m", "cannot read"),
        ("", "m", "empty"),
        ("5 mm", "", "expected dimensionless"),
    ],
)
def test_parse_rejects_with_a_clear_message(text, unit, fragment):
    with pytest.raises(units.UnitError, match=fragment) as exc:
        units.parse(text, unit, name="block_radius")
    assert str(exc.value).startswith("block_radius:")


def test_angular_frequency_hz_is_converted_explicitly():
    assert units.parse_angular_frequency("2 Hz") == pytest.approx(4 * math.pi)
    assert units.parse_angular_frequency("18 rad/s") == pytest.approx(18.0)
    with pytest.raises(units.UnitError):
        units.parse_angular_frequency("18")


def test_factor_and_format():
    assert units.factor("m", "mm") == pytest.approx(1000.0)
    assert units.format_quantity(0.04, "m", "mm") == "40 mm"
    assert units.format_quantity(float("nan"), "m", "mm") == "n/a"


def test_a_value_longer_than_the_bound_is_refused_before_parsing():
    from mvds.units import MAX_LENGTH, UnitError, parse, parse_angular_frequency, parse_rate

    long = "1" * 20_000 + " mm"
    for fn, args in ((parse, (long, "m", "r_E")), (parse_rate, (long, "tool_build")),
                     (parse_angular_frequency, (long, "B"))):
        with pytest.raises(UnitError, match=f"20003 characters is not allowed: at most "
                                            f"{MAX_LENGTH}"):
            fn(*args)
    assert parse("1" * 150 + "e-150 mm", "m", "x") == pytest.approx(1.1111111111e-4, rel=1e-9)


def test_the_number_patterns_read_every_form_once():
    # digits, a point, digits, an exponent: one way to split each (no backtracking blow-up)
    from mvds.units import _LEADING_NUMBER, _NUMBER

    for text, ok in (("12", True), ("12.", True), ("12.5", True), (".5", True), ("1e3", True),
                     ("-1.5E-3", True), ("1.2.3", False), (".", False), ("1e", False),
                     ("1" * 50_000 + "x", False), ("1" * 50_000, True)):
        assert bool(_NUMBER.match(text)) is ok, text[:20]
    assert _LEADING_NUMBER.match("1" * 50_000 + "x").end() == 50_000
