"""Benchmark: the drill string's wave model, its lumped-segment reference, and what
``--drillstring`` costs ``mvds critical``.

In one run, on the example string (``examples/drillstring.toml``) at 60 r/min, 80 s:

(a) the wave model (:func:`mvds.drillstring.simulate`, no space-time frames) at the CFL step
    of its 10 m grid (300 cells), best of REPEATS after a warm-up call that compiles (or
    loads) the kernel;
(b) the lumped-segment reference (:func:`mvds.drillstring.lumped.simulate_lumped`, 10 m
    segments, DOP853, its default tolerances) on the same case, best of 2, and the ratio
    lumped / wave, with both summaries side by side;
(c) ``mvds critical --drillstring examples/drillstring.toml --surface-speed "60 rpm"`` against
    ``mvds critical --speed-file bit_speed.csv`` of the same run (written by
    ``StringRun.speed_csv()``), both through ``mvds.cli.main`` in this process after a
    warm-up, best of 3; the string-run cache is cleared before each ``--drillstring`` call
    so its string run is counted.

    python benchmarks/bench_drillstring.py [REPEATS]
"""

import contextlib
import io
import math
import sys
import tempfile
import time
from pathlib import Path

from mvds import cli
from mvds.drillstring import DrillString, simulate
from mvds.drillstring import term as string_term
from mvds.drillstring.lumped import simulate_lumped

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "drillstring.toml"
RPM = 60.0
DURATION = 80.0


def _best(fn, reps):
    """Best wall time of ``reps`` calls of ``fn`` and the last result."""
    best, out = math.inf, None
    for _ in range(reps):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _cli(argv):
    """``mvds.cli.main(argv)`` with its output swallowed; its exit status must be 0."""
    with contextlib.redirect_stdout(io.StringIO()) as out:
        rc = cli.main(argv)
    if rc != 0:
        raise SystemExit(f"mvds {' '.join(argv)} exited with {rc}:\n{out.getvalue()}")
    return out.getvalue()


def _row(name, s):
    b = s["bit_speed_rpm"]
    per = "-" if s["period_s"] is None else f"{s['period_s']:.4f}"
    return (f"  {name:22s} {'yes' if s['stick_slip'] else 'no':>10s} {per:>9s} "
            f"{s['stick_fraction']:8.4f} {b['max']:9.2f} {s['surface_torque_kNm']['max']:9.4f}")


def main(reps=5):
    string = DrillString.from_toml(EXAMPLE)
    w = RPM * math.pi / 30.0
    cells = sum(string.cells())
    print(f"drill-string benchmark: {string.name!r}, {string.length:g} m, {RPM:g} r/min, "
          f"{DURATION:g} s")

    # (a) the wave model
    simulate(string, w, 1.0, frames=0)  # warm-up: compiles or loads the kernel
    kernel = []

    def wave_call():
        r = simulate(string, w, DURATION, frames=0)
        kernel.append(r.elapsed_s)
        return r

    t_wave, wave = _best(wave_call, reps)
    steps = wave.time.size - 1
    print(f"(a) wave model, {cells} cells, {steps} CFL steps of "
          f"{string.time_step * 1e3:.3f} ms: {t_wave * 1e3:.1f} ms (best of {reps}; kernel "
          f"{min(kernel) * 1e3:.1f} ms, {cells * steps / min(kernel) / 1e6:.0f} M cell-steps/s)")

    # (b) the lumped reference
    t_ref, ref = _best(lambda: simulate_lumped(string, w, DURATION), 2)
    print(f"(b) lumped reference, {sum(ref.segments)} segments of {string.cell_length:g} m, "
          f"{ref.method}: {t_ref:.2f} s (best of 2; {ref.nfev} evaluations, {ref.phases} "
          f"stick / slip phases)")
    print(f"    lumped / wave: {t_ref / t_wave:,.0f}x")
    print(f"  {'':22s} {'stick-slip':>10s} {'period s':>9s} {'stuck':>8s} {'bit max':>9s} "
          f"{'T_s max':>9s}")
    print(_row("wave", wave.summary()))
    print(_row("lumped", ref.summary()))

    # (c) mvds critical: --drillstring against --speed-file of the same run
    with tempfile.TemporaryDirectory() as tmp:
        csv = Path(tmp) / "bit_speed.csv"
        csv.write_text(wave.speed_csv())
        by_string = ["critical", "--drillstring", str(EXAMPLE), "--surface-speed",
                     f"{RPM:g} rpm"]
        by_file = ["critical", "--speed-file", str(csv)]
        _cli(by_string)  # warm-up: the engine's kernels, the string run
        _cli(by_file)

        def string_call():
            string_term._CACHE.clear()  # count the string run
            return _cli(by_string)

        t_string, out_s = _best(string_call, 3)
        t_file, out_f = _best(lambda: _cli(by_file), 3)
    same = _critical_line(out_s) == _critical_line(out_f)
    print(f"(c) mvds critical --drillstring: {t_string:.3f} s; --speed-file bit_speed.csv: "
          f"{t_file:.3f} s (best of 3); ratio {t_string / t_file:.2f}; same critical angle: "
          f"{same}")
    print(f"    {_critical_line(out_s)}")


def _critical_line(text):
    return next((ln.strip() for ln in text.splitlines()
                 if ln.strip().startswith("critical deviation angle ")),
                "")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:2]))
