"""Documentation contracts: every public function, class and method documents each of its
parameters in a numpydoc ``Parameters`` section (as python-control's docstring test does),
and the API reference builds with Sphinx without a warning."""

import dataclasses
import enum
import importlib
import inspect
import pathlib
import pkgutil
import subprocess
import sys
import warnings

import pytest
from numpydoc.docscrape import NumpyDocString

import mvds

ROOT = pathlib.Path(__file__).resolve().parents[1]
#: Known gaps, each with its reason (they are documented once that work is merged).
EXEMPT = {
    "mvds.sweep.MapRun.run": "its options are being reworked by issue 12 (robustness)",
    "mvds.units.format_quantity": "units.py is being reworked by issue 12",
    "mvds.units.parse_angular_frequency": "units.py is being reworked by issue 12",
    "mvds.cli.main": "the CLI's error path is being reworked by issue 12",
}


def _public_modules():
    mods = [mvds]
    for info in pkgutil.walk_packages(mvds.__path__, "mvds."):
        if any(part.startswith("_") for part in info.name.split(".")):
            continue
        mod = importlib.import_module(info.name)
        if hasattr(mod, "__all__"):
            mods.append(mod)
    return mods


def _callables():
    """(qualified name, object) of every public function, class and public method."""
    seen = set()
    for mod in _public_modules():
        for name in mod.__all__:
            obj = getattr(mod, name)
            obj = getattr(obj, "py_func", obj)  # numba dispatchers
            if id(obj) in seen or not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            if not getattr(obj, "__module__", "").startswith("mvds"):
                continue
            seen.add(id(obj))
            yield f"{obj.__module__}.{obj.__qualname__}", obj
            if inspect.isclass(obj) and not issubclass(obj, BaseException):
                for mname, meth in vars(obj).items():
                    meth = getattr(meth, "__func__", meth)
                    if mname.startswith("_") or not inspect.isfunction(meth):
                        continue
                    yield f"{obj.__module__}.{obj.__qualname__}.{mname}", meth


def _signature_params(obj):
    if inspect.isclass(obj):
        if issubclass(obj, BaseException | enum.Enum) or obj.__init__ is object.__init__:
            return []
        target = obj.__init__ if not dataclasses.is_dataclass(obj) else obj
    else:
        target = obj
    try:
        sig = inspect.signature(target)
    except (TypeError, ValueError):
        return []
    out = []
    for p in sig.parameters.values():
        if p.name in ("self", "cls"):
            continue
        prefix = {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "")
        out.append(prefix + p.name)
    return out


def _documented(obj):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        doc = NumpyDocString(inspect.getdoc(obj) or "")
    names = set()
    for section in ("Parameters", "Other Parameters"):
        for par in doc[section]:
            names.update(n.strip() for n in par.name.split(","))
    return names


CALLABLES = sorted(_callables())


def test_every_public_callable_has_a_docstring():
    missing = [name for name, obj in CALLABLES if not (inspect.getdoc(obj) or "").strip()]
    assert not missing, "no docstring: " + ", ".join(missing)


def test_every_public_parameter_is_documented():
    bad = {}
    for name, obj in CALLABLES:
        if name in EXEMPT:
            continue
        params = _signature_params(obj)
        missing = [p for p in params if p not in _documented(obj)
                   and p.lstrip("*") not in _documented(obj)]
        if missing:
            bad[name] = missing
    assert not bad, "undocumented parameters:\n" + "\n".join(
        f"  {k}: {', '.join(v)}" for k, v in sorted(bad.items()))


@pytest.mark.slow  # about 20 s; .ci/run builds the reference with -W on every run
@pytest.mark.skipif(importlib.util.find_spec("sphinx") is None, reason="sphinx not installed")
def test_api_reference_builds_without_warnings(tmp_path):
    out = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b",
                          "html", str(ROOT / "docs" / "api"), str(tmp_path / "html")],
                         capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr[-4000:]
    assert (tmp_path / "html" / "index.html").exists()
