"""Fuzz `ontogeny codegen` with mutations of a shipped controller.json (Hypothesis, derandomized).

Each example takes hierarchies/trained/standing/controller.json (one in four: reaching's, three
modules in a chain) and applies one to three
mutations: a value replaced by an odd one (null, a bool, a string, NaN, +-infinity, 1e39,
2^32, 10^30, a long or non-ASCII string, [] or {}), a number nudged within or past its range,
a key deleted, a list truncated or extended, a name renamed or duplicated (with the model
forgotten, so that joint names are free), every link removed. Most of the time the
document is then re-hashed so that the checks behind the hash are reached. Then, for each:

    refused: exit status 2, one line naming the file and the key path, nothing written; or
    accepted: the generated C compiles with C99 -pedantic -Wtrigraphs and as C++17, both with
        -Werror (the MuJoCo examples too), and gen_equiv (tests/c) finds the double build
        bit-identical to runtime_c's interpreter, and the float build within its
        guarantees, on a few random and adversarial inputs under every module mask.

An internal error (exit 1) or any other outcome fails, and Hypothesis shrinks it to the
smallest mutation list. The run is deterministic (derandomize, no example database).
"""

from __future__ import annotations

import collections
import copy
import hashlib
import io
import json
import math
import os
import re
import tempfile
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ontogeny import cli
from ontogeny.core import controller
from test_generator import C99, CC, CXX, CXX17, MUJOCO_CFLAGS, build_equiv, sh, sh_all

REPO = Path(__file__).resolve().parents[1]
SHIPPED = REPO / "hierarchies" / "trained" / "standing" / "controller.json"
SHIPPED_3 = REPO / "hierarchies" / "trained" / "reaching" / "controller.json"  # three modules, a chain
EXAMPLES = int(os.environ.get("FUZZ_EXAMPLES", 300))  # FUZZ_EXAMPLES=2000 for a longer run
BASE = json.loads(SHIPPED.read_text())
BASE_3 = json.loads(SHIPPED_3.read_text())
STRICT = [*C99, "-Wtrigraphs"]


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def _group(path) -> tuple:
    return tuple("*" if isinstance(p, int) else p for p in path[:2])


# Every path into the document, grouped so that each kind of key is as likely as any other
# (the 168 link weights are one group, as is 'tau_max').
GROUPS: dict = {}
for _p in list(_paths(BASE))[1:]:
    GROUPS.setdefault(_group(_p), []).append(_p)
GROUP_KEYS = sorted(GROUPS, key=repr)

ODD = st.one_of(
    st.none(), st.booleans(), st.just([]), st.just({}), st.just({"a": 1}), st.lists(st.integers(-3, 40), max_size=3),
    st.sampled_from([0, -1, 1, 2, 7, 31, 32, 2**31 - 1, 2**31, 2**32, 4294967296, -2**31 - 1, 10**30, 10**400]),
    st.integers(-2**33, 2**33),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([math.nan, math.inf, -math.inf, 1e39, -1e308, 1e308, 5e-324, -0.0, 1e30, 0.5, 1e6, 100.0]),
    st.text(max_size=12),
    st.sampled_from(["0.5", "true", "", "??/", "a*/b", "x" * 300, "\u00e9" * 200, "a\nb", "\ud800", "1e400",
                     "casadi_x", "m/s", "posing", "standing"]),
)
NAME_CHARS = st.sampled_from(["q", "Q", "_", "2", " ", "-", "?", "*/", "??/", "\u00e9", "x", "/*", "\\", "\""])
NAMES = st.one_of(st.sampled_from(["q_2", "q", "Q", "q 2", "x", "x_2", "X", "bias", "all", "9lives", "MASK_ALL",
                                   "posing", "x" * 255, "_", "casadi_f0", "int", "\u00e9t\u00e9"]),
                  st.lists(NAME_CHARS, min_size=1, max_size=12).map("".join),
                  st.integers(1, 127).map(lambda n: "\u00e9" * n + "q"))  # up to 255 bytes


def _get(doc, path):
    for p in path:
        doc = doc[p]
    return doc


def _exists(doc, path) -> bool:
    try:
        _get(doc, path)
        return True
    except (KeyError, IndexError, TypeError):
        return False


def _nudge(data, value):
    """A value of the same kind, near or past its range."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return value + data.draw(st.sampled_from([-1, 1, -value - 1, 2**31 - value, 10]))
    if isinstance(value, float):
        factor = data.draw(st.sampled_from([0.0, -1.0, 0.5, 1.0000001, 2.0, 1e3, 1e300]))
        return value * factor + data.draw(st.sampled_from([0.0, 1e-9, 1.0]))
    if isinstance(value, str):
        return value + data.draw(st.sampled_from(["_", "x", " ", "??/", "*/", "\u00e9"]))
    return value


def mutate(data, doc) -> list[str]:
    """Apply one mutation to doc in place; return what was done (for the failure report)."""
    kind = data.draw(st.sampled_from(["replace", "nudge", "nudge", "delete", "truncate", "extend",
                                      "rename", "duplicate", "forget_model", "no_links"]))
    if kind == "forget_model":
        doc.get("model", {}).update(sha256="0" * 64) if isinstance(doc.get("model"), dict) else None
        return [kind]
    if kind == "no_links":
        net = doc.get("network")
        if isinstance(net, dict) and isinstance(net.get("first_link"), list):
            net["first_link"] = [0] * len(net["first_link"])
            net["link_src"], net["link_w"], net["link_module"] = [], [], []
        return [kind]
    if kind in ("rename", "duplicate"):
        table = data.draw(st.sampled_from(["outputs", "modules"]))
        items = doc.get(table)
        if not isinstance(items, list) or not items or not all(isinstance(x, dict) for x in items):
            return [kind, table, "skipped"]
        k = data.draw(st.integers(0, len(items) - 1))
        name = (items[data.draw(st.integers(0, len(items) - 1))].get("name") if kind == "duplicate"
                else data.draw(NAMES))
        if table == "modules" and kind == "rename":  # a rename: what depended on it follows
            for m in items:
                if isinstance(m.get("depends_on"), list):
                    m["depends_on"] = [name if d == items[k].get("name") else d for d in m["depends_on"]]
        items[k]["name"] = name
        if table == "outputs" and isinstance(doc.get("model"), dict):
            doc["model"]["sha256"] = "0" * 64  # joint names are free when the model is not at hand
        return [kind, f"{table}[{k}].name={name!r}"]
    path = data.draw(st.sampled_from(GROUPS[data.draw(st.sampled_from(GROUP_KEYS))]))
    if not _exists(doc, path):
        return [kind, repr(path), "gone"]
    parent, key = (_get(doc, path[:-1]), path[-1])
    value = parent[key]
    if kind == "replace":
        parent[key] = data.draw(ODD)
    elif kind == "nudge":
        parent[key] = _nudge(data, value)
    elif kind == "delete":
        del parent[key]
    elif kind == "truncate" and isinstance(value, list):
        parent[key] = value[: data.draw(st.integers(0, max(0, len(value) - 1)))]
    elif kind == "extend" and isinstance(value, list):
        parent[key] = value + copy.deepcopy(value[-1:] or [0]) * data.draw(st.integers(1, 3))
    elif kind in ("truncate", "extend") and isinstance(value, dict):
        value["extra"] = data.draw(ODD)
    return [kind, repr(path), repr(parent[key])[:80] if isinstance(parent, dict) and key in parent
            or isinstance(parent, list) and key < len(parent) else "deleted"]


def rehash(doc) -> None:
    """Give doc the hash of its contents, where it is otherwise valid (the hash check is last)."""
    try:
        c = controller.from_json(copy.deepcopy(doc), Path("x"), verify_hash=False)
    except controller.ControllerError:
        return
    doc["hash"] = c.hash


REFUSAL = re.compile(r"key '[^']*'|not valid JSON|not a JSON object|nested more than")


class Counts:
    def __init__(self):
        self.refused = self.accepted = 0
        self.kinds = collections.Counter()
        self.seen = set()


def check_accepted(work: Path, out: Path, prefix: str, real: str, path: Path, what, seen: set) -> None:
    """The CLI's files compile strictly, and the controller's double and float builds agree
    with the interpreter (gen_equiv); skipped where the same files were checked already (a
    mutation of a key the C does not depend on)."""
    digest = hashlib.sha256(b"".join(f.name.encode() + b"\0" + f.read_bytes() for f in sorted(out.iterdir()))).hexdigest()
    if digest in seen:
        return
    seen.add(digest)
    c = controller.load(path)
    cases = work / "equiv"
    cases.mkdir()
    exe = build_equiv(cases, {"fuzz": c}, ["-O0", *STRICT])  # c0d.c, c0f.c, gen_equiv.c, ont_net.c
    sh_all([[CXX, *CXX17, "-x", "c++", "-fsyntax-only", cases / "c0d.c", cases / "c0f.c"],
            [CXX, *CXX17, "-pedantic", *MUJOCO_CFLAGS, "-fsyntax-only", out / "example_mujoco_many.cpp"],
            [CC, *STRICT, *MUJOCO_CFLAGS, "-fsyntax-only", out / f"{prefix}.c", out / "example_mujoco.c"]])
    result = sh([exe, 12, 12])
    assert "failures 0" in result, (what, result)


def test_mutated_controllers_are_refused_in_one_line_or_compile_and_agree(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))  # a crash report, if any, lands here
    counts = Counts()

    @settings(max_examples=EXAMPLES, derandomize=True, database=None, deadline=None,
              suppress_health_check=list(HealthCheck))
    @given(st.data())
    def one(data):
        doc = copy.deepcopy(BASE if data.draw(st.integers(0, 3)) else BASE_3)  # paths: BASE_3 has them all
        what = []
        for _ in range(data.draw(st.integers(1, 3))):
            what.append(mutate(data, doc))
        if data.draw(st.integers(0, 3)):  # three in four: re-hashed
            rehash(doc)
            what.append(["rehash"])
        real = data.draw(st.sampled_from(["double", "float"]))
        prefix = data.draw(st.sampled_from(["ctl", "hero", "x_2"]))
        work = Path(tempfile.mkdtemp(dir=tmp_path))
        path = work / "controller.json"
        path.write_text(json.dumps(doc))
        out = work / "gen"
        err, stdout = io.StringIO(), io.StringIO()
        with redirect_stderr(err), redirect_stdout(stdout):
            rc = cli.main(["codegen", str(path), "--out", str(out), "--prefix", prefix, "--real", real])
        err = err.getvalue()
        for w in what:
            counts.kinds[f"{w[0]} {'refused' if rc == 2 else 'accepted'}"] += 1
        if rc == 2:
            counts.refused += 1
            if os.environ.get("FUZZ_VERBOSE"):
                print("REFUSED", what, err.split(": ", 2)[-1][:150])
            assert err.count("\n") == 1 and str(path) in err and REFUSAL.search(err), (what, err)
            assert not out.exists(), what
        else:
            assert rc == 0, (what, err)
            counts.accepted += 1
            check_accepted(work, out, prefix, real, path, what, counts.seen)

    one()
    print(f"fuzz: {EXAMPLES} examples, {counts.refused} refused, {counts.accepted} accepted, "
          f"{len(counts.seen)} distinct outputs compiled and run; "
          + ", ".join(f"{k} {n}" for k, n in sorted(counts.kinds.items())))
    assert counts.refused + counts.accepted >= EXAMPLES * 0.9
    assert counts.accepted >= EXAMPLES // 10 and counts.refused >= EXAMPLES // 3, (counts.accepted, counts.refused)
