"""controller.json: a trained controller, the file the generator reads and a user archives.

Format (format_version 1); every key is required unless marked optional:

    format              "ontogeny-controller"
    format_version      1
    hash                sha256 of the canonical JSON of {inputs, outputs, tau_max,
                        sigmoid_slope, rates, modules[].name, network}: what the C depends on
    versions            {ontogeny, mujoco, neat_python}
    model               {file, sha256}: the MJCF the controller was trained on
    rates               {physics_hz, control_hz}; control_hz divides physics_hz
    sigmoid_slope       4.924273 (Eq. 2.1)
    tau_max             200.0 (Nm)
    inputs              [{name, scale, unit}] in input order (ontogeny.contract)
    outputs             [{name, lo, rest, hi, kp, kv}] in actuator order
    modules             [{name, index, depends_on, ...results}] results: generations,
                        wall_s, fitness, fraction, threshold, evaluations (optional)
    spec                {name, sha256, text} (optional): the hierarchy spec it came from
    network             the merged flat network (ontogeny.network.FlatNet):
                        ninput, noutput, first_link, link_src, link_w, link_module,
                        output_node, node_module, node_key

Floats are written with Python's repr, which round-trips exactly, so a loaded network
computes the same bits as the one that was trained.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__, contract
from .network import MAX_MODULES, FlatNet, NetworkError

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
        return doc


def default_inputs() -> list:
    units = {"com_forward": ("m", 0.1), "com_left": ("m", 0.1), "vel_forward": ("m/s", 0.5),
             "vel_left": ("m/s", 0.5), "com_height": ("m", 0.1), "reach": ("", 1.0), "bias": ("", 1.0)}
    return [{"name": n, "scale": units[n][1], "unit": units[n][0]} for n in contract.INPUT_NAMES]


def current_versions() -> dict:
    import mujoco
    from importlib.metadata import version

    return {"ontogeny": __version__, "mujoco": mujoco.__version__, "neat_python": version("neat-python")}


def write_atomic(path: Path, data: str | bytes) -> None:
    """Write text or bytes to path atomically: a temporary file in the same folder, then rename."""
    path = Path(path)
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
    write_atomic(Path(path), json.dumps(controller.to_json(), indent=1) + "\n")


def _need(doc: dict, key: str, kind, where: str, path: Path):
    if key not in doc:
        raise ControllerError(f"{path}: missing key '{where}{key}'")
    value = doc[key]
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
        raise ControllerError(f"{path}: key '{where}{key}' should be {getattr(kind, '__name__', kind)}, got {type(value).__name__}")
    return value


def _int_list(doc, key, path, where="network."):
    values = _need(doc, key, list, where, path)
    if not all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        raise ControllerError(f"{path}: key '{where}{key}' should be a list of integers")
    return np.array(values, dtype=np.int64)


def from_json(doc, path: Path = Path("<controller>")) -> Controller:
    """Validate a parsed controller.json and return the Controller (raises ControllerError)."""
    if not isinstance(doc, dict):
        raise ControllerError(f"{path}: not a JSON object")
    if doc.get("format") != FORMAT:
        raise ControllerError(f"{path}: key 'format' should be {FORMAT!r}, got {doc.get('format')!r}: not an Ontogeny controller")
    version = doc.get("format_version")
    if version != FORMAT_VERSION:
        raise ControllerError(f"{path}: unsupported format_version {version!r}; this Ontogeny reads {FORMAT_VERSION}")
    rates = _need(doc, "rates", dict, "", path)
    physics_hz = _need(rates, "physics_hz", float, "rates.", path)
    control_hz = _need(rates, "control_hz", float, "rates.", path)
    if physics_hz <= 0 or control_hz <= 0 or abs(physics_hz / control_hz - round(physics_hz / control_hz)) > 1e-9:
        raise ControllerError(f"{path}: key 'rates': control_hz {control_hz} should divide physics_hz {physics_hz}")
    slope = _need(doc, "sigmoid_slope", float, "", path)
    if slope != contract.SIGMOID_SLOPE:
        raise ControllerError(f"{path}: key 'sigmoid_slope' is {slope}; this Ontogeny uses {contract.SIGMOID_SLOPE}")
    tau_max = _need(doc, "tau_max", float, "", path)
    if not (tau_max > 0 and math.isfinite(tau_max)):
        raise ControllerError(f"{path}: key 'tau_max' should be a positive number")
    inputs = _need(doc, "inputs", list, "", path)
    names = [i.get("name") if isinstance(i, dict) else None for i in inputs]
    if tuple(names) != contract.INPUT_NAMES:
        raise ControllerError(f"{path}: key 'inputs' should name {', '.join(contract.INPUT_NAMES)} in that order")
    outputs = _need(doc, "outputs", list, "", path)
    for k, o in enumerate(outputs):
        if not isinstance(o, dict):
            raise ControllerError(f"{path}: key 'outputs[{k}]' should be an object")
        _need(o, "name", str, f"outputs[{k}].", path)
        for key in ("lo", "rest", "hi", "kp", "kv"):
            v = _need(o, key, float, f"outputs[{k}].", path)
            if not math.isfinite(v):
                raise ControllerError(f"{path}: key 'outputs[{k}].{key}' should be finite")
            o[key] = v
        if not o["lo"] <= o["rest"] <= o["hi"] or o["kp"] < 0 or o["kv"] < 0:
            raise ControllerError(f"{path}: key 'outputs[{k}]' needs lo <= rest <= hi and kp, kv >= 0")
    modules = _need(doc, "modules", list, "", path)
    seen = set()
    for k, m in enumerate(modules):
        if not isinstance(m, dict):
            raise ControllerError(f"{path}: key 'modules[{k}]' should be an object")
        _need(m, "name", str, f"modules[{k}].", path)
        idx = _need(m, "index", int, f"modules[{k}].", path)
        if not 0 <= idx < MAX_MODULES or idx in seen:
            raise ControllerError(f"{path}: key 'modules[{k}].index' should be a unique integer in 0..{MAX_MODULES - 1}")
        seen.add(idx)
        _need(m, "depends_on", list, f"modules[{k}].", path)
    nj = _need(doc, "network", dict, "", path)
    net = FlatNet(
        ninput=_need(nj, "ninput", int, "network.", path),
        noutput=_need(nj, "noutput", int, "network.", path),
        first_link=_int_list(nj, "first_link", path).astype(np.int32),
        link_src=_int_list(nj, "link_src", path).astype(np.int32),
        link_w=np.array(_need(nj, "link_w", list, "network.", path), dtype=np.float64),
        link_module=_int_list(nj, "link_module", path).astype(np.int32),
        output_node=_int_list(nj, "output_node", path).astype(np.int32),
        node_module=_int_list(nj, "node_module", path).astype(np.int32),
        node_key=list(_need(nj, "node_key", list, "network.", path)),
    )
    if len(net.first_link) == 0:
        raise ControllerError(f"{path}: key 'network.first_link' is empty")
    if net.ninput != len(inputs) or net.noutput != len(outputs):
        raise ControllerError(f"{path}: key 'network': {net.ninput} inputs and {net.noutput} outputs, but 'inputs' has {len(inputs)} and 'outputs' {len(outputs)}")
    try:
        net.check()
    except NetworkError as exc:
        raise ControllerError(f"{path}: key 'network': {exc}") from None
    unknown = set(net.link_module.tolist()) - seen
    if unknown:
        raise ControllerError(f"{path}: key 'network.link_module' names module {sorted(unknown)[0]}, which 'modules' lacks")
    c = Controller(net=net, inputs=inputs, outputs=outputs, modules=modules, physics_hz=physics_hz,
                   control_hz=control_hz, tau_max=tau_max, sigmoid_slope=slope,
                   versions=doc.get("versions", {}), model=doc.get("model", {}), spec=doc.get("spec"))
    stored = _need(doc, "hash", str, "", path)
    c.hash = c.compute_hash()
    if stored != c.hash:
        raise ControllerError(f"{path}: key 'hash' does not match the contents (edited or corrupt file)")
    return c


def load(path) -> Controller:
    path = Path(path)
    if not path.is_file():
        raise ControllerError(f"{path}: controller file not found")
    try:
        doc = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ControllerError(f"{path}: not valid JSON: {exc}") from None
    return from_json(doc, path)


def build(net: FlatNet, modules: list, dof_names, lo, rest, hi, kp, physics_hz=500.0, control_hz=100.0,
          model_file: Path | None = None, spec: dict | None = None) -> Controller:
    """Assemble a Controller from a merged network and the character's joint data."""
    from .paths import DEFAULT_MODEL

    model_file = Path(model_file) if model_file else DEFAULT_MODEL
    outputs = [{"name": n, "lo": float(a), "rest": float(r), "hi": float(b), "kp": float(k),
                "kv": contract.critical_kv(float(k))} for n, a, r, b, k in zip(dof_names, lo, rest, hi, kp)]
    return Controller(
        net=net, inputs=default_inputs(), outputs=outputs, modules=modules, physics_hz=float(physics_hz),
        control_hz=float(control_hz), versions=current_versions(),
        model={"file": model_file.name, "sha256": hashlib.sha256(model_file.read_bytes()).hexdigest()}, spec=spec,
    )
