"""The package's layering: no import circles, and each part imports only the parts below it.

    cli                                   the `ontogeny` command
    experiments                           experiment, sweep, report, demo
    robustness | recovery | muscles       side by side, none imports another
    harness                               the C harness driver and the benchmarks
    generator                             controller.json -> C (CasADi)
    train                                 specs, tasks, NEAT and CMA-ES, the trainer
    core                                  paths, checks, the contract, model, network, runtime,
                                          controller.json, the reflex and muscle definitions

An import inside a function counts: it only hides a circle. The graph is read from the sources
with `ast`, not from an import linter: import-linter's graph (grimp) walks one folder per
package, and `ontogeny` is spread over two (hierarchies/ and generator/, pyproject.toml's
package-dir), so it cannot see ontogeny.generator at all.
"""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
LAYERS = [["core"], ["train"], ["generator"], ["harness"], ["robustness", "recovery", "muscles"], ["experiments"], ["cli"]]
RANK = {part: i for i, layer in enumerate(LAYERS) for part in layer}


def modules() -> dict[str, Path]:
    """Every module of the package, by dotted name, from pyproject.toml's package-dir."""
    cfg = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    found = {}
    for package in cfg["packages"]:
        folder = next((REPO / d / Path(*package.split(".")[len(p.split(".")):])
                       for p, d in sorted(cfg["package-dir"].items(), key=lambda kv: -len(kv[0]))
                       if package == p or package.startswith(p + ".")), None)
        for f in sorted(folder.glob("*.py")):
            found[package if f.stem == "__init__" else f"{package}.{f.stem}"] = f
    return found


def imports(name: str, file: Path, known: dict) -> set[str]:
    """The package's modules that `name` imports anywhere in its file (functions included)."""
    package = name if file.stem == "__init__" else name.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(file.read_text(), str(file))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(parent + ([base] if base else []))
            targets = [f"{base}.{a.name}" for a in node.names] + [base]
        else:
            continue
        for t in targets:
            while t and t not in known:  # ontogeny.core.checks.refuse -> ontogeny.core.checks
                t = t.rpartition(".")[0]
            if t and t != name:
                out.add(t)
    return out


def graph() -> dict[str, set[str]]:
    known = modules()
    return {n: imports(n, f, known) - {"ontogeny"} for n, f in known.items()}


def part(name: str) -> str:
    parts = name.split(".")
    return parts[1] if len(parts) > 1 else "ontogeny"


def circles(g: dict) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(g[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(g):
        if v not in index:
            visit(v)
    return out


def test_the_graph_sees_the_whole_package():
    g = graph()
    assert "ontogeny.generator.codegen" in g and "ontogeny.core.controller" in g
    assert "ontogeny.core.controller" in g["ontogeny.generator.codegen"]  # from ontogeny.core import controller
    # an import inside a function counts: codegen reads the motor layer that way
    assert "ontogeny.train.controller_task" in g["ontogeny.generator.codegen"]


def test_no_import_circles():
    found = circles(graph())
    assert not found, "import circles: " + "; ".join(" -> ".join(c) for c in found)


def test_every_module_sits_in_a_layer():
    unplaced = [n for n in graph() if n != "ontogeny" and part(n) not in RANK]
    assert not unplaced, f"modules outside the layers {LAYERS}: {unplaced}"


def test_side_by_side_parts_import_none_of_each_other():
    peers = {p for layer in LAYERS if len(layer) > 1 for p in layer}
    wrong = [f"{n} -> {t}" for n, ts in graph().items() for t in sorted(ts)
             if part(n) in peers and part(t) in peers and part(n) != part(t)]
    assert not wrong, "robustness, recovery and muscles import each other:\n  " + "\n  ".join(wrong)


def test_the_layering_is_written_where_the_package_starts():
    import ontogeny

    for layer in LAYERS:
        for p in layer:
            assert f"\n    {p} " in ontogeny.__doc__, f"hierarchies/__init__.py does not describe {p}"


def test_each_part_imports_only_parts_below_it():
    wrong = []
    for name, targets in graph().items():
        if name == "ontogeny":
            assert not targets, "ontogeny/__init__.py imports nothing of its own"
            continue
        for t in sorted(targets):
            a, b = part(name), part(t)
            if a != b and RANK[b] >= RANK[a]:
                wrong.append(f"{name} -> {t}")
    assert not wrong, "imports against the layering (a part imports only the layers below it):\n  " + "\n  ".join(wrong)


def test_the_circle_finder_finds_a_circle():
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert circles({"a": {"b"}, "b": set()}) == []
