"""A sweep folder's own files: sweep.json (the plan) and whether a run folder in it is finished.
Read by the sweep (ontogeny.experiments.sweep) to resume and by its report (sweep_report)."""

from __future__ import annotations

import json
import shlex
from pathlib import Path

from ontogeny.core import checks

FORMAT = "ontogeny-sweep"
VERSION = 1


class SweepError(ValueError):
    """A sweep that cannot start or continue; one line naming the option or file."""


def read_sweep(out: Path) -> dict:
    path = out / "sweep.json"
    doc = checks.read_json(path, SweepError, "not a sweep folder that --resume can continue")
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise SweepError(f"{path}: key 'format' should be {FORMAT!r}")
    if doc.get("version") != VERSION:
        checks.refuse(SweepError, path, "version", str(VERSION), doc.get("version"))
    for key in ("spec", "seeds", "set", "runs"):
        if key not in doc:
            raise SweepError(f"{path}: key {key!r} is missing")
    checks.printable(doc["spec"], SweepError, path, "spec", max_bytes=4096)
    checks.array(doc["seeds"], SweepError, path, "seeds", lo=1)
    checks.array(doc["set"], SweepError, path, "set")
    for k, s in enumerate(doc["set"]):
        checks.printable(s, SweepError, path, f"set[{k}]", max_bytes=65536)
    return doc


def finished(folder: Path) -> bool:
    """A run folder the trainer finished: controller.json and run.json's state done."""
    try:
        return (folder / "controller.json").is_file() and json.loads((folder / "run.json").read_text()).get("state") == "done"
    except (OSError, ValueError, AttributeError):
        return False


def describe(doc: dict) -> str:
    parts = [doc["spec"], "--seeds", *map(str, doc["seeds"])]
    for s in doc["set"]:
        parts += ["--set", s]
    return "ontogeny sweep " + shlex.join(parts)
