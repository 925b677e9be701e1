"""`ontogeny codegen`: controller.json -> allocation-free, reentrant C through CasADi.

    ontogeny codegen RUN/controller.json --out DIR [--prefix NAME] [--real double|float]

writes into DIR:

    <prefix>.h, <prefix>.c   the controller: network step (control rate), PD step (physics
                             rate), sensing, the reach state machine, the model check, name
                             tables and the contract's constants; C99, also compiles as C++
    <prefix>_mujoco.h        header-only MuJoCo adapter (optional): one call per physics tick
    example_mujoco.c         one character in MuJoCo, one JSON line (the harness's trajectory)
    example_mujoco_many.cpp  C++17: many characters in MuJoCo in a fixed-timestep game loop
    <model>.xml              the MJCF it was trained on (when it names no other file)
    CMakeLists.txt           a static library target <prefix> (add_subdirectory), <prefix>_mujoco
                             where MuJoCo is found (MUJOCO_DIR) and, built on its own, the examples
    Makefile                 the same for plain make: lib<prefix>.a, `make examples MUJOCO_DIR=...`

The contract's constants (standing COM height, rest hand, reach task, fall rules, model
hashes and mass) come from the spec and model the controller was trained on
(ontogeny.generator.model_contract); the sensing and reach C from
ontogeny.generator.templates_sensing, the text runtime_c/ont_sense.c is rendered from.

The network and the PD are CasADi SX graphs (ontogeny.generator.casadi_graph, which explains how they
are kept bit-identical to runtime_c's interpreter); the API around CasADi's functions and the
tables are written here (ontogeny.generator.templates). Nothing is written to DIR unless every file
was made: the prefix and DIR are checked first (check_prefix, check_out), a malformed
controller.json is refused (ontogeny.core.controller.ControllerError, naming file and key), and
the files are staged in a hidden folder and moved into place, all or nothing (write_files).
"""

from __future__ import annotations

import keyword
import os
import re
import secrets
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ontogeny import __version__
from ontogeny.core import checks, controller

from . import casadi_graph, model_contract, templates, templates_build, templates_mujoco, templates_mujoco_examples

REALS = ("double", "float")
DEFAULT_PREFIX = "ontogeny"

# C and C++ keywords and names a prefix must not take (the prefix names the files, the
# functions <prefix>_..., the macros <PREFIX>_... and the library target).
_RESERVED = {
    "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else", "enum",
    "extern", "float", "for", "goto", "if", "inline", "int", "long", "register", "restrict", "return",
    "short", "signed", "sizeof", "static", "struct", "switch", "typedef", "union", "unsigned", "void",
    "volatile", "while", "bool", "class", "delete", "new", "namespace", "operator", "private", "public",
    "protected", "template", "this", "throw", "try", "catch", "virtual", "using", "friend", "typename",
    "casadi", "example_engine", "example_mujoco", "main", "m", "std",
    "mj", "mju", "mjv", "mjr", "mjui", "mjs", "mjc",  # MuJoCo's name spaces: <prefix>_mujoco.h includes mujoco.h
    # standard header names: <prefix>.h must not shadow one
    "assert", "complex", "ctype", "errno", "fenv", "float", "inttypes", "iso646", "limits", "locale", "math",
    "setjmp", "signal", "stdalign", "stdarg", "stdatomic", "stdbool", "stddef", "stdint", "stdio", "stdlib",
    "stdnoreturn", "string", "tgmath", "threads", "time", "uchar", "wchar", "wctype",
}
# Target names CMake reserves (policy CMP0037) or its generators make: add_library(<prefix>)
# would be refused. Compared case-insensitively (Visual Studio's ALL_BUILD, INSTALL, ...).
_CMAKE_RESERVED = {
    "all", "clean", "help", "install", "test", "package", "package_source", "edit_cache", "rebuild_cache",
    "list_install_components", "preinstall", "depend", "all_build", "zero_check", "run_tests",
    "experimental", "nightly", "continuous", "nightlymemorycheck",
    "example", "example_mujoco_many",  # the output's own targets: example_mujoco (= "example" + _mujoco), ...
}



class CodegenError(ValueError):
    """A request the generator refuses (bad prefix, unusable output folder, unsupported controller)."""


def check_prefix(prefix: str) -> str:
    if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,39}", prefix or "") or "__" in prefix or prefix.endswith("_"):
        raise CodegenError(f"--prefix {prefix!r}: should be a C identifier of 1-40 letters, digits and single "
                           "underscores, starting with a letter")
    if prefix.lower() in _RESERVED or keyword.iskeyword(prefix):
        raise CodegenError(f"--prefix {prefix!r}: a C/C++ keyword or a name the output already uses")
    if prefix.lower().startswith("casadi"):
        raise CodegenError(f"--prefix {prefix!r}: should not start with 'casadi' (CasADi's own names)")
    if prefix.lower() in _CMAKE_RESERVED:
        raise CodegenError(f"--prefix {prefix!r}: a target name CMake reserves (all, clean, help, install, test, ...)")
    return prefix


def identifier(name: str) -> str:
    """A name as the tail of a C macro: upper case, anything else than [A-Z0-9] as '_'."""
    ident = re.sub(r"[^A-Za-z0-9]+", "_", str(name)).strip("_").upper()
    return ident if ident and not ident[0].isdigit() else f"N{ident}"


def unique_identifiers(names) -> list[str]:
    """identifier() of each name, made unique: a name whose identifier an earlier one took gets
    _<its index> appended, and more (_2, _3, ...) until the result is no other name's
    identifier either (["q_2", "q", "q "] -> Q_2, Q, Q_2_2)."""
    idents = [identifier(n) for n in names]
    taken = set(idents)
    out, seen = [], set()
    for k, ident in enumerate(idents):
        if ident in seen:
            base, n = f"{ident}_{k}", 1
            ident = base
            while ident in taken:
                n += 1
                ident = f"{base}_{n}"
            taken.add(ident)
        seen.add(ident)
        out.append(ident)
    return out


@dataclass
class Spec:
    """Everything the templates need, checked and in C-ready form."""

    prefix: str
    upper: str
    real: str
    c: controller.Controller
    module_names: list
    module_bits: list
    module_idents: list
    input_idents: list
    joint_idents: list
    network_body: str
    pd_body: str
    source_name: str
    hash: str
    contract: "model_contract.ModelContract | None" = None  # the model, sensing and reach constants
    motor_layer: object = None  # the evolved lower motor layer it was trained through (motor_layer.MotorLayer), or None
    casadi_version: str = casadi_graph.CASADI_VERSION
    ontogeny_version: str = __version__

    @property
    def mask_all(self) -> int:
        mask = 0
        for b in self.module_bits:
            mask |= b
        return mask


def make_spec(c: controller.Controller, prefix: str = DEFAULT_PREFIX, real: str = "double",
              source_name: str = "controller.json", controller_path=None) -> Spec:
    prefix = check_prefix(prefix)
    if real not in REALS:
        raise CodegenError(f"--real {real!r}: should be one of {', '.join(REALS)}")
    if not c.modules:
        raise CodegenError(f"{source_name}: key 'modules' is empty; a controller needs at least one module")
    if c.net.noutput < 1:
        raise CodegenError(f"{source_name}: key 'outputs' is empty; a controller needs at least one joint")
    if c.net.noutput >= 0x10000 or c.net.ninput >= 0x10000:
        raise CodegenError(f"{source_name}: more than 65535 inputs or joints; the status codes cannot index them")
    for key, names in (("inputs", [i["name"] for i in c.inputs]), ("outputs", [o["name"] for o in c.outputs]),
                       ("modules", [m["name"] for m in c.modules])):
        for k, name in enumerate(names):  # controller.load refuses these; a Controller made in code may not be
            if not isinstance(name, str) or not 0 < len(name.encode("utf-8", "replace")) <= checks.NAME_MAX_BYTES:
                raise CodegenError(f"{source_name}: key '{key}[{k}].name' should be a name of 1..{checks.NAME_MAX_BYTES} "
                                   f"bytes (the width of the C name tables), got {checks.show(name)}")
    if real == "float":
        values = np.concatenate([c.net.link_w, [v for o in c.outputs for v in (o["lo"], o["rest"], o["hi"], o["kp"], o["kv"])],
                                 [c.tau_max]])
        with np.errstate(over="ignore"):
            big = np.flatnonzero(~np.isfinite(values.astype(np.float32)))
        if big.size:
            raise CodegenError(f"{source_name}: a weight or joint constant ({values[big[0]]!r}) is beyond float range; "
                               "generate with --real double")
    modules = sorted(c.modules, key=lambda m: m["index"])
    graphs = casadi_graph.build(c, real)
    bodies = casadi_graph.function_bodies(casadi_graph.casadi_source(graphs, real), prefix, real)
    return Spec(
        prefix=prefix, upper=prefix.upper(), real=real, c=c,
        module_names=[m["name"] for m in modules], module_bits=[1 << m["index"] for m in modules],
        module_idents=unique_identifiers(m["name"] for m in modules),
        input_idents=unique_identifiers(i["name"] for i in c.inputs),
        joint_idents=unique_identifiers(o["name"] for o in c.outputs),
        network_body=bodies["network"], pd_body=bodies["pd"], source_name=source_name,
        hash=c.compute_hash(),  # what controller.json's 'hash' holds (load checks they agree)
        contract=_contract(c, source_name, controller_path),
        motor_layer=_motor_layer(c, source_name, controller_path),
    )


def _motor_layer(c, source_name, controller_path):
    from ontogeny.train import controller_task

    try:
        return controller_task.motor_layer(c, controller_path)
    except Exception as exc:  # noqa: BLE001 - the spec's motor_layer file: say which
        raise CodegenError(f"{controller_path or source_name}: the motor layer it was trained through: {exc}") from None


def _contract(c, source_name, controller_path):
    try:
        return model_contract.for_controller(c, controller_path)
    except Exception as exc:  # noqa: BLE001 - the spec or the model: say which file
        raise CodegenError(f"{controller_path or source_name}: the model or spec it was trained on: {exc}") from None


def output_names(prefix: str) -> list[str]:
    """The files codegen always writes for a prefix (render may add the model's MJCF)."""
    return [f"{prefix}.h", f"{prefix}.c", "CMakeLists.txt", "Makefile", f"{prefix}_mujoco.h", "example_mujoco.c",
            "example_mujoco_many.cpp"]


def render(c: controller.Controller, prefix: str = DEFAULT_PREFIX, real: str = "double",
           source_name: str = "controller.json", controller_path=None) -> dict[str, str]:
    """Every output file, name -> text, in memory (nothing is written)."""
    spec = make_spec(c, prefix, real, source_name, controller_path)
    return {
        f"{spec.prefix}.h": templates.header(spec),
        f"{spec.prefix}.c": templates.source(spec),
        "CMakeLists.txt": templates_build.cmake(spec),
        "Makefile": templates_build.makefile(spec),
        f"{spec.prefix}_mujoco.h": templates_mujoco.adapter(spec),
        "example_mujoco.c": templates_mujoco_examples.example_one(spec),
        "example_mujoco_many.cpp": templates_mujoco_examples.example_many(spec),
        **_model_copy(spec),
    }


def _model_copy(spec) -> dict:
    """The MJCF the controller was trained on, beside the code, when it stands alone."""
    k = spec.contract
    reserved = {f"{spec.prefix}.h", f"{spec.prefix}.c", f"{spec.prefix}_mujoco.h", "CMakeLists.txt", "Makefile",
                "example_mujoco.c", "example_mujoco_many.cpp"}
    if k.model_text is None or k.model_file in reserved or not re.fullmatch(r"[\w.-]+\.xml", k.model_file):
        return {}
    return {k.model_file: k.model_text}


def _refuse_path(out_dir: Path, what: str):
    raise CodegenError(f"--out {out_dir}: {what}")


def check_out(out_dir, names=()) -> list[Path]:
    """Refuse an output folder that cannot take the files, before anything is made or replaced:
    --out or a folder above it is a regular file, a folder to write in is not writable, or
    one of the files to write (names) is a folder there. Returns the folders to make, top first."""
    out_dir = Path(out_dir)
    missing, p = [], out_dir.absolute()
    while not p.exists() and not p.is_symlink():
        missing.append(p)
        p = p.parent
    if not p.is_dir():
        _refuse_path(out_dir, "exists and is not a folder" if not missing else f"{p} is a file, not a folder")
    if not os.access(p, os.W_OK | os.X_OK):
        _refuse_path(out_dir, f"cannot write in {p} (permission denied)")
    if not missing:
        for name in names:
            target = out_dir / name
            if target.is_dir() and not target.is_symlink():
                _refuse_path(out_dir, f"{name} there is a folder; the generator writes a file of that name")
    return missing[::-1]


def _stage_name(folder: Path, name: str) -> Path:
    return folder / f".{name}.codegen-{os.getpid()}-{secrets.token_hex(4)}"


def write_files(files: dict[str, str], out_dir: Path) -> list[Path]:
    """Write files into out_dir all or nothing: every check first (check_out), then the files
    staged in a hidden folder and moved into place. A new out_dir (and any missing folder
    above it) is made with the umask's permissions, and appears complete in one rename; in
    an existing out_dir each file is replaced by an atomic rename, the files it replaces kept
    until all are in place and put back if any move fails. Other files in out_dir are left alone."""
    out_dir = Path(out_dir)
    made = []
    try:
        missing = check_out(out_dir, files)
        for folder in missing[:-1]:
            os.mkdir(folder)  # default mode 0o777: the umask decides, as for mkdir(1)
            made.append(folder)
        home = out_dir.absolute().parent if missing else out_dir
        stage = _stage_name(home, out_dir.name)
        os.mkdir(stage)
    except OSError as exc:
        for folder in reversed(made):
            os.rmdir(folder)
        raise CodegenError(f"--out {out_dir}: {exc.strerror or exc}") from None
    try:
        for name, text in files.items():
            with open(stage / name, "w", newline="\n", encoding="utf-8") as f:
                f.write(text)
                f.flush()
                os.fsync(f.fileno())
        if missing:
            os.rename(stage, out_dir)
        else:
            _replace_all(stage, out_dir, list(files))
    except OSError as exc:
        for folder in reversed(made):
            shutil.rmtree(folder, ignore_errors=True)
        raise CodegenError(f"--out {out_dir}: nothing was changed: {exc.strerror or exc}"
                           + (f" ({exc.filename})" if exc.filename else "")) from None
    finally:
        if stage.exists():
            shutil.rmtree(stage, ignore_errors=True)
    return [out_dir / name for name in files]


def _replace_all(stage: Path, out_dir: Path, names: list[str]) -> None:
    """Move stage/NAME over out_dir/NAME for every name, or (on an error) leave out_dir as it was."""
    old = stage / ".old"
    os.mkdir(old)
    kept, placed = [], []
    try:
        for name in names:
            if os.path.lexists(out_dir / name):
                os.replace(out_dir / name, old / name)
                kept.append(name)
        for name in names:
            os.replace(stage / name, out_dir / name)
            placed.append(name)
    except BaseException:  # an OSError, or Ctrl-C between two moves
        for name in placed:
            os.unlink(out_dir / name)
        for name in kept:
            os.replace(old / name, out_dir / name)
        raise


def generate(controller_path, out_dir, prefix: str = DEFAULT_PREFIX, real: str = "double") -> list[Path]:
    """Load and check controller_path, make every file, then write them into out_dir."""
    prefix = check_prefix(prefix)
    if real not in REALS:
        raise CodegenError(f"--real {real!r}: should be one of {', '.join(REALS)}")
    out_dir = Path(out_dir)
    check_out(out_dir, output_names(prefix))  # refused before the controller is even read
    c = controller.load(controller_path)
    files = render(c, prefix, real, source_name=Path(controller_path).name, controller_path=controller_path)
    return write_files(files, out_dir)
