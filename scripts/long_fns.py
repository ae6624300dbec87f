"""List the Rust functions longer than a limit, outside the tests.

A function's length runs from its `fn` line to the line of its matching closing brace. Test code
is left out: files named `tests.rs` or `*_tests.rs`, the `tests/` folder, and any item under
`#[cfg(test)]` or `#[test]`.

Usage: python scripts/long_fns.py [--limit 100] [folders or files ...] (default: rust benches)
"""

import argparse
import re
import sys
from pathlib import Path

FN = re.compile(r"\bfn\s+([A-Za-z_][A-Za-z0-9_]*)")
TEST_ATTR = re.compile(r"#\[(cfg\(test\)|test)\]")


def code_only(text: str) -> str:
    """The text with comments, strings and char literals blanked (newlines kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif m := re.match(r'b?r(#*)"', text[i:]):
            end = '"' + m.group(1)
            j = text.find(end, i + m.end())
            j = n if j < 0 else j + len(end)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif m := re.match(r"'(\\.|\\u\{[0-9a-fA-F]+\}|[^\\'])'", text[i:]):
            # A char literal; a lone quote is a lifetime.
            out.append(" " * m.end())
            i += m.end()
        else:
            out.append(c)
            i += 1
    return "".join(out)


def matching_brace(code: str, open_at: int) -> int:
    depth = 0
    for k in range(open_at, len(code)):
        if code[k] == "{":
            depth += 1
        elif code[k] == "}":
            depth -= 1
            if depth == 0:
                return k
    return len(code) - 1


def test_spans(code: str) -> list[tuple[int, int]]:
    """Character spans of the items under `#[cfg(test)]` or `#[test]`."""
    spans = []
    for m in TEST_ATTR.finditer(code):
        brace = code.find("{", m.end())
        semi = code.find(";", m.end())
        if brace < 0 or (0 <= semi < brace):
            continue  # `#[cfg(test)] mod tests;` or a use: nothing inline
        spans.append((m.start(), matching_brace(code, brace)))
    return spans


def long_fns(path: Path, limit: int):
    code = code_only(path.read_text())
    skip = test_spans(code)
    line_of = lambda pos: code.count("\n", 0, pos) + 1  # noqa: E731
    for m in FN.finditer(code):
        if any(a <= m.start() <= b for a, b in skip):
            continue
        # The body is the first brace after the signature; a `;` first is a declaration.
        brace, semi = code.find("{", m.end()), code.find(";", m.end())
        if brace < 0 or (0 <= semi < brace):
            continue
        first, last = line_of(m.start()), line_of(matching_brace(code, brace))
        if last - first + 1 > limit:
            yield first, last - first + 1, m.group(1)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limit", type=int, default=100)
    parser.add_argument("paths", nargs="*", default=["rust", "benches"])
    args = parser.parse_args()
    files = []
    for p in map(Path, args.paths):
        files += sorted(p.rglob("*.rs")) if p.is_dir() else [p]
    found = 0
    for f in files:
        if f.name == "tests.rs" or f.name.endswith("_tests.rs") or "tests" in f.parts[:1]:
            continue
        for line, length, name in long_fns(f, args.limit):
            print(f"{f}:{line}: {name} ({length} lines)")
            found += 1
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
