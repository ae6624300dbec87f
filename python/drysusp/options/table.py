"""The table of every option for docs/options.md, generated from the declaration."""

from __future__ import annotations

from typing import Any

from .declare import AUTO_OR_FLOAT, Spec, spec_of
from .groups import GROUPS


def _shown(value: Any) -> str:
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, tuple):
        return "[" + ", ".join(f"{v:g}" for v in value) + "]"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, str):
        return f'"{value}"'
    return str(value)


def _allowed(spec: Spec) -> str:
    if spec.choices:
        return ", ".join(f'"{c}"' for c in spec.choices)
    rule = {"positive": "> 0", "non_negative": ">= 0", "beta": "(0, 1]", "count": ">= 1"}.get(
        spec.check or "", ""
    )
    if spec.kind is tuple:
        rule = "each >= 0"
    if spec.kind is AUTO_OR_FLOAT:
        rule = f'"auto" or {rule}'
    if spec.optional:
        rule = f"{rule}, or none (0 in a file)" if rule else "none (0 in a file)"
    return rule


def markdown_table() -> str:
    """The table of every option, generated from the declaration (docs/options.md shows it,
    and a test checks that the page holds this table)."""
    lines = [
        "| scene file | Python | default | unit | allowed | what it does |",
        "|---|---|---|---|---|---|",
    ]
    for g in GROUPS:
        for f in g.fields():
            spec = spec_of(f)
            lines.append(
                f"| `[{g.TABLE}] {f.name}{spec.suffix}` | `{g.__name__}({f.name}=)` | "
                f"{_shown(getattr(g(), f.name))} | {spec.unit} | {_allowed(spec)} | "
                f"{spec.help.replace('|', '/')} |"
            )
    return "\n".join(lines) + "\n"
