"""What one episode measures (thesis 4.1.1): rates, length, objectives, failure rules, reaching.

A Task is the Python face of runtime_c's ont_task. Hierarchy specs (issue: trainer) build
Tasks per module; the defaults here are the thesis's where it gives numbers and documented
choices where it does not.

Error normalisation (the `scales`): each error is divided by a unit chosen so that a
controller doing what the thesis means has x of order 0.01-0.1, which makes the thresholds
of Table 4.1 (95 % of the maximum for posing) reachable:
    rest, rest_end  0.1 rad   RMS joint error per unit
    com             0.05 m    COM distance from its balanced target
    feet            0.02 m    sole height
    reach           0.05 m    hand distance from its goal
    torque          50 Nm     RMS joint torque
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ontogeny.core import contract
from ontogeny.core.runtime import FAIL_BITS, MAX_DOF, OBJECTIVES, TaskStruct

DEFAULT_SCALES = {"rest": 0.1, "rest_end": 0.1, "com": 0.05, "feet": 0.02, "reach": 0.05, "torque": 50.0}
RIGHT_ARM = ("shoulder_r", "elbow_r", "wrist_r")


@dataclass
class Task:
    duration_s: float = 4.0
    physics_hz: float = 500.0
    control_hz: float = 100.0
    weights: dict = field(default_factory=lambda: {"rest": 3.0, "rest_end": 1.0})  # Table 4.1, posing
    scales: dict = field(default_factory=lambda: dict(DEFAULT_SCALES))
    fail: tuple = ("pose",)
    pose_limit: float = 200.0 * math.pi  # rad^2, section 4.1.1
    com_drop: float = 0.20
    foot_high: float = 0.20
    feet_apart: float = 0.50
    arm_penetration: float = 0.02
    pose_joints: tuple = ()  # anatomical joints in J; empty: all
    reach: bool = False
    reach_offset: tuple = (0.35, 0.0, 0.40)  # m, heading frame, from the rest hand position
    reach_tol: float = 0.08
    reach_hold_s: float = 1.0  # section 5.2.2: a second at each goal
    bonus: float = 100.0
    kp: dict = field(default_factory=dict)  # per anatomical joint or DoF name, over contract.DEFAULT_KP
    tau_max: float = contract.TAU_MAX

    @property
    def control_every(self) -> int:
        return int(round(self.physics_hz / self.control_hz))

    @property
    def nstep(self) -> int:
        return int(round(self.duration_s * self.physics_hz))

    @property
    def frames(self) -> int:
        return -(-self.nstep // self.control_every)

    def check(self, timestep: float | None = None) -> None:
        if self.physics_hz <= 0 or self.control_hz <= 0 or self.duration_s <= 0:
            raise ValueError("physics_hz, control_hz and duration_s must be > 0")
        ratio = self.physics_hz / self.control_hz
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(f"control rate {self.control_hz} Hz must divide the physics rate {self.physics_hz} Hz")
        if timestep is not None and abs(timestep * self.physics_hz - 1.0) > 1e-9:
            raise ValueError(f"physics rate {self.physics_hz} Hz does not match the model's timestep {timestep} s")
        for name in list(self.weights) + list(self.scales):
            if name not in OBJECTIVES:
                raise ValueError(f"unknown objective {name!r}; expected one of {', '.join(OBJECTIVES)}")
        for name in self.fail:
            if name not in FAIL_BITS:
                raise ValueError(f"unknown failure rule {name!r}; expected one of {', '.join(FAIL_BITS)}")

    def kp_of(self, dof_name: str) -> float:
        joint = dof_name.rsplit("_", 1)[0]
        for key in (dof_name, joint, joint.split("_")[0]):
            if key in self.kp:
                return float(self.kp[key])
        return contract.default_kp(dof_name)

    def to_struct(self, dof_names, rest, timestep: float | None = None) -> TaskStruct:
        """The ont_task for a character with these DoF (actuator order) and rest angles."""
        self.check(timestep)
        n = len(dof_names)
        if n > MAX_DOF:
            raise ValueError(f"{n} DoF, at most {MAX_DOF}")
        t = TaskStruct()
        t.ndof, t.nstep, t.control_every, t.tau_max = n, self.nstep, self.control_every, self.tau_max
        joints = [d.rsplit("_", 1)[0] for d in dof_names]
        for j, name in enumerate(dof_names):
            kp = self.kp_of(name)
            t.kp[j], t.kv[j], t.rest[j] = kp, contract.critical_kv(kp), float(rest[j])
            t.pose_dof[j] = 1 if not self.pose_joints or joints[j] in self.pose_joints else 0
            t.reach_dof[j] = 1 if joints[j] in RIGHT_ARM else 0
        for k, name in enumerate(OBJECTIVES):
            t.weight[k] = float(self.weights.get(name, 0.0))
            t.scale[k] = float(self.scales.get(name, DEFAULT_SCALES[name]))
        t.fail = sum(FAIL_BITS[f] for f in self.fail)
        t.pose_limit, t.com_drop, t.foot_high = self.pose_limit, self.com_drop, self.foot_high
        t.feet_apart, t.arm_penetration = self.feet_apart, self.arm_penetration
        t.reach = int(self.reach)
        for k in range(3):
            t.reach_offset[k] = float(self.reach_offset[k])
        t.reach_tol = self.reach_tol
        t.reach_hold_frames = max(1, int(round(self.reach_hold_s * self.control_hz)))
        t.bonus = self.bonus
        return t


def posing() -> Task:
    return Task()


def standing() -> Task:
    return Task(
        weights={"rest": 1.0, "rest_end": 1.0, "com": 1.0, "feet": 1.0},
        fail=("pose", "com_low", "foot_high", "feet_apart"),
    )


def reaching() -> Task:
    return Task(
        weights={"rest": 1.0, "rest_end": 1.0, "com": 1.0, "feet": 1.0, "reach": 2.0, "torque": 1.0},
        fail=("pose", "com_low", "foot_high", "feet_apart", "arm"),
        reach=True,
    )
