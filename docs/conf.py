"""Sphinx configuration of the hydrofem documentation.

Build: ``sphinx-build -W --keep-going -b html docs docs/_build/html`` (``pip install
".[docs]"`` first). The build needs no network: intersphinx is not loaded (it would download
other projects' inventories) and MathJax is served from the built site
(sphinx-mathjax-offline). The gallery executes the jupytext notebooks ``validation/nb_*.py``
in their quick mode (``HYDROFEM_QUICK=1``). While editing prose, ``-D nb_execution_mode=off``
skips the execution (without ``-W``: code cells that no kernel ran have no lexer and warn).
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
VALIDATION = ROOT / "validation"
GALLERY = DOCS / "gallery"

# Document (and execute the notebooks with) the checkout's hydrofem, installed or not; the
# local extensions live in docs/_ext.
sys.path[:0] = [str(ROOT), str(DOCS / "_ext")]

# --- the gallery -------------------------------------------------------------------------
# The notebooks live in validation/ (the tests run them there); Sphinx reads only files under
# docs/, so copy them into docs/gallery (git-ignored). A file is rewritten only when its text
# changed, so that an incremental build re-executes only the notebooks that changed.
for _src in sorted(VALIDATION.glob("nb_*.py")):
    _dst = GALLERY / _src.name
    if not _dst.exists() or _dst.read_bytes() != _src.read_bytes():
        shutil.copyfile(_src, _dst)
for _dst in GALLERY.glob("nb_*.py"):  # a notebook removed from validation/
    if not (VALIDATION / _dst.name).exists():
        _dst.unlink()

# The kernel inherits this process's environment. The notebooks import ``_common`` from
# validation/ (beside them in the repository, so a plain ``python validation/nb_x.py`` finds
# it); here they run in docs/gallery, so validation/ goes on the kernel's PYTHONPATH. Quick
# mode is what CI affords; the figures the notebooks save go to docs/_build, not over the
# full-mode outputs of the validation scripts in validation/output.
os.environ["PYTHONPATH"] = os.pathsep.join(
    [str(VALIDATION), str(ROOT)] + [p for p in [os.environ.get("PYTHONPATH")] if p])
os.environ["HYDROFEM_QUICK"] = "1"
os.environ["HYDROFEM_VALIDATION_OUT"] = str(DOCS / "_build" / "gallery-output")

# --- project -----------------------------------------------------------------------------
import hydrofem  # noqa: E402  (after the sys.path line above)

project = "hydrofem"
author = "hydrofem developers"
copyright = "hydrofem developers"  # noqa: A001  (the name Sphinx reads)
release = version = hydrofem.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "sphinx.ext.mathjax",
    "sphinx-mathjax-offline",  # MathJax 3 copied into _static/mathjax: the math renders offline
    "sphinxarg.ext",
    "myst_nb",
    "hydrofem_docs",
]

# Markdown and reStructuredText pages (the API stubs autosummary writes are .rst) and the
# gallery notebooks; any other .py under docs/ (conf.py, docs/_ext, the figure scripts) is
# code, not a page.
include_patterns = ["**.md", "**.rst", "gallery/nb_*.py"]
# Script outputs that pages {include} are fragments, not pages of their own; the autosummary
# templates are Jinja, not pages.
exclude_patterns = ["_build", "**/_generated/**", "api/_templates"]
root_doc = "index"
# Quotes and ellipses only: "--" stays two hyphens, as the command-line options are written.
smartquotes_action = "qe"

# --- MyST and the notebooks ---------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3  # [text](page.md#a-heading) links
nb_custom_formats = {".py": ["jupytext.reads", {"fmt": "py:percent"}]}
# Executed on every build that reads them (a fresh clone, as in CI, reads all of them): a
# notebook that no longer runs fails the build, with its traceback in the log.
nb_execution_mode = "force"
nb_execution_timeout = 300  # s per notebook, as tests/test_notebooks.py
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_execution_cache_path = str(DOCS / "_build" / ".jupyter_cache")
nb_merge_streams = True

# --- API reference -----------------------------------------------------------------------
autosummary_generate = True
autosummary_ignore_module_all = False  # a module's public names are its __all__
autosummary_context = {"top_level": sorted(hydrofem.__all__)}
templates_path = ["api/_templates"]
autodoc_typehints = "none"  # the numpydoc sections give the types, in words
autodoc_member_order = "bysource"
add_module_names = False
numpydoc_show_class_members = False  # the class template documents the members itself
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# --- HTML --------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"hydrofem {release}"
html_static_path = ["_static"]
html_css_files = ["hydrofem.css"]
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "header_links_before_dropdown": 7,  # the rest under "More": one line at 1400 px
    "secondary_sidebar_items": ["page-toc"],
    "navbar_end": ["theme-switcher", "navbar-icon-links"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
# Single pages without sub-pages: no empty "Section Navigation" column.
html_sidebars = {page: [] for page in ("index", "getting-started", "cli", "performance",
                                       "changelog")}
html_show_sourcelink = False
