"""`ontogeny harness` and `ontogeny render`: build the C harness for a controller and run it.

    ontogeny harness RUN [--rebuild] [--build-dir DIR] [--record DIR] [harness options...]
    ontogeny render RUN --out DIR [--fps N] [--size WxH] [harness options...]
    ontogeny bench harness [--controller RUN]

RUN is a run folder (RUN/controller.json) or a controller.json. The harness (sim_harness/)
links the controller that ontogeny.generator.codegen writes for RUN (prefix ctl, in double) with
runtime_c's MuJoCo adapter and objectives, and drives the humanoid through MuJoCo's C API;
harness_config.c, written here, gives it the task the controller's top module trained on
(from the controller's spec) so that a run reproduces that training rollout to the last bit,
and the standing module's failure rules, which say when the character fell.

The build goes to build/harness/<key>/ in a checkout, ~/.cache/ontogeny/harness/<key>/ when
installed (paths.build_dir; ONTOGENY_BUILD_DIR overrides both), key: a hash of every input, so
an unchanged controller and unchanged sources are not rebuilt. It holds harness (headless),
harness-view (with the GLFW viewer, where GLFW is installed) and harness_malloc.so (the
allocation counter the binaries preload themselves). Both binaries run on their own; `--help`
lists the options.

Rendering (`render`, `harness --record`) runs the headless harness with --trajectory and
draws the recorded states with mujoco.Renderer (MUJOCO_GL=egl, else osmesa) into PNG frames.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from ontogeny.core import checks
from ontogeny.core import controller as ctlmod
from ontogeny.core.paths import HARNESS_C_DIR, IN_CHECKOUT, REPO_DIR, RUNTIME_C_DIR, TRAINED_DIR, build_dir
from ontogeny.train.controller_task import Tasks, tasks  # noqa: F401 - harness.tasks, as callers know it

HARNESS_DIR = HARNESS_C_DIR
RUNTIME_DIR = RUNTIME_C_DIR
# sim_harness/'s C, one file per concern (harness.h lists them); viewer.c, the Bullet backend's
# C++ and harness_malloc.c are built apart (below).
SOURCES = ("harness.c", "harness_sim.c", "harness_options.c", "harness_pacing.c", "harness_stats.c",
           "harness_notes.c", "harness_report.c", "harness_trajectory.c", "harness_bench.c", "harness_mujoco.c",
           "harness_muscle_sim.c")
RUNTIME_SOURCES = ("ont_character.c", "ont_episode.c", "ont_control.c", "ont_sense.c", "ont_motor.c")
PREFIX = "ctl"
SHIPPED = {name: TRAINED_DIR / name / "controller.json" for name in ("standing", "reaching", "recovery")}
# -ffp-contract=off: no fused multiply-adds, the trainer's numbers to the last bit.
# -ffunction-sections + --gc-sections: runtime_c's episode loop and its interpreter, which the
# harness does not call, are left out of the binary (the generated controller replaces them).
CFLAGS = ["-std=c99", "-O2", "-g", "-ffp-contract=off", "-ffunction-sections", "-fdata-sections",
          "-Wall", "-Wextra", "-Werror", "-pedantic"]
LDFLAGS = ["-Wl,--gc-sections"]
ENGINES = ("mujoco", "bullet")
# the Bullet backend (harness_bullet.h lists them), built only for --engine bullet
BULLET_SOURCES = ("harness_bullet.cpp", "harness_bullet_world.cpp", "harness_bullet_contact.cpp",
                  "harness_bullet_state.cpp", "harness_bullet_conventions.cpp")
CXXFLAGS = ["-std=c++17", "-O2", "-g", "-ffp-contract=off", "-Wall", "-Wextra", "-Werror"]
BULLET_MISSING = ("--engine bullet needs Bullet 3 in double precision (Debian: libbullet-dev, pkg-config "
                  "bullet-float64; `make setup` installs it where it can)")


class HarnessError(ValueError):
    """A harness request that cannot be met; the message says what and why."""


# --- the controller and its tasks --------------------------------------------------------

def controller_path(run) -> Path:
    """RUN as a run folder or a controller.json."""
    p = Path(run)
    if p.is_dir():
        p = p / "controller.json"
    if p.exists() and not p.is_file():
        raise HarnessError(f"{p}: should be a run folder or a controller.json file, got a device or another "
                           "special file")
    if not p.is_file():
        raise HarnessError(f"{p}: controller file not found (give a run folder or a controller.json)")
    return p


def check_joints(ctl: ctlmod.Controller, path: Path, model_file: Path) -> None:
    """The controller's outputs must be the model's DoF, in actuator order, before anything is built."""
    from ontogeny.core import model as modelmod

    dofs = [d.name for d in modelmod.describe(modelmod.load(model_file)).dofs]
    ctlmod.check_joint_names(ctl.output_names, dofs, HarnessError, path, model_file.name)


def _c_value(value) -> str:
    if isinstance(value, float):
        text = repr(value)
        return text if text not in ("inf", "-inf", "nan") else {"inf": "INFINITY", "-inf": "-INFINITY", "nan": "NAN"}[text]
    return str(value)


def _struct_init(ts) -> str:
    parts = []
    for name, _ in ts._fields_:
        v = getattr(ts, name)
        if hasattr(v, "__len__"):
            parts.append(f"  .{name} = {{{', '.join(_c_value(x) for x in v)}}}")
        else:
            parts.append(f"  .{name} = {_c_value(v)}")
    return ",\n".join(parts)


def _c_string(text: str) -> str:
    from ontogeny.generator.templates import c_string

    return c_string(text)


def config_source(ctl: ctlmod.Controller, t: Tasks) -> str:
    """harness_config.c: the tasks and the model, as C data."""
    names = ctl.output_names
    rest = [o["rest"] for o in ctl.outputs]
    main = t.task.to_struct(names, rest)
    fall = t.fall.to_struct(names, rest)
    return f"""\
/* harness_config.c: generated by hierarchies/harness/driver.py for controller {ctl.hash}; do not edit.
 * The training task of module '{t.module}' and the fall rules ({', '.join(t.fall.fail)}). */
#include <math.h>

#include "harness_config.h"

const ont_task harness_task = {{
{_struct_init(main)}
}};
const char harness_task_module[] = {_c_string(t.module)};
const double harness_reach_hold_s = {t.task.reach_hold_s!r};
const double harness_task_duration_s = {t.task.duration_s!r};

const ont_task harness_fall_task = {{
{_struct_init(fall)}
}};
const char harness_model_path[] = {_c_string(str(t.model))};
const int harness_passive_springs = {int(t.passive_springs)};
"""


# --- the build ---------------------------------------------------------------------------

@dataclass
class Build:
    folder: Path
    exe: Path
    view_exe: Path | None
    malloc_so: Path
    controller: ctlmod.Controller
    tasks: Tasks


def _mujoco_flags() -> tuple[list, list]:
    from ontogeny.core import mujoco_build

    return mujoco_build.cflags().split(), mujoco_build.libs().split()


def glfw_flags() -> tuple[list, list] | None:
    """(cflags, libs) for GLFW 3, or None where it is not installed."""
    if shutil.which("pkg-config"):
        r = subprocess.run(["pkg-config", "--cflags", "--libs", "glfw3"], capture_output=True, text=True)
        if r.returncode == 0:
            flags = r.stdout.split()
            return [f for f in flags if not f.startswith(("-l", "-L"))], [f for f in flags if f.startswith(("-l", "-L"))]
    for inc in ("/usr/include", "/usr/local/include"):
        if (Path(inc) / "GLFW" / "glfw3.h").is_file():
            return [], ["-lglfw"]
    return None


def bullet_flags() -> tuple[list, list] | None:
    """(cflags, libs) for Bullet in double precision (pkg-config bullet-float64), or None where
    it is not installed. Its headers are -isystem: their warnings are not ours."""
    if shutil.which("pkg-config"):
        r = subprocess.run(["pkg-config", "--cflags", "--libs", "bullet-float64"], capture_output=True, text=True)
        if r.returncode == 0:
            flags = r.stdout.split()
            cflags = [("-isystem" + f[2:]) if f.startswith("-I") else f for f in flags if not f.startswith(("-l", "-L"))]
            libs = [f for f in flags if f.startswith(("-l", "-L")) and "SoftBody" not in f]
            return cflags, libs
    if (Path("/usr/include/bullet") / "btBulletDynamicsCommon.h").is_file() and any(
            Path(d, "libBulletDynamics-float64.so").is_file() for d in ("/usr/lib/x86_64-linux-gnu", "/usr/lib/aarch64-linux-gnu", "/usr/lib")):
        return (["-DBT_USE_DOUBLE_PRECISION", "-isystem/usr/include/bullet"],
                ["-lBulletDynamics-float64", "-lBulletCollision-float64", "-lLinearMath-float64"])
    return None


def engine_of(args) -> str:
    """The --engine the harness binary will get (the last one given; mujoco by default)."""
    engine, args = "mujoco", [str(a) for a in args]
    for i, a in enumerate(args):
        if a == "--engine" and i + 1 < len(args):
            engine = args[i + 1]
        elif a.startswith("--engine="):
            engine = a.split("=", 1)[1]
    return engine


def _run_all(cmds) -> None:
    """Compile side by side (two at a time: this machine may have few, busy cores)."""
    jobs = max(2, min(4, os.cpu_count() or 2))
    for i in range(0, len(cmds), jobs):
        procs = [(cmd, subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
                 for cmd in cmds[i:i + jobs]]
        for cmd, p in procs:
            out, err = p.communicate()
            if p.returncode != 0:
                raise HarnessError(f"building the harness failed: {' '.join(cmd)}\n{out}{err}")


def build(run, out: Path | None = None, force: bool = False, view: bool = False, engine: str = "mujoco") -> Build:
    """Generate and compile the harness for RUN (cached by a hash of every input). The viewer
    (harness-view) is built where GLFW is installed; view=True makes its absence an error.
    engine="bullet" builds the variant with Bullet's backend linked in (a folder of its own;
    it runs --engine mujoco too); it needs Bullet installed."""
    from ontogeny.generator import codegen

    path = controller_path(run)
    ctl = ctlmod.load(path)
    t = tasks(ctl, path)
    check_joints(ctl, path, t.model)
    files = codegen.render(ctl, prefix=PREFIX, real="double", source_name=path.name, controller_path=path)
    files = {k: v for k, v in files.items() if k.startswith(PREFIX + ".")}
    files["harness_config.c"] = config_source(ctl, t)
    cc = os.environ.get("CC", "cc")
    mj_c, mj_l = _mujoco_flags()
    glfw = glfw_flags()
    if engine not in ENGINES:
        raise HarnessError(f"--engine {engine!r}: expected one of {', '.join(ENGINES)}")
    bullet = bullet_flags() if engine == "bullet" else None
    if engine == "bullet" and bullet is None:
        raise HarnessError(BULLET_MISSING)
    cxx = os.environ.get("CXX", "c++")
    if view and glfw is None:
        raise HarnessError("--view needs GLFW 3 (Debian: libglfw3-dev; `make setup` installs it where it can); "
                           "the headless harness works without it")
    key = hashlib.sha256()
    for name in sorted(files):
        key.update(name.encode() + b"\0" + files[name].encode() + b"\0")
    for folder in (HARNESS_DIR, RUNTIME_DIR):
        for f in sorted([*folder.glob("*.[ch]"), *folder.glob("*.cpp")]):
            key.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")
    key.update(json.dumps([cc, CFLAGS, LDFLAGS, mj_c, mj_l, glfw] + ([cxx, CXXFLAGS, bullet] if bullet else [])).encode())
    folder = Path(out) if out else build_dir() / "harness" / f"{ctl.hash[:12]}-{key.hexdigest()[:12]}{'-bullet' if bullet else ''}"
    exe, view_exe, so = folder / "harness", folder / "harness-view", folder / "harness_malloc.so"
    stamp = folder / "build.key"
    want_view = glfw is not None
    if not force and stamp.is_file() and stamp.read_text() == key.hexdigest() and exe.is_file() and so.is_file() \
            and (view_exe.is_file() or not want_view):
        return Build(folder, exe, view_exe if view_exe.is_file() else None, so, ctl, t)
    folder.mkdir(parents=True, exist_ok=True)
    stamp.unlink(missing_ok=True)
    for name, text in files.items():
        (folder / name).write_text(text)
    inc = [f"-I{folder}", f"-I{HARNESS_DIR}", f"-I{RUNTIME_DIR}"]
    sources = [folder / f"{PREFIX}.c", folder / "harness_config.c", *(HARNESS_DIR / s for s in SOURCES),
               *(RUNTIME_DIR / s for s in RUNTIME_SOURCES)]
    objs = [folder / (s.stem + ".o") for s in sources]
    cmds = [[cc, *CFLAGS, *mj_c, *inc, "-c", str(s), "-o", str(o)] for s, o in zip(sources, objs)]
    link_cc, extra_libs = cc, []
    if bullet:
        for src in BULLET_SOURCES:
            bobj = folder / (Path(src).stem + ".o")
            cmds.append([cxx, *CXXFLAGS, *mj_c, *bullet[0], *inc, "-c", str(HARNESS_DIR / src), "-o", str(bobj)])
            objs.append(bobj)
        link_cc, extra_libs = cxx, bullet[1]
    cmds.append([cc, "-O2", "-shared", "-fPIC", "-Wall", "-Wextra", "-Werror", str(HARNESS_DIR / "harness_malloc.c"),
                 "-o", str(so)])
    view_obj = folder / "viewer.o"
    if want_view:
        cmds.append([cc, *CFLAGS, *mj_c, *glfw[0], *inc, "-c", str(HARNESS_DIR / "viewer.c"), "-o", str(view_obj)])
    _run_all(cmds)
    links = [[link_cc, *map(str, objs), *LDFLAGS, *mj_l, *extra_libs, "-lm", "-o", str(exe)]]
    if want_view:
        links.append([link_cc, *map(str, objs), str(view_obj), *LDFLAGS, *mj_l, *extra_libs, *glfw[1], "-lm", "-o",
                      str(view_exe)])
    _run_all(links)
    stamp.write_text(key.hexdigest())
    return Build(folder, exe, view_exe if want_view else None, so, ctl, t)


# --- running -----------------------------------------------------------------------------

def run(b: Build, args, capture: bool = False, timeout: float | None = None, view: bool = False):
    """Run the built harness with these options; the CompletedProcess."""
    exe = b.view_exe if view else b.exe
    if exe is None:
        raise HarnessError("--view needs the harness-view build, which needs GLFW 3 (Debian: libglfw3-dev)")
    return subprocess.run([str(exe), *map(str, args)], capture_output=capture, text=True, timeout=timeout)


def run_json(b: Build, args, timeout: float | None = 600, view: bool = False) -> dict:
    """Run with --json into a temporary file and return the report (raises on a failed run)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "report.json"
        r = run(b, [*args, "--json", out, "--quiet"], capture=True, timeout=timeout, view=view)
        if r.returncode != 0:
            raise HarnessError(f"harness {' '.join(map(str, args))} -> exit {r.returncode}\n{r.stdout}{r.stderr}")
        return json.loads(out.read_text())


def take_option(args: list, name: str, has_value: bool = True):
    """Remove --name [value] (or --name=value) from args; its value, True, or None."""
    for i, a in enumerate(args):
        if a == name:
            if not has_value:
                del args[i]
                return True
            if i + 1 >= len(args):
                raise HarnessError(f"option {name} needs a value")
            value = args[i + 1]
            del args[i:i + 2]
            return value
        if has_value and a.startswith(name + "="):
            del args[i]
            return a.split("=", 1)[1]
    return None


def cli(run_arg: str, args: list) -> int:
    """`ontogeny harness RUN ...`: build, then run; the harness's own exit status."""
    args = list(args)
    rebuild = bool(take_option(args, "--rebuild", has_value=False))
    build_at = take_option(args, "--build-dir")
    record = take_option(args, "--record")
    size = take_option(args, "--record-size") or "640x480"
    view = "--view" in args
    if record and view:
        raise HarnessError("--record renders headless; drop --view")
    if record:
        check_output_folder(record, "--record")
        parse_size(size)
    if build_at:
        check_output_folder(build_at, "--build-dir")
    check_run(run_arg, args)
    if build_at:
        try:  # a cache folder, made once every check passed: a place it cannot be is named as the option
            Path(build_at).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise HarnessError(f"--build-dir {build_at}: cannot be made ({exc.strerror or exc}); expected a folder in "
                               "a place this user can write") from None
    b = build(run_arg, out=Path(build_at) if build_at else None, force=rebuild, view=view, engine=engine_of(args))
    if record:
        return record_frames(b, Path(record), args, size=size)
    sys.stdout.flush()
    return run(b, args, view=view).returncode


# --- the harness binary's options, checked before anything is built --------------------

# sim_harness/harness_options.c's parser, option by option: what takes a value, what is a flag.
VALUE_OPTIONS = ("--duration", "--physics-hz", "--control-hz", "--modules", "--without", "--push", "--command", "--goal",
                 "--model",
                 "--mass-scale", "--friction-scale",
                 "--json", "--trajectory", "--fps", "--frames", "--screenshot", "--size", "--engine", "--conventions")
FLAG_OPTIONS = ("--realtime", "--no-rt", "--stop-on-failure", "--hold-heading", "--stepper-off", "--quiet", "--view", "--help")
DURATION_MAX_S = 86_400.0
STEPS_MAX = 50_000_000  # the harness keeps 16 bytes of timings per physics step
RATE_MAX_HZ = 100_000.0
PUSH_MAX = 32  # HS_MAX_PUSH
COMMAND_MAX = 256  # HS_MAX_COMMAND
PUSH_FORCE_MAX_N = 1e6
_DECIMAL = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def _option_number(text: str, option: str, lo=None, hi=None, lo_open=False) -> float:
    """A decimal number as the harness's strtod reads it, finite and in range."""
    value = float(text) if _DECIMAL.fullmatch(text) else text
    return checks.number(value, HarnessError, None, option, lo=lo, hi=hi, lo_open=lo_open)


def _option_int(text: str, option: str, lo: int, hi: int) -> int:
    value = int(text) if re.fullmatch(r"[+-]?\d{1,12}", text) else text
    return checks.integer(value, HarnessError, None, option, lo=lo, hi=hi)


def _option_path(text: str, option: str) -> None:
    """A file the harness will write: not a folder nor a device, in a folder that exists and is writable."""
    expected = {"folder": "a file path (not a folder)", "special": "a regular file path (not a device or another "
                "special file)", "place": "a file in a folder that exists and is writable"}
    problem = checks.output_file_problem(text)
    if problem:
        checks.refuse(HarnessError, None, option, expected[problem], text)


def _option_modules(text: str, option: str, names: list) -> None:
    if text == "all":
        return
    items = text.split(",")
    expected = f"'all' or comma-separated modules of the controller ({', '.join(names)})"
    for k, item in enumerate(items):
        if item not in names:
            checks.refuse(HarnessError, None, option, expected, got=f"got {checks.show(item)} in {checks.show(text)}")
    checks.unique(items, HarnessError, None, option)


def split_options(args) -> list:
    """[(option, value or None)] as the harness parses them (--name value, --name=value; --bench's
    repeat count is optional); an argument that is not an option is refused."""
    out, i, args = [], 0, [str(a) for a in args]
    while i < len(args):
        arg = args[i]
        name, eq, value = arg.partition("=")
        value = value if eq else None
        if not arg.startswith("--") or len(arg) >= 64:
            checks.refuse(HarnessError, None, checks.show(arg, 40), "an option (see `ontogeny harness RUN --help`)", got="it is not one")
        if name in VALUE_OPTIONS:
            if value is None:
                if i + 1 >= len(args):
                    checks.refuse(HarnessError, None, name, "followed by a value", got="got none")
                i += 1
                value = args[i]
        elif name == "--bench":
            if value is None and i + 1 < len(args) and re.fullmatch(r"[+-]?\d+", args[i + 1]):
                i += 1
                value = args[i]
        elif name in FLAG_OPTIONS:
            if value is not None:
                checks.refuse(HarnessError, None, name, "a flag without a value", value)
        else:
            checks.refuse(HarnessError, None, checks.show(name, 40), f"one of the harness's options ({', '.join(VALUE_OPTIONS + FLAG_OPTIONS)}, --bench)", got="it is unknown")
        out.append((name, value))
        i += 1
    return out


def check_options(args, ctl: ctlmod.Controller, t: Tasks) -> None:
    """Every option the harness binary gets, checked here first (numbers finite and in range,
    rates dividing, module names in the controller, push bodies in the model, writable outputs):
    a HarnessError of one line naming the option. --help is passed through unchecked."""
    if "--help" in map(str, args):
        return
    opts = split_options(args)
    given = {name for name, _ in opts}
    # as the harness parses them: each given value checked, the last one counts
    value_of = {"--physics-hz": ctl.physics_hz, "--control-hz": ctl.control_hz, "--duration": 10.0}
    for name, value in opts:
        if name in value_of:
            hi = DURATION_MAX_S if name == "--duration" else RATE_MAX_HZ
            value_of[name] = _option_number(value, name, lo=0.0, hi=hi, lo_open=True)
    physics_hz, control_hz, duration = value_of["--physics-hz"], value_of["--control-hz"], value_of["--duration"]
    last = {name: value for name, value in opts}
    ratio = physics_hz / control_hz
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        checks.refuse(HarnessError, None, "--control-hz", f"a whole divisor of the physics rate {physics_hz:g} Hz", control_hz)
    if duration * physics_hz > STEPS_MAX:
        checks.refuse(HarnessError, None, "--duration", f"at most {STEPS_MAX} physics steps at {physics_hz:g} Hz "
                      f"({STEPS_MAX / physics_hz:g} s; the harness keeps every step's timings)", duration)
    model_path, bodies = t.model, None
    if "--model" in last:
        from ontogeny.core import model as modelmod

        model_path = Path(last["--model"])
        try:
            info = modelmod.describe(modelmod.load(model_path))
        except (ValueError, OSError) as exc:
            checks.refuse(HarnessError, None, "--model", "an MJCF file of a humanoid MuJoCo loads",
                          got=f"{checks.show(str(model_path))}: {checks.show(str(exc).splitlines()[0] if str(exc) else '', 160)}")
        names = [d.name for d in info.dofs]
        if names != ctl.output_names:
            diff = next((k for k, (a, b) in enumerate(zip(names, ctl.output_names)) if a != b), min(len(names), len(ctl.output_names)))
            checks.refuse(HarnessError, None, "--model", f"a model whose actuated joints are the controller's ({len(ctl.output_names)}, "
                          f"in its order)", got=f"{model_path} differs at joint {diff}")
        bodies = [b for b, _ in info.bodies]
    if last.get("--engine") == "bullet":  # what the binary refuses, refused before a 20 s build
        from ontogeny.core import model as modelmod

        if modelmod.muscles_on_general_tendons(modelmod.load(model_path)):
            checks.refuse(HarnessError, None, "--engine bullet", "run on a model whose muscles pull fixed tendons (the "
                          "Bullet backend simulates those only)", got=f"{model_path.name} has muscles on spatial tendons")
    for name, value in opts:  # training's randomize ranges (ontogeny.train.perturb.SCALE_RANGE)
        if name in ("--mass-scale", "--friction-scale"):
            _option_number(value, name, lo=1e-3, hi=1e3)
    pushes = [v for n, v in opts if n == "--push"]
    if len(pushes) > PUSH_MAX:
        checks.refuse(HarnessError, None, "--push", f"given at most {PUSH_MAX} times", got=f"got {len(pushes)}")
    if pushes and bodies is None:
        from ontogeny.core import model as modelmod

        bodies = [b for b, _ in modelmod.describe(modelmod.load(model_path)).bodies]
    for value in pushes:
        fields = value.split(":")
        form = "BODY:FORCE:DX,DY,DZ:START:DURATION, e.g. thorax:150:1,0,0:2:0.2"
        if len(fields) != 5 or len(fields[2].split(",")) != 3:
            checks.refuse(HarnessError, None, "--push", form, value)
        body, force, direction, start, length = fields
        if body not in bodies:
            checks.refuse(HarnessError, None, "--push", f"a body of the model ({', '.join(bodies)})", body)
        _option_number(force, "--push (FORCE, N)", lo=0.0, hi=PUSH_FORCE_MAX_N)
        comps = [_option_number(c, "--push (DX,DY,DZ)", lo=-1e6, hi=1e6) for c in direction.split(",")]
        if not sum(c * c for c in comps) > 0:
            checks.refuse(HarnessError, None, "--push (DX,DY,DZ)", "a non-zero direction", direction)
        t0 = _option_number(start, "--push (START, s)", lo=0.0, hi=DURATION_MAX_S)
        _option_number(length, "--push (DURATION, s)", lo=0.0, hi=DURATION_MAX_S, lo_open=True)
        if t0 >= duration:
            checks.refuse(HarnessError, None, "--push (START, s)", f"a start before the run ends (--duration {duration:g} s)",
                          got=f"got {checks.show(start)} in {checks.show(value)}: the push would never act")
    commands = [v for n, v in opts if n == "--command"]
    if len(commands) > COMMAND_MAX:
        checks.refuse(HarnessError, None, "--command", f"given at most {COMMAND_MAX} times", got=f"got {len(commands)}")
    last_t = 0.0
    for value in commands:
        fields = value.split(":")
        if len(fields) != 4:
            checks.refuse(HarnessError, None, "--command", "T:FORWARD:SIDE:TURN, e.g. 1:0.6:0:0", value)
        t0 = _option_number(fields[0], "--command (T, s)", lo=0.0, hi=DURATION_MAX_S)
        _option_number(fields[1], "--command (FORWARD, m/s)", lo=-1e6, hi=1e6)
        _option_number(fields[2], "--command (SIDE, m/s)", lo=-1e6, hi=1e6)
        _option_number(fields[3], "--command (TURN, rad/s)", lo=-1e6, hi=1e6)
        if t0 < last_t:
            checks.refuse(HarnessError, None, "--command (T, s)", f"at least the last command's {last_t:g} s (the "
                          "schedule in time order)", fields[0])
        last_t = t0
    if commands and getattr(ctl, "step", None) is None:
        checks.refuse(HarnessError, None, "--command", "a controller with a stepper (controller.json's step section): "
                      "a command is a velocity for the stepper to walk at", got="this controller has none")
    if "--stepper-off" in given and getattr(ctl, "step", None) is None:
        checks.refuse(HarnessError, None, "--stepper-off", "a controller with a stepper (controller.json's step section)",
                      got="this controller has none")
    if any(n == "--hold-heading" for n, _ in opts) and not commands and "--view" not in given:
        checks.refuse(HarnessError, None, "--hold-heading", "with --command or --view (it holds the heading of a "
                      "command schedule, its turn rates integrated)", got="neither given")
    for value in [v for n, v in opts if n == "--goal"]:
        fields = value.split(",")
        if len(fields) != 3:
            checks.refuse(HarnessError, None, "--goal", "X,Y,Z (m, world), e.g. 3,0,1", value)
        for f, what in zip(fields, "XYZ"):
            _option_number(f, f"--goal ({what}, m)", lo=-1e6, hi=1e6)
        if commands:
            checks.refuse(HarnessError, None, "--goal", "without --command (the goal sets the command every tick)",
                          got=f"{len(commands)} --command given too")
        if getattr(ctl, "step", None) is None:
            checks.refuse(HarnessError, None, "--goal", "a controller with a stepper (controller.json's step section): "
                          "it walks to the goal", got="this controller has none")
    for name in sorted({n for n, _ in opts}):  # the binary takes the last of each: a second one is a mistake
        if name not in ("--push", "--command") and sum(n == name for n, _ in opts) > 1:
            checks.refuse(HarnessError, None, name, "given once (--push and --command may repeat)", got=f"got it "
                          f"{sum(n == name for n, _ in opts)} times")
    for name, value in opts:
        if name in ("--modules", "--without"):
            _option_modules(value, name, ctl.module_names)
        elif name == "--engine" and value not in ENGINES:
            checks.refuse(HarnessError, None, name, f"one of {', '.join(ENGINES)}", value)
        elif name in ("--json", "--trajectory", "--screenshot", "--conventions"):
            _option_path(value, name)
        elif name == "--fps":
            _option_int(value, name, 1, 10_000)
        elif name == "--frames":
            _option_int(value, name, 1, checks.INT32_MAX)
        elif name == "--bench" and value is not None:
            _option_int(value, name, 1, 1000)
        elif name == "--size":
            m = re.fullmatch(r"(\d{1,5})x(\d{1,5})", value)
            if not m or not all(16 <= int(x) <= 8192 for x in m.groups()):
                checks.refuse(HarnessError, None, name, "WIDTHxHEIGHT, each 16..8192, e.g. 1280x800", value)
    if "--without" in last:  # the harness: --modules (default all), then --without; the last of each counts
        on = ctl.module_names if last.get("--modules", "all") == "all" else last["--modules"].split(",")
        off = ctl.module_names if last["--without"] == "all" else last["--without"].split(",")
        if not [m for m in on if m not in off]:
            checks.refuse(HarnessError, None, "--without", "a list that leaves at least one module of --modules on",
                          got=f"got {checks.show(last['--without'])} with --modules {checks.show(last.get('--modules', 'all'))}: "
                          "mask 0, every module off")
    if "--bench" in given and last.get("--engine", "mujoco") != "mujoco":
        checks.refuse(HarnessError, None, "--bench", "left out with --engine bullet (it replays the torques through "
                      "plain mj_step; the report's physics_ns times any engine)", got="got both")
    for a, b, why in (("--view", "--realtime", "--view runs against the wall clock already"),
                      ("--view", "--bench", "--bench times the headless loop"),
                      ("--bench", "--realtime", "--bench runs as fast as possible")):
        if a in given and b in given:
            checks.refuse(HarnessError, None, b, f"left out with {a} ({why})", got="got both")
    for name in ("--frames", "--screenshot"):
        if name in given and "--view" not in given:
            checks.refuse(HarnessError, None, name, "given with --view", got="got it without")
    if "--screenshot" in given and "--frames" not in given:
        checks.refuse(HarnessError, None, "--screenshot", "given with --frames N (the frame to save)", got="got it without")


def check_output_folder(text: str, option: str) -> None:
    """A folder to write frames into: an existing folder, or one whose nearest existing parent is writable."""
    p = Path(text)
    if not text or "\0" in text or (p.exists() and not p.is_dir()):
        checks.refuse(HarnessError, None, option, "a folder (made if missing)", text)
    q = p if p.exists() else next((a for a in p.absolute().parents if a.exists()), Path("/"))
    if not q.is_dir() or not os.access(q, os.W_OK | os.X_OK):
        checks.refuse(HarnessError, None, option, "a folder that can be written", text)


def check_run(run_arg, args) -> None:
    """check_options for RUN's controller: loads it (and its spec) without building anything."""
    path = controller_path(run_arg)
    ctl = ctlmod.load(path)
    t = tasks(ctl, path)
    check_joints(ctl, path, t.model)
    check_options(args, ctl, t)
    if t.note:  # after the checks: a refusal stays one line
        print(f"ontogeny harness: note: {path}: {t.note}", file=sys.stderr)


# --- rendering ---------------------------------------------------------------------------

def parse_size(size: str) -> tuple[int, int]:
    try:
        w, h = (int(x) for x in size.lower().split("x"))
    except ValueError:
        raise HarnessError(f"--size {size!r}: expected WIDTHxHEIGHT, e.g. 640x480") from None
    if not (16 <= w <= 4096 and 16 <= h <= 4096):
        raise HarnessError(f"--size {size!r}: width and height should be 16-4096")
    return w, h


def record_frames(b: Build, out: Path, args: list, size: str = "640x480", fps: int | None = None) -> int:
    """Run the headless harness with a trajectory, then draw it into out/frame_NNNNN.png."""
    w, h = parse_size(size)
    args = list(args)
    if fps is not None:
        args += ["--fps", str(fps)]
    out.mkdir(parents=True, exist_ok=True)
    traj = out / "trajectory.npy"
    sys.stdout.flush()
    r = run(b, [*args, "--trajectory", traj])
    if r.returncode != 0:
        return r.returncode
    model = b.tasks.model
    for i, a in enumerate(args):
        if a == "--model" and i + 1 < len(args):
            model = Path(args[i + 1])
        elif a.startswith("--model="):
            model = Path(a.split("=", 1)[1])
    errors = []
    for backend in ("egl", "osmesa"):
        env = dict(os.environ, MUJOCO_GL=backend, PYOPENGL_PLATFORM=backend)
        p = subprocess.run([sys.executable, "-m", "ontogeny.harness.driver", "draw", str(model), str(traj), str(out),
                            str(w), str(h)], env=env, capture_output=True, text=True)
        if p.returncode == 0:
            print(p.stdout.strip())
            return 0
        errors.append(f"MUJOCO_GL={backend}: {(p.stderr.strip().splitlines() or ['failed'])[-1]}")
    raise HarnessError("rendering needs EGL or OSMesa (Debian: libegl1 and libgl1-mesa-dri, or libosmesa6); "
                       + "; ".join(errors))


def draw(model_file: str, traj_file: str, out_dir: str, width: int, height: int) -> int:
    """Draw a harness trajectory (the child process `render` starts, with MUJOCO_GL set)."""
    import mujoco
    import numpy as np
    from matplotlib import image

    m = mujoco.MjModel.from_xml_path(model_file)
    m.vis.global_.offwidth = max(m.vis.global_.offwidth, width)
    m.vis.global_.offheight = max(m.vis.global_.offheight, height)
    d = mujoco.MjData(m)
    rows = np.load(traj_file)
    renderer = mujoco.Renderer(m, height, width)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = m.body("pelvis").id
    cam.distance, cam.azimuth, cam.elevation = 3.2, 135.0, -12.0
    out = Path(out_dir)
    for old in out.glob("frame_*.png"):
        old.unlink()
    for k, row in enumerate(rows):
        d.qpos[:] = row[6:6 + m.nq]
        mujoco.mj_forward(m, d)
        renderer.update_scene(d, camera=cam)
        scn = renderer.scene
        if row[1] > 0.5 and scn.ngeom < scn.maxgeom:  # reaching: the goal as a green ball
            mujoco.mjv_initGeom(scn.geoms[scn.ngeom], mujoco.mjtGeom.mjGEOM_SPHERE, np.array([0.04, 0, 0]),
                                np.array(row[3:6]), np.eye(3).ravel(), np.array([0.2, 0.9, 0.2, 0.8], np.float32))
            scn.ngeom += 1
        image.imsave(out / f"frame_{k:05d}.png", renderer.render())
    renderer.close()
    print(f"render: {len(rows)} frames ({width}x{height}) in {out}")
    return 0


# --- the benchmark -----------------------------------------------------------------------

def default_bench_controller() -> Path:
    """The shipped standing controller (package data); a checkout without it falls back on tests/c's."""
    if SHIPPED["standing"].is_file() or not IN_CHECKOUT:
        return SHIPPED["standing"]
    return REPO_DIR / "tests" / "c" / "gen_trained_controller.json"


def bench(run_arg=None, duration: float = 4.0, repeats: int = 15) -> dict:
    """Harness steps/s (controller in the loop) against plain mj_step on the same torques."""
    path = controller_path(run_arg) if run_arg else default_bench_controller()
    checks.number(duration, HarnessError, None, "--duration", lo=0.0, hi=3600.0, lo_open=True)
    b = build(path, view=False)
    rep = run_json(b, ["--bench", repeats, "--duration", duration])
    return {"controller": str(path), "report": rep}


def format_bench(r: dict) -> str:
    rep = r["report"]
    bm, t, run_ = rep["benchmark"], rep["timing"], rep["run"]
    lines = [
        f"harness benchmark: {r['controller']}",
        f"  {run_['steps']} physics steps ({run_['duration_s']:g} s at {run_['physics_hz']:g} Hz, control "
        f"{run_['control_hz']:g} Hz), best of {bm['repeats']}, one thread",
        f"  {'harness (controller, sensors, objectives, timing), steps/s':<60}{bm['harness_steps_per_s']:>14,.0f}",
        f"  {'plain mj_step on the same torques, steps/s':<60}{bm['mj_step_steps_per_s']:>14,.0f}",
        f"  {'harness / mj_step, best against best (target >= 0.95)':<60}{bm['ratio']:>14.3f}",
        f"  {'harness / mj_step, median of back-to-back pairs':<60}{bm['ratio_median_paired']:>14.3f}",
        f"  {'same final state (replay identical)':<60}{str(bm['replay_identical']):>14}",
        f"  {'CPU time the hypervisor stole meanwhile, ms (of ' + format(bm['wall_ms'], '.0f') + ' ms wall)':<60}"
        f"{'unknown' if bm['steal_ms'] is None else format(bm['steal_ms'], '.0f'):>14}",
        f"  {'physics share of a harness tick, p50 (steal-proof estimate)':<60}"
        f"{t['physics_ns']['p50'] / t['tick_ns']['p50']:>14.3f}",
        f"  {'controller per tick p50 / p99, ns':<60}{t['controller_ns']['p50']:>7} /{t['controller_ns']['p99']:>6}",
        f"  {'physics per tick p50 / p99, ns':<60}{t['physics_ns']['p50']:>7} /{t['physics_ns']['p99']:>6}",
        f"  {'allocations during the run':<60}{str(rep['allocations']):>14}",
    ]
    return "\n".join(lines)


def bench_engines(run_arg=None, duration: float = 2.0, repeats: int = 5) -> dict:
    """Physics time per step in MuJoCo and in Bullet, the controller in the loop, side by side:
    repeats pairs of harness runs, one per engine back to back, the report's physics_ns p50 each
    (Bullet's: its step and the mirror into mjData)."""
    path = controller_path(run_arg) if run_arg else default_bench_controller()
    checks.number(duration, HarnessError, None, "--duration", lo=0.0, hi=3600.0, lo_open=True)
    if bullet_flags() is None:
        raise HarnessError(BULLET_MISSING)
    builds = {e: build(path, view=False, engine=e) for e in ENGINES}
    runs = []
    for _ in range(repeats):
        pair = {}
        for e in ENGINES:
            rep = run_json(builds[e], ["--engine", e, "--duration", duration])
            pair[e] = {"physics_ns_p50": rep["timing"]["physics_ns"]["p50"], "fell": rep["behaviour"]["fell"],
                       "steps": rep["run"]["steps"]}
        runs.append(pair)
    med = {e: statistics.median(r[e]["physics_ns_p50"] for r in runs) for e in ENGINES}
    ratios = [r["bullet"]["physics_ns_p50"] / r["mujoco"]["physics_ns_p50"] for r in runs]
    return {"controller": str(path), "duration_s": duration, "repeats": repeats, "runs": runs,
            "physics_ns_p50_median": med, "ratio_median_paired": statistics.median(ratios),
            "ratio_min": min(ratios), "ratio_max": max(ratios)}


def format_bench_engines(r: dict) -> str:
    med = r["physics_ns_p50_median"]
    steps = r["runs"][0]["mujoco"]["steps"]
    fell = {e: sum(x[e]["fell"] for x in r["runs"]) for e in ENGINES}
    return "\n".join([
        f"engines benchmark: {r['controller']}",
        f"  {r['repeats']} pairs of harness runs ({steps} physics steps, {r['duration_s']:g} s each), MuJoCo then Bullet, "
        f"one thread each",
        f"  {'MuJoCo physics per step (mj_step1 + mj_step2), p50, median, us':<64}{med['mujoco'] / 1000:>10.1f}",
        f"  {'Bullet physics per step (its step + the mirror), p50, median, us':<64}{med['bullet'] / 1000:>10.1f}",
        f"  {'Bullet / MuJoCo, median of back-to-back pairs (aim: <= 2)':<64}{r['ratio_median_paired']:>10.1f}",
        f"  {'Bullet / MuJoCo, smallest and largest pair':<64}{r['ratio_min']:>5.1f} {r['ratio_max']:>4.1f}",
        f"  {'runs that fell, MuJoCo / Bullet':<64}{fell['mujoco']:>5} {fell['bullet']:>4}",
    ])


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) == 6 and argv[0] == "draw":
        return draw(argv[1], argv[2], argv[3], int(argv[4]), int(argv[5]))
    print("usage: python -m ontogeny.harness.driver draw MODEL TRAJECTORY.npy OUT_DIR WIDTH HEIGHT "
          "(use `ontogeny harness` / `ontogeny render`)", file=sys.stderr)
    return 2


if __name__ == "__main__":  # one line for a refusal or a bug, as `ontogeny` does
    from ontogeny.core import front_door

    sys.exit(front_door.guarded("python -m ontogeny.harness.driver", main))
