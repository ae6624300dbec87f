"""Sphinx configuration of the API reference, built from the docstrings of the installed package.

Build (README, and checked for warnings by scripts/test-all.sh)::

    pip install "dist/drysusp-<version>-cp310-abi3-<platform>.whl[docs]"
    python -m sphinx -W -b html docs/api build/api

The package is imported from where it is installed, not from python/: the compiled
``drysusp._core`` exists only in the wheel.
"""

import re

import drysusp

project = "drysusp"
author = "drysusp developers"
release = drysusp.__version__
version = release

extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon"]

# Docstrings are prose with Google-style ``Args:`` sections (a few numpy-style ``Parameters``).
napoleon_google_docstring = True
napoleon_numpy_docstring = True
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
# Annotations name matplotlib and numpy types imported only for type checking: show them as
# written rather than resolving them.
autodoc_typehints = "signature"
autodoc_typehints_format = "short"
python_use_unqualified_type_names = True

exclude_patterns = ["_build"]
html_theme = "alabaster"
html_title = f"drysusp {release} API"


# The docstrings write absolute values as plain-text |x| (they read well in help()); to docutils
# that is a substitution reference. Escape such pairs outside literals, tables and line blocks.
_ABS = re.compile(r"(?<![\\`|])\|(?=[^\s|`])([^|`\n]*?[^\s|`\\])\|(?![|`])")


def _escape_absolute_values(app, what, name, obj, options, lines):
    for i, line in enumerate(lines):
        if not line.lstrip().startswith(("|", "+")):
            lines[i] = _ABS.sub(r"\\|\1\\|", line)


def setup(app):
    app.connect("autodoc-process-docstring", _escape_absolute_values)
