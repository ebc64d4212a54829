"""Sphinx configuration of vislight's documentation site.

Build it with ``python -m pip install -e ".[docs]" && sphinx-build -W -b html docs
docs/_build/html`` (warnings are errors). The Markdown pages stay Markdown (myst-parser);
``examples/`` becomes the sphinx-gallery under ``auto_examples/``; ``api.rst`` documents
every public name.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(DOCS))

# Headless: the gallery renders off-screen (EGL), never opens a window.
os.environ.pop("DISPLAY", None)
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
os.environ.setdefault("MPLBACKEND", "Agg")

from gallery_scraper import png_scraper, reset_argv  # noqa: E402

import vislight  # noqa: E402

project = "vislight"
author = "the vislight developers"
copyright = "2026, the vislight developers"  # noqa: A001
release = vislight.__version__
version = release

extensions = [
    "myst_parser",
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.intersphinx",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "**/GALLERY_HEADER.rst", "_inventories"]
# The gallery configuration holds functions (the scraper), which Sphinx cannot pickle.
suppress_warnings = ["config.cache"]
templates_path = ["_templates"]

# --- Markdown pages -------------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# --- API reference ----------------------------------------------------------------------------
autosummary_generate = True
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_typehints = "signature"
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()

# --- links to the projects vislight builds on (offline inventories, see _inventories/) -------
intersphinx_mapping = {
    "numpy": ("https://numpy.org/doc/stable/", str(DOCS / "_inventories" / "numpy.inv")),
    "pyvista": ("https://docs.pyvista.org/", str(DOCS / "_inventories" / "pyvista.inv")),
    "vtk": ("https://vtk.org/doc/nightly/html/", str(DOCS / "_inventories" / "vtk.inv")),
    "colour": (
        "https://colour.readthedocs.io/en/latest/",
        str(DOCS / "_inventories" / "colour.inv"),
    ),
}
intersphinx_timeout = 5

# --- the gallery --------------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": "../examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"\.py$",  # run every example: each one makes its figure
    "ignore_pattern": r"__init__\.py|_scene\.py",
    "image_scrapers": (png_scraper,),
    "reset_argv": reset_argv,
    "within_subsection_order": "FileNameSortKey",
    "subsection_order": [
        f"../examples/{name}"
        for name in ("model", "global_effects", "colour", "reports", "pyvista_plots")
    ],
    "download_all_examples": False,
    "remove_config_comments": True,
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "show_memory": False,
    "plot_gallery": os.environ.get("VISLIGHT_DOCS_GALLERY", "True"),
}

# --- the site -----------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"vislight {release}"
html_static_path: list[str] = []
html_theme_options = {
    "navigation_with_keys": False,
    # the top bar's labels are the section pages' short titles (index.md's toctree):
    # Getting Started, User Guide, Examples, API Reference, Development, on one row
    "header_links_before_dropdown": 5,
    "navbar_persistent": ["search-button"],
    "show_toc_level": 2,
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_context = {"default_mode": "light"}
