"""Sphinx configuration of the documentation site: the Markdown pages of docs/ (MyST) and the API reference
from the docstrings. Built in CI with warnings as errors: python -m sphinx -W -b html docs build/docs"""
project = "graphene-contact"
author = "graphene-contact developers"
extensions = ["myst_parser", "sphinx.ext.autodoc", "sphinx.ext.napoleon"]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "figures/*.md"]
myst_heading_anchors = 3
autodoc_default_options = {"members": True}
autodoc_member_order = "bysource"
suppress_warnings = ["myst.header"]
html_theme = "alabaster"
