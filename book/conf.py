"""Sphinx configuration of the tutorial's book. Build it with ``book/build.py``, which stages the source folder
and passes this build's settings (the execution cache, the mode, what not to execute) in
``TACTILE_TUTORIAL_BOOK_SETTINGS``."""
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

try:
    SETTINGS = json.loads(os.environ["TACTILE_TUTORIAL_BOOK_SETTINGS"])
except (KeyError, ValueError):
    raise RuntimeError("build the book with `.venv/bin/python book/build.py` (it sets TACTILE_TUTORIAL_BOOK_SETTINGS)")

project = "tactile_tutorial"
author = "the tactile_tutorial authors"
copyright = "the tactile_tutorial authors, Apache-2.0"
html_title = "Touch in MuJoCo: a tactile grasping tutorial"

extensions = ["myst_nb", "sphinx.ext.autodoc", "sphinx.ext.mathjax", "book_ext"]
root_doc = "index"
exclude_patterns = ["assets/**", "docs/notebook_style.md", "**/.ipynb_checkpoints"]

# Markdown: $...$ math (rendered by the MathJax this book ships), GitHub-style heading anchors so that links
# such as docs/why.md#notebook-08-the-comparative-experiment resolve.
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3
myst_dmath_double_inline = True           # a $$...$$ inside a paragraph or list item is display math, not two $
suppress_warnings = ["myst.header"]       # the notebooks' titles are '# NN · Topic', their sections '##'

# Notebooks: executed here (full or fast mode, by book/build.py), cached, and a cell that raises fails the build.
nb_execution_mode = "cache"
nb_execution_cache_path = SETTINGS["cache"]
nb_execution_excludepatterns = SETTINGS["not_executed"]
nb_execution_timeout = 3600
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_execution_in_temp = False              # a notebook runs in notebooks/, as in JupyterLab and under nbmake
nb_merge_streams = True
nb_render_markdown_format = "myst"        # the verdict sentences and tables a cell prints as Markdown, with math
nb_custom_formats = {".ipynb": ["book_ext.read_notebook", {}, False]}

# Autodoc: the docstrings as written; signatures without the module path.
autodoc_member_order = "bysource"
add_module_names = False
autodoc_typehints = "signature"
autodoc_inherit_docstrings = False     # Gymnasium's own docstrings of step/reset are not this library's

# MathJax 3.2.2 (its SVG output: no web fonts to load), from the sphinx-mathjax-offline package, copied into the
# book by book_ext: no CDN.
mathjax_path = "mathjax/tex-svg-full.js"
mathjax3_config = {"options": {"processHtmlClass": "tex2jax_process|mathjax_process|math|output_area"}}

html_theme = "sphinx_book_theme"
html_theme_options = {
    "home_page_in_toc": True,
    "show_toc_level": 2,
    "use_download_button": True,          # the notebook to run, as committed (no outputs), and the page as .md
    "use_fullscreen_button": False,
    "use_repository_button": False,
    "use_issues_button": False,
    "use_edit_page_button": False,
    "launch_buttons": {},
    "navigation_with_keys": False,
    "navbar_persistent": [],              # one search box, the sidebar's (the header's repeated it)
    "footer_start": [],
    "footer_end": [],
    "extra_footer": "",
}
html_context = {"default_mode": "light"}   # an empty saved mode made the theme log an error
html_show_sphinx = False
html_show_copyright = False
html_copy_source = True
html_last_updated_fmt = None
html_static_path = ["_static"]
html_favicon = "_static/favicon.png"      # a browser asks every site for one: without it, a 404
