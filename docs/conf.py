"""Sphinx configuration of the judderlab documentation site (``make docs``).

The pages are the Markdown files beside this one (MyST), the API reference is generated
from the packages' ``__all__`` (autosummary + autodoc, numpydoc docstrings read by
napoleon), and the gallery (``docs/gallery/plot_*.py``) is executed by sphinx-gallery on
every build, so that each worked example's figure is the one the current code draws.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS.parent / "src"))   # the source tree, also without an editable install

os.environ.setdefault("MPLBACKEND", "Agg")     # the gallery draws off-screen

import judderlab  # noqa: E402

project = "judderlab"
author = "judderlab developers"
copyright = "judderlab developers"
release = judderlab.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
templates_path = ["_templates"]
html_static_path: list[str] = []   # no static files of our own (the theme brings its own)
exclude_patterns = ["_build", "gallery",   # the gallery's sources; its pages are auto_examples/
                    "**/*.ipynb", "**/*.py.md5", "**/*.codeobj.json",
                    "Thumbs.db", ".DS_Store"]

# The docstrings' types are numpydoc's free text ("list of (material, condition, reason)",
# "callable(v, **params) -> (mu, dmu_dv)"); Sphinx looks each word of a type up as a
# Python object by its last name, and a plain word that happens to name an attribute of
# two classes ("law": CaseResult.law and Condition.law) is "more than one target". Those
# words name no object: the ambiguity warnings (and only they: ref.python) are left out.
suppress_warnings = ["ref.python"]

# --- MyST: the docs/*.md pages as they are ---------------------------------------------
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3            # [text](page.md#a-heading) links resolve

# --- API reference ------------------------------------------------------------------------
autosummary_generate = True
autosummary_ignore_module_all = False   # a package's public face is its __all__, nothing else
autosummary_imported_members = True     # the packages re-export names from their modules
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "none"          # the numpydoc docstrings state the types
autodoc_class_signature = "mixed"
autodoc_preserve_defaults = True
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
napoleon_preprocess_types = False

# --- the gallery --------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": ["gallery"],
    "gallery_dirs": ["auto_examples"],
    "filename_pattern": r"/plot_",          # execute every plot_*.py
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "abort_on_example_error": False,        # one failing example is an error at the end (-W)
    "only_warn_on_example_error": False,
    "image_scrapers": ("matplotlib",),
    "matplotlib_animations": False,
    "show_memory": False,
    "write_computation_times": False,
    "run_stale_examples": True,             # every build runs every example on the current code
    "show_signature": False,
    "default_thumb_file": None,
    "capture_repr": (),                     # no "Out:" of the Axes a plot call returns
}

# --- HTML ---------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"judderlab {release}"
html_theme_options = {
    "navigation_depth": 2,
    "header_links_before_dropdown": 4,
    "show_toc_level": 2,
    "navbar_align": "left",
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_show_sourcelink = False
html_context = {"default_mode": "light"}


# --- docstrings: the project's plain numpydoc text, as Sphinx must read it ------------------
# Two conventions of the docstrings that reStructuredText reads otherwise (applied before
# napoleon turns the numpydoc sections into fields):
# * ``|x|`` is an absolute value (``|mu'|``, ``|w_b - w_a|``), never a substitution;
# * a field line may carry its description after two spaces on the type's line
#   (``n_points : int  points used.``): the description goes on a line of its own, and a
#   ``*`` in a type (``callable(v, **params)``) is a character, not emphasis.
import re  # noqa: E402

_FIELD_SECTIONS = {"Parameters", "Other Parameters", "Attributes", "Returns", "Yields", "Raises",
                   "Warns", "Receives", "Keyword Arguments"}
_LITERAL = re.compile(r"(``.+?``|`[^`]+`)")
_FIELD = re.compile(r"^(?P<indent>\s*)(?P<name>[^\s:][^:]*?) : (?P<type>\S.*?)\s*$")


def _escape_pipes(line: str) -> str:
    text = line.strip()
    if "|" not in line or text.startswith(("+", "| ")) or (text.startswith("|") and text.endswith("|")):
        return line                                     # a grid table's row or a line block
    parts = _LITERAL.split(line)
    return "".join(p if i % 2 else p.replace("|", r"\|") for i, p in enumerate(parts))


def _plain_docstring(app, what, name, obj, options, lines):
    out: list[str] = []
    section, indent = None, ""
    for i, line in enumerate(lines):
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        if re.fullmatch(r"\s*-{3,}\s*", nxt) and line.strip():
            section, indent = line.strip(), line[: len(line) - len(line.lstrip())]
            out.append(line)
            continue
        line = _escape_pipes(line)
        m = _FIELD.match(line) if section in _FIELD_SECTIONS else None
        if m and m["indent"] == indent:
            type_, desc = (re.split(r"(?<=\S)\s{2,}(?=\S)", m["type"], maxsplit=1) + [""])[:2]
            type_ = type_.replace("*", r"\*")
            out.append(f"{indent}{m['name']} : {type_}")
            if desc:
                out.append(f"{indent}    {desc}")
            continue
        out.append(line)
    lines[:] = out


# --- constants: documented where they are defined ----------------------------------------
# A package re-exports constants from its modules (``judderlab.bench.R_THRESHOLD`` from
# ``bench/r_factor.py``), where a comment or a string after the assignment says what they
# are; autodoc, which looks only in the package, would show the doc of the value's type
# (``float``'s) instead. The doc is taken from the module that defines the name for the
# same object: its ``#:`` comment or string (Sphinx's own reading), else the comment at the
# end of the assignment's line, else the comment lines just above it.
import importlib  # noqa: E402
import pkgutil  # noqa: E402

from sphinx.pycode import ModuleAnalyzer  # noqa: E402

_MODULES: list[str] = []


def _all_modules() -> list[str]:
    if not _MODULES:
        _MODULES.extend(m.name for m in pkgutil.walk_packages(judderlab.__path__, "judderlab.")
                        if not m.name.endswith("__main__"))   # importing that one runs the CLI
    return _MODULES


def _defined_doc(modname: str, attr: str, obj) -> list[str] | None:
    try:
        module = importlib.import_module(modname)
    except Exception:   # noqa: BLE001 - an optional dependency missing: not this module
        return None
    if getattr(module, attr, None) is not obj or not getattr(module, "__file__", None):
        return None
    docs = ModuleAnalyzer.for_module(modname).find_attr_docs()
    if ("", attr) in docs:
        return [line for line in docs[("", attr)] if line.strip()] or None
    lines = Path(module.__file__).read_text(encoding="utf-8").splitlines()
    assign = re.compile(rf"^{re.escape(attr)}\s*(:[^=]+)?=")
    for i, line in enumerate(lines):
        if assign.match(line):
            trailing = re.search(r"#\s*(.+)$", line.split("=", 1)[1]) if "#" in line else None
            if trailing and "noqa" not in trailing.group(1):
                return [trailing.group(1).strip()]
            above = []
            for prev in reversed(lines[:i]):
                if not prev.startswith("#"):
                    break
                above.insert(0, prev.lstrip("#").strip())
            return above or None
    return None


def _constant_doc(app, what, name, obj, options, lines):
    if what != "data":
        return
    own = " ".join(" ".join(lines).split())
    type_doc = " ".join((type(obj).__doc__ or "").split())
    if own and own != type_doc and not type_doc.startswith(own):
        return
    package, _, attr = name.rpartition(".")
    first = [m for m in _all_modules() if m == package or m.startswith(package + ".")]
    for modname in [*first, *(m for m in _all_modules() if m not in first)]:
        found = _defined_doc(modname, attr, obj)
        if found:
            lines[:] = [*found, ""]
            if modname != package:
                lines.append(f"Defined in :mod:`{modname}`.")
            return
    lines[:] = []


def setup(app):
    app.connect("autodoc-process-docstring", _plain_docstring, priority=400)   # napoleon: 500
    app.connect("autodoc-process-docstring", _constant_doc, priority=300)
