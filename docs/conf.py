"""Sphinx configuration of the yade_ext documentation (built by tools/docs.sh into docs/_build/html).

Only what Debian bookworm ships is used: python3-sphinx 5.3 with its default theme (alabaster), and
our extension docs/_ext/yade_ext_docs.py, which generates the parameter tables from the scenario
modules and the C++ class reference from the headers. No MathJax (it would load from the network):
formulas are written in Unicode or with the extension's ``:texm:`` role.
"""
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))
sys.path.insert(0, str(ROOT))  # yade_ext itself, for autodoc and the parameter tables

project = "yade_ext"
author = "the yade_ext contributors"
copyright = "the yade_ext contributors; model of M. Shoaib, KTH 2011"
release = version = __import__("yade_ext").__version__

extensions = ["sphinx.ext.autodoc", "yade_ext_docs"]
yade_ext_docs_hash = __import__("hashlib").sha256((DOCS / "_ext" / "yade_ext_docs.py").read_bytes()).hexdigest()
exclude_patterns = ["_build", "figures/**/*.md"]
templates_path = []
html_static_path = ["_static"]
html_theme = "alabaster"
html_theme_options = {
    "page_width": "96%",
    "sidebar_width": "230px",
    "description": "High-velocity compaction of metal powders in YADE (Shoaib, KTH 2011)",
    "fixed_sidebar": False,
    "show_relbars": True,
}
html_sidebars = {"**": ["about.html", "navigation.html", "relations.html", "searchbox.html"]}
html_title = "yade_ext documentation"
html_show_sourcelink = False
html_last_updated_fmt = None

# The scenario modules and the rest of the package import YADE inside their functions only, so
# autodoc imports them with Debian's python3 and no YADE. Should a module ever import it at the top,
# the mock keeps the reference building (its doc strings are what the page shows).
autodoc_mock_imports = ["yade"]
autodoc_default_options = {"members": True, "undoc-members": False, "member-order": "bysource"}
autodoc_typehints = "none"
autodoc_preserve_defaults = True
# Doc strings are written for the console's help() as much as for this site: a nitpicky build would
# flag every plain-text reference in them.
nitpicky = False
# Doc strings name modules by their full path (the die3d package has an ``analysis`` and an ``output``
# beside yade_ext's own): an ambiguous reference is a warning, and so an error.
