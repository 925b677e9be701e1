"""The character: loading the humanoid and describing it (bodies, joints, DoF, masses).

The MJCF file (models/humanoid27.xml) is the one definition of the body; this module only
reads it. Table A.2 of the thesis is kept here so that `ontogeny model-info` and the tests
can show and check the mass split against it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ontogeny.core.paths import DEFAULT_MODEL

TOTAL_MASS_KG = 75.16  # Table A.1
HEIGHT_M = 1.80  # section 3.1
PASSIVE_SPRING_NM_PER_RAD = 30.0  # section 5.2.1: passive spring-dampers against toe vibration

# Table A.2: share of the total mass per body part, in percent; (s) parts count twice.
TABLE_A2_PERCENT = {
    "pelvis": 15.6,
    "thorax": 35.7,
    "femur": 12.4,
    "tibia": 4.9,
    "talus": 1.8,
    "toes": 0.3,
    "humerus": 2.7,
    "forearm": 1.6,
    "hand": 0.6,
}
PAIRED = {"femur", "tibia", "talus", "toes", "humerus", "forearm", "hand"}


class ModelError(ValueError):
    """The model file is missing or is not a humanoid Ontogeny can drive."""


def body_part(body_name: str) -> str:
    """'femur_r' -> 'femur'; 'pelvis' -> 'pelvis'."""
    return body_name.rsplit("_", 1)[0] if body_name.endswith(("_r", "_l")) else body_name


def anatomical_joint(dof_name: str) -> str:
    """'hip_r_flexion' -> 'hip_r': a hinge per DoF, named <joint>_<dof>."""
    return dof_name.rsplit("_", 1)[0]


def load(path: str | Path | None = None, passive_springs: bool = False):
    """Load the MJCF model; optionally add the thesis's 30 Nm/rad passive joint springs."""
    import mujoco

    path = Path(path) if path is not None else DEFAULT_MODEL
    if path.exists() and not path.is_file():  # a device or a folder: MuJoCo would log a warning file for it
        raise ModelError(f"{path}: not an MJCF file (a folder, a device or another special file)")
    if not path.is_file():
        raise ModelError(f"{path}: model file not found")
    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        raise ModelError(f"{path}: MuJoCo could not load it: {exc}") from exc
    if passive_springs:
        apply_passive_springs(model)
    return model


def apply_passive_springs(model) -> None:
    """Spring every hinge toward its rest angle (qpos_spring = qpos0) at 30 Nm/rad."""
    import mujoco

    hinges = model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE
    model.jnt_stiffness[hinges] = PASSIVE_SPRING_NM_PER_RAD


@dataclass(frozen=True)
class Dof:
    name: str
    joint: str  # anatomical joint, e.g. hip_r
    lo: float
    hi: float
    qpos: int  # address in qpos
    dof: int  # address in qvel
    actuator: int  # its motor; -1 in a muscle model


@dataclass(frozen=True)
class ModelInfo:
    bodies: list[tuple[str, float]]  # (name, mass) without the world body
    dofs: list[Dof]  # in actuator order (a muscle model: joint order)
    total_mass: float
    height: float  # sole to crown in the rest keyframe

    @property
    def joints(self) -> list[str]:
        seen: list[str] = []
        for dof in self.dofs:
            if dof.joint not in seen:
                seen.append(dof.joint)
        return seen

    def part_share_percent(self) -> dict[str, float]:
        """Mass share of one body of each part (one side for paired parts), percent of total."""
        shares: dict[str, float] = {}
        for name, mass in self.bodies:
            shares.setdefault(body_part(name), 100.0 * mass / self.total_mass)
        return shares


def muscles_on_general_tendons(model) -> bool:
    """Whether an actuator pulls a tendon that is not one hinge's fixed tendon (a spatial path,
    or a fixed tendon of several joints): runtime_c/ont_character.c's muscle_general, which the
    Bullet backend refuses (it simulates fixed tendons only)."""
    import mujoco

    for a in range(model.nu):
        t = int(model.actuator_trnid[a, 0])
        if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_TENDON and (
                model.tendon_num[t] != 1 or model.wrap_type[model.tendon_adr[t]] != mujoco.mjtWrap.mjWRAP_JOINT):
            return True
    return False


def describe(model) -> ModelInfo:
    """Bodies, DoF in actuator order, mass and rest height; refuses a model that lacks them."""
    import mujoco

    bodies = [(model.body(i).name, float(model.body_mass[i])) for i in range(1, model.nbody)]
    dofs = []
    if model.nu and model.actuator_gaintype[0] == mujoco.mjtGain.mjGAIN_MUSCLE:
        # a muscle model (models/humanoid27_muscles.xml): the DoF are the hinges in joint order,
        # each driven by an antagonist pair (hierarchies/core/muscles.py; actuator -1: no one motor)
        from ontogeny.core import muscles

        try:
            muscles.from_model(model)
        except ValueError as exc:
            raise ModelError(str(exc)) from None
        for j in range(model.njnt):
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
                lo, hi = (float(x) for x in model.jnt_range[j])
                name = model.joint(j).name
                dofs.append(Dof(name, anatomical_joint(name), lo, hi, int(model.jnt_qposadr[j]), int(model.jnt_dofadr[j]), -1))
    for a in range(model.nu if not dofs else 0):
        if model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT:
            raise ModelError(f"actuator {model.actuator(a).name!r} does not drive a joint")
        j = int(model.actuator_trnid[a, 0])
        if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
            raise ModelError(f"actuator {model.actuator(a).name!r} drives a joint that is not a hinge")
        lo, hi = (float(x) for x in model.jnt_range[j])
        name = model.joint(j).name
        dofs.append(Dof(name, anatomical_joint(name), lo, hi, int(model.jnt_qposadr[j]), int(model.jnt_dofadr[j]), a))
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "rest")
    if key < 0:
        raise ModelError("model has no keyframe named 'rest'")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, key)
    mujoco.mj_forward(model, data)
    geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] != 0]
    top = max(data.geom_xpos[g][2] + model.geom_rbound[g] for g in geoms if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE)
    sole = min(data.site_xpos[s][2] for s in range(model.nsite) if model.site(s).name.startswith("foot_"))
    return ModelInfo(bodies, dofs, float(np.sum(model.body_mass)), float(top - sole))


def format_table(info: ModelInfo, path: Path) -> str:
    """The table `ontogeny model-info` prints."""
    lines = [f"model  {path}", ""]
    lines.append(f"{'body':<12}{'mass kg':>9}{'share %':>9}{'Table A.2 %':>13}")
    for name, mass in info.bodies:
        lines.append(f"{name:<12}{mass:>9.3f}{100 * mass / info.total_mass:>9.3f}{TABLE_A2_PERCENT.get(body_part(name), float('nan')):>13.1f}")
    lines.append("")
    lines.append(f"{'joint':<12}{'dof':<22}{'range rad':>18}")
    for dof in info.dofs:
        lines.append(f"{dof.joint:<12}{dof.name:<22}{dof.lo:>8.2f} .. {dof.hi:<6.2f}")
    lines.append("")
    lines.append(
        f"{len(info.bodies)} bodies, {len(info.joints)} joints, {len(info.dofs)} DoF, "
        f"{info.total_mass:.2f} kg, {info.height:.2f} m"
    )
    return "\n".join(lines)
