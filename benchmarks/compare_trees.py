"""Run a benchmark on another source tree (before) and on this one (after), back to back.

    python benchmarks/compare_trees.py /path/to/other/checkout [bench_dynamics.py ...]

Each tree runs its own copy of the benchmark script with its own ``src`` on PYTHONPATH, so a
refactoring's cost shows in one run. Timings are noisy on a shared machine: rerun on a quiet
one before reading small differences.
"""

import os
import pathlib
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parents[1]


def run(tree: pathlib.Path, script: str) -> str:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    out = subprocess.run([sys.executable, str(tree / "benchmarks" / script)], env=env,
                         capture_output=True, text=True, check=False)
    return out.stdout + (out.stderr[-2000:] if out.returncode else "")


def main(before: str, *scripts: str) -> None:
    scripts = scripts or ("bench_dynamics.py", "bench_maps.py")
    for script in scripts:
        for label, tree in (("before", pathlib.Path(before).resolve()), ("after", HERE)):
            print(f"===== {script} {label} ({tree})", flush=True)
            print(run(tree, script), flush=True)


if __name__ == "__main__":
    main(*sys.argv[1:])
