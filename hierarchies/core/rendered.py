"""Files rendered from one definition and checked in (runtime_c/ont_sense.c, ont_muscle.c, the
muscle humanoid's MJCF): the command line each renderer shares, `--write` to rewrite the file,
`--check` to say whether it is current (its tests check the same)."""

from __future__ import annotations

import sys
from pathlib import Path


def write_or_check(path: Path, text: str, module: str, argv=None) -> int:
    """`python -m MODULE --write | --check` for the file at PATH, whose text must be TEXT."""
    return write_or_check_all({path: text}, module, argv)


def write_or_check_all(files: dict, module: str, argv=None) -> int:
    """`python -m MODULE --write | --check` for every {path: text}: one usage line for other
    arguments (exit 2); --write replaces each file whole (a temporary renamed over it)."""
    argv = sys.argv[1:] if argv is None else argv
    if argv not in (["--write"], ["--check"]):
        print(f"usage: python -m {module} --write | --check", file=sys.stderr)
        return 2
    rc = 0
    for path, text in files.items():
        path = Path(path)
        if argv == ["--write"]:
            tmp = path.with_name(path.name + ".tmp")
            tmp.write_text(text)
            tmp.replace(path)
            print(f"wrote {path}")
        else:
            ok = path.is_file() and path.read_text() == text
            print(f"{path}: {'current' if ok else 'stale: run with --write'}")
            rc = max(rc, 0 if ok else 1)
    return rc
