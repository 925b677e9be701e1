"""C text from Python values, shared by every template: string and comment literals, double
literals, initialiser tables. Nothing here knows what it is writing."""

from __future__ import annotations

import re


def c_string(text) -> str:
    """A C string literal: printable ASCII kept, quotes and backslashes escaped, the rest octal."""
    out = []
    for b in str(text).encode("utf-8"):
        ch = chr(b)
        if ch in '"\\':
            out.append("\\" + ch)
        elif 32 <= b < 127 and ch != "?":  # '?' escaped: no trigraphs
            out.append(ch)
        else:
            out.append(f"\\{b:03o}")
    return '"' + "".join(out) + '"'


def c_comment(text) -> str:
    """Text safe inside a /* */ comment, on one line: printable ASCII only, no comment ends or
    starts, no trigraphs (`??/` would splice lines: a '?' before a '?' gets a space)."""
    text = "".join(ch if 32 <= ord(ch) < 127 else "?" for ch in str(text))
    text = re.sub(r"\?(?=\?)", "? ", text)
    return text.replace("*/", "* /").replace("/*", "/ *")


def double(x: float) -> str:
    """A C double literal that reads back as x (repr, with a '.0' where repr has no point or
    exponent; callers pass validated finite values)."""
    text = repr(float(x))
    return text if ("." in text or "e" in text) else text + ".0"


def table(items, per_line: int, indent: str = "  ") -> str:
    """Items as the rows of a C initialiser, per_line to a row, no trailing comma."""
    lines, line = [], []
    for item in items:
        line.append(item)
        if len(line) == per_line:
            lines.append(indent + ", ".join(line) + ",")
            line = []
    if line:
        lines.append(indent + ", ".join(line) + ",")
    text = "\n".join(lines)
    return text[:-1] if text.endswith(",") else text
