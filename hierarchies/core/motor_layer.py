"""The evolved lower motor layer (the thesis's §4.2, Figure 4.2) on the fixed-tendon muscle model:
its definition, the Python reference of runtime_c/ont_motor.c.

Per DoF a fixed-topology network (4 inputs, 4 tanh units, 2 logistic outputs: runtime_c/ont_motor.h
says what it computes) maps the target angle's error, the angular velocity and the pair's two
activations to the pair's excitations, in place of the PD law and the hand-written torque ->
excitation layer. DoF alike share weights: the left and right of each joint DoF form one group
(15 groups for 27 DoF), so a module is one joint DoF of the anatomy, as in the thesis.

Every physics step the layer runs in runtime_c (ont_motor_excitations through ctypes), the same C
the trainer's episodes and the harness run; motor_module / excitations below are its Python
reference (the same bits in double, tests/test_motor_layer.py). Training it is
ontogeny.muscles.motor_train (`python -m ontogeny.muscles.motor_train train`).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# The layer's shape and input scales; generator/templates_motor.py writes the same numbers into the C.
NIN, NHID = 4, 4  # ONT_MOTOR_NIN, ONT_MOTOR_NHID
NPARAM = NHID * (NIN + 1) + 2 * (NHID + 1)
ERR_SCALE, VEL_SCALE = 10.0, 0.1
FORMAT = "ontogeny-motor-layer-1"


def _finite(x: float) -> bool:
    return x * 0.0 == 0.0


def motor_module(param, x) -> tuple[float, float]:
    """ont_motor_module: the two excitations (up, down) of one DoF's module."""
    p = [float(v) for v in param]
    Wm, b, V, c = p[:NHID * NIN], p[NHID * NIN:NHID * NIN + NHID], p[NHID * (NIN + 1):NHID * (NIN + 1) + 2 * NHID], p[-2:]
    h = []
    for k in range(NHID):
        s = b[k]
        for i in range(NIN):
            s += Wm[k * NIN + i] * x[i]
        h.append(math.tanh(s))
    u = []
    for m in range(2):
        o = c[m]
        for k in range(NHID):
            o += V[m * NHID + k] * h[k]
        try:
            e = 1.0 / (1.0 + math.exp(-o))
        except OverflowError:  # C: exp -> inf, 1 / inf = 0
            e = 0.0
        u.append(e if _finite(e) else 0.0)
    return u[0], u[1]


def excitations(layer: "MotorLayer", pos, neg, target, theta, dtheta, lo, hi, act) -> np.ndarray:
    """ont_motor_excitations: the excitations (indexed like act) of every DoF's pair."""
    ctrl = np.zeros(len(act))
    for j in range(layer.ndof):
        x = [ERR_SCALE * (float(target[j]) - float(theta[j])) / (float(hi[j]) - float(lo[j])),
             VEL_SCALE * float(dtheta[j]), float(act[pos[j]]), float(act[neg[j]])]
        u = motor_module(layer.params[layer.groups[j]], x) if all(_finite(v) for v in x) else (0.0, 0.0)
        ctrl[pos[j]], ctrl[neg[j]] = u
    return ctrl


def group_of(dof_name: str) -> str:
    """The group of a DoF: its name without the side (hip_r_flexion -> hip_flexion)."""
    return re.sub(r"_[rl]_", "_", dof_name)


class MotorLayerError(ValueError):
    """A motor layer file that is malformed; names file and key."""


@dataclass
class MotorLayer:
    dof_names: list
    group_names: list
    groups: list  # per DoF, index into group_names
    params: list  # per group, NPARAM floats
    meta: dict = field(default_factory=dict)

    @property
    def ndof(self) -> int:
        return len(self.dof_names)

    def struct(self):
        from ontogeny.core.runtime import MotorStruct

        s = MotorStruct()
        s.ndof, s.ngroup = self.ndof, len(self.group_names)
        for j, g in enumerate(self.groups):
            s.group[j] = g
        for g, p in enumerate(self.params):
            for k, v in enumerate(p):
                s.param[g][k] = float(v)
        return s

    def save(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({"format": FORMAT, "nin": NIN, "nhid": NHID, "dof_names": self.dof_names,
                                    "group_names": self.group_names, "groups": self.groups,
                                    "params": [[float(v) for v in p] for p in self.params], "meta": self.meta},
                                   indent=1) + "\n")

    @classmethod
    def load(cls, path: Path) -> "MotorLayer":
        """Read and validate a motor layer file (MotorLayerError, a ValueError, names file and key)."""
        from ontogeny.core import checks

        E = MotorLayerError
        d = checks.mapping(checks.read_json(path, E, "a motor layer file (ontogeny.muscles.motor_train writes one)"),
                           E, path, "(the document)")
        checks.known_keys(d, {"format", "nin", "nhid", "dof_names", "group_names", "groups", "params", "meta"}, E, path)
        for key, want in (("format", FORMAT), ("nin", NIN), ("nhid", NHID)):
            if checks.required(d, key, E, path) != want or type(d[key]) is not type(want):
                checks.refuse(E, path, key, repr(want) + " (this build's motor layer)", d[key])
        dofs = checks.array(checks.required(d, "dof_names", E, path), E, path, "dof_names", lo=1, hi=256)
        for k, n in enumerate(dofs):
            checks.text(n, E, path, f"dof_names[{k}]")
        checks.unique(dofs, E, path, "dof_names")
        want_names = list(dict.fromkeys(group_of(n) for n in dofs))  # one group per joint DoF, left and right
        names = checks.array(checks.required(d, "group_names", E, path), E, path, "group_names", lo=1, hi=256)
        if names != want_names:
            checks.refuse(E, path, "group_names", f"the {len(want_names)} groups of its DoF in order "
                          f"({checks.show(', '.join(want_names), 80)})", got=f"got {len(names)}: {checks.show(names, 80)}")
        groups = checks.array(checks.required(d, "groups", E, path), E, path, "groups", lo=len(dofs), hi=len(dofs),
                              what=f"a list of {len(dofs)} group indices (one per DoF)")
        for k, g in enumerate(groups):
            if g != names.index(group_of(dofs[k])) or type(g) is not int:
                checks.refuse(E, path, f"groups[{k}]", f"{names.index(group_of(dofs[k]))} (the group of {dofs[k]})", g)
        params = checks.array(checks.required(d, "params", E, path), E, path, "params", lo=len(names), hi=len(names),
                              what=f"a list of {len(names)} parameter lists (one per group)")
        for g, p in enumerate(params):
            checks.array(p, E, path, f"params[{g}]", lo=NPARAM, hi=NPARAM, what=f"a list of {NPARAM} numbers")
            for k, v in enumerate(p):
                checks.number(v, E, path, f"params[{g}][{k}]")
        meta = checks.mapping(d.get("meta", {}), E, path, "meta")
        return cls(dofs, names, groups, params, meta)

    @classmethod
    def for_model(cls, dof_names, params=None) -> "MotorLayer":
        names = list(dict.fromkeys(group_of(n) for n in dof_names))
        groups = [names.index(group_of(n)) for n in dof_names]
        return cls(list(dof_names), names, groups, params if params is not None else [[0.0] * NPARAM for _ in names])


