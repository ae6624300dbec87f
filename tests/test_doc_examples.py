"""Every Python block of the README and the guides in docs/ runs as written, pasted into a fresh
directory (issue 32). A block that would take minutes runs shrunk, and the shrinking is listed in
QUICK below and said on its page."""

from __future__ import annotations

import pathlib
import re

import matplotlib
import pytest

matplotlib.use("Agg")

ROOT = pathlib.Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: (page, block index on the page) -> text replacements that shrink a slow block.
QUICK = {
    ("docs/stability.md", 0): [("for n in (1e3, 1e4, 1e5):", "for n in (1e3,):")],
    ("docs/accuracy.md", 0): [
        ("study.accuracy(quick=True,", 'study.accuracy(quick=True, knobs=["beta"],')
    ],
}


def _blocks() -> list[tuple[str, int, str]]:
    found = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for index, match in enumerate(re.finditer(r"```python\n(.*?)```", text, re.DOTALL)):
            found.append((page.relative_to(ROOT).as_posix(), index, match.group(1)))
    return found


BLOCKS = _blocks()


def test_the_guides_have_python_blocks_to_test():
    assert len(BLOCKS) >= 9
    for page, index in QUICK:
        assert (page, index) in {(p, i) for p, i, _ in BLOCKS}, (page, index)


@pytest.mark.parametrize(("page", "index", "code"), BLOCKS, ids=[f"{p}#{i}" for p, i, _ in BLOCKS])
def test_a_guide_block_runs_as_written(page, index, code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for old, new in QUICK.get((page, index), []):
        assert old in code, f"{page} block {index}: the quick replacement {old!r} is stale"
        code = code.replace(old, new)
    exec(compile(code, f"{page} (block {index})", "exec"), {"__name__": "__doc_example__"})
    import matplotlib.pyplot as plt

    plt.close("all")
