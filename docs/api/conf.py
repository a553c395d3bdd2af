"""Sphinx configuration of the mvds API reference (built from the docstrings).

    python -m sphinx -W -b html docs/api docs/api/_build
"""

import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "src"))

project = "mvds"
author = "mvds developers"
extensions = ["sphinx.ext.autodoc", "numpydoc"]
exclude_patterns = ["_build"]
autodoc_default_options = {"members": True, "undoc-members": False, "member-order": "bysource"}
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_validation_checks = set()
html_theme = "alabaster"
suppress_warnings = ["autodoc.import_object"]
