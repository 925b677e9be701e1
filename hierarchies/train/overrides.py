"""Spec overrides: `--set KEY=VALUE` on `ontogeny train`, `--set KEY=V1,V2,...` on `ontogeny sweep`.

A KEY names one key of a spec (hierarchies/train/spec.py):

    standing.neat.add_node_prob   the module `standing`'s key (a module name first)
    neat.add_node_prob            the same key in every module
    defaults.population           the [defaults] table's key (modules that set their own keep it)
    passive_springs               a top-level key (passive_springs, model, description)

A module key that is a table (neat, cma, weights, scales, kp, topology) takes a sub-key; the
table the module has (its own, else the one [defaults] gives it) is copied with that one entry
changed, so `standing.scales.com=0.1` keeps the scales standing inherits. A VALUE is a TOML
value (0.01, true, "cma", [0.3, 0.0, 0.4]); a bare word is a string (optimizer=cma).

`apply` edits the spec's own text with tomlkit, so the run folder's spec.toml keeps the file's
comments and says on its first lines which overrides made it; the result goes through the
spec's one validation pass (spec.from_dict) after each override, so a refusal names the
override and the spec's key and expectation. `check_key` refuses an unknown key against the
spec's own tables before any value is tried (a sweep refuses it before anything starts).
"""

from __future__ import annotations

import copy
import json
import tomllib

from ontogeny.core import checks
from ontogeny.train import spec as specmod
from ontogeny.train.neat_thesis import THESIS_PARAMS
from ontogeny.core.runtime import OBJECTIVES

TOP_SETTABLE = ("passive_springs", "model", "description")  # name and the module list stay as written
MODULE_SETTABLE = [k for k in specmod.MODULE_KEYS if k != "name"]
# the sub-keys of a module key that is a table; kp's are the model's names (checked by the spec)
SUBKEYS = {"neat": tuple(THESIS_PARAMS), "cma": tuple(specmod.CMA_KEYS), "stepper": (*specmod.STEPPER_KEYS, "start"),
           "weights": tuple(OBJECTIVES),
           "scales": tuple(OBJECTIVES), "topology": ("connect", "outputs", "inputs"), "kp": None}


class OverrideError(ValueError):
    """A --set that cannot apply; one line naming the option, the key and what was expected."""


def split_assignment(text: str, option: str = "--set") -> tuple[str, str]:
    """'KEY=VALUE' -> (KEY, VALUE)."""
    key, eq, value = str(text).partition("=")
    key = key.strip()
    if not eq or not key:
        raise OverrideError(f"option {option} should be KEY=VALUE (e.g. standing.neat.add_node_prob=0.03), got {checks.show(text)}")
    return key, value.strip()


def split_values(text: str, key: str) -> list[str]:
    """'0.01,0.03,[1, 2]' -> ['0.01', '0.03', '[1, 2]']: commas inside brackets, braces and quotes stay."""
    parts, depth, quote, cur = [], 0, None, []
    for ch in text:
        if quote:
            quote = None if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append("".join(cur).strip())
            cur = []
            continue
        cur.append(ch)
    parts.append("".join(cur).strip())
    if any(p == "" for p in parts):
        raise OverrideError(f"option --set {key}: expected values separated by commas, got {checks.show(text)}")
    return parts


def parse_value(text: str):
    """A TOML value, or the text itself as a string where it is not one (a bare word)."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def _fail(key: str, what: str):
    raise OverrideError(f"option --set {key}: {what}")


def resolve(doc: dict, key: str, spec_path=None) -> tuple[str, list, str, str | None]:
    """Where KEY points in a parsed spec: (kind, module indices, module key, sub-key), kind one of
    'top', 'defaults', 'module'. Refuses an unknown module, key or sub-key, naming it."""
    parts = key.split(".")
    modules = doc.get("module") if isinstance(doc.get("module"), list) else []
    names = [m.get("name") for m in modules if isinstance(m, dict)]
    if len(parts) == 1 and parts[0] in TOP_SETTABLE:
        return "top", [], parts[0], None
    if parts[0] in names:
        kind, where, rest = "module", [names.index(parts[0])], parts[1:]
    elif parts[0] == "defaults":
        kind, where, rest = "defaults", [], parts[1:]
    elif parts[0] in MODULE_SETTABLE:
        kind, where, rest = "module", list(range(len(modules))), parts
    else:
        _fail(key, f"unknown key {parts[0]!r}; expected a module of the spec ({', '.join(map(str, names))}), "
                   f"'defaults', a module key ({', '.join(MODULE_SETTABLE)}) or a top-level key ({', '.join(TOP_SETTABLE)})")
    if not rest:
        _fail(key, f"names a {'module' if kind == 'module' else 'table'}, not a key; expected {parts[0]}.KEY")
    mkey = rest[0]
    allowed = specmod.DEFAULTABLE if kind == "defaults" else MODULE_SETTABLE
    if mkey not in allowed:
        _fail(key, f"unknown key {mkey!r}; expected one of {', '.join(sorted(allowed) if kind == 'defaults' else allowed)}")
    sub = None
    if len(rest) > 1:
        if mkey not in SUBKEYS or len(rest) > 2:
            whole = (f" (set the whole value: {mkey}={{ ... }})" if mkey in ("pushes", "randomize")
                     else " (it is not a table)")
            _fail(key, f"key {mkey!r} has no sub-key {'.'.join(rest[1:])!r}" +
                  (f"; expected {mkey}.KEY" if mkey in SUBKEYS else whole))
        sub = rest[1]
        known = SUBKEYS[mkey]
        if known is None:  # kp: a joint group, an anatomical joint or a DoF of the spec's model
            known = _kp_names(doc, spec_path)
        if known is not None and sub not in known:
            shown = ", ".join(known) if len(known) <= 40 else ", ".join(known[:40]) + ", ..."
            _fail(key, f"unknown key {sub!r} of {mkey}; expected one of {shown}")
    return kind, where, mkey, sub


def _kp_names(doc: dict, path):
    if path is None:
        return None
    facts = specmod.model_facts(specmod._model_path(doc, path), path)
    return tuple(dict.fromkeys((*facts.groups, *facts.joints, *facts.dof_names)))  # a group can be a joint (lumbar)


def _as_toml(value):
    import tomlkit

    if isinstance(value, dict):
        table = tomlkit.inline_table()
        table.update({k: _as_toml(v) for k, v in value.items()})
        return table
    return value


def _set(tdoc, kind: str, where: list, mkey: str, sub: str | None, value) -> None:
    """Set the resolved key in the tomlkit document (edits keep the file's comments and layout)."""
    import tomlkit

    if kind == "top":
        tdoc[mkey] = value
        return
    if kind == "defaults":
        if "defaults" not in tdoc:
            tdoc["defaults"] = tomlkit.table()
        tables = [tdoc["defaults"]]
    else:
        tables = [tdoc["module"][i] for i in where]
    defaults = tdoc.get("defaults", {})
    for table in tables:
        if sub is None:
            table[mkey] = _as_toml(value)
            continue
        own = table.get(mkey, defaults.get(mkey, {}) if kind == "module" else {})
        merged = copy.deepcopy(own.unwrap() if hasattr(own, "unwrap") else dict(own))
        merged[sub] = value
        table[mkey] = _as_toml(merged)


def check_key(spec_text: str, spec_path, key: str) -> None:
    """Refuse KEY if it names nothing in this spec (before any value is tried)."""
    resolve(tomllib.loads(spec_text), key, spec_path)


def apply(spec_text: str, spec_path, spec_name: str, assignments) -> str:
    """The spec's text with each (KEY, VALUE-text) applied in order, validated after each; the
    overrides listed in comment lines on top. A spec the whole list makes valid is valid in any
    order (duration_s=0.5 before the pushes' start_s that fits it); where the whole list leaves it
    invalid, OverrideError names the first assignment after which it was."""
    import tomlkit

    assignments = [(str(k), str(v)) for k, v in assignments]
    if not assignments:
        return spec_text
    keys = [k for k, _ in assignments]
    for i, k in enumerate(keys):  # the last would win silently: one key, one value (sweep lists its values)
        if k in keys[:i]:
            raise OverrideError(f"option --set {k}: given twice; give each key once")
    tdoc = tomlkit.parse(spec_text)
    # comments hold no control characters in TOML: each override as a JSON string's inside
    header = "".join(f"# --set {json.dumps(f'{k}={v}')[1:-1]}\n" for k, v in assignments)
    header = f"# {spec_name} with these overrides (ontogeny train/sweep --set):\n{header}"
    first, valid = None, True
    for k, v in assignments:
        kind, where, mkey, sub = resolve(tomllib.loads(tomlkit.dumps(tdoc)), k, spec_path)
        _set(tdoc, kind, where, mkey, sub, parse_value(v))
        text = header + tomlkit.dumps(tdoc)
        try:
            specmod.from_dict(tomllib.loads(text), spec_path, text)
            valid = True
        except specmod.SpecError as exc:
            valid = False
            first = first or OverrideError(f"option --set {checks.show(f'{k}={v}', 200)[1:-1]}: {exc}")
        except tomllib.TOMLDecodeError as exc:  # what tomlkit wrote, tomllib cannot read: refuse, never guess
            raise OverrideError(f"option --set {checks.show(f'{k}={v}', 200)[1:-1]}: the spec it makes is not "
                                f"valid TOML ({checks.show(str(exc), 120)})") from None
    if not valid:
        raise first
    return text


def load(name_or_path, assignments=()) -> specmod.HierarchySpec:
    """spec.load, then the overrides: the spec as `ontogeny train SPEC --set ...` trains it."""
    base = specmod.load(name_or_path)
    if not assignments:
        return base
    text = apply(base.text, base.path, base.name, assignments)
    return specmod.from_dict(tomllib.loads(text), base.path, text)
