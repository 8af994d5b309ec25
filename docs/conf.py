"""Sphinx configuration for gyroctl.

The build is strict: warnings are errors (``sphinx-build -W``, used by the tests and CI)
and every tutorial is executed by myst-nb, failing the build on any error.
"""

import os
import sys

sys.path.insert(0, os.path.abspath(".."))
# The notebook kernels inherit the environment: a non-interactive MPLBACKEND (set by
# the tests and CI) would keep the tutorials' figures out of the pages.
os.environ.pop("MPLBACKEND", None)

import gyroctl

project = "gyroctl"
author = "gyroctl developers"
copyright = "2026, gyroctl developers"
version = release = gyroctl.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.intersphinx",
    "numpydoc",
    "myst_nb",
]

source_suffix = {".rst": "restructuredtext", ".md": "myst-nb"}
exclude_patterns = ["_build", "jupyter_execute", "**.ipynb_checkpoints"]
master_doc = "index"

# Tutorials execute on every build; an error in a cell fails the build.
nb_execution_mode = "force"
nb_execution_raise_on_error = True
nb_execution_timeout = 600
nb_execution_show_tb = True
nb_merge_streams = True
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
# Markdown that a cell displays (the generated nomenclature tables) is MyST, with
# tables and math.
nb_render_markdown_format = "myst"

numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
autodoc_default_options = {"members": True, "member-order": "bysource"}
autosummary_generate = False

intersphinx_mapping = {}  # no network on the build machines: no external inventories

html_theme = "alabaster"
html_static_path = []
suppress_warnings = ["mystnb.unknown_mime_type"]
