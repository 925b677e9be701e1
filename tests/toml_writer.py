"""A tiny TOML writer for tests: a parsed spec (dicts, lists, str, int, float, bool) back to text.

tomllib reads but does not write, and the tests only need what specs hold, so this stays small:
top-level scalars, then each table as an inline table on its own line. Floats keep their exact
value (repr, and nan/inf as TOML spells them); strings are basic strings with every character
TOML does not allow raw escaped. tomllib.loads(dumps(doc)) == doc (NaN aside) for such docs.
"""

from __future__ import annotations

import math
import re

_BARE = re.compile(r"[A-Za-z0-9_-]+")


def _string(text: str) -> str:
    out = []
    for ch in text:
        code = ord(ch)
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif code < 0x20 or code == 0x7F:
            out.append(f"\\u{code:04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _key(key) -> str:
    key = str(key)
    return key if _BARE.fullmatch(key) else _string(key)


def value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"no TOML for {type(v).__name__}")


def dumps(doc: dict) -> str:
    """doc as TOML: every key on its own line, tables and arrays of tables inline."""
    return "".join(f"{_key(k)} = {value(v)}\n" for k, v in doc.items())
