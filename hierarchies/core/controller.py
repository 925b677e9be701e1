"""controller.json: a trained controller, the file the generator reads and a user archives.

Format (format_version 1); every key is required unless marked optional, and a key not
listed is refused (except in modules, which may carry further results):

    format              "ontogeny-controller"
    format_version      1
    hash                sha256 of the canonical JSON of {inputs, outputs, tau_max,
                        sigmoid_slope, rates, modules[].name, network}: what the C depends on
    versions            {name: version} strings, e.g. {ontogeny, mujoco, neat_python}
    model               {file, sha256}: the MJCF the controller was trained on; where a file
                        of that name with that sha256 lies beside controller.json or among the
                        shipped models, outputs[].name must be its DoF, in actuator order
    rates               {physics_hz, control_hz}: 0 < physics_hz <= 100 kHz, and control_hz
                        divides it into at most 10,000 physics steps per control step
    sigmoid_slope       4.924273 (Eq. 2.1)
    tau_max             200.0 (Nm), in (0, 1e5]
    inputs              [{name, scale, unit}] in input order (ontogeny.core.contract); scale in
                        [1e-6, 1e6], unit at most 32 of [A-Za-z0-9/^*. -] or ""
    outputs             [{name, lo, rest, hi, kp, kv}] in actuator order, 1..1024 joints;
                        -100 <= lo <= rest <= hi <= 100 (rad), kp in [0, 1e6], kv in [0, 1e5]
    modules             [{name, index, depends_on, ...results}], 1..32; index 0..31 unique;
                        depends_on names other modules, no cycle; results (optional):
                        generations, evaluations, population, hidden, links (integers >= 0),
                        wall_s (>= 0), fitness, fraction, threshold, validation_fraction (numbers),
                        reached (bool)
    spec                {name, sha256, text} (optional): the hierarchy spec it came from
    network             the merged flat network (ontogeny.core.network.FlatNet):
                        ninput, noutput, first_link, link_src, link_w, link_module,
                        output_node, node_module, node_key; |link_w| <= 1e6, indices int32

Names (joints, module names, versions, spec name) are printable, 1..255 UTF-8 bytes
(ontogeny.core.checks.NAME_MAX_BYTES), unique where they name things; module names are
identifiers. Numbers are never bools or strings and always finite; the ranges (constants
below) lie far beyond any real humanoid's and keep every value the generated C computes from
them finite, in float too. Documents nested deeper than 64 levels are refused.

Floats are written with Python's repr, which round-trips exactly, so a loaded network
computes the same bits as the one that was trained.
"""

from __future__ import annotations

import errno
import hashlib
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ontogeny import __version__
from ontogeny.core import checks, contract
from ontogeny.core.network import MAX_MODULES, FlatNet, NetworkError

FORMAT = "ontogeny-controller"
FORMAT_VERSION = 1


class ControllerError(ValueError):
    """A controller file that is missing, malformed or foreign; the message names file and key."""


@dataclass
class Controller:
    net: FlatNet
    inputs: list  # [{name, scale, unit}]
    outputs: list  # [{name, lo, rest, hi, kp, kv}]
    modules: list  # [{name, index, depends_on, ...}]
    physics_hz: float
    control_hz: float
    tau_max: float = contract.TAU_MAX
    sigmoid_slope: float = contract.SIGMOID_SLOPE
    versions: dict = field(default_factory=dict)
    model: dict = field(default_factory=dict)
    spec: dict | None = None
    hash: str = ""
    reflex: dict | None = None  # the step reflex (ontogeny.core.reflex), played on top of the network
    step: dict | None = None  # the stepper (ontogeny.core.stepper), after the network and the reflex

    @property
    def output_names(self) -> list[str]:
        return [o["name"] for o in self.outputs]

    @property
    def module_names(self) -> list[str]:
        return [m["name"] for m in sorted(self.modules, key=lambda m: m["index"])]

    def mask_of(self, names) -> int:
        """Module mask with the named modules on."""
        index = {m["name"]: m["index"] for m in self.modules}
        mask = 0
        for n in names:
            if n not in index:
                raise ControllerError(f"no module named {n!r}; the controller has {', '.join(index)}")
            mask |= 1 << index[n]
        return mask

    def network_json(self) -> dict:
        n = self.net
        return {
            "ninput": n.ninput,
            "noutput": n.noutput,
            "first_link": n.first_link.tolist(),
            "link_src": n.link_src.tolist(),
            "link_w": n.link_w.tolist(),
            "link_module": n.link_module.tolist(),
            "output_node": n.output_node.tolist(),
            "node_module": (n.node_module.tolist() if n.node_module is not None else [-1] * n.nnode),
            "node_key": [k if isinstance(k, int) else str(k) for k in (n.node_key or range(n.nnode))],
        }

    def compute_hash(self) -> str:
        core = {
            "inputs": self.inputs,
            "outputs": self.outputs,
            "tau_max": self.tau_max,
            "sigmoid_slope": self.sigmoid_slope,
            "rates": {"physics_hz": self.physics_hz, "control_hz": self.control_hz},
            "modules": [m["name"] for m in sorted(self.modules, key=lambda m: m["index"])],
            "network": self.network_json(),
        }
        if self.reflex is not None:  # absent from older files: their hashes stay
            core["reflex"] = self.reflex
        if self.step is not None:  # likewise
            core["step"] = self.step
        return hashlib.sha256(json.dumps(core, sort_keys=True, separators=(",", ":")).encode()).hexdigest()

    def to_json(self) -> dict:
        self.hash = self.compute_hash()
        doc = {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "hash": self.hash,
            "versions": self.versions,
            "model": self.model,
            "rates": {"physics_hz": self.physics_hz, "control_hz": self.control_hz},
            "sigmoid_slope": self.sigmoid_slope,
            "tau_max": self.tau_max,
            "inputs": self.inputs,
            "outputs": self.outputs,
            "modules": self.modules,
            "network": self.network_json(),
        }
        if self.spec is not None:
            doc["spec"] = self.spec
        if self.reflex is not None:
            doc["reflex"] = self.reflex
        if self.step is not None:
            doc["step"] = self.step
        return doc


def default_inputs(n: int = contract.NINPUT_THESIS) -> list:
    """The first n inputs of the contract, with their scales and units."""
    units = contract.INPUT_UNITS
    return [{"name": name, "scale": units[name][1], "unit": units[name][0]} for name in contract.INPUT_NAMES[:n]]


def current_versions() -> dict:
    import mujoco
    from importlib.metadata import version

    return {"ontogeny": __version__, "mujoco": mujoco.__version__, "neat_python": version("neat-python")}


def write_atomic(path: Path, data: str | bytes) -> None:
    """Write text or bytes to path atomically: a temporary file in the same folder, then rename.
    A path that is (or links to) a device, a folder or another special file is refused: the rename
    would replace it (as root, /dev/full itself)."""
    path = Path(path)
    real = Path(os.path.realpath(path))
    if real.exists() and not real.is_file():
        raise OSError(errno.EINVAL, "not a regular file (a device, a folder or another special file): refusing to replace it", str(path))
    path = real  # a link is written through, not replaced
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; a user's file gets the usual mode
        with os.fdopen(fd, "wb" if isinstance(data, bytes) else "w") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def save(controller: Controller, path: Path) -> None:
    """Write controller.json; what load would refuse is refused here, and nothing is written."""
    try:
        text = json.dumps(controller.to_json(), indent=1, allow_nan=False)
    except ValueError:
        raise ControllerError(f"{path}: the controller holds a NaN or infinite number; not written") from None
    from_json(json.loads(text), Path(path))
    write_atomic(Path(path), text + "\n")


# Ranges every number must fall in (checks.number): far beyond what a real humanoid reaches,
# close enough that nothing computed from them in the generated C (float build included)
# can overflow or become a constant the compiler rejects.
PHYSICS_HZ_MAX = 100_000.0  # a 10 us step; MuJoCo humanoids run at 100 Hz..2 kHz
CONTROL_EVERY_MAX = 10_000  # physics steps per control step (CONTROL_EVERY, a small integer)
TAU_MAX_MAX = 100_000.0  # Nm; a human hip or knee peaks near 300 Nm
ANGLE_MAX = 100.0  # rad, |lo|, |rest|, |hi|: a hinge's range lies within +-2 pi; 100 keeps
#                    hi - lo and every target lo + s (hi - lo) small and finite in float too
KP_MAX = 1e6  # Nm/rad; the stiffest joint trained here is 1000 (DeepMimic's chest)
KV_MAX = 1e5  # Nm s/rad; critical damping of KP_MAX is 2000
SCALE_MIN, SCALE_MAX = 1e-6, 1e6  # physical units per unit of network input
WEIGHT_MAX = 1e6  # |link weight|; NEAT clamps weights to +-30, the sigmoid saturates at |z| 60
MAX_JOINTS = 1024
# Trained networks hold a few hundred links; the generated C is straight-line code whose compile
# time grows with the link count (100,000 links: a 5 MB source that gcc had not compiled after
# 5 minutes), so the format stops well before a controller becomes unbuildable.
MAX_NODES = 20_000
MAX_LINKS = 20_000
PHYSICS_HZ_MIN = 1.0  # a 1 s step; 1/physics_hz is the step every C side computes
TAU_MIN = 1e-3  # Nm; below this no joint of a character can move
SPEC_TEXT_MAX_BYTES = 1 << 20
UNIT_PATTERN = r"[A-Za-z0-9/^*. -]{0,32}"
TOP_KEYS = {"format", "format_version", "hash", "versions", "model", "rates", "sigmoid_slope", "tau_max", "inputs",
            "outputs", "modules", "spec", "network", "reflex", "step"}
NETWORK_KEYS = {"ninput", "noutput", "first_link", "link_src", "link_w", "link_module", "output_node", "node_module",
                "node_key"}
# Optional per-module results, key -> check; modules may carry others (the trainer adds them,
# nothing here reads them). Every other object refuses a key it does not know.
MODULE_RESULTS = {
    "generations": "count", "evaluations": "count", "hidden": "count", "links": "count",
    "population": "count", "wall_s": "seconds", "fitness": "real", "fraction": "real",
    "threshold": "real", "reached": "bool", "validation_fraction": "real",
}


def _model_dofs(doc_path: Path, model_doc: dict) -> list | None:
    """The DoF names of the model controller.json names, where that model is found (beside
    the file or among the shipped models) with the same sha256; None where it is not."""
    from ontogeny.core.paths import MODELS_DIR

    for folder in (Path(doc_path).parent, MODELS_DIR):
        candidate = folder / model_doc["file"]
        try:
            if candidate.is_file() and hashlib.sha256(candidate.read_bytes()).hexdigest() == model_doc["sha256"]:
                if model_doc["sha256"] not in _DOF_CACHE:
                    from ontogeny.core import model

                    _DOF_CACHE[model_doc["sha256"]] = [d.name for d in model.describe(model.load(candidate)).dofs]
                return _DOF_CACHE[model_doc["sha256"]]
        except (OSError, ValueError):
            continue
    return None


_DOF_CACHE: dict = {}


def from_json(doc, path: Path = Path("<controller>"), *, verify_hash: bool = True) -> Controller:
    """Validate a parsed controller.json and return the Controller (raises ControllerError).

    One pass over every key, in file order, before anything is built: types (a bool is not a
    number, a float is not an integer), finiteness and the ranges above, integers as int32,
    names (length, characters, unique), indices and lengths of the network arrays, the
    model's DoF names where the model is at hand, and last the hash. Each refusal is one line
    naming the file and the key path (ontogeny.core.checks). verify_hash=False skips only the last
    check (tests re-hash edited documents with it)."""
    E = ControllerError
    if isinstance(doc, (list, dict)) and checks.depth(doc) > checks.MAX_DEPTH:
        raise E(f"{path}: nested more than {checks.MAX_DEPTH} levels deep: not a controller file")
    if not isinstance(doc, dict):
        raise E(f"{path}: not a JSON object")
    need = lambda d, key, where="": checks.required(d, key, E, path, where)  # noqa: E731
    if doc.get("format") != FORMAT:
        raise E(f"{path}: key 'format' should be {FORMAT!r}, got {checks.show(doc.get('format'))}: not an Ontogeny controller")
    version = need(doc, "format_version")
    if isinstance(version, bool) or not isinstance(version, int):
        checks.refuse(E, path, "format_version", f"the integer {FORMAT_VERSION}", version)
    if version != FORMAT_VERSION:
        raise E(f"{path}: key 'format_version' should be {FORMAT_VERSION}, got {checks.show(version)}: "
                "unsupported, written by another Ontogeny")
    checks.known_keys(doc, TOP_KEYS, E, path)
    stored = checks.text(need(doc, "hash"), E, path, "hash", pattern=checks.SHA256_PATTERN,
                         what="a sha256 (64 lower-case hex digits)")

    versions = checks.mapping(need(doc, "versions"), E, path, "versions")
    if len(versions) > 32:  # they are written into the generated header's first comment
        checks.refuse(E, path, "versions", "an object of at most 32 names", got=f"got {len(versions)}")
    for k, v in versions.items():
        checks.printable(k, E, path, "versions", max_bytes=64)
        checks.printable(v, E, path, f"versions.{k}", max_bytes=64)
    model_doc = checks.mapping(need(doc, "model"), E, path, "model")
    checks.known_keys(model_doc, {"file", "sha256"}, E, path, "model.")
    checks.printable(need(model_doc, "file", "model."), E, path, "model.file")
    if "/" in model_doc["file"] or "\\" in model_doc["file"] or not model_doc["file"].endswith(".xml"):
        checks.refuse(E, path, "model.file", "an MJCF file name (NAME.xml, without folders)", model_doc["file"])
    checks.text(need(model_doc, "sha256", "model."), E, path, "model.sha256", pattern=checks.SHA256_PATTERN,
                what="a sha256 (64 lower-case hex digits)")

    rates = checks.mapping(need(doc, "rates"), E, path, "rates")
    checks.known_keys(rates, {"physics_hz", "control_hz"}, E, path, "rates.")
    physics_hz = checks.number(need(rates, "physics_hz", "rates."), E, path, "rates.physics_hz",
                               lo=PHYSICS_HZ_MIN, hi=PHYSICS_HZ_MAX)
    control_hz = checks.number(need(rates, "control_hz", "rates."), E, path, "rates.control_hz",
                               lo=physics_hz / CONTROL_EVERY_MAX, hi=physics_hz)
    every = physics_hz / control_hz
    if abs(every - round(every)) > 1e-9 * every:
        raise E(f"{path}: key 'rates.control_hz' should divide physics_hz {physics_hz!r} "
                f"(at most {CONTROL_EVERY_MAX} physics steps per control step), got {control_hz!r}")
    slope = checks.number(need(doc, "sigmoid_slope"), E, path, "sigmoid_slope")
    if slope != contract.SIGMOID_SLOPE:
        raise E(f"{path}: key 'sigmoid_slope' should be {contract.SIGMOID_SLOPE} (this Ontogeny's), got {slope!r}")
    tau_max = checks.number(need(doc, "tau_max"), E, path, "tau_max", lo=TAU_MIN, hi=TAU_MAX_MAX)

    inputs = checks.array(need(doc, "inputs"), E, path, "inputs", lo=contract.NINPUT_THESIS, hi=contract.NINPUT)
    if len(inputs) not in contract.INPUT_COUNTS:
        checks.refuse(E, path, "inputs", f"a list of {contract.NINPUT_THESIS} inputs (Figure 4.3's) or "
                      f"{contract.NINPUT} (with the recovery inputs)", got=f"got {len(inputs)}")
    for k, i in enumerate(inputs):
        where = f"inputs[{k}]"
        checks.mapping(i, E, path, where)
        checks.known_keys(i, {"name", "scale", "unit"}, E, path, where + ".")
        name = need(i, "name", where + ".")
        if name != contract.INPUT_NAMES[k]:
            checks.refuse(E, path, where + ".name", f"{contract.INPUT_NAMES[k]!r} (inputs in the order "
                          f"{', '.join(contract.INPUT_NAMES)})", name)
        checks.number(need(i, "scale", where + "."), E, path, where + ".scale", lo=SCALE_MIN, hi=SCALE_MAX)
        unit = need(i, "unit", where + ".")
        if unit != "":
            checks.text(unit, E, path, where + ".unit", pattern=UNIT_PATTERN,
                        what="a unit: at most 32 letters, digits, spaces and / ^ * . - (or empty)")

    outputs = checks.array(need(doc, "outputs"), E, path, "outputs", lo=1, hi=MAX_JOINTS)
    for k, o in enumerate(outputs):
        where = f"outputs[{k}]"
        checks.mapping(o, E, path, where)
        checks.known_keys(o, {"name", "lo", "rest", "hi", "kp", "kv"}, E, path, where + ".")
        checks.printable(need(o, "name", where + "."), E, path, where + ".name")
        for key in ("lo", "rest", "hi"):
            o[key] = checks.number(need(o, key, where + "."), E, path, f"{where}.{key}", lo=-ANGLE_MAX, hi=ANGLE_MAX)
        o["kp"] = checks.number(need(o, "kp", where + "."), E, path, where + ".kp", lo=0, hi=KP_MAX)
        o["kv"] = checks.number(need(o, "kv", where + "."), E, path, where + ".kv", lo=0, hi=KV_MAX)
        if not o["lo"] <= o["hi"]:
            checks.refuse(E, path, where + ".hi", f"a number >= lo ({o['lo']!r})", o["hi"])
        if not o["lo"] <= o["rest"] <= o["hi"]:
            checks.refuse(E, path, where + ".rest", f"a number in lo..hi ({o['lo']!r}..{o['hi']!r})", o["rest"])
    checks.unique([o["name"] for o in outputs], E, path, "outputs", "a unique joint name (outputs[].name)")

    modules = checks.array(need(doc, "modules"), E, path, "modules", lo=1, hi=MAX_MODULES)
    for k, m in enumerate(modules):
        where = f"modules[{k}]"
        checks.mapping(m, E, path, where)
        name = checks.text(need(m, "name", where + "."), E, path, where + ".name",
                           what="a module name (letters, digits, _; not starting with a digit), at most "
                                f"{checks.NAME_MAX_BYTES} bytes")
        if not name.isidentifier():
            checks.refuse(E, path, where + ".name", "a module name (letters, digits, _; not starting with a digit)", name)
        checks.integer(need(m, "index", where + "."), E, path, where + ".index", lo=0, hi=MAX_MODULES - 1)
        for key, kind in MODULE_RESULTS.items():
            if key not in m:
                continue
            if kind == "bool":
                checks.boolean(m[key], E, path, f"{where}.{key}")
            elif kind == "count":
                checks.integer(m[key], E, path, f"{where}.{key}", lo=0)
            else:
                checks.number(m[key], E, path, f"{where}.{key}", lo=0 if kind == "seconds" else None)
    checks.unique([m["name"] for m in modules], E, path, "modules", "a unique module name (modules[].name)")
    checks.unique([m["index"] for m in modules], E, path, "modules", "a unique module index (modules[].index)")
    names = {m["name"] for m in modules}
    for k, m in enumerate(modules):
        where = f"modules[{k}].depends_on"
        deps = checks.array(need(m, "depends_on", f"modules[{k}]."), E, path, where, hi=MAX_MODULES)
        for d, dep in enumerate(deps):
            if not isinstance(dep, str) or dep not in names or dep == m["name"]:
                checks.refuse(E, path, f"{where}[{d}]", "the name of another module of this controller", dep)
        checks.unique(deps, E, path, where)
    _check_acyclic(modules, path)

    spec = doc.get("spec")
    if "spec" in doc:
        checks.mapping(spec, E, path, "spec")
        checks.known_keys(spec, {"name", "sha256", "text"}, E, path, "spec.")
        checks.printable(need(spec, "name", "spec."), E, path, "spec.name")
        checks.text(need(spec, "sha256", "spec."), E, path, "spec.sha256", pattern=checks.SHA256_PATTERN,
                    what="a sha256 (64 lower-case hex digits)")
        checks.text(need(spec, "text", "spec."), E, path, "spec.text", max_bytes=SPEC_TEXT_MAX_BYTES)
        if hashlib.sha256(spec["text"].encode("utf-8")).hexdigest() != spec["sha256"]:
            checks.refuse(E, path, "spec.sha256", "the sha256 of spec.text", got="got another (edited or corrupt file)")

    net = _network(checks.mapping(need(doc, "network"), E, path, "network"), inputs, outputs, modules, path)

    dofs = _model_dofs(path, model_doc)
    if dofs is not None:
        check_joint_names([o["name"] for o in outputs], dofs, E, path, f"{model_doc['file']} (same sha256)")

    reflex = None
    if "reflex" in doc:
        from ontogeny.core.reflex import parse as parse_reflex

        reflex = parse_reflex(doc["reflex"], outputs, path, E)
        if not any(i["name"] == "vel_forward" for i in inputs) or not any(i["name"] == "vel_left" for i in inputs):
            checks.refuse(E, path, "reflex", "on a controller whose inputs include vel_forward and vel_left",
                          got="its inputs lack one (the reflex senses the COM velocity)")

    step = None
    if "step" in doc:
        from ontogeny.core.stepper import parse as parse_step

        step = parse_step(doc["step"], outputs, inputs, path, E)

    c = Controller(net=net, inputs=inputs, outputs=outputs, modules=modules, physics_hz=physics_hz,
                   control_hz=control_hz, tau_max=tau_max, sigmoid_slope=slope,
                   versions=versions, model=model_doc, spec=spec, reflex=reflex, step=step)
    c.hash = c.compute_hash()
    if verify_hash and stored != c.hash:
        raise E(f"{path}: key 'hash' does not match the contents (edited or corrupt file)")
    return c


def _check_acyclic(modules: list, path) -> None:
    """depends_on makes no cycle (the hierarchy is trained bottom up)."""
    left = {m["name"]: set(m["depends_on"]) for m in modules}
    while left:
        ready = [n for n, deps in left.items() if not deps & left.keys()]
        if not ready:
            k = next(k for k, m in enumerate(modules) if m["name"] in left)
            checks.refuse(ControllerError, path, f"modules[{k}].depends_on",
                          "names of modules that do not, in turn, depend on this one", modules[k]["depends_on"])
        for n in ready:
            del left[n]


def _network(nj: dict, inputs: list, outputs: list, modules: list, path) -> FlatNet:
    """network: sizes, int32 indices in range, finite weights, acyclic (evaluation order)."""
    E = ControllerError
    need = lambda key: checks.required(nj, key, E, path, "network.")  # noqa: E731
    checks.known_keys(nj, NETWORK_KEYS, E, path, "network.")
    ninput = checks.integer(need("ninput"), E, path, "network.ninput", lo=len(inputs), hi=len(inputs))
    noutput = checks.integer(need("noutput"), E, path, "network.noutput", lo=len(outputs), hi=len(outputs))
    first = checks.array(need("first_link"), E, path, "network.first_link", lo=noutput + 1,
                         hi=MAX_NODES - ninput + 1, what="a list (one more item than evaluated nodes)")
    neval = len(first) - 1
    nnode = ninput + neval
    src = checks.array(need("link_src"), E, path, "network.link_src", hi=MAX_LINKS)
    nlink = len(src)
    w = checks.array(need("link_w"), E, path, "network.link_w", lo=nlink, hi=nlink,
                     what="a list as long as link_src")
    mod = checks.array(need("link_module"), E, path, "network.link_module", lo=nlink, hi=nlink,
                       what="a list as long as link_src")
    out = checks.array(need("output_node"), E, path, "network.output_node", lo=noutput, hi=noutput,
                       what="a list with one node per output")
    node_module = checks.array(need("node_module"), E, path, "network.node_module", lo=nnode, hi=nnode,
                               what="a list with one item per node")
    node_key = checks.array(need("node_key"), E, path, "network.node_key", lo=nnode, hi=nnode,
                            what="a list with one item per node")
    previous = 0
    for i, f in enumerate(first):
        lo, hi = (0, 0) if i == 0 else ((nlink, nlink) if i == neval else (previous, nlink))
        previous = checks.integer(f, E, path, f"network.first_link[{i}]", lo=lo, hi=hi)
    for i in range(neval):
        for link in range(first[i], first[i + 1]):
            v = src[link]
            if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v < ninput + i:
                checks.refuse(E, path, f"network.link_src[{link}]", f"a node before node {ninput + i}, its "
                              f"destination, in 0..{ninput + i - 1} (else a cycle or a bad index)", v)
    indices = {m["index"] for m in modules}
    for link in range(nlink):
        checks.number(w[link], E, path, f"network.link_w[{link}]", lo=-WEIGHT_MAX, hi=WEIGHT_MAX)
        if checks.integer(mod[link], E, path, f"network.link_module[{link}]", lo=0, hi=MAX_MODULES - 1) not in indices:
            checks.refuse(E, path, f"network.link_module[{link}]", "the index of one of 'modules'", mod[link])
    for o, k in enumerate(out):
        checks.integer(k, E, path, f"network.output_node[{o}]", lo=ninput, hi=nnode - 1)
    checks.unique(out, E, path, "network.output_node", "a node that is no other output's")
    for k, m in enumerate(node_module):
        if checks.integer(m, E, path, f"network.node_module[{k}]", lo=-1, hi=MAX_MODULES - 1) != -1 and m not in indices:
            checks.refuse(E, path, f"network.node_module[{k}]", "-1 or the index of one of 'modules'", m)
    for k, key in enumerate(node_key):
        if isinstance(key, str):
            checks.printable(key, E, path, f"network.node_key[{k}]")
        else:
            checks.integer(key, E, path, f"network.node_key[{k}]")
    net = FlatNet(
        ninput=ninput, noutput=noutput, first_link=np.array(first, dtype=np.int32),
        link_src=np.array(src, dtype=np.int32), link_w=np.array(w, dtype=np.float64),
        link_module=np.array(mod, dtype=np.int32), output_node=np.array(out, dtype=np.int32),
        node_module=np.array(node_module, dtype=np.int32), node_key=list(node_key),
    )
    try:
        net.check()  # the checks above cover these rules; kept as the network's own guard
    except NetworkError as exc:
        raise E(f"{path}: key 'network': {exc}") from None
    return net


def check_joint_names(names, dofs, error, path, model_name: str) -> None:
    """The controller's outputs must be the model's DoF, in actuator order."""
    if len(names) != len(dofs):
        checks.refuse(error, path, "outputs", f"{len(dofs)} joints, the DoF of {model_name}", got=f"got {len(names)}")
    for k, (name, dof) in enumerate(zip(names, dofs)):
        if name != dof:
            checks.refuse(error, path, f"outputs[{k}].name", f"{dof!r}, DoF {k} of {model_name}", name)


def load(path) -> Controller:
    """Read and validate a controller.json (raises ControllerError naming file and key)."""
    path = Path(path)
    if not path.exists():
        raise ControllerError(f"{path}: controller file not found")
    if not path.is_file():
        raise ControllerError(f"{path}: should be a controller.json file, got a folder or a device")
    text = checks.read_text(path, ControllerError)
    try:
        doc = checks.json_loads(text)
    except checks.DuplicateKey as exc:
        raise ControllerError(f"{path}: {exc}") from None
    except json.JSONDecodeError as exc:
        raise ControllerError(f"{path}: not valid JSON: {exc}") from None
    except RecursionError:
        raise ControllerError(f"{path}: not valid JSON: nested too deeply "
                              f"(a controller file nests {checks.MAX_DEPTH} levels at most)") from None
    except ValueError as exc:  # an integer of more than 4300 digits
        raise ControllerError(f"{path}: not valid JSON: {checks.show(str(exc), 120)}") from None
    return from_json(doc, path)


def build(net: FlatNet, modules: list, dof_names, lo, rest, hi, kp, physics_hz=500.0, control_hz=100.0,
          model_file: Path | None = None, spec: dict | None = None) -> Controller:
    """Assemble a Controller from a merged network and the character's joint data."""
    from ontogeny.core.paths import DEFAULT_MODEL

    model_file = Path(model_file) if model_file else DEFAULT_MODEL
    outputs = [{"name": n, "lo": float(a), "rest": float(r), "hi": float(b), "kp": float(k),
                "kv": contract.critical_kv(float(k))} for n, a, r, b, k in zip(dof_names, lo, rest, hi, kp)]
    return Controller(
        net=net, inputs=default_inputs(net.ninput), outputs=outputs, modules=modules, physics_hz=float(physics_hz),
        control_hz=float(control_hz), versions=current_versions(),
        model={"file": model_file.name, "sha256": hashlib.sha256(model_file.read_bytes()).hexdigest()}, spec=spec,
    )
