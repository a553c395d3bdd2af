"""The ``mvds`` command line.

Every subcommand runs with no flags on the paper's platform (Table 2). Quantities are typed
with units (``--set block_radius="45 mm"``, ``--speed "120 rpm"``). Invalid input prints one
line naming the parameter and exits with status 2; no traceback.

Heavy modules (matplotlib, the dynamics engine) are imported inside the subcommands.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings

__all__ = ["app", "main"]


class CLIError(Exception):
    """Bad input at the command line: printed as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, status 2 (argparse prints usage + error otherwise)
        raise CLIError(f"{message} (see 'mvds {self.prog.split()[-1]} --help')"
                       if " " in self.prog else f"{message} (see 'mvds --help')")


def _add_design_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", metavar="FILE",
                   help="TOML design file: field names or paper symbols, values with units")
    p.add_argument("--set", metavar="NAME=VALUE", action="append", default=[],
                   help='override one parameter, e.g. --set block_radius="45 mm" or '
                        '--set mu_p=0.06 (repeatable)')


def _build(args, need_operation: bool = False):
    """Design and the operation mapping from --config, --set, --deviation and --speed."""
    from .parameters import Design, Operation, load_toml

    design_map, op_map = ({}, {}) if not args.config else load_toml(args.config)
    for item in args.set:
        if "=" not in item:
            raise CLIError(f"--set {item!r}: expected NAME=VALUE, e.g. block_radius=\"45 mm\"")
        name, value = (s.strip() for s in item.split("=", 1))
        if Design.knows(name):
            design_map[name] = value
        elif Operation.knows(name):
            op_map[name] = value
        else:
            Design.spec(name)  # raises: unknown name, lists the allowed ones
    for opt in ("deviation", "speed"):
        val = getattr(args, opt, None)
        if val is not None:
            op_map[opt] = val
    design = Design.from_mapping(design_map)
    op = {}
    for key, raw in op_map.items():
        name, si = Operation.parse_value(key, raw)
        op[name] = si
    if op.get("deviation") is not None:
        Operation(deviation=op["deviation"])  # validate range
    if op.get("speed") is not None:
        Operation(speed=op["speed"])
    return design, op


def _fmt(value, unit: str, digits: int = 4) -> str:
    if value is None:
        return "-"
    if not math.isfinite(value):
        return "none (no real solution)"
    return f"{value:.{digits}f} {unit}"


def _cmd_analyze(args) -> int:
    from . import analytic

    design, op = _build(args)
    res = analytic.analyze(design, deviation=op.get("deviation"), speed=op.get("speed"),
                           stiction=args.stiction)
    if args.json:
        out = res.to_dict()
        out["design"] = design.to_dict()
        out["stiction"] = args.stiction
        print(json.dumps(out, indent=2))
        return 0
    d = res.to_dict()
    print("mvds analyze: closed-form model of the stable platform (Chai et al. 2024, Sec. 2)")
    print("\nDesign")
    for name, sym, shown, _desc in design.describe():
        print(f"  {name:<22} {sym:<5} {shown}")
    rows = [
        ("extreme deviation angle", "alpha_l", _fmt(d["alpha_l_deg"], "deg", 3), "Eq. (6)"),
        ("critical deviation angle", "alpha_c", _fmt(d["alpha_c_deg"], "deg", 3), "Eq. (11)"),
        ("critical deflection angle at alpha_c", "theta_C", _fmt(d["theta_c_deg"], "deg", 2),
         "Eq. (5)"),
        ("upper critical deflection angle", "pi-theta_C", _fmt(d["theta_c_upper_deg"], "deg", 2),
         "Eq. (5)"),
        ("critical angular velocity", "omega_c", _fmt(d["omega_c_rad_s"], "rad/s", 3),
         "Eq. (16)"),
        ("critical speed", "n_c", _fmt(d["n_c_rpm"], "r/min", 1), "Eq. (17)"),
    ]
    if res.speed is not None:
        rows += [
            ("shell speed", "omega", f"{d['speed_rad_s']:.3f} rad/s ({d['speed_rpm']:.1f} r/min)",
             ""),
            ("critical deviation angle at this speed", "alpha_crit",
             _fmt(d["alpha_crit_deg"], "deg", 3), "Eq. (21)/(11)"),
        ]
    if res.deviation is not None:
        rows += [
            ("well deviation", "alpha", _fmt(d["deviation_deg"], "deg", 3), ""),
            ("critical deflection angle (lower)", "theta_C",
             _fmt(d["theta_c_at_deviation_deg"], "deg", 2), "Eq. (5)"),
            ("critical deflection angle (upper)", "pi-theta_C",
             _fmt(d["theta_c_upper_at_deviation_deg"], "deg", 2), "Eq. (5)"),
            ("maximum deflection of the first swing", "theta_max",
             _fmt(d["max_deflection_deg"], "deg", 2), "Eq. (28)"),
            ("motion state", "", f"{d['motion_state_number']} ({d['motion_state']})", "Fig. 3"),
        ]
    print("\nResults")
    for label, sym, val, eq in rows:
        print(f"  {label:<40} {sym:<11} {val:<28} {eq}")
    if res.torques is not None:
        t = d["torques_N_m"]
        print("\nTorques at this operating point (N*m)")
        print(f"  eccentric moment, max (Eq. 1)   {t['eccentric_max']:.4g}")
        print(f"  plate-valve friction  (Eq. 2)   {t['valve_friction']:.4g}")
        print(f"  bearing friction, max (Eq. 3)   {t['bearing_max']:.3g}  "
              f"({100 * t['bearing_ratio']:.2f} % of T_p)")
        print(f"  mud viscous torque    (Eq. 4)   {t['mud']:.3g}  "
              f"({100 * t['mud_ratio']:.2f} % of T_p)")
        print("  -> T_B and T_M negligible (< 10 % of T_p)" if t["negligible"]
              else "  -> WARNING: T_B or T_M is not negligible here; Eq. (5) underestimates")
    if d["notes"]:
        print("\nNotes")
        for n in d["notes"]:
            print(f"  - {n}")
    return 0


def _cmd_plot(args) -> int:
    import pathlib

    from . import plotting

    if args.what != "theory":  # pragma: no cover - argparse restricts choices
        raise CLIError(f"plot {args.what!r}: allowed: theory")
    design, _op = _build(args)
    out = pathlib.Path(args.out)
    written = plotting.theory_figures(design, out)
    for path in written:
        print(path)
    return 0


def _parser() -> argparse.ArgumentParser:
    from . import __version__

    p = _Parser(prog="mvds", description=__doc__.split("\n\n")[0])
    p.add_argument("--version", action="version", version=f"mvds {__version__}")
    sub = p.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")

    a = sub.add_parser("analyze", help="closed-form critical angles of a design (Sec. 2)",
                       description="Closed-form model of Section 2: alpha_l, alpha_c, theta_C, "
                                   "omega_c, n_c; with --speed the speed-dependent critical "
                                   "deviation angle; with --deviation the motion state.")
    _add_design_options(a)
    a.add_argument("--deviation", metavar="ANGLE", help='well deviation, e.g. "7.05 deg"')
    a.add_argument("--speed", metavar="SPEED", help='shell speed, e.g. "120 rpm", "3.14 rad/s"')
    a.add_argument("--stiction", action="store_true",
                   help="let static friction (mu_s) hold the block once it catches the shell "
                        "(mvds extension; the paper uses mu_p throughout)")
    a.add_argument("--json", action="store_true", help="print one JSON object")
    a.set_defaults(func=_cmd_analyze)

    pl = sub.add_parser("plot", help="figures of the paper (theory: Figs. 2, 3A, 4, 5, 7)",
                        description="Write the theory figures as PNG with the CSV of the "
                                    "plotted data.")
    pl.add_argument("what", choices=["theory"], help="which figures")
    _add_design_options(pl)
    pl.add_argument("--out", metavar="DIR", default="theory", help="output folder")
    pl.set_defaults(func=_cmd_plot)
    return p


def _one_line_warnings(message, category, filename, lineno, file=None, line=None):
    print(f"mvds: warning: {message}", file=sys.stderr)


def main(argv=None) -> int:
    """Run the CLI; returns the exit status."""
    from .parameters import ParameterError
    from .units import UnitError

    warnings.showwarning = _one_line_warnings
    try:
        parser = _parser()
        args = parser.parse_args(argv)
        if not getattr(args, "command", None):
            parser.print_help()
            return 0
        return args.func(args)
    except (CLIError, ParameterError, UnitError) as exc:
        print(f"mvds: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mvds: interrupted", file=sys.stderr)
        return 130


def app() -> None:
    """Console-script entry point."""
    sys.exit(main())


if __name__ == "__main__":  # pragma: no cover
    app()
