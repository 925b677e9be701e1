"""Files rendered from one definition and checked in (runtime_c/ont_sense.c, ont_muscle.c, the
muscle humanoid's MJCF): the command line each renderer shares, `--write` to rewrite the file,
`--check` to say whether it is current (its tests check the same)."""

from __future__ import annotations

import sys
from pathlib import Path


def write_or_check(path: Path, text: str, module: str, argv=None) -> int:
    """`python -m MODULE --write | --check` for the file at PATH, whose text must be TEXT."""
    argv = sys.argv[1:] if argv is None else argv
    if argv == ["--write"]:
        path.write_text(text)
        print(f"wrote {path}")
        return 0
    if argv == ["--check"]:
        ok = path.is_file() and path.read_text() == text
        print(f"{path}: {'current' if ok else 'stale: run with --write'}")
        return 0 if ok else 1
    print(f"usage: python -m {module} --write | --check", file=sys.stderr)
    return 2
