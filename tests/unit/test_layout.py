"""engine/layout.py: the kernel's array interface (pack, unpack, results, the ledger)."""

import dataclasses
import math

import numpy as np
import pytest

from mvds import FrictionModel
from mvds.engine import rules
from mvds.engine.layout import (
    LEDGER,
    RECORD_COLUMNS,
    KernelParams,
    KernelResult,
    KernelSettings,
    Law,
    Model,
    OutcomeKind,
    eccentric_amplitude,
    new_ledger,
    pack_result,
    record,
    result_column,
    set_eccentric,
    unpack_params,
    unpack_settings,
)
from mvds.results import Outcome


def _distinct(cls):
    """An instance whose fields all hold different values (so a swap would show)."""
    vals = {}
    for i, f in enumerate(dataclasses.fields(cls)):
        if f.type in ("bool",):
            vals[f.name] = bool(i % 2)
        elif f.name == "law":
            vals[f.name] = Law.REGULARIZED
        elif f.type == "int":
            vals[f.name] = 10 + i
        else:
            vals[f.name] = 0.5 + i
    return cls(**vals)


def test_params_pack_unpack_round_trip():
    kp = _distinct(KernelParams)
    p = kp.pack()
    assert p.dtype == np.float64 and p.shape == (len(dataclasses.fields(KernelParams)),)
    assert KernelParams.from_row(p) == kp
    # the compiled view has the same fields, in the same order, with the same values
    m = unpack_params(p)
    assert m._fields == Model._fields == tuple(f.name for f in dataclasses.fields(kp))
    assert tuple(m) == tuple(getattr(kp, f) for f in m._fields)


def test_settings_pack_unpack_round_trip_and_flags_are_booleans():
    ks = _distinct(KernelSettings)
    s = ks.pack()
    assert KernelSettings.from_row(s) == ks
    cfg = unpack_settings(s)
    assert tuple(cfg) == dataclasses.astuple(ks)
    for name in ("early_decision", "record", "stop_when_decided"):
        assert isinstance(getattr(cfg, name), bool)
    assert isinstance(cfg.max_steps, int)


def test_params_from_design_are_the_paper_closed_forms(paper):
    """Eq. (15) J = pi/4 rho l r_E^4, Eq. (1) T_E = 2/3 rho g l r_E^3 sin(alpha), Eq. (2)
    r_f = 2/3 r_p, evaluated here from Table 2's printed values."""
    a = math.radians(7.0)
    kp = KernelParams.from_design(paper, a, FrictionModel(), initial_angle=0.1,
                                  initial_speed=-0.2)
    rho, g, l, rE, rp = 7800.0, 9.8, 1.0, 0.040, 0.012
    assert kp.inertia == pytest.approx(math.pi / 4 * rho * l * rE**4, rel=1e-12)
    assert kp.eccentric == pytest.approx(2 / 3 * rho * g * l * rE**3 * math.sin(a), rel=1e-12)
    assert kp.friction_radius == pytest.approx(2 / 3 * rp, rel=1e-12)
    assert (kp.mu_dynamic, kp.mu_static, kp.damping) == (0.08, 0.1, 1e-3)
    assert kp.bearing == 0.0 and kp.mud == 0.0 and kp.law == Law.COULOMB
    assert (kp.theta0, kp.omega0) == (0.1, -0.2)
    on = KernelParams.from_design(paper, a, FrictionModel(bearing=True, mud=True,
                                                          law="regularized"))
    assert on.bearing > 0 and on.mud > 0 and on.law == Law.REGULARIZED


def test_eccentric_moment_of_a_batch_is_set_in_one_column(paper):
    devs = np.radians([5.0, 7.0, 9.0])
    kp = KernelParams.from_design(paper, 0.1, FrictionModel())
    P = np.repeat(kp.pack()[None, :], devs.size, axis=0)
    set_eccentric(P, eccentric_amplitude(paper, devs))
    for row, a in zip(P, devs, strict=True):
        back = KernelParams.from_row(row)
        assert back.eccentric == pytest.approx(eccentric_amplitude(paper, a), rel=1e-15)
        assert dataclasses.replace(back, eccentric=kp.eccentric) == kp  # nothing else moved


def test_result_from_a_ledger():
    ledger = new_ledger()
    led = ledger[0]
    rules.start(led, 0.3, 0.0)
    led["th_min"], led["th_max"] = 0.1, 2.0
    led["outcome"] = OutcomeKind.SETTLES
    led["nrec"] = 12
    r = pack_result(led, 7.5, 10)
    res = KernelResult.from_row(r)
    assert res.outcome is OutcomeKind.SETTLES
    assert res.theta_min == pytest.approx(0.1 - 0.3) and res.theta_max == pytest.approx(1.7)
    assert res.t_end == 7.5 and res.n_recorded == 12 and res.overflow  # 12 rows > 10
    assert math.isnan(res.decided_at) and not res.early
    R = np.vstack([r, r])
    assert result_column(R, "outcome").tolist() == [2, 2]
    assert result_column(R, "t_end").tolist() == [7.5, 7.5]
    with pytest.raises(KeyError, match="unknown"):
        result_column(R, "outcomes")


def test_outcome_codes_name_the_result_kinds():
    assert [k.label for k in OutcomeKind] == ["oscillates", "rotates", "settles"]
    assert Outcome.__doc__.count('"rotates"') and Outcome.__doc__.count('"settles"')


def test_record_counts_rows_beyond_the_buffer():
    ledger = np.zeros(1, dtype=LEDGER)
    buf = np.zeros((2, len(RECORD_COLUMNS)))
    for i in range(3):
        record(buf, ledger[0], float(i), 0.1, 0.2, 0.3, 400.0, 0.01, i == 1)
    assert ledger[0]["nrec"] == 3  # the caller reruns with 3 rows
    assert buf[:, 0].tolist() == [0.0, 1.0] and buf[:, 6].tolist() == [0.0, 1.0]
