"""Contracts of the code layout: the kernel's array layout is private to one module, the
modules import each other without circles, and the orchestrating functions fit a screen."""

import ast
import pathlib
import re

import pytest

SRC = pathlib.Path(__file__).resolve().parents[2] / "src" / "mvds"
#: The longest function allowed in the modules a newcomer changes first (lines).
MAX_LINES = 80
SCREEN_MODULES = ("engine/kernel.py", "engine/reference.py", "engine/rules.py", "sweep.py",
                  "batch.py", "maps.py", "studyfile.py", "quantities.py", "drive.py",
                  "dynamics/laws.py", "cli.py")
#: Known exceptions, each with its reason (none since the split of sweep.py, issue 19).
EXEMPT: dict[tuple[str, str], str] = {}


def _modules():
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).with_suffix("")
        parts = ["mvds", *rel.parts]
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield ".".join(parts), path


def _imports(name, path):
    """Every mvds module imported by a module, at any depth of the file (lazy ones too)."""
    pkg = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")
                base = base[:len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.startswith("mvds"):
                out.add(mod)
                out.update(f"{mod}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("mvds"))
    return out


def test_no_import_circles():
    mods = dict(_modules())
    graph = {n: {m for m in _imports(n, p) if m in mods and m != n} for n, p in mods.items()}
    # a package's __init__ re-exports its modules; importing the package is not a cycle
    # through them, so edges into package __init__ files are dropped
    packages = {n for n, p in mods.items() if p.name == "__init__.py"}
    graph = {n: {m for m in e if m not in packages} for n, e in graph.items()}
    state = {}

    def visit(n, stack):
        state[n] = 1
        for m in graph[n]:
            if state.get(m) == 1:
                cycle = [*stack[stack.index(m):], m]
                pytest.fail("import circle: " + " -> ".join(cycle))
            if m not in state:
                visit(m, [*stack, m])
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n, [n])


def test_kernel_index_constants_stay_in_the_layout_module():
    pattern = re.compile(r"\b[PSR]_[A-Z0-9]+\b")
    root = SRC.parents[1]
    for path in [*SRC.rglob("*.py"), *(root / "benchmarks").glob("*.py"),
                 *(root / "tests").rglob("*.py")]:
        if path.name == "layout.py" or path == pathlib.Path(__file__).resolve():
            continue
        hits = pattern.findall(path.read_text())
        assert not hits, f"{path}: uses the kernel layout's index constants {sorted(set(hits))}"


@pytest.mark.parametrize("module", SCREEN_MODULES)
def test_functions_fit_a_screen(module):
    tree = ast.parse((SRC / module).read_text())
    long = [(n.name, n.end_lineno - n.lineno + 1) for n in ast.walk(tree)
            if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef)
            and n.end_lineno - n.lineno + 1 > MAX_LINES and (module, n.name) not in EXEMPT]
    assert not long, f"{module}: functions longer than {MAX_LINES} lines: {long}"
