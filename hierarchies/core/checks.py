"""The checks every file format shares: one refusal format, numbers, integers, names.

Every validation pass (controller.json, hierarchy specs, checkpoints, harness options) refuses
bad input with one line naming the file, the key path and what was expected:

    runs/x/controller.json: key 'outputs[3].kp' should be a finite number >= 0, got nan
    option --duration should be a finite number > 0, got 'inf'     (path None: a command-line option)

The functions here raise the caller's error class (ControllerError, SpecError, ...; all are
ValueErrors, which the CLI prints as that one line with exit status 2) so each format keeps its
own exception while the wording and the rules (a bool is not a number, a float is not an
integer, NaN and infinity are not finite) are written once.
"""

from __future__ import annotations

import math
import re

INT32_MAX = 2**31 - 1
# Names end up as C string literals (C99 guarantees 4095 bytes) and in tables; far below that
# keeps generated files readable and their size proportional to the controller.
NAME_MAX_BYTES = 255


def show(value, limit: int = 60) -> str:
    """A short repr of a bad value for a message (a 5 MB string stays one line)."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 4] + " ..."


def refuse(error, path, key: str, expected: str, value=None, *, got: str | None = None):
    """Raise error('PATH: key 'KEY' should be EXPECTED, got VALUE'); with path None, KEY is a
    command-line option: error('option --seed should be EXPECTED, got VALUE')."""
    tail = got if got is not None else f"got {show(value)}" if value is not None else ""
    where = f"option {key}" if path is None else f"{path}: key '{key}'"
    raise error(f"{where} should be {expected}" + (f", {tail}" if tail else ""))


def _bounds(lo, hi, lo_open: bool, hi_open: bool) -> str:
    parts = []
    if lo is not None:
        parts.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if hi_open else '<='} {hi:g}")
    return " and ".join(parts)


def number(value, error, path, key: str, *, lo=None, hi=None, lo_open=False, hi_open=False) -> float:
    """A finite real number (int or float, never bool or string) within [lo, hi], as float."""
    bounds = _bounds(lo, hi, lo_open, hi_open)
    expected = "a finite number" + (f" {bounds}" if bounds else "")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        refuse(error, path, key, expected, value)
    try:
        x = float(value)
    except OverflowError:  # an int past double's range
        refuse(error, path, key, expected, value)
    if not math.isfinite(x):
        refuse(error, path, key, expected, value)
    if lo is not None and (x < lo or (lo_open and x == lo)):
        refuse(error, path, key, expected, value)
    if hi is not None and (x > hi or (hi_open and x == hi)):
        refuse(error, path, key, expected, value)
    return x


def integer(value, error, path, key: str, *, lo: int = -INT32_MAX - 1, hi: int = INT32_MAX) -> int:
    """An integer (never bool, never a float such as 3.0) within [lo, hi]; the default is C's int32."""
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        refuse(error, path, key, f"an integer in {lo}..{hi}", value)
    return int(value)


def text(value, error, path, key: str, *, max_bytes: int = NAME_MAX_BYTES, pattern: str | None = None,
         what: str | None = None) -> str:
    """A non-empty string of at most max_bytes UTF-8 bytes, optionally matching pattern (fullmatch)."""
    expected = what or f"a non-empty string of at most {max_bytes} bytes"
    if not isinstance(value, str) or not value:
        refuse(error, path, key, expected, value)
    try:
        size = len(value.encode("utf-8"))
    except UnicodeEncodeError:  # lone surrogates from JSON's \\ud800
        refuse(error, path, key, expected + " (valid UTF-8)", value)
    if size > max_bytes:
        refuse(error, path, key, expected, got=f"got {size} bytes")
    if pattern is not None and not re.fullmatch(pattern, value):
        refuse(error, path, key, expected, value)
    return value


def read_text(path, error) -> str:
    """A file's text as UTF-8, or one line saying why it cannot be read."""
    try:
        return open(path, encoding="utf-8").read()
    except UnicodeDecodeError as exc:
        raise error(f"{path}: cannot be read: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise error(f"{path}: cannot be read: {exc.strerror or exc}") from None


class DuplicateKey(ValueError):
    """A JSON object that names one key twice (json.loads would keep the last silently)."""


def _no_duplicates(pairs):
    doc = {}
    for k, v in pairs:
        if k in doc:
            raise DuplicateKey(f"key {show(k)} given twice in one object (which one is meant?)")
        doc[k] = v
    return doc


def json_loads(text: str):
    """json.loads that refuses an object naming a key twice (DuplicateKey, a ValueError)."""
    import json

    return json.loads(text, object_pairs_hook=_no_duplicates)


def read_json(path, error, missing: str, invalid_suffix: str = ""):
    """A JSON file's document, or one line: MISSING when there is no file, else why it is not JSON
    (a key given twice in one object included)."""
    try:
        return json_loads(open(path, encoding="utf-8").read())
    except FileNotFoundError:
        raise error(f"{path}: missing; {missing}") from None
    except DuplicateKey as exc:
        raise error(f"{path}: {exc}{invalid_suffix}") from None
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise error(f"{path}: not valid JSON ({show(str(exc), 120)}){invalid_suffix}") from None


def unique(values, error, path, key: str, what: str = "unique") -> None:
    """Refuse the first repeated value (names after every transformation, indices)."""
    seen = {}
    for k, v in enumerate(values):
        if v in seen:
            refuse(error, path, f"{key}[{k}]", what, got=f"got {show(v)} again (also at [{seen[v]}])")
        seen[v] = k


SHA256_PATTERN = r"[0-9a-f]{64}"
# Nesting a parsed document may have: far deeper than any Ontogeny file, far shallower than
# Python's recursion limit (json.loads of 200,000 '[' raises RecursionError).
MAX_DEPTH = 64


def required(doc: dict, key: str, error, path, where: str = ""):
    """doc[key], or a refusal naming the missing key ('PATH: missing key 'WHERE.KEY'')."""
    if key not in doc:
        raise error(f"{path}: missing key '{where}{key}'")
    return doc[key]


def mapping(value, error, path, key: str) -> dict:
    """A JSON object (dict)."""
    if not isinstance(value, dict):
        refuse(error, path, key, "an object", got=f"got {show(value)}")
    return value


def array(value, error, path, key: str, *, lo: int = 0, hi: int | None = None, what: str = "a list") -> list:
    """A JSON array (list) of lo..hi items."""
    n = (f" ({lo} items)" if lo == hi else f" of {lo}..{hi} items" if hi is not None
         else f" of at least {lo} items" if lo else "")
    if not isinstance(value, list):
        refuse(error, path, key, what + n, got=f"got {show(value)}")
    if len(value) < lo or (hi is not None and len(value) > hi):
        refuse(error, path, key, what + n, got=f"got {len(value)} items")
    return value


def boolean(value, error, path, key: str) -> bool:
    """true or false (never 0, 1 or a string)."""
    if not isinstance(value, bool):
        refuse(error, path, key, "true or false", got=f"got {show(value)}")
    return value


def printable(value, error, path, key: str, *, max_bytes: int = NAME_MAX_BYTES, empty: bool = False) -> str:
    """A string of printable characters (no control characters, no line breaks), at most
    max_bytes UTF-8 bytes; empty only if allowed."""
    what = f"a{'' if empty else ' non-empty'} string of printable characters, at most {max_bytes} bytes"
    if empty and value == "":
        return value
    text(value, error, path, key, max_bytes=max_bytes, what=what)
    if not value.isprintable():
        refuse(error, path, key, what, value)
    return value


def depth(value, limit: int = MAX_DEPTH) -> int:
    """How deeply lists and objects nest in value (iteratively: no recursion limit), up to limit + 1."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, (list, dict)):
            deepest = max(deepest, d)
            if deepest > limit:
                return deepest
            stack.extend((x, d + 1) for x in (v.values() if isinstance(v, dict) else v))
    return deepest


def known_keys(doc: dict, allowed, error, path, where: str = "") -> None:
    """Refuse the first key of doc that is not in allowed (a typo is not silently ignored)."""
    for key in doc:
        if key not in allowed:
            refuse(error, path, f"{where}{key}", f"absent: not a key here (known: {', '.join(sorted(allowed))})")


def output_file_problem(text: str) -> str | None:
    """Why TEXT cannot be a file a command writes (None: it can): 'folder', 'special' (a device, a
    fifo, or a link to one: an atomic write would replace it) or 'place' (its folder, after links,
    is missing or not writable). One definition for every --json-like option."""
    import os
    from pathlib import Path

    if not text or "\0" in text or Path(text).is_dir():
        return "folder"
    real = Path(os.path.realpath(text))  # a link: the file written is its target
    if real.exists() and not real.is_file():
        return "special"
    parent = real.parent if str(real.parent) else Path(".")
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        return "place"
    return None
