"""Model variants for `ontogeny robustness`: MJCF copies written into OUT/models/ and passed
with --model.

mass-K scales every body's mass and inertia by K (the geoms' mass or density, explicit
inertials), friction-MU sets the sliding friction of every geom to MU (MuJoCo takes the larger of
a pair, so every contact gets MU; the shipped model has 0.8 for the feet on a 0.5 floor). Only
numbers change: bodies, joints and the keyframe stay as they are, so the controller still fits.
"nominal" is the controller's own model (no --model); the same writer's unchanged copy is checked
against it through the harness (nominal_check in the JSON, robustness_measure.py).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from ontogeny.robustness.settings import RobustnessError, parse_variant


def _floats(text: str) -> list:
    return [float(x) for x in text.split()]


def _text(values) -> str:
    return " ".join(repr(float(v)) for v in values)


def variant_xml(model_file: Path, kind: str, value: float | None) -> str:
    """The MJCF of model_file with every body's mass scaled (kind 'mass') or every geom's sliding
    friction set (kind 'friction'); 'nominal' changes no number. The text is edited as XML
    (not through MjSpec, whose to_xml rounds numbers to 6 digits), so everything else stays bit
    for bit; file references are made absolute, so the copy loads from anywhere."""
    import mujoco

    model_file = Path(model_file).resolve()
    tree = ET.parse(model_file)
    root = tree.getroot()
    for el in root.iter():
        f = el.get("file")
        if f is not None and not Path(f).is_absolute():
            el.set("file", str((model_file.parent / f).resolve()))
    compiler = root.find("compiler")
    for attr in ("meshdir", "texturedir", "assetdir"):
        if compiler is not None and compiler.get(attr) and not Path(compiler.get(attr)).is_absolute():
            compiler.set(attr, str((model_file.parent / compiler.get(attr)).resolve()))
    m = mujoco.MjModel.from_xml_path(str(model_file))
    world = root.find("worldbody")
    if kind == "mass":
        for body in world.iter("body"):
            for geom in body.findall("geom"):  # a geom's mass, else its density (default 1000)
                if geom.get("mass") is not None:
                    geom.set("mass", repr(float(geom.get("mass")) * value))
                else:
                    geom.set("density", repr(float(geom.get("density", _default_density(root, geom))) * value))
            inertial = body.find("inertial")
            if inertial is not None:
                inertial.set("mass", repr(float(inertial.get("mass")) * value))
                for attr in ("diaginertia", "fullinertia"):
                    if inertial.get(attr):
                        inertial.set(attr, _text(v * value for v in _floats(inertial.get(attr))))
    elif kind == "friction":
        for i, geom in enumerate(world.iter("geom")):  # in the compiled model's geom order
            geom.set("friction", _text([value, *m.geom_friction[i][1:]]))  # torsional, rolling kept
    text = ET.tostring(root, encoding="unicode")
    _check_variant(m, text, kind, value, model_file)
    return text


def _default_density(root, geom) -> str:
    """The density a geom inherits from its default class (or MuJoCo's 1000)."""
    classes = {}
    for d in root.iter("default"):
        g = d.find("geom")
        classes[d.get("class", "main")] = g.get("density") if g is not None else None
    for name in (geom.get("class"), "main"):
        if name and classes.get(name):
            return classes[name]
    return "1000"


def _check_variant(m0, text: str, kind: str, value, model_file: Path) -> None:
    """The copy compiles, keeps every joint and body, and changed exactly what it says."""
    import mujoco
    import numpy as np

    try:
        m1 = mujoco.MjModel.from_xml_string(text)
    except ValueError as exc:
        raise RobustnessError(f"{model_file}: the {kind} variant does not compile: {exc}") from None
    same = [(a, getattr(m0, a), getattr(m1, a)) for a in ("nq", "nv", "nu", "nbody", "njnt", "ngeom", "nkey")]
    if any(a != b for _, a, b in same):
        raise RobustnessError(f"{model_file}: the {kind} variant changed the model's structure")
    unchanged = ["jnt_type", "jnt_range", "body_pos", "body_quat", "geom_size", "key_qpos", "dof_armature"]
    if kind != "mass":
        unchanged += ["body_mass", "body_inertia"]
    if kind != "friction":
        unchanged += ["geom_friction"]
    for a in unchanged:
        if not np.array_equal(getattr(m0, a), getattr(m1, a)):
            raise RobustnessError(f"{model_file}: the {kind} variant changed {a}")
    if kind == "mass" and not np.allclose(m1.body_mass, m0.body_mass * value, rtol=1e-9, atol=0):
        raise RobustnessError(f"{model_file}: the mass variant did not scale every body's mass by {value}")
    if kind == "friction" and not (np.all(m1.geom_friction[:, 0] == value)
                                   and np.array_equal(m1.geom_friction[:, 1:], m0.geom_friction[:, 1:])):
        raise RobustnessError(f"{model_file}: the friction variant did not set every geom's friction to {value}")


def write_models(model_file: Path, variants, folder: Path) -> dict:
    """OUT/models/<variant>.xml for every variant but nominal (and nominal.xml for the check)."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = {}
    for name in {"nominal", *variants}:
        kind, value = parse_variant(name)
        path = folder / f"{name}.xml"
        path.write_text(variant_xml(model_file, kind, value))
        paths[name] = path
    return paths
