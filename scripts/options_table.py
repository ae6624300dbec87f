"""Writes the table of every scene option into docs/options.md, from the declaration in
``drysusp.options`` (``tests/test_options.py`` checks that the page holds the current table).

    python scripts/options_table.py          # rewrite the table in place
    python scripts/options_table.py --check  # exit 1 if the page's table is not current
"""

from __future__ import annotations

import pathlib
import sys

from drysusp.options import markdown_table

PAGE = pathlib.Path(__file__).resolve().parent.parent / "docs" / "options.md"
START, END = "<!-- options-table:start -->\n", "<!-- options-table:end -->"


def current_page(text: str) -> str:
    """``text`` with the generated table between the markers."""
    head, _, rest = text.partition(START)
    _, _, tail = rest.partition(END)
    return head + START + markdown_table() + END + tail


def main(argv: list[str]) -> int:
    text = PAGE.read_text(encoding="utf-8")
    new = current_page(text)
    if "--check" in argv:
        return 0 if new == text else 1
    PAGE.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
