"""The scene's options, in groups that mirror the tables of a scene file (docs/options.md).

Each group is a frozen dataclass: :class:`Drying`, :class:`Evaporation`, :class:`Curing`,
:class:`Front`, :class:`Relaxation`, :class:`Explicit` or :class:`Implicit` (the solver),
:class:`Effects` and :class:`Output`. A group's field has one name everywhere: ``front.update``
is ``Front(update=...)`` in Python, ``[front] update`` in a scene file, ``front.update`` in
``--vary``, an ensemble grid or a study plan, and ``{"front": {"update": ...}}`` in the core's
options. A scene-file key may carry the field's unit as a suffix (``[drying] rate_Pa_per_s``
is ``Drying(rate=...)``); the suffixes are :data:`UNIT_SUFFIXES`.

Defaults are the core's (``_core.scene_defaults()``), read here once; units, checks and the
help text are declared with each field, and :func:`check_value` is the one validator every road
uses (the API, scene files, ``--vary``, grids, study plans). Adding an option is one
:func:`option` line in its group plus its physics in the core.
"""

from .declare import (
    AUTO_OR_FLOAT,
    CORE_DEFAULTS,
    UNIT_SUFFIXES,
    Group,
    OptionError,
    Spec,
    check_value,
    file_value,
    option,
    spec_of,
)
from .groups import (
    BY_TABLE,
    GROUPS,
    MOVED_KEYS,
    OLD_KEYWORDS,
    SOLVERS,
    Curing,
    Drying,
    Effects,
    Evaporation,
    Explicit,
    Front,
    Implicit,
    Output,
    Relaxation,
)
from .scene import (
    SceneOptions,
    curing_of,
    legacy_groups,
    solver_of,
    stored_option,
    upgrade_flat_options,
)
from .table import markdown_table

__all__ = [
    "AUTO_OR_FLOAT",
    "BY_TABLE",
    "CORE_DEFAULTS",
    "GROUPS",
    "MOVED_KEYS",
    "OLD_KEYWORDS",
    "SOLVERS",
    "UNIT_SUFFIXES",
    "Curing",
    "Drying",
    "Effects",
    "Evaporation",
    "Explicit",
    "Front",
    "Group",
    "Implicit",
    "OptionError",
    "Output",
    "Relaxation",
    "SceneOptions",
    "Spec",
    "check_value",
    "curing_of",
    "file_value",
    "legacy_groups",
    "markdown_table",
    "option",
    "solver_of",
    "spec_of",
    "stored_option",
    "upgrade_flat_options",
]
