"""`ontogeny robustness RUN...`: the largest push a controller survives, per direction, in the C harness.

    ontogeny robustness RUN... [--out DIR] [--json FILE] [--threads N] [--directions LIST]
                       [--durations LIST] [--variants LIST] [--body NAME] [--push-at S]
                       [--window S] [--tolerance N] [--max-force N] [--quiet]

The measurement (issue 15): a push of force F for D seconds on the thorax, horizontal, in the
world frame, at t = --push-at (2 s), and the run goes on for --window (6 s) after it; the
character survived when the harness's own fall rules did not fire in the whole run ("fell" in
its --json report: the standing module's com_low, foot_high and feet_apart, the same rules
`ontogeny harness` reports). For every (model variant, push duration, direction) a bisection on
F: first F = --max-force (a push that never fells the character is reported as ">= F"), then
halving [largest survived, smallest fallen] from [0, max] until it is --tolerance wide, then
1/4, 1/2 and 3/4 of the result (MONOTONE_PROBES: does a smaller push fall?). Reported: the
largest survived force and its impulse F * D, the smallest force that fell, how long after the
push began that push's fall came, and any smaller force that fell. Every step is in the JSON.
Output: OUT/robustness.md (tables), robustness.json, robustness.png (polar plot), models/.

Directions are the eight compass points of the character's stance, angles from +x (forward,
where the toes point) towards +y (its left): forward 0, forward-left 45, left 90, ... right 270.

Model variants are MJCF copies written into OUT/models/ and passed with --model: mass-K scales
every body's mass and inertia by K (the geoms' mass or density, explicit inertials), friction-MU
sets the sliding friction of every geom to MU (MuJoCo takes the larger of a pair, so every
contact gets MU; the shipped model has 0.8 for the feet on a 0.5 floor). Only numbers change:
bodies, joints and the keyframe stay as they are, so the controller still fits. "nominal" is the
controller's own model (no --model); the same writer's unchanged copy is checked against it
through the harness (nominal_check in the JSON: the behaviour reports must be equal).

The harness is built once (harness.build) and its binary runs --threads at a time (default: one
per CPU); the harness is deterministic, so the same RUN and options give the same table.

The capture-point bound (the reference in the plot): with the COM at height z above the floor,
omega = sqrt(g / z), an impulse J on a body of mass M moves the capture point by J / (M omega);
the stance can take it without stepping while the capture point stays in the support polygon
(the convex hull of the foot boxes' soles), J <= M omega d(theta), d the distance from the COM's
ground projection to the polygon's edge in the push's direction. Taken from the unpushed harness
run's state at --push-at, on the controller's model.
"""

from __future__ import annotations

import json
import math
import os
import platform
import subprocess
import threading
import time
import xml.etree.ElementTree as ET
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path

from . import harness
from .paths import TRAINED_DIR

FORMAT = "ontogeny-robustness"
FORMAT_VERSION = 1
DIRECTIONS = {"forward": 0, "forward-left": 45, "left": 90, "back-left": 135, "back": 180,
              "back-right": 225, "right": 270, "forward-right": 315}
SHORT = {"forward": "fwd", "forward-left": "fwd-L", "left": "left", "back-left": "back-L", "back": "back",
         "back-right": "back-R", "right": "right", "forward-right": "fwd-R"}
DEFAULT_VARIANTS = ("nominal", "mass-0.9", "mass-1.1", "friction-0.4", "friction-1.2")
DEFAULT_DURATIONS = (0.1, 0.2)
RESULT_FILE = "robustness.json"
# After a bisection, pushes of these fractions of the largest survived force are run too: the
# bisection assumes that a smaller push never fells the character where a larger one did not;
# these say where that does not hold (fell_below_N in the JSON, * in the table).
MONOTONE_PROBES = (0.25, 0.5, 0.75)
MAX_FORCE_N = harness.PUSH_FORCE_MAX_N  # what the harness takes
MAX_RUN_S = 86_400.0


class RobustnessError(ValueError):
    """A request that cannot be met; the message names the option and what was expected."""


# --- settings ----------------------------------------------------------------------------

@dataclass
class Settings:
    body: str = "thorax"
    push_at: float = 2.0  # s, when the push starts
    window: float = 6.0  # s after the push starts that the run goes on
    durations: tuple = DEFAULT_DURATIONS
    directions: tuple = tuple(DIRECTIONS)
    variants: tuple = DEFAULT_VARIANTS
    tolerance: float = 2.0  # N: the bisection stops when [survived, fell] is this narrow
    max_force: float = 2000.0  # N: the first probe; a cell that survives it is ">= max_force"
    threads: int = field(default_factory=lambda: os.cpu_count() or 1)
    engine: str = "mujoco"  # the harness's physics (--engine): mujoco or bullet
    model: str | None = None  # --model: the MJCF file the runs and variants use (default: the controller's)
    without: tuple = ()  # modules switched off in every run (the harness's --without)

    @property
    def run_s(self) -> float:
        return self.push_at + self.window

    def max_steps(self) -> int:
        """Harness runs one bisection takes at most: the probe at max_force, the halvings, the
        monotonicity probes below the result."""
        return 1 + max(0, math.ceil(math.log2(self.max_force / self.tolerance))) + len(MONOTONE_PROBES)


def _number(option: str, text, low: float | None = 0.0, strict: bool = True) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise RobustnessError(f"{option} {text!r}: expected a number") from None
    if not math.isfinite(value) or (low is not None and (value <= low if strict else value < low)):
        raise RobustnessError(f"{option} {text}: expected a finite number {'>' if strict else '>='} {low:g}")
    return value


def _names(option: str, text: str) -> list:
    items = [x.strip() for x in str(text).split(",")]
    if not all(items):
        raise RobustnessError(f"{option} {text!r}: expected a comma-separated list without empty items")
    if len(set(items)) != len(items):
        raise RobustnessError(f"{option} {text!r}: an item is given twice")
    return items


def parse_variant(name: str) -> tuple[str, float | None]:
    """'nominal', 'mass-K' or 'friction-MU' -> (kind, value)."""
    if name == "nominal":
        return "nominal", None
    kind, _, value = name.partition("-")
    if kind in ("mass", "friction") and value:
        try:
            v = float(value)
        except ValueError:
            v = float("nan")
        if math.isfinite(v) and v > 0:
            return kind, v
    raise RobustnessError(f"--variants {name!r}: expected nominal, mass-K (K > 0, e.g. mass-0.9) or "
                          f"friction-MU (MU > 0, e.g. friction-0.4)")


def settings_from(threads=None, directions=None, durations=None, variants=None, body=None, push_at=None,
                  window=None, tolerance=None, max_force=None, engine=None, model=None, without=None) -> Settings:
    """Settings from the command line's strings (None: the default); RobustnessError names the option."""
    s = Settings()
    if threads is not None:
        try:
            s.threads = int(threads)
        except ValueError:
            raise RobustnessError(f"--threads {threads!r}: expected a positive integer") from None
        if s.threads < 1:
            raise RobustnessError(f"--threads {threads}: expected a positive integer")
    if directions is not None:
        names = list(DIRECTIONS) if directions == "all" else _names("--directions", directions)
        bad = [n for n in names if n not in DIRECTIONS]
        if bad:
            raise RobustnessError(f"--directions {bad[0]!r}: expected 'all' or names from {', '.join(DIRECTIONS)}")
        s.directions = tuple(sorted(names, key=DIRECTIONS.get))
    if durations is not None:
        s.durations = tuple(sorted(_number("--durations", d) for d in _names("--durations", durations)))
    if variants is not None:
        names = _names("--variants", variants)
        for n in names:
            parse_variant(n)
        s.variants = tuple(names)
    if body is not None:
        if not body or any(c in body for c in ":, "):
            raise RobustnessError(f"--body {body!r}: expected a body name of the model")
        s.body = body
    if push_at is not None:
        s.push_at = _number("--push-at", push_at, strict=False)
    if window is not None:
        s.window = _number("--window", window)
    if tolerance is not None:
        s.tolerance = _number("--tolerance", tolerance)
    if max_force is not None:
        s.max_force = _number("--max-force", max_force)
        if s.max_force > MAX_FORCE_N:
            raise RobustnessError(f"--max-force {max_force}: expected at most {MAX_FORCE_N:g} N")
    if engine is not None:
        if engine not in harness.ENGINES:
            raise RobustnessError(f"--engine {engine!r}: expected one of {', '.join(harness.ENGINES)}")
        s.engine = engine
    if without is not None:
        s.without = tuple(_names("--without", without))
    if model is not None:
        from . import model as modelmod

        try:
            modelmod.describe(modelmod.load(model))
        except modelmod.ModelError as exc:
            raise RobustnessError(f"--model {model}: expected an MJCF file of a humanoid MuJoCo loads: "
                                  f"{str(exc).splitlines()[0]}") from None
        s.model = str(Path(model).resolve())
    if s.push_at + s.window > MAX_RUN_S:
        raise RobustnessError(f"--window {s.window:g}: --push-at + --window should be at most {MAX_RUN_S:g} s")
    if s.max_force <= s.tolerance:
        raise RobustnessError(f"--max-force {s.max_force:g}: expected more than --tolerance ({s.tolerance:g} N)")
    for d in s.durations:
        if d > s.window:
            raise RobustnessError(f"--durations {d:g}: a push must end inside --window ({s.window:g} s)")
    return s


# --- model variants ----------------------------------------------------------------------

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


# --- one harness run, one bisection ------------------------------------------------------

def _component(x: float) -> str:
    return "0" if abs(x) < 1e-12 else repr(x)


def push_option(s: Settings, force: float, angle_deg: float, duration: float) -> str:
    a = math.radians(angle_deg)
    return f"{s.body}:{force!r}:{_component(math.cos(a))},{_component(math.sin(a))},0:{s.push_at!r}:{duration!r}"


def _without(s: Settings) -> list:
    return ["--without", ",".join(s.without)] if s.without else []


def trial(b: harness.Build, s: Settings, model: Path | None, force: float = 0.0, angle_deg: float = 0.0,
          duration: float = 0.1) -> dict:
    """One harness run; the behaviour that decides (force 0: no push)."""
    args = ["--duration", repr(s.run_s), "--engine", s.engine, *_without(s)]
    if model is not None:
        args += ["--model", model]
    if force > 0:
        args += ["--push", push_option(s, force, angle_deg, duration)]
    rep = harness.run_json(b, args, timeout=None)
    beh = rep["behaviour"]
    fall = beh["fall_time_s"]
    return {"force_N": force, "impulse_Ns": force * duration, "fell": bool(beh["fell"]), "fall_time_s": fall,
            "after_push_s": None if fall is None or force == 0 else round(fall - s.push_at, 9), "fall_rule": beh["fall_rule"],
            "min_com_height_m": beh["min_com_height_m"]}


def bisect(run_force, s: Settings, tick=lambda: None) -> dict:
    """The largest force run_force(F) survives, to s.tolerance, from [0, s.max_force]; then the
    monotonicity probes below it. Every run is a step (probe: bisection or monotone)."""
    steps = []

    def probe(f, kind="bisection"):
        r = {**run_force(f), "probe": kind}
        steps.append(r)
        tick()
        return r

    top = probe(s.max_force)
    if not top["fell"]:
        return {"max_survived_N": s.max_force, "capped": True, "min_fell_N": None, "after_push_s": None,
                "fall_rule": None, "fell_below_N": [], "steps": steps}
    lo, hi, fell = 0.0, s.max_force, top
    while hi - lo > s.tolerance:
        mid = (lo + hi) / 2
        r = probe(mid)
        if r["fell"]:
            hi, fell = mid, r
        else:
            lo = mid
    done = {st["force_N"] for st in steps}  # every force below lo that was run survived
    below = [probe(lo * k, "monotone") for k in MONOTONE_PROBES if lo * k > 0 and lo * k not in done]
    return {"max_survived_N": lo, "capped": False, "min_fell_N": hi, "after_push_s": fell["after_push_s"],
            "fall_rule": fell["fall_rule"], "fell_below_N": [r["force_N"] for r in below if r["fell"]], "steps": steps}


# --- the capture-point bound -------------------------------------------------------------

def _hull(points):
    """Convex hull, counter-clockwise (Andrew's monotone chain)."""
    pts = sorted(set(map(tuple, points)))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def _ray_to_edge(c, u, hull) -> float:
    """Distance from c along the unit vector u to the hull's boundary (inf if c is outside)."""
    best = math.inf
    for i in range(len(hull)):
        a, b = hull[i], hull[(i + 1) % len(hull)]
        ex, ey = b[0] - a[0], b[1] - a[1]
        det = u[0] * (-ey) + u[1] * ex
        if abs(det) < 1e-15:
            continue
        rx, ry = a[0] - c[0], a[1] - c[1]
        t = (rx * (-ey) + ry * ex) / det
        w = (u[0] * ry - u[1] * rx) / det
        if t >= 0 and -1e-12 <= w <= 1 + 1e-12:
            best = min(best, t)
    return best


def capture_bound(b: harness.Build, s: Settings, folder: Path) -> dict:
    """J_max(theta) = M omega d(theta) for the stance of the unpushed run at s.push_at."""
    import mujoco
    import numpy as np

    traj = folder / "stance.npy"
    model = ["--model", s.model] if s.model else []
    r = harness.run(b, ["--engine", s.engine, *_without(s), "--duration", repr(s.push_at), "--trajectory", traj, "--fps",
                        "50", "--quiet", *model], capture=True)
    if r.returncode != 0:
        raise RobustnessError(f"the harness failed on the unpushed stance run:\n{r.stdout}{r.stderr}")
    rows = np.load(traj)
    traj.unlink()
    m = mujoco.MjModel.from_xml_path(str(s.model or b.tasks.model))
    d = mujoco.MjData(m)
    d.qpos[:] = rows[-1][6:6 + m.nq]
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    corners = []
    for g in range(m.ngeom):
        if m.geom_type[g] != mujoco.mjtGeom.mjGEOM_BOX or m.geom_bodyid[g] == 0:
            continue
        R, size = d.geom_xmat[g].reshape(3, 3), m.geom_size[g]
        for sx in (-1, 1):
            for sy in (-1, 1):
                for sz in (-1, 1):
                    corners.append(d.geom_xpos[g] + R @ (size * [sx, sy, sz]))
    if not corners:
        return {}
    corners = np.array(corners)
    sole = corners[corners[:, 2] < corners[:, 2].min() + 0.01][:, :2]  # the soles: the lowest corners
    hull = _hull(sole.tolist())
    root = 1
    com, mass = d.subtree_com[root], float(m.body_subtreemass[root])
    omega = math.sqrt(-float(m.opt.gravity[2]) / float(com[2]))
    out = {"time_s": float(rows[-1][0]), "com_m": [float(x) for x in com], "mass_kg": mass, "omega_per_s": omega,
           "support_polygon_m": [[float(x), float(y)] for x, y in hull], "bound_Ns": {}}
    for name, deg in DIRECTIONS.items():
        u = (math.cos(math.radians(deg)), math.sin(math.radians(deg)))
        out["bound_Ns"][name] = mass * omega * _ray_to_edge(com[:2], u, hull)
    return out


# --- the measurement ---------------------------------------------------------------------

def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _behaviour_equal(a: dict, b: dict) -> bool:
    return all(a[k] == b[k] for k in ("fell", "fall_time_s", "fall_rule", "min_com_height_m"))


def measure(run, out: Path, s: Settings, progress: bool = True) -> dict:
    """The whole measurement for one controller; writes OUT/robustness.{json,md,png}, OUT/models/."""
    from tqdm import tqdm

    t0 = time.perf_counter()
    path = harness.controller_path(run)
    b = harness.build(path, engine=s.engine)
    import mujoco

    base = Path(s.model) if s.model else b.tasks.model
    m = mujoco.MjModel.from_xml_path(str(base))
    if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, s.body) < 0:
        raise RobustnessError(f"--body {s.body!r}: the model {base} has no such body")
    bad = [n for n in s.without if n not in b.controller.module_names]
    if bad:
        raise RobustnessError(f"--without {bad[0]!r}: expected modules of {path} ({', '.join(b.controller.module_names)})")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    models = write_models(base, s.variants, out / "models")
    cells = [(v, dur, name) for v in s.variants for dur in s.durations for name in s.directions]
    bar = tqdm(total=5 + len(s.variants) + len(cells) * s.max_steps(), unit="run", disable=not progress,
               desc=f"robustness {path.parent.name}", dynamic_ncols=True)
    lock = threading.Lock()

    def tick(n=1):
        with lock:
            bar.update(n)

    def model_of(v):
        return s.model if v == "nominal" else models[v]

    stop = threading.Event()  # set when one run fails or on Ctrl-C: the queued runs are dropped

    def run_one(model, force=0.0, angle=0.0, dur=s.durations[0]):
        if stop.is_set():
            raise RobustnessError("stopped")
        return trial(b, s, model, force, angle, dur)

    def cell(c):
        v, dur, name = c
        if unpushed[v]["fell"]:
            tick(s.max_steps())
            return None
        res = bisect(lambda f: run_one(model_of(v), f, DIRECTIONS[name], dur), s, tick)
        tick(s.max_steps() - len(res["steps"]))
        return res

    pool = ThreadPoolExecutor(max_workers=s.threads)
    try:
        # the nominal copy against the model it copies (the controller's, or --model): unpushed and one mid push
        mid = min(s.max_force, 100.0)
        check_args = [(s.model, 0.0), (models["nominal"], 0.0), (s.model, mid), (models["nominal"], mid)]
        checks = list(pool.map(lambda a: run_one(*a), check_args))
        unpushed = dict(zip(s.variants, pool.map(lambda v: run_one(model_of(v)), s.variants)))
        tick(4 + len(s.variants))
        results = list(pool.map(cell, cells))
        bound = capture_bound(b, s, out)
        tick()
    except BaseException:
        stop.set()
        pool.shutdown(wait=False, cancel_futures=True)
        bar.close()
        raise
    pool.shutdown()
    bar.close()
    nominal_check = {"equal": _behaviour_equal(checks[0], checks[1]) and _behaviour_equal(checks[2], checks[3]),
                     "default_model": [checks[0], checks[2]], "nominal_copy": [checks[1], checks[3]],
                     "push_N": mid}
    variants = []
    for v in s.variants:
        kind, value = parse_variant(v)
        rows = []
        for (cv, dur, name), res in zip(cells, results):
            if cv != v:
                continue
            row = {"direction": name, "angle_deg": DIRECTIONS[name], "duration_s": dur}
            if res is None:
                row.update(max_survived_N=None, capped=False, min_fell_N=None, after_push_s=None, fall_rule=None,
                           fell_below_N=[], steps=[])
            else:
                row.update(res)
            row["max_survived_Ns"] = None if row["max_survived_N"] is None else row["max_survived_N"] * dur
            rows.append(row)
        variants.append({"name": v, "kind": kind, "value": value,
                         "model": None if v == "nominal" else _show(models[v]), "unpushed": unpushed[v], "cells": rows})
    wall = time.perf_counter() - t0
    result = {"format": FORMAT, "format_version": FORMAT_VERSION, "controller": str(path),
              "controller_hash": b.controller.hash, "name": _name(path), "model": _show(base),
              "harness": _show(b.exe), "settings": asdict(s), "fall_rules": list(b.tasks.fall.fail),
              "capture_point": bound, "nominal_check": nominal_check, "variants": variants,
              "runs": sum(len(r["steps"]) for v in variants for r in v["cells"]) + 4 + len(s.variants) + 1,
              "host": {"cpu": _cpu(), "cpus": os.cpu_count(), "threads": s.threads}, "wall_s": wall}
    write(result, out)
    return result


def _show(path) -> str:
    """A path as given relative to the current folder where it is inside it (results travel)."""
    p = Path(path)
    try:
        return str(p.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(p)


def _name(path: Path) -> str:
    return path.parent.name if path.name == "controller.json" else path.stem


# --- output ------------------------------------------------------------------------------

def _fmt_cell(row) -> str:
    if row["max_survived_N"] is None:
        return "falls unpushed"
    j, f = row["max_survived_Ns"], row["max_survived_N"]
    star = "*" if row["fell_below_N"] else ""
    return f"≥ {j:.1f} ({f:.0f})" if row["capped"] else f"{j:.1f} ({f:.0f}){star}"


def tables(result: dict) -> str:
    """The two markdown tables (deterministic: no timings)."""
    s = result["settings"]
    dirs = list(s["directions"])
    head = "| model | push |" + "".join(f" {SHORT[d]} |" for d in dirs)
    rule = "| --- | ---: |" + " ---: |" * len(dirs)
    imp, fall = [head, rule], [head, rule]
    for v in result["variants"]:
        for dur in s["durations"]:
            rows = {r["direction"]: r for r in v["cells"] if r["duration_s"] == dur}
            label = f"| {v['name']} | {dur:g} s |"
            imp.append(label + "".join(f" {_fmt_cell(rows[d])} |" for d in dirs))
            fall.append(label + "".join(
                f" {'-' if rows[d]['after_push_s'] is None else format(rows[d]['after_push_s'], '.2f')} |" for d in dirs))
    bound = result.get("capture_point", {}).get("bound_Ns")
    if bound:
        imp.append("| capture point | bound |" + "".join(f" {bound[d]:.1f} |" for d in dirs))
    starred = sum(bool(r["fell_below_N"]) for v in result["variants"] for r in v["cells"])
    note = (f"\n\n\\* {starred} of them not monotone: a push of 1/4, 1/2 or 3/4 of that force fell "
            f"(fell_below_N in the JSON)." if starred else "")
    return ("Largest survived impulse, N·s (force, N):\n\n" + "\n".join(imp) + note
            + "\n\nSeconds from the push's start to the fall, at the smallest force that fell:\n\n" + "\n".join(fall))


def overview(results: list) -> str:
    """Several controllers side by side: the nominal model's table, then each variant's mean and
    smallest survived impulse over the directions (deterministic: no timings)."""
    dirs = [d for d in DIRECTIONS if all(d in r["settings"]["directions"] for r in results)]
    lines = ["Nominal model, largest survived impulse, N·s:", "",
             "| controller | push |" + "".join(f" {SHORT[d]} |" for d in dirs), "| --- | ---: |" + " ---: |" * len(dirs)]
    for r in results:
        nominal = [v for v in r["variants"] if v["name"] == "nominal"]
        for v in nominal:
            for dur in r["settings"]["durations"]:
                rows = {c["direction"]: c for c in v["cells"] if c["duration_s"] == dur}
                lines.append(f"| {r['name']} | {dur:g} s |" + "".join(
                    f" {_fmt_cell(rows[d]).split(' (')[0]}{'*' if rows[d]['fell_below_N'] else ''} |" for d in dirs))
        bound = r.get("capture_point", {}).get("bound_Ns")
        if bound:
            lines.append(f"| {r['name']} | capture point |" + "".join(f" {bound[d]:.1f} |" for d in dirs))
    names = list(dict.fromkeys(v["name"] for r in results for v in r["variants"]))
    durations = sorted({d for r in results for d in r["settings"]["durations"]})
    lines += ["", "Every model variant: mean (smallest) largest survived impulse over the directions, N·s:", "",
              "| controller | push |" + "".join(f" {n} |" for n in names), "| --- | ---: |" + " ---: |" * len(names)]
    for r in results:
        by = {v["name"]: v for v in r["variants"]}
        for dur in durations:
            cells = []
            for n in names:
                js = [c["max_survived_Ns"] for c in by[n]["cells"] if c["duration_s"] == dur] if n in by else []
                if not js:
                    cells.append("-")
                elif any(j is None for j in js):
                    cells.append("falls unpushed")
                else:
                    cells.append(f"{sum(js) / len(js):.1f} ({min(js):.1f})")
            lines.append(f"| {r['name']} | {dur:g} s |" + "".join(f" {c} |" for c in cells))
    after = [c["after_push_s"] for r in results for v in r["variants"] for c in v["cells"] if c["after_push_s"] is not None]
    if after:
        lines += ["", f"Falls came {min(after):.2f}-{max(after):.2f} s after the push began (at the smallest force "
                  f"that fell, every controller, variant, duration and direction)."]
    return "\n".join(lines)


def markdown(result: dict, plot: str | None = None) -> str:
    s = result["settings"]
    lines = [f"## Robustness: pushes, `{result['name']}`", "",
             f"`{result['controller']}` (hash {result['controller_hash'][:12]}): {s['body']} pushed at "
             f"{s['push_at']:g} s for each duration, horizontal in the world frame, run to {s['push_at'] + s['window']:g} s; "
             f"fell = the harness's fall rules ({', '.join(result['fall_rules'])}); bisection on the force from "
             f"[0, {s['max_force']:g}] N to {s['tolerance']:g} N (≥: survived {s['max_force']:g} N). "
             f"fwd = +x, left = +y.", ""]
    for v in result["variants"]:
        if v["unpushed"]["fell"]:
            lines.append(f"{v['name']}: falls without a push at {v['unpushed']['fall_time_s']:.2f} s.")
    check = result["nominal_check"]
    lines += [tables(result), "",
              f"Nominal copy of the model (models/nominal.xml) against the controller's own: "
              f"{'the same behaviour' if check['equal'] else 'DIFFERENT behaviour'} (unpushed, and "
              f"{check['push_N']:g} N forward).",
              f"{result['runs']} harness runs, {result['wall_s']:.0f} s wall with {result['host']['threads']} "
              f"threads on {result['host']['cpu']} ({result['host']['cpus']} CPUs).", ""]
    if plot:
        lines += [f"![robustness]({plot})", ""]
    return "\n".join(lines)


def plot(results: list, path: Path) -> Path:
    """Polar plots of the largest survived impulse per direction: a row per controller, a column per duration."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    durations = sorted({d for r in results for d in r["settings"]["durations"]})
    fig, axes = plt.subplots(len(results), len(durations), subplot_kw={"projection": "polar"},
                             figsize=(4.6 * len(durations), 4.4 * len(results)), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, r in enumerate(results):
        dirs = list(r["settings"]["directions"])
        top = max([c["max_survived_Ns"] or 0 for v in r["variants"] for c in v["cells"]] + [1.0])
        bound = r.get("capture_point", {}).get("bound_Ns") or {}
        for j, dur in enumerate(durations):
            ax = axes[i][j]
            ax.set_theta_zero_location("N")  # forward up, left on the left: the stance seen from above
            ax.set_theta_direction(1)
            for k, v in enumerate(r["variants"]):
                cells = {c["direction"]: c for c in v["cells"] if c["duration_s"] == dur}
                if v["unpushed"]["fell"] or not cells:
                    continue
                ds = [d for d in dirs if d in cells]
                th = [math.radians(DIRECTIONS[d]) for d in ds]
                js = [cells[d]["max_survived_Ns"] for d in ds]
                if len(ds) > 2 and len(ds) == len(DIRECTIONS):
                    th, js = th + th[:1], js + js[:1]
                ax.plot(th, js, "o-", color=colours[k % len(colours)], lw=2 if v["name"] == "nominal" else 1,
                        ms=3, label=v["name"])
            if bound:
                bd = [d for d in DIRECTIONS if d in bound]
                th = [math.radians(DIRECTIONS[d]) for d in bd]
                js = [bound[d] for d in bd]
                ax.plot(th + th[:1], js + js[:1], "k--", lw=1, label="capture-point bound")
                top = max(top, max(js))
            ax.set_ylim(0, top * 1.08)
            ax.set_xticks([math.radians(a) for a in DIRECTIONS.values()])
            ax.set_xticklabels([SHORT[d] for d in DIRECTIONS], fontsize=8)
            ax.tick_params(axis="y", labelsize=7)
            ax.set_title(f"{r['name']}, {dur:g} s push: survived N·s", fontsize=10)
            ax.set_rlabel_position(157.5)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(6, len(labels)), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.5 / (4.4 * len(results)), 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write(result: dict, out: Path) -> None:
    from .controller import write_atomic

    png = plot([result], out / "robustness.png")
    write_atomic(out / RESULT_FILE, json.dumps(result, indent=1) + "\n")
    write_atomic(out / "robustness.md", markdown(result, png.name))


def default_out(run) -> Path:
    """RUN/robustness (beside the controller.json); for a shipped controller, which lives in the
    package, runs/robustness/NAME under the current folder."""
    p = Path(run)
    folder = p if p.is_dir() else p.parent
    if folder.resolve().is_relative_to(TRAINED_DIR.resolve()):
        return Path("runs") / "robustness" / _name(harness.controller_path(run))
    return folder / "robustness"


def run_all(runs, out: Path | None, s: Settings, json_file: Path | None = None, progress: bool = True) -> list:
    """`ontogeny robustness RUN...`: one measurement per RUN (OUT/<name>/ when several), then a
    combined table and plot in OUT when several share it."""
    from .controller import write_atomic

    paths = [harness.controller_path(r) for r in runs]
    if out is not None and out.exists() and not out.is_dir():
        raise RobustnessError(f"--out {out}: expected a folder, it is a file")
    if json_file is not None:
        jf = Path(json_file)
        if jf.is_dir() or not jf.parent.is_dir() or not os.access(jf.parent, os.W_OK):
            raise RobustnessError(f"--json {jf}: expected a file in a folder that exists and is writable")
    names = [_name(p) for p in paths]
    if len(set(names)) != len(names):
        raise RobustnessError("RUN: two runs have the same name; measure them one at a time with --out")
    results = []
    for r, name in zip(runs, names):
        where = (out / name if len(runs) > 1 else out) if out else default_out(r)
        results.append((measure(r, where, s, progress=progress), where))
    if out and len(runs) > 1:
        combine(results, out)
    if json_file:
        doc = results[0][0] if len(results) == 1 else {"format": FORMAT + "-set", "format_version": FORMAT_VERSION,
                                                       "runs": [r for r, _ in results]}
        write_atomic(Path(json_file), json.dumps(doc, indent=1) + "\n")
    return results


def combine(results: list, out: Path) -> None:
    """OUT/robustness.{md,png} for several (result, folder) pairs: the overview, then each one."""
    from .controller import write_atomic

    png = plot([r for r, _ in results], out / "robustness.png")
    write_atomic(out / "robustness.md", "# Robustness: pushes\n\n" + overview([r for r, _ in results])
                 + f"\n\n![robustness, all]({png.name})\n\n"
                 + "\n".join(markdown(r, f"{w.name}/robustness.png") for r, w in results))


def summary(result: dict, where: Path) -> str:
    warn = "" if result["nominal_check"]["equal"] else (
        "\nWARNING: the unchanged copy of the model (models/nominal.xml) behaves differently from the "
        "controller's own model, so the variants' figures are not comparable (nominal_check in the JSON)")
    return (f"robustness {result['name']}: {result['runs']} harness runs in {result['wall_s']:.0f} s -> "
            f"{where / 'robustness.md'}{warn}\n{tables(result)}")


# --- the report's section ----------------------------------------------------------------

def report_section(run_path: Path, out: Path) -> list:
    """Lines for `ontogeny report` when RUN/robustness/robustness.json exists (else [])."""
    import shutil

    src = Path(run_path) / "robustness"
    if not (src / RESULT_FILE).is_file():
        return []
    result = json.loads((src / RESULT_FILE).read_text())
    if result.get("format") != FORMAT:
        return []
    lines = [markdown(result).replace("## Robustness", "### Robustness", 1)]
    if (src / "robustness.png").is_file():
        name = f"robustness-{result['name']}.png"
        shutil.copyfile(src / "robustness.png", out / name)
        lines += [f"![robustness]({name})", ""]
    return lines
