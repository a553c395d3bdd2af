"""Time-domain simulation of the stable platform (paper Sections 2.4, 3.1, 4): public API.

``simulate(design, operation, ...)`` builds the kernel inputs from validated parameter objects,
runs the compiled engine (:mod:`mvds.integrate`) or the scipy reference
(:mod:`mvds.reference`) and returns a :class:`mvds.results.SimulationResult`.
``simulate_many`` runs a batch of deviations / designs in parallel inside one compiled call.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass

import numpy as np

from . import analytic, integrate
from .dynamics import contact as _contact
from .dynamics import excitation as _exc
from .parameters import (
    AxialVibration,
    ContactModel,
    Design,
    FrictionModel,
    Operation,
    ParameterError,
    SolverSettings,
    TorsionalVibration,
)
from .results import Outcome, SimulationResult, Trajectory

__all__ = ["SpeedProfile", "batch_inputs", "kernel_inputs", "pad_rows", "simulate",
           "simulate_many"]

_OUTCOME_NAMES = {integrate.OUT_OSCILLATES: "oscillates", integrate.OUT_ROTATES: "rotates",
                  integrate.OUT_SETTLES: "settles"}


@dataclass(frozen=True)
class SpeedProfile:
    """Piecewise-linear shell speed (start-up ramps, steps, measured series), SI.

    ``times`` (s, non-decreasing, >= 0; a repeated time is a step) and ``speeds`` (rad/s).
    Held at the first value before the first time and at the last value after the last.
    Added to the operation's constant speed and to any torsional vibration.
    """

    times: np.ndarray
    speeds: np.ndarray
    source: str = "profile"

    def __post_init__(self):
        t = np.asarray(self.times, dtype=float).ravel()
        w = np.asarray(self.speeds, dtype=float).ravel()
        if t.size == 0 or t.shape != w.shape:
            raise ParameterError(f"speed profile ({self.source}): needs matching, non-empty "
                                 f"times and speeds (got {t.size} and {w.size})")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(w))):
            raise ParameterError(f"speed profile ({self.source}): times and speeds must be "
                                 "finite numbers")
        if t[0] < 0 or np.any(np.diff(t) < 0):
            raise ParameterError(f"speed profile ({self.source}): times must be >= 0 and "
                                 "non-decreasing")
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "speeds", w)

    @classmethod
    def ramp(cls, t_start: float, t_end: float, speed_from: float, speed_to: float):
        """Linear ramp of the shell speed (rad/s) between two times (s): a start-up."""
        return cls(np.array([t_start, t_end]), np.array([speed_from, speed_to]), "ramp")

    @classmethod
    def from_csv(cls, path):
        """Read a measured shell-speed series from a two-column CSV file.

        Parameters
        ----------
        path : str or os.PathLike
            CSV file (UTF-8; ``#`` lines are comments). The header names each column's unit,
            read by the unit parser (:func:`mvds.units.parse`): as the whole header
            (``rpm``, ``krpm``, ``rad/s``), after the first underscore (``time_s``,
            ``time_ms``, ``speed_rad_s`` with ``_`` read as ``/``) or in brackets
            (``time (min)``, ``speed [deg/s]``). The first column is a time, the second an
            angular speed; a header without a readable unit, or with one of the wrong
            dimension, is refused.

        Returns
        -------
        SpeedProfile
            Times in s, speeds in rad/s.

        Raises
        ------
        ParameterError
            Unreadable file, unknown header unit, a row that is not two finite numbers,
            times not >= 0 and non-decreasing, or a speed outside ``[0, MAX_SPEED]`` (the
            shell turns clockwise, Operation's rule; 10000 r/min is the documented cap).
        """
        import io

        from .files import read_text
        from .parameters import MAX_SPEED

        text = read_text(path, "speed file")
        where = f"speed file {str(path)!r}"
        rows = [(k + 1, r) for k, r in enumerate(csv.reader(io.StringIO(text)))
                if r and "".join(r).strip() and not r[0].lstrip().startswith("#")]
        if len(rows) < 2 or len(rows[0][1]) != 2:
            raise ParameterError(f"{where}: needs a header of two columns (e.g. time_s,rpm) "
                                 "and at least one row of two numbers")
        f_t = _header_factor(rows[0][1][0], "s", "time", where)
        f_w = _header_factor(rows[0][1][1], "rad/s", "shell speed", where)
        data = []
        for line, r in rows[1:]:
            try:
                if len(r) != 2:
                    raise ValueError
                t, w = float(r[0]), float(r[1])
            except ValueError:
                raise ParameterError(f"{where}, line {line}: expected two numbers (time, "
                                     f"speed), got {','.join(r)!r}") from None
            if not (math.isfinite(t) and math.isfinite(w)):
                raise ParameterError(f"{where}, line {line}: {','.join(r)!r} is not finite")
            data.append((t * f_t, w * f_w))
        arr = np.array(data)
        bad = np.flatnonzero((arr[:, 1] < 0) | (arr[:, 1] > MAX_SPEED))
        if bad.size:
            k = int(bad[0])
            raise ParameterError(
                f"{where}, line {rows[k + 1][0]}: shell speed {arr[k, 1]:g} rad/s "
                f"({arr[k, 1] * 30 / math.pi:g} r/min) is not allowed: must be >= 0 (the "
                f"shell turns clockwise) and <= {MAX_SPEED * 30 / math.pi:g} r/min")
        return cls(arr[:, 0], arr[:, 1], str(path))


def _header_factor(head: str, si: str, what: str, where: str) -> float:
    """SI factor of a CSV column from its header (see :meth:`SpeedProfile.from_csv`)."""
    import re

    from . import units

    h = head.strip()
    m = re.search(r"[\[(]([^\[\]()]+)[\])]\s*$", h)
    cands = [m.group(1).strip()] if m else [h] + ([h.split("_", 1)[1]] if "_" in h else [])
    for c in cands:
        for u in dict.fromkeys((c, c.replace("_", "/"))):
            if not u:
                continue
            try:
                return units.parse(f"1 {u}", si, what)
            except units.UnitError:
                continue
    example = "time_s, time_ms, 'time (min)'" if si == "s" else "rpm, krpm, rad/s, deg/s"
    raise ParameterError(f"{where}: the {what} column's header {head!r} must name its unit "
                         f"of {'time' if si == 's' else 'angular speed'} (e.g. {example})")


def _as_list(torsional):
    if torsional is None:
        return []
    if isinstance(torsional, TorsionalVibration):
        return [torsional]
    return list(torsional)


def kernel_inputs(design: Design, operation: Operation, torsional=None, axial=None,
                  profile: SpeedProfile | None = None, friction: FrictionModel | None = None,
                  contact: ContactModel | None = None, solver: SolverSettings | None = None,
                  initial_angle: float = 0.0, initial_speed: float = 0.0,
                  record: bool = True):
    """The plain arrays the kernels take: (p, s, sh, fn) and a dict of derived facts."""
    friction = FrictionModel() if friction is None else friction
    contact = ContactModel() if contact is None else contact
    solver = SolverSettings() if solver is None else solver
    if design.shape != () or operation.shape != ():
        raise ParameterError("simulate() takes a scalar design and operation; use "
                             "simulate_many() for batches")
    for name, v in (("initial_angle", initial_angle), ("initial_speed", initial_speed)):
        if not math.isfinite(v):
            raise ParameterError(f"{name} = {v} is not allowed: must be finite")
    tors = _as_list(torsional)
    for tv in tors:
        if not isinstance(tv, TorsionalVibration):
            raise ParameterError(f"torsional: expected TorsionalVibration, got {tv!r}")
    if axial is not None and not isinstance(axial, AxialVibration):
        raise ParameterError(f"axial: expected AxialVibration, got {axial!r}")
    alpha = operation.deviation

    # shell speed: constant + torsional terms + profile
    cos_terms = [(tv.amplitude, tv.frequency, tv.phase) for tv in tors if tv.amplitude != 0.0]
    knots_t, knots_w = ((profile.times, profile.speeds) if profile is not None else ((), ()))
    sh = _exc.pack_shell(operation.speed, cos_terms, knots_t, knots_w)

    # contact force
    f0 = design.valve_pressure * math.pi * design.valve_radius**2
    if contact.include_weight:
        f0 += contact.axial_mass * design.gravity * math.cos(alpha)
    axial_info = {"static_contact_force_N": f0}
    if axial is None or axial.amplitude == 0.0 or axial.frequency == 0.0:
        fn = _contact.pack_constant(f0)
        axial_resp = None
    elif contact.model == "rigid":
        try:
            fn = _contact.pack_rigid(f0, contact.axial_mass, axial.amplitude, axial.frequency,
                                     axial.phase)
        except ValueError as exc:
            raise ParameterError(str(exc)) from None
        axial_resp = _contact.axial_response(
            f0, contact.axial_mass, contact.stiffness, contact.exponent, contact.max_damping,
            contact.max_penetration, axial.amplitude, axial.frequency, axial.phase,
            model="rigid")
    else:
        axial_resp = _contact.axial_response(
            f0, contact.axial_mass, contact.stiffness, contact.exponent, contact.max_damping,
            contact.max_penetration, axial.amplitude, axial.frequency, axial.phase)
        fn = axial_resp.packed()
        axial_info["contact_opens"] = axial_resp.separated
    if axial is not None:
        axial_info["peak_acceleration_m_s2"] = axial.peak_acceleration
        axial_info["severity"] = axial.severity(design.gravity)

    p = np.zeros(integrate.N_P)
    p[integrate.P_J] = analytic.moment_of_inertia(design)
    p[integrate.P_TE] = analytic.eccentric_moment(design, alpha, math.pi / 2)
    p[integrate.P_RF] = 2.0 / 3.0 * design.valve_radius
    p[integrate.P_MUD] = design.valve_friction
    p[integrate.P_MUS] = design.valve_static_friction
    p[integrate.P_CD] = design.damping
    if friction.bearing:
        p[integrate.P_TB] = abs(analytic.bearing_torque(design, alpha, 0.0))
    if friction.mud:
        p[integrate.P_CM] = analytic.mud_torque(design, 1.0)  # torque per rad/s of slip
    p[integrate.P_LAW] = (integrate.LAW_COULOMB if friction.law == "coulomb"
                          else integrate.LAW_REGULARIZED)
    r_eff = friction.effective_radius_factor * design.valve_radius
    p[integrate.P_WS] = friction.stiction_velocity / r_eff
    p[integrate.P_WD] = friction.dynamic_velocity / r_eff
    p[integrate.P_TH0] = initial_angle
    p[integrate.P_OM0] = initial_speed

    # early decision is exact only for constant inputs (docs/theory.md, "Outcome rules")
    constant = _exc.is_constant(sh) and int(fn[0]) == _contact.MODE_CONSTANT
    tp = design.valve_friction * p[integrate.P_RF] * f0
    early = constant and design.damping * abs(operation.speed) < tp and operation.speed >= 0

    hmax = solver.max_step
    period = _exc.min_period(sh)
    if int(fn[0]) != _contact.MODE_CONSTANT:
        period = min(period, 2 * math.pi / axial.frequency)
    if math.isfinite(period):
        hmax = min(hmax, period / 16.0)
    s = np.zeros(integrate.N_S)
    s[integrate.S_TEND] = solver.duration
    s[integrate.S_RTOL] = solver.rtol
    s[integrate.S_ATOL] = solver.atol
    s[integrate.S_HMAX] = hmax
    s[integrate.S_SETTLE] = solver.settle_tolerance
    s[integrate.S_EARLY] = 1.0 if early else 0.0
    s[integrate.S_RECORD] = 1.0 if record else 0.0
    s[integrate.S_MAXSTEPS] = 5e7
    s[integrate.S_STOP_DECIDED] = 1.0 if solver.stop_when_decided else 0.0
    s[integrate.S_LAPS] = solver.laps
    s[integrate.S_H0] = min(1e-4, hmax)
    info = {"early_decision": early, "max_step_s": hmax, **axial_info,
            "axial_response": axial_resp}
    return p, s, sh, fn, info


def _outcome(r) -> Outcome:
    kind = _OUTCOME_NAMES[int(r[integrate.R_OUTCOME])]
    if kind == "rotates":
        rule = "passed the top (theta = pi) at constant input" if r[integrate.R_EARLY] else \
            "completed a lap"
    elif kind == "settles":
        rule = "swing amplitude below the settle tolerance"
    elif r[integrate.R_EARLY]:
        rule = "turned back before the top at constant input: bounded, cannot rotate"
    else:
        rule = "neither rotated nor settled within the duration"
    return Outcome(
        kind=kind,
        decided_at=float(r[integrate.R_TDECIDED]),
        settled_angle=float(r[integrate.R_SETTLED]),
        stable_time=float(r[integrate.R_STABLE]),
        max_deflection=float(r[integrate.R_MAXDEFL]),
        theta_range=(float(r[integrate.R_THMIN]), float(r[integrate.R_THMAX])),
        direction=int(r[integrate.R_DIRECTION]) if math.isfinite(r[integrate.R_DIRECTION])
        else 0,
        decided_by=rule,
        simulated_time=float(r[integrate.R_TEND]),
        n_steps=int(r[integrate.R_NSTEPS]),
        n_events=int(r[integrate.R_NEVENTS]),
        n_stick_phases=int(r[integrate.R_NSTICK]),
        last_amplitude=float(r[integrate.R_LASTAMP]),
    )


def _trajectory(buf, n, p, attrs) -> Trajectory:
    b = buf[:n]
    theta, omega = b[:, 1].copy(), b[:, 2].copy()
    energy = 0.5 * p[integrate.P_J] * omega**2 + p[integrate.P_TE] * (1.0 - np.cos(theta))
    return Trajectory(t=b[:, 0].copy(), theta=theta, omega=omega, omega_shell=b[:, 3].copy(),
                      contact_force=b[:, 4].copy(), friction_torque=b[:, 5].copy(),
                      stick=b[:, 6].astype(bool), energy=energy, attrs=attrs)


def simulate(design: Design | None = None, operation: Operation | None = None, *,
             torsional=None, axial: AxialVibration | None = None,
             profile: SpeedProfile | None = None, friction: FrictionModel | None = None,
             contact: ContactModel | None = None, solver: SolverSettings | None = None,
             initial_angle: float = 0.0, initial_speed: float = 0.0, record: bool = True,
             method: str = "compiled") -> SimulationResult:
    """Simulate the block released at ``initial_angle`` (rad, default: the low side) with
    ``initial_speed`` (rad/s) in a shell turning at ``operation.speed`` (+ vibration/profile).

    Parameters
    ----------
    design, operation : Design, Operation
        Defaults: the paper's platform at 7.04 deg and 12.56 rad/s.
    torsional : TorsionalVibration or list of them
        Eq. (33) terms added to the shell speed.
    axial : AxialVibration
        Eq. (35) housing motion; the contact force follows ``contact``.
    profile : SpeedProfile
        Piecewise-linear shell speed added to the constant speed (start-up procedures,
        measured series).
    friction, contact, solver : FrictionModel, ContactModel, SolverSettings
    record : bool
        Keep the trajectory (False: outcome only, faster).
    method : {"compiled", "scipy"}
        The numba engine, or the scipy ``solve_ivp`` reference (tests and benchmarks).
    """
    design = Design() if design is None else design
    operation = Operation() if operation is None else operation
    friction = FrictionModel() if friction is None else friction
    contact = ContactModel() if contact is None else contact
    solver = SolverSettings() if solver is None else solver
    if method not in ("compiled", "scipy"):
        raise ParameterError(f"method = {method!r} is not allowed: use 'compiled' or 'scipy'")
    p, s, sh, fn, info = kernel_inputs(design, operation, torsional, axial, profile, friction,
                                       contact, solver, initial_angle, initial_speed, record)
    if method == "compiled":
        cap = int(solver.max_points) if record else 0
        while True:
            buf = np.zeros((cap, 7))
            r = integrate.run_kernel(p, s, sh, fn, buf)
            if not record or r[integrate.R_OVERFLOW] == 0.0:
                break
            cap = int(r[integrate.R_NREC]) + 16
    else:
        from . import reference

        r, buf = reference.run_scipy(p, s, sh, fn)
    from . import __version__

    meta = {
        "mvds_version": __version__,
        "method": method,
        "design": design.to_dict(),
        "operation": operation.to_dict(),
        "torsional": [tv.to_dict() for tv in _as_list(torsional)],
        "axial": None if axial is None else axial.to_dict(),
        "profile": None if profile is None else {"source": profile.source,
                                                 "times": profile.times.tolist(),
                                                 "speeds": profile.speeds.tolist()},
        "friction": friction.to_dict(),
        "contact": contact.to_dict(),
        "solver": solver.to_dict(),
        "initial_angle": initial_angle,
        "initial_speed": initial_speed,
        **{k: v for k, v in info.items() if k != "axial_response"},
    }
    traj = None
    if record:
        traj = _trajectory(buf, int(min(r[integrate.R_NREC], buf.shape[0])), p,
                           {"mvds_version": __version__, "method": method,
                            "deviation_rad": operation.deviation,
                            "speed_rad_s": operation.speed,
                            "friction_law": friction.law})
    return SimulationResult(_outcome(r), traj, design, operation, meta,
                            info["axial_response"])


def pad_rows(rows) -> np.ndarray:
    """Stack 1-D packed kernel arrays of different lengths, zero-padded (the packed arrays
    carry their own lengths)."""
    width = max(r.size for r in rows)
    out = np.zeros((len(rows), width))
    for i, r in enumerate(rows):
        out[i, :r.size] = r
    return out


def batch_inputs(design: Design, deviations, speed: float, torsional=None, axial=None,
                 profile=None, friction=None, contact=None, solver=None):
    """Kernel rows (P, S, SH, FN) for many deviations of one design and input.

    The inputs are built once (the axial contact response is the expensive part) and only the
    deviation-dependent eccentric moment is set per row; with ``contact.include_weight`` the
    static contact force depends on the deviation too, and every row is built in full.
    """
    devs = np.atleast_1d(np.asarray(deviations, dtype=float))
    contact = ContactModel() if contact is None else contact
    if contact.include_weight:
        rows = [kernel_inputs(design, Operation(deviation=float(a), speed=speed), torsional,
                              axial, profile, friction, contact, solver, record=False)
                for a in devs]
        return (np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
                pad_rows([r[2] for r in rows]), pad_rows([r[3] for r in rows]))
    for a in devs:  # validate every deviation as Operation does
        Operation(deviation=float(a), speed=speed)
    p, s, sh, fn, _info = kernel_inputs(design, Operation(deviation=float(devs[0]),
                                                          speed=speed),
                                        torsional, axial, profile, friction, contact, solver,
                                        record=False)
    P = np.repeat(p[None, :], devs.size, axis=0)
    P[:, integrate.P_TE] = analytic.eccentric_moment(design, devs, math.pi / 2)
    n = devs.size
    return (P, np.repeat(s[None, :], n, axis=0), np.repeat(sh[None, :], n, axis=0),
            np.repeat(fn[None, :], n, axis=0))


def simulate_many(design: Design, deviations, speed: float, *, torsional=None, axial=None,
                  profile=None, friction=None, contact=None, solver=None) -> dict:
    """Outcomes for many deviations (array, rad) of one design at one shell input, in one
    parallel compiled call. Returns arrays: ``outcome`` (0 oscillates, 1 rotates,
    2 settles), ``settled_angle``, ``max_deflection``, ``decided_at``."""
    devs = np.atleast_1d(np.asarray(deviations, dtype=float))
    solver = SolverSettings(stop_when_decided=True) if solver is None else solver
    res = integrate.run_rows(*batch_inputs(design, devs, speed, torsional, axial, profile,
                                           friction, contact, solver))
    return {"deviation": devs, "outcome": res[:, integrate.R_OUTCOME].astype(int),
            "settled_angle": res[:, integrate.R_SETTLED],
            "max_deflection": res[:, integrate.R_MAXDEFL],
            "decided_at": res[:, integrate.R_TDECIDED]}
