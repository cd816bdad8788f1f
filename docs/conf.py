"""Sphinx: the API reference from the docstrings (autodoc + napoleon), pages in Markdown.

Build: ``python -m sphinx -W -b html docs docs/_build/html`` (MyST for the Markdown).
"""

project = "pp_pin"
author = "pp_pin developers"
extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "myst_parser"]
source_suffix = {".md": "markdown"}
exclude_patterns = ["_build"]
napoleon_google_docstring = True
napoleon_numpy_docstring = False
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": True}
myst_heading_anchors = 3
suppress_warnings = ["myst.header"]
html_theme = "alabaster"
html_static_path: list[str] = []


def _skip_namedtuple_fields(app, what, name, obj, skip, options):
    """A NamedTuple's fields are its ``Attributes:`` section already (napoleon)."""
    if (getattr(obj, "__doc__", None) or "").startswith("Alias for field number"):
        return True
    return None


def _absolute_values(app, what, name, obj, options, lines):
    """``|e|`` in a docstring is an absolute value, not a reStructuredText substitution."""
    lines[:] = [line.replace("|", "\\|") for line in lines]


def setup(app):
    """Register the hooks above."""
    app.connect("autodoc-skip-member", _skip_namedtuple_fields)
    app.connect("autodoc-process-docstring", _absolute_values)
