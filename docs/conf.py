"""Sphinx configuration of the geosmc documentation (``make docs``: strict, a warning fails the build)."""
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS))

import generate  # noqa: E402  (docs/generate.py: the pages generated from the schemas, the parser, variables.json)

import geosmc  # noqa: E402

generate.write_all()

project = "geosmc"
author = "the geosmc developers"
copyright = "2026, the geosmc developers"
release = version = geosmc.__version__

extensions = ["myst_parser", "sphinx.ext.autodoc", "numpydoc", "sphinx.ext.mathjax"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "generated", "README.md", "results/*/README.md"]
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]
suppress_warnings = ["myst.header"]  # moved README sections keep their heading levels

autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_xref_param_type = False

html_theme = "alabaster"
html_title = f"geosmc {release}"
html_static_path = []

import re  # noqa: E402

# a Python name with a trailing underscore (``lambda_``) written bare in a docstring is a reST reference; show it as
# the literal it is (outside existing ``literals``)
_TRAILING = re.compile(r"(``.*?``|`[^`]*`)|(?<![\w`*])([A-Za-z][A-Za-z0-9_]*_)(?![\w`])")


def _literal_trailing_underscores(app, what, name, obj, options, lines):
    for i, line in enumerate(lines):
        lines[i] = _TRAILING.sub(lambda m: m.group(1) or f"``{m.group(2)}``", line)


def setup(app):
    app.connect("autodoc-process-docstring", _literal_trailing_underscores)
