"""Sphinx configuration of the gyroakf documentation (``make docs``: warnings are errors)."""
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path[:0] = [str(DOCS / "_ext"), str(DOCS.parent / "src")]

import gyroakf  # noqa: E402

project = "gyroakf"
author = "the gyroakf project"
copyright = "2026, the gyroakf project"
version = release = gyroakf.__version__

extensions = [
    "myst_nb",  # Markdown pages (MyST) and the notebooks
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx-mathjax-offline",  # MathJax from the package, not a CDN: math renders offline
    "sphinx.ext.napoleon",  # numpy-style sections; plain docstrings pass through as written
    "sphinx.ext.viewcode",  # each function's source, linked from the API pages
    "gyroakf_docs",  # writes _generated/: schema, CLI and API references, the notebooks
]
exclude_patterns = ["_build", "_generated/*.md", "**/.ipynb_checkpoints"]
source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb"}

myst_enable_extensions = ["colon_fence", "dollarmath", "deflist"]
myst_heading_anchors = 3
nb_execution_mode = "off"  # rendered as saved: the executed copies when the pipeline ran
nb_merge_streams = True

autodoc_member_order = "bysource"
autodoc_default_options = {"undoc-members": False}
napoleon_google_docstring = False

html_theme = "pydata_sphinx_theme"
html_title = f"gyroakf {release}"
html_theme_options = {"navigation_with_keys": False, "show_toc_level": 2,
                      "secondary_sidebar_items": ["page-toc"]}
html_static_path = ["_static"]
html_css_files = ["gyroakf.css"]
# Typed as written: "--fs" stays two hyphens (smart quotes would make it an en dash that a
# pasted command line rejects), quotes stay straight.
smartquotes = False
# No "Section Navigation" sidebar on a page with nothing under it: only the API reference
# has pages below it.
html_sidebars = {p.stem: [] for p in DOCS.glob("*.md") if p.stem != "api"}
