"""The peer: mvds's drill-string model against Aarsnes and Shor's own code on its case.

Aarsnes and Shor (2018, J. Petrol. Sci. Eng. 163) publish their torsional model as MATLAB
(`Open-Source-Drilling-Community/Aarsnes-and-Shor-Torsional-Model`, MIT). Its MAIN.m runs
`parameters_WellB(2500, 0.3, 0.65, 1.5)`: 2,270 m of pipe and 230 m of BHA in a well that
builds from vertical at 500 m to 60 deg at 1,600 m, the bit off bottom, stick-slip from the
side friction alone (mu 0.3, sliding 0.65 of it, static regime below 1.5 rad/s), a PI top
drive (kp 38e3, ki 100e3, I_TD 2900) at 40 r/min, 60 s.

This script builds the same case for mvds *as their code computes it* (docs/theory.md
section 22.8 and 22.9): their collar's polar moment with its extra factor pi (0.00047067 m^4),
their collar's wave speed (the pipe's: c = sqrt(G_p / rho), so the collar's inertia per
metre is rho G_c / G_p J_c), their side friction (the steel's weight without buoyancy) and
their damping as it acts (the viscous term multiplied by the inner step twice: a rate of
2 k_t dt = 0.0833 1/s). It runs mvds, reads their time series (run under GNU Octave by
`run_peer.sh` in the peer folder, or `--rerun` here) and prints both with the same statistics
over the same steady window: stick-slip period, surface torque range, bit speed, time stuck,
and their analytic bound on the torque swing, tau_min = tau_max (1 - 2 (1 - f_rat)).

    python benchmarks/peer_aarsnes_shor.py [--peer-dir /work/peer_as] [--rerun]

The peer folder holds their exported source (src/), run_peer.sh and peer_timeseries.csv
(time_s, omega_td_rad_s, tau_motor_Nm, omega_bit_rad_s, tau_string_top_Nm, ...). Octave is
not a CI requirement; without the folder the script says so and stops.
"""

from __future__ import annotations

import argparse
import math
import os
import pathlib
import subprocess
import sys
import time

import numpy as np
from scipy.optimize import fsolve

from mvds.drillstring import Bit, DrillString, Section, TopDrive, simulate
from mvds.drillstring.config import SideFriction

RHO, GP, GC, G = 7850.0, 61e9, 67e9, 9.81
MU, F_RAT, O_THRES = 0.3, 0.65, 1.5
LP, LC = 2270.0, 230.0
PRO, PRI = 0.146529 / 2, 0.123024 / 2
JC = 0.0004706711414  # their p.Jc, with its extra factor pi (parameters_WellB.m:36)
AC, CRO = 0.02286618846, 0.09712894106  # their p.Ac and p.Cro
DT_SUB = 0.01 / 12  # their inner step
K_EFF = 2 * 50 * DT_SUB  # their damping rate as it acts, 1/s (kt = 50, dt applied twice)
SPEED = 40 * math.pi / 30
EPS = 1e-6


def collar_section() -> Section:
    """A collar whose J, inertia per metre and side-friction torque are theirs.

    Their collar: torque J_c G_c f with the pipe's wave speed, so inertia per metre
    rho G_c / G_p J_c, and side friction g rho A_c r_o mu acting on omega through rho J_c:
    a density rho_c = rho G_c / G_p with G_c gives both. The diameters solve J = J_c and
    A r_o = A_c C_ro (their area and radius are averages of other diameters)."""
    rho_c = RHO * GC / GP

    def eqs(x):
        d_o, d_i = x
        j = math.pi / 32 * (d_o ** 4 - d_i ** 4)
        ar = math.pi / 4 * (d_o ** 2 - d_i ** 2) * d_o / 2
        return [j / JC - 1, ar / (AC * CRO) - 1]

    d_o, d_i = fsolve(eqs, [0.26, 0.1])
    return Section(LC, float(d_o), float(d_i), GC, rho_c, name="BHA (as their code)",
                   viscous=rho_c * JC * K_EFF)


def their_case() -> DrillString:
    """parameters_WellB(2500, 0.3, 0.65, 1.5) of MAIN.m, as mvds sections."""
    pipe = Section(LP, 2 * PRO, 2 * PRI, GP, RHO, name="drill pipe")
    pipe = Section(LP, 2 * PRO, 2 * PRI, GP, RHO, name="drill pipe",
                   viscous=RHO * pipe.polar_moment * K_EFF)
    return DrillString(
        (pipe, collar_section()), viscous=0.0, bit=Bit(on_bottom=False),
        top_drive=TopDrive(mode="pi", ramp_time=2.0, inertia=2900.0, kp=38e3, ki=100e3),
        cell_length=2.5, name="Aarsnes and Shor, Well B (MAIN.m)",
        side_friction=SideFriction(MU, MU * F_RAT, O_THRES, 0.0, G),
        well=((0.0, 0.0), (500.0, 0.0), (1600.0, math.radians(60)), (4000.0, math.radians(60))))


def stats(t, w_bit, tau_top) -> dict:
    """The peer's statistics (their analyze_peer.py): stick onsets |w| < 1e-6 after the bit
    exceeded o_thres; steady window from the first to the last onset."""
    on, armed = [], False
    for k in range(1, t.size):
        if w_bit[k] > O_THRES:
            armed = True
        if armed and abs(w_bit[k]) < EPS:
            on.append(t[k])
            armed = False
    if len(on) < 2:
        return {"cycles": 0}
    m = (t >= on[0] - 1e-9) & (t < on[-1] - 1e-9)
    return {"cycles": len(on) - 1, "window": (on[0], on[-1]),
            "period_s": (on[-1] - on[0]) / (len(on) - 1),
            "torque_min": float(tau_top[m].min()), "torque_max": float(tau_top[m].max()),
            "bit_max": float(w_bit[m].max()), "bit_mean": float(w_bit[m].mean()),
            "stuck": float(np.mean(np.abs(w_bit[m]) < EPS))}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--peer-dir", default=os.environ.get("MVDS_PEER_AS", "/work/peer_as"))
    p.add_argument("--rerun", action="store_true", help="run their code under Octave first")
    args = p.parse_args(argv)
    peer = pathlib.Path(args.peer_dir)
    if args.rerun:
        t0 = time.perf_counter()
        subprocess.run(["sh", str(peer / "run_peer.sh")], check=True)
        print(f"peer (Octave) ran in {time.perf_counter() - t0:.1f} s")
    csv = peer / "peer_timeseries.csv"
    if not csv.exists():
        print(f"no peer time series at {csv}: export their repository and run run_peer.sh "
              "(see the module docstring)")
        return 1
    d = np.genfromtxt(csv, delimiter=",", names=True)
    theirs = stats(d["time_s"], d["omega_bit_rad_s"], d["tau_string_top_Nm"])
    string = their_case()
    simulate(string, SPEED, 1.0, frames=0)  # compile
    t0 = time.perf_counter()
    r = simulate(string, SPEED, 60.0, frames=0)
    wall = time.perf_counter() - t0
    ours = stats(r.time, r.bit_speed, r.surface_torque)
    md = np.linspace(0, LP + LC, 20001)
    # their analytic bound (MAIN.m:45-57): the static side torque integrated over the string
    pipe, coll = string.sections
    fs_pipe = string.side_torque(pipe, md[md <= LP])[0]
    fs_coll = string.side_torque(coll, md[md > LP])[0] * GP / GC  # their rho, not rho_c
    tau_max = np.trapezoid(fs_pipe, md[md <= LP]) + np.trapezoid(fs_coll, md[md > LP])
    tau_min = tau_max * (1 - 2 * (1 - F_RAT))
    print(f"Aarsnes and Shor's case (MAIN.m, WellB 2500 m, 40 r/min, 60 s): {r.time.size - 1} "
          f"steps of {string.time_step * 1e3:.3f} ms, {sum(string.cells())} cells")
    print(f"  analytic bound (theirs, MAIN.m:45-57): tau_max {tau_max:.1f} N*m, tau_min "
          f"{tau_min:.1f} N*m (their printout: 19531.0, 5859.3)")
    rows = [("stick-slip cycles in the window", "cycles", "{:d}"),
            ("period (s)", "period_s", "{:.3f}"),
            ("surface torque min (N*m)", "torque_min", "{:.0f}"),
            ("surface torque max (N*m)", "torque_max", "{:.0f}"),
            ("bit speed max (rad/s)", "bit_max", "{:.3f}"),
            ("bit speed mean (rad/s)", "bit_mean", "{:.3f}"),
            ("fraction of time stuck", "stuck", "{:.3f}")]
    print(f"  {'':34s} {'theirs':>10s} {'mvds':>10s} {'mvds/theirs':>12s}")
    for label, key, fmt in rows:
        a, b = theirs.get(key), ours.get(key)
        if a is None or b is None:
            print(f"  {label:34s} {'-' if a is None else fmt.format(a):>10s} "
                  f"{'-' if b is None else fmt.format(b):>10s}")
            continue
        ratio = b / a if a else math.nan
        print(f"  {label:34s} {fmt.format(a):>10s} {fmt.format(b):>10s} {ratio:12.3f}")
    if "torque_min" in ours:
        print(f"  torque minimum vs the bound tau_min: theirs {theirs['torque_min'] / tau_min:.3f},"
              f" mvds {ours['torque_min'] / tau_min:.3f}")
    print(f"  mvds ran 60 s in {wall:.3f} s (theirs, Octave: about 25-33 s, REPORT.md)")
    print(f"  energy balance residual of the mvds run: {r.energy_residual():.1e}; side friction "
          f"dissipated {r.energy['side'] / 1e3:.1f} kJ of {r.energy['work'] / 1e3:.1f} kJ")
    return 0


if __name__ == "__main__":
    sys.exit(main())
