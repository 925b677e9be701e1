"""sim_harness/'s C in layers (harness.h's map): the includes between its files form no circle.

A file belongs to the unit of its name (harness_pacing.c and harness_pacing.h are one unit;
viewer.c's header is harness_view.h, the Bullet backend's files are one unit with harness_bullet.h,
harness_config.h's source is generated); a unit that includes another's header depends on it.
The dependencies go one way (issue 28: harness.c, harness_pacing.c and harness_sim.c, with
viewer.c, included each other in a circle), and nothing includes harness.h, the map and main's
header, but harness.c.
"""

from __future__ import annotations

import re
from pathlib import Path

HARNESS = Path(__file__).resolve().parents[1] / "sim_harness"
OWN_HEADER = {"viewer": "harness_view"}  # a source whose header has another name


def unit(name: str) -> str:
    stem = Path(name).stem
    if stem.startswith("harness_bullet"):
        return "harness_bullet"
    return {v: k for k, v in OWN_HEADER.items()}.get(stem, stem)


def units() -> dict:
    """unit -> the units whose headers its files include (local headers only)."""
    files = sorted([*HARNESS.glob("*.c"), *HARNESS.glob("*.h"), *HARNESS.glob("*.cpp")])
    local = {f.name for f in files}
    deps = {}
    for f in files:
        u = unit(f.name)
        deps.setdefault(u, set())
        for inc in re.findall(r'^\s*#\s*include\s+"([^"]+)"', f.read_text(), re.M):
            if inc in local and unit(inc) != u:
                deps[u].add(unit(inc))
    return deps


def circle(deps: dict):
    """One circle of deps (a list of units), or None."""
    state, path = {}, []

    def visit(u):
        state[u] = 1
        path.append(u)
        for v in sorted(deps.get(u, ())):
            if state.get(v) == 1:
                return path[path.index(v):] + [v]
            if v not in state:
                found = visit(v)
                if found:
                    return found
        state[u] = 2
        path.pop()
        return None

    for u in sorted(deps):
        if u not in state:
            found = visit(u)
            if found:
                return found
    return None


def test_sim_harness_includes_form_no_circle():
    deps = units()
    assert {"harness", "harness_sim", "harness_pacing", "viewer", "harness_stats"} <= set(deps)
    assert circle(deps) is None, " -> ".join(circle(deps))
    # the simulation is below the loop, the viewer and main; the samples below all three
    for caller in ("harness", "harness_pacing", "viewer", "harness_bench"):
        assert "harness_sim" in deps[caller] or any("harness_sim" in deps[d] for d in deps[caller]), caller
    for low in ("harness_sim", "harness_stats", "harness_notes", "harness_config", "harness_malloc"):
        assert not deps[low] & {"harness", "harness_pacing", "viewer", "harness_report", "harness_bench"}, low


def test_only_main_includes_the_map():
    for f in [*HARNESS.glob("*.c"), *HARNESS.glob("*.h"), *HARNESS.glob("*.cpp")]:
        if f.name != "harness.c":
            assert '#include "harness.h"' not in f.read_text(), f.name


def test_the_check_finds_a_circle():
    assert circle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert circle({"a": {"b"}, "b": set()}) is None
