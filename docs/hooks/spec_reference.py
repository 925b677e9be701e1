"""MkDocs hook: the spec reference page, made at build time from the spec validator's own tables.

docs/spec-reference.md holds the prose and the marker lines below; this hook replaces each
marker with a table read from the code that validates a spec (MODULE_KEYS, NUMBERS, INTEGERS,
TOP_KEYS, CMA_KEYS, the NEAT parameters with their ranges, the pushes and randomize keys), so
the page says what the validator checks and cannot drift from it. A marker missing from the
page, or a key the page's hand-written top-level descriptions do not cover, fails the build.
"""

from __future__ import annotations

import math

from mkdocs.exceptions import PluginError

PAGE = "spec-reference.md"
MARKERS = ("<!-- spec:top-keys -->", "<!-- spec:module-keys -->", "<!-- spec:neat -->", "<!-- spec:cma -->",
           "<!-- spec:stepper -->",
           "<!-- spec:pushes -->", "<!-- spec:limits -->")

# The top-level keys have no description table in the code (spec.from_dict checks each by hand);
# these lines say what each is, and the build fails when spec.TOP_KEYS gains or loses a key.
TOP_DESCRIPTIONS = {
    "name": ("string", "required", "the hierarchy's name: a letter or digit, then up to 63 letters, digits, `_`, `.` or `-`"),
    "description": ("string", '`""`', "free text, at most {DESCRIPTION_MAX_BYTES} bytes"),
    "model": ("string", "`humanoid27.xml`", "the MJCF: a file beside the spec, or one of the shipped models (`hierarchies/models/`)"),
    "motor_layer": ("string", "none", "an evolved lower motor layer JSON (`ontogeny.core.motor_layer`), beside the spec or under `hierarchies/trained/`"),
    "passive_springs": ("boolean", "`false`", "the 30 Nm/rad joint spring-dampers of the thesis's §5.2.1, applied at load time"),
    "defaults": ("table", "`{}`", "module keys every module inherits (any module key but `name` and `builds_on`); checked on their own too"),
    "module": ("array of tables", "required", "one `[[module]]` table per module, 1 to {MAX_MODULES} (the bits of the module mask)"),
}


def _type_name(t) -> str:
    names = {str: "string", int: "integer", float: "number", bool: "boolean", dict: "table", list: "array"}
    if isinstance(t, tuple):
        return "number" if set(t) == {int, float} else " or ".join(names.get(x, x.__name__) for x in t)
    return names.get(t, t.__name__)


def _value(v) -> str:
    if v is None:
        return "required"
    if isinstance(v, bool):
        return f"`{str(v).lower()}`"
    if isinstance(v, float):
        if math.isclose(v, 200.0 * math.pi):
            return f"`{v:.6g}` (200π)"
        return f"`{v!r}`"
    if isinstance(v, str):
        return f'`"{v}"`'
    if isinstance(v, dict):
        return "`{" + ", ".join(f"{k} = {_value(x).strip('`')}" for k, x in v.items()) + "}`"
    if isinstance(v, list):
        return "`[" + ", ".join(_value(x).strip("`") for x in v) + "]`"
    return f"`{v}`"


def _range(lo, hi, lo_open=False) -> str:
    show = lambda x: str(x) if isinstance(x, int) else f"{x:g}"
    return f"{'(' if lo_open else '['}{show(lo)}, {show(hi)}]"


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _tables() -> dict:
    from ontogeny.train import neat_thesis, perturb, spec  # the validator; its tables are the reference

    out = {}

    if set(TOP_DESCRIPTIONS) != set(spec.TOP_KEYS):
        raise PluginError(f"docs/hooks/spec_reference.py: TOP_DESCRIPTIONS has {sorted(TOP_DESCRIPTIONS)}, "
                          f"spec.TOP_KEYS is {sorted(spec.TOP_KEYS)}: describe the new key")
    rows = ["| key | type | default | what |", "| --- | --- | --- | --- |"]
    for key in sorted(spec.TOP_KEYS, key=list(TOP_DESCRIPTIONS).index):
        t, d, what = TOP_DESCRIPTIONS[key]
        what = what.format(DESCRIPTION_MAX_BYTES=spec.DESCRIPTION_MAX_BYTES, MAX_MODULES=spec.MAX_MODULES)
        rows.append(f"| `{key}` | {t} | {d} | {_cell(what)} |")
    out["<!-- spec:top-keys -->"] = "\n".join(rows)

    extra_ranges = {
        "weights": f"each weight in [0, {spec.WEIGHT_MAX:g}]",
        "scales": f"each unit in [{spec.SCALE_RANGE[0]:g}, {spec.SCALE_RANGE[1]:g}]",
        "kp": f"each gain in [0, {spec.KP_MAX:g}] Nm/rad",
        "reach_offset": f"each component in [−{spec.REACH_OFFSET_MAX:g}, {spec.REACH_OFFSET_MAX:g}] m",
        "optimizer": "one of " + ", ".join(f"`{o}`" for o in spec.OPTIMIZERS),
        "start": "one of " + ", ".join(f"`{s}`" for s in spec.STARTS),
        "name": f"`{spec.MODULE_NAME}`, not " + ", ".join(f"`{n}`" for n in sorted(spec.RESERVED_MODULE_NAMES)),
        "neat": "see [NEAT parameters](#neat-parameters)",
        "cma": "see [CMA-ES options](#cma-es-options)",
        "stepper": "see [Stepper modules](#stepper-modules)",
        "pushes": "see [Pushes and randomize](#pushes-and-randomize)",
        "randomize": "see [Pushes and randomize](#pushes-and-randomize)",
    }
    rows = ["| key | type | default | range | in `[defaults]` | what |", "| --- | --- | --- | --- | :---: | --- |"]
    for key, (t, default, what) in spec.MODULE_KEYS.items():
        if key in spec.NUMBERS:
            rng = _range(*spec.NUMBERS[key])
        elif key in spec.INTEGERS:
            rng = _range(*spec.INTEGERS[key]) + " (integer)"
        else:
            rng = extra_ranges.get(key, "")
        inherit = "yes" if key in spec.DEFAULTABLE else "no"
        rows.append(f"| `{key}` | {_type_name(t)} | {_cell(_value(default))} | {_cell(rng)} | {inherit} | {_cell(what)} |")
    out["<!-- spec:module-keys -->"] = "\n".join(rows)

    rows = ["| key | type | default (experimental column) | baseline (`baseline = true`) | range |",
            "| --- | --- | --- | --- | --- |"]
    for key, default in neat_thesis.THESIS_PARAMS.items():
        rng = neat_thesis.PARAM_RANGES[key]
        base = neat_thesis.BASELINE_OVERRIDES.get(key)
        rows.append(f"| `{key}` | {_type_name(type(default))} | {_value(default)} | "
                    f"{_value(base) if base is not None else ''} | {'' if rng is None else _range(*rng)} |")
    out["<!-- spec:neat -->"] = "\n".join(rows)

    rows = ["| key | expected |", "| --- | --- |"]
    rows += [f"| `{k}` | {_cell(v)} |" for k, v in spec.CMA_KEYS.items()]
    out["<!-- spec:cma -->"] = "\n".join(rows)

    rows = ["| key | default | range |", "| --- | --- | --- |"]
    rows += [f"| `{k}` | {_value(d)} | {_range(lo, hi, isinstance(d, float))}{' (integer)' if isinstance(d, int) else ''} |"
             for k, (lo, hi, d) in spec.STEPPER_KEYS.items()]
    rows.append(f"| `start` | none | a walker module's only: {_cell(spec.WALKER_START)} |")
    out["<!-- spec:stepper -->"] = ("Its keys (any other module key is refused on it): "
                                    + ", ".join(f"`{k}`" for k in spec.STEPPER_MODULE_KEYS) + ".\n\n"
                                    + "The `stepper` table:\n\n" + "\n".join(rows))

    rows = ["| table | key | expected |", "| --- | --- | --- |"]
    rows += [f"| `pushes` | `{k}` | {_cell(v)} |" for k, v in perturb.PUSH_KEYS.items()]
    rows += [f"| `randomize` | `{k}` | {_cell(v)} |" for k, v in perturb.RANDOMIZE_KEYS.items()]
    out["<!-- spec:pushes -->"] = "\n".join(rows)

    limits = [
        ("modules per spec", f"at most {spec.MAX_MODULES} (`MAX_MODULES`)"),
        ("module name", f"`{spec.MODULE_NAME}` (`MODULE_NAME`), unique also upper-cased (the generator's C macros)"),
        ("spec name", f"`{spec.SPEC_NAME}` (`SPEC_NAME`)"),
        ("description", f"at most {spec.DESCRIPTION_MAX_BYTES} bytes (`DESCRIPTION_MAX_BYTES`)"),
        ("error weights", f"[0, {spec.WEIGHT_MAX:g}] (`WEIGHT_MAX`)"),
        ("error units (`scales`)", f"[{spec.SCALE_RANGE[0]:g}, {spec.SCALE_RANGE[1]:g}] (`SCALE_RANGE`)"),
        ("gains (`kp`)", f"[0, {spec.KP_MAX:g}] Nm/rad (`KP_MAX`)"),
        ("reach offset components", f"±{spec.REACH_OFFSET_MAX:g} m (`REACH_OFFSET_MAX`)"),
        ("episodes per evaluation", f"1 to {perturb.EPISODES_MAX} (`perturb.EPISODES_MAX`)"),
        ("push force", f"0 to {perturb.FORCE_MAX_N:g} N (`perturb.FORCE_MAX_N`)"),
        ("push times", f"0 to {perturb.TIME_MAX_S:g} s (`perturb.TIME_MAX_S`)"),
        ("default push directions", ", ".join(f"{d:g}°" for d in perturb.DEFAULT_DIRECTIONS)),
    ]
    rows = ["| what | limit |", "| --- | --- |"] + [f"| {a} | {_cell(b)} |" for a, b in limits]
    out["<!-- spec:limits -->"] = "\n".join(rows)
    return out


def on_page_markdown(markdown, page, config, files):
    if page.file.src_uri != PAGE:
        return markdown
    tables = _tables()
    for marker in MARKERS:
        if marker not in markdown:
            raise PluginError(f"docs/{PAGE}: the marker {marker} is missing (docs/hooks/spec_reference.py fills it)")
        markdown = markdown.replace(marker, tables[marker])
    return markdown
