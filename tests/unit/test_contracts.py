"""Contracts as tests: the packed-array shapes the docstrings state are the layout's.

Every ``shape (...)`` in the docstrings of the package names its sizes by the layout
constants of :mod:`mvds.engine.layout` (or a free size such as ``n``), never by a number
that can drift (the section ring once said 3 rows and had 6, the results (n, 16) and had 18).
The constants themselves are checked against what the code builds and returns.
"""

import dataclasses
import math
import re
from pathlib import Path

import numpy as np

import mvds
from mvds.engine import kernel, layout
from mvds.simulation import kernel_inputs

SRC = Path(mvds.__file__).resolve().parent
SHAPE = re.compile(r"(?:ndarray|array|``)[^\n]*?shape \(([^()]*)\)")
#: Free sizes a docstring may use (rows of a batch, a grid's sizes, samples ...).
FREE = re.compile(r"^[a-z][a-z_0-9]*$")


def _shapes():
    for path in sorted(SRC.rglob("*.py")):
        for m in SHAPE.finditer(path.read_text()):
            yield path.relative_to(SRC), m.group(1)


def test_docstring_shapes_name_layout_constants_not_numbers():
    found = 0
    for where, inner in _shapes():
        for part in (p.strip() for p in inner.split(",")):
            if not part:
                continue
            found += 1
            if FREE.match(part) or part in ("1", "2"):  # a free size; pairs, single rows
                continue
            assert hasattr(layout, part), f"{where}: shape ({inner}) uses {part!r}"
    assert found > 20  # the scan sees the engine's docstrings


def test_layout_constants_are_what_the_code_builds(paper):
    assert layout.N_P == len(dataclasses.fields(layout.KernelParams))
    assert layout.N_S == len(dataclasses.fields(layout.KernelSettings))
    assert layout.N_R == len(dataclasses.fields(layout.KernelResult))
    assert layout.N_REC == len(layout.RECORD_COLUMNS)
    assert layout.new_ring().shape == (layout.RING_ROWS, layout.SECTION_RING)
    p, s, sh, fn, _info = kernel_inputs(paper, mvds.Operation(deviation=math.radians(7.0),
                                                              speed=4 * math.pi))
    assert p.shape == (layout.N_P,) and s.shape == (layout.N_S,)
    buf = np.zeros((16, layout.N_REC))
    assert kernel.run_kernel(p, s, sh, fn, buf).shape == (layout.N_R,)
    rows = kernel.run_batch(np.vstack([p, p]), np.vstack([s, s]), sh, fn)
    assert rows.shape == (2, layout.N_R)
