"""What a generated controller needs to know about the character it was trained on.

The numbers the generated sensing, reach state machine and model check carry as constants:
the standing COM height and the rest hand position (as runtime_c's ont_character_init
computes them: the 'rest' keyframe's pelvis-subtree COM height minus the lower sole, and the
hand site in the pelvis heading frame), the total mass, the reach task and the fall rules of
the spec the controller was trained on (ontogeny.harness.driver.tasks: the same choice the harness
makes), passive springs, the model's file and hashes, and what the MuJoCo adapter checks at
start-up: each body's mass, each joint's axis, armature and stiffness, the integrator, gravity.

They are computed here with MuJoCo's Python bindings (the same libmujoco the runtime links)
in ont_character_init's operation order, so they equal the C's to the bit;
tests/test_contract.py checks them against ontogeny.core.runtime.Simulator.
"""

from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass
from pathlib import Path

from ontogeny.core import contract
from ontogeny.core import controller as ctlmod

SITE_SOLES = ("foot_r", "foot_l")
SITE_HAND = "hand_r"
ROOT_BODY = "pelvis"
REST_KEY = "rest"
MASS_TOLERANCE = 0.01  # relative: an engine's character within 1 % of the trained mass passes
BODY_MASS_TOLERANCE = 0.01  # each body's mass within 1 % of the trained total mass
COM_HEIGHT_TOLERANCE = 0.002  # m: the standing COM height an adapter recomputes from the engine's model


@dataclass
class ModelContract:
    module: str                 # the module whose training task this is (the controller's top one)
    model_file: str             # the MJCF's file name
    model_sha256: str           # sha256 of the MJCF file's bytes
    mjb_sha256: str             # sha256 of the compiled model (mj_saveModel), this MuJoCo version
    mujoco_version: str
    passive_springs: bool
    spring_stiffness: float     # Nm/rad on every hinge when passive_springs
    standing_com_height: float  # m
    rest_hand: tuple            # m, heading frame relative to the pelvis
    total_mass: float           # kg
    nbody: int
    reach: bool
    reach_offset: tuple
    reach_tol: float
    reach_hold_s: float
    reach_hold_frames: int
    com_drop: float             # fall rules (the standing module's)
    foot_high: float
    feet_apart: float
    fall_rules: tuple
    scales: tuple               # every input's scale, input order (contract.INPUT_NAMES)
    rest_root: tuple = ()       # the 'rest' keyframe's pelvis free joint: x, y, z, qw, qx, qy, qz
    rest_sole_height: float = 0.0  # m: the lower sole's height (site z) in the 'rest' keyframe
    rest_angles: tuple = ()     # its angle of each controller joint (0 where the model lacks one)
    body_names: tuple = ()      # the bodies of the pelvis's tree (the character), model order, pelvis first
    body_masses: tuple = ()     # kg, each
    joint_axes: tuple = ()      # each controller joint's unit axis (x, y, z), in its body's frame (MJCF jnt_axis)
    joint_armature: tuple = ()  # kg m^2, each controller joint's dof_armature
    joint_damping: tuple = ()   # Nm s/rad, dof_damping (for reference: not part of the contract)
    joint_stiffness: tuple = () # Nm/rad, jnt_stiffness as trained (passive springs applied)
    integrator: str = "mjINT_EULER"  # the model's mjtIntegrator, by name
    gravity: tuple = (0.0, 0.0, -9.81)
    option_flags: tuple = ()    # (name, 1 disable / 0 enable bit, bit value, trained on) of the flags that change the dynamics
    model_text: str | None = None  # the MJCF, when it names no other file (copied beside the code)
    note: str = ""
    actuation: str = "motors"   # the trained model's actuators: ACTUATIONS (ont_character_init's rule)
    muscle_pos: tuple = ()      # muscle_pairs: per controller joint the name of the muscle pulling it up
    muscle_neg: tuple = ()      # and of the one pulling it down


# what drives the joints: torque motors, an antagonist pair of muscles per hinge on fixed tendons
# (the pair layer), or muscles on tendons of any kind (the general layer); the adapter's NAME_MJ_*
ACTUATIONS = ("motors", "muscle_pairs", "muscles")


def actuation(m, joint_names=()) -> tuple:
    """(kind, pos names, neg names) of a model, as runtime_c's ont_character_init decides it."""
    import mujoco

    if m.nu == 0 or m.actuator_gaintype[0] != mujoco.mjtGain.mjGAIN_MUSCLE:
        return "motors", (), ()
    pos, neg = {}, {}
    for a in range(m.nu):
        t = int(m.actuator_trnid[a, 0])
        if (m.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_TENDON or m.tendon_num[t] != 1
                or m.wrap_type[m.tendon_adr[t]] != mujoco.mjtWrap.mjWRAP_JOINT):
            return "muscles", (), ()
        w = int(m.tendon_adr[t])
        jn = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, int(m.wrap_objid[w]))
        coef = float(m.wrap_prm[w]) * float(m.actuator_gear[a, 0])
        (pos if coef < 0 else neg)[jn] = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or ""
    return "muscle_pairs", tuple(pos.get(n, "") for n in joint_names), tuple(neg.get(n, "") for n in joint_names)


def _heading(x0: float, x1: float):
    """ont_sense_heading, operation for operation."""
    fx, fy = x0, x1
    n = math.sqrt(fx * fx + fy * fy)
    if n < 1e-9:
        fx, fy, n = 1.0, 0.0, 1.0
    fwd = (fx / n, fy / n)
    return fwd, (-fwd[1], fwd[0])


def _to_heading(pelvis, fwd, left, world):
    """ont_sense_to_heading, operation for operation."""
    dx, dy = world[0] - pelvis[0], world[1] - pelvis[1]
    return (dx * fwd[0] + dy * fwd[1], dx * left[0] + dy * left[1], world[2] - pelvis[2])


def model_constants(model_path: Path, joint_names=()) -> dict:
    """Standing COM height, rest hand, mass and hashes of an MJCF (ont_character_init's rules)."""
    import mujoco
    import numpy as np

    m = mujoco.MjModel.from_xml_path(str(model_path))
    size = mujoco.mj_sizeModel(m)
    buf = np.zeros(size, np.uint8)
    mujoco.mj_saveModel(m, None, buf)
    d = mujoco.MjData(m)
    key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, REST_KEY)
    root = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, ROOT_BODY)
    sites = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, n) for n in (*SITE_SOLES, SITE_HAND)]
    if key < 0 or root < 0 or min(sites) < 0:
        raise ValueError(f"{model_path}: needs a keyframe '{REST_KEY}', a body '{ROOT_BODY}' and sites "
                         f"{', '.join((*SITE_SOLES, SITE_HAND))}")
    mujoco.mj_resetDataKeyframe(m, d, key)
    mujoco.mj_forward(m, d)
    sole = float(d.site_xpos[sites[0]][2])
    sole_l = float(d.site_xpos[sites[1]][2])
    if sole_l < sole:
        sole = sole_l
    standing = float(d.subtree_com[root][2]) - sole
    x = d.xmat[root]
    fwd, left = _heading(float(x[0]), float(x[3]))
    hand = _to_heading([float(v) for v in d.xpos[root]], fwd, left, [float(v) for v in d.site_xpos[sites[2]]])
    root_jnt = int(m.body_jntadr[root])
    rest_root = ()
    if root_jnt >= 0 and m.jnt_type[root_jnt] == mujoco.mjtJoint.mjJNT_FREE:
        a = int(m.jnt_qposadr[root_jnt])
        rest_root = tuple(float(v) for v in d.qpos[a:a + 7])
    angles, axes, armature, damping, stiffness = [], [], [], [], []
    for name in joint_names:
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        angles.append(float(d.qpos[m.jnt_qposadr[j]]) if j >= 0 else 0.0)
        axes.append(tuple(float(v) for v in m.jnt_axis[j]) if j >= 0 else (0.0, 0.0, 0.0))
        dof = int(m.jnt_dofadr[j]) if j >= 0 else -1
        armature.append(float(m.dof_armature[dof]) if j >= 0 else 0.0)
        damping.append(float(m.dof_damping[dof]) if j >= 0 else 0.0)
        stiffness.append(float(m.jnt_stiffness[j]) if j >= 0 else 0.0)
    bodies = [b for b in range(m.nbody) if m.body_rootid[b] == m.body_rootid[root]]
    kind, pos, neg = actuation(m, joint_names)
    return {
        "actuation": kind, "muscle_pos": pos, "muscle_neg": neg,
        "rest_root": rest_root, "rest_angles": tuple(angles), "joint_axes": tuple(axes),
        "joint_armature": tuple(armature), "joint_damping": tuple(damping), "joint_stiffness": tuple(stiffness),
        "body_names": tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in bodies),
        "body_masses": tuple(float(m.body_mass[b]) for b in bodies),
        "integrator": "mjINT_" + mujoco.mjtIntegrator(int(m.opt.integrator)).name.removeprefix("mjINT_"),
        "gravity": tuple(float(v) for v in m.opt.gravity), "option_flags": _option_flags(m),
        "standing_com_height": standing, "rest_hand": tuple(hand), "rest_sole_height": sole,
        "total_mass": float(m.body_subtreemass[root]), "nbody": int(m.nbody),
        "model_sha256": hashlib.sha256(Path(model_path).read_bytes()).hexdigest(),
        "mjb_sha256": hashlib.sha256(buf.tobytes()).hexdigest(), "mujoco_version": mujoco.__version__,
    }


# the mjOption flags the adapter checks: those that switch a force or a constraint off or on
DYNAMICS_FLAGS = (("mjDSBL_CONSTRAINT", 1), ("mjDSBL_EQUALITY", 1), ("mjDSBL_FRICTIONLOSS", 1), ("mjDSBL_LIMIT", 1),
                  ("mjDSBL_CONTACT", 1), ("mjDSBL_SPRING", 1), ("mjDSBL_DAMPER", 1), ("mjDSBL_GRAVITY", 1),
                  ("mjDSBL_ACTUATION", 1), ("mjENBL_OVERRIDE", 0), ("mjENBL_SLEEP", 0))


def _option_flags(m) -> tuple:
    """(name, disable?, bit, trained on) for each of DYNAMICS_FLAGS this MuJoCo has."""
    import mujoco

    rows = []
    for name, disable in DYNAMICS_FLAGS:
        enum = mujoco.mjtDisableBit if disable else mujoco.mjtEnableBit
        bit = getattr(enum, name, None)
        if bit is None:
            continue
        flags = int(m.opt.disableflags if disable else m.opt.enableflags)
        rows.append((name, disable, int(bit), bool(flags & int(bit))))
    return tuple(rows)


def _standalone_text(path: Path) -> str | None:
    """The MJCF's text if it stands alone (no include, mesh, texture or other file)."""
    try:
        text = Path(path).read_text()
    except (OSError, UnicodeDecodeError):
        return None
    return None if re.search(r"\bfile\s*=|<include\b", text) else text


def for_controller(c: ctlmod.Controller, controller_path: Path | None = None) -> ModelContract:
    """The contract of a controller: its training task (from its spec, as the harness reads it)
    and the constants of the model that task names."""
    from ontogeny.core import model as modelmod
    from ontogeny.train import controller_task

    path = Path(controller_path) if controller_path else Path("controller.json")
    t = controller_task.tasks(c, path)
    k = model_constants(t.model, [o["name"] for o in c.outputs])
    main, fall = t.task, t.fall
    scale = {i["name"]: float(i.get("scale", 1.0)) for i in c.inputs}
    return ModelContract(
        module=t.module, model_file=Path(t.model).name, model_sha256=k["model_sha256"], mjb_sha256=k["mjb_sha256"],
        mujoco_version=k["mujoco_version"], passive_springs=bool(t.passive_springs),
        spring_stiffness=float(modelmod.PASSIVE_SPRING_NM_PER_RAD), standing_com_height=k["standing_com_height"],
        rest_hand=k["rest_hand"], total_mass=k["total_mass"], nbody=k["nbody"], reach=bool(main.reach),
        reach_offset=tuple(float(v) for v in main.reach_offset), reach_tol=float(main.reach_tol),
        reach_hold_s=float(main.reach_hold_s), reach_hold_frames=max(1, int(round(main.reach_hold_s * main.control_hz))),
        com_drop=float(fall.com_drop), foot_high=float(fall.foot_high), feet_apart=float(fall.feet_apart),
        fall_rules=tuple(fall.fail),
        scales=tuple(scale.get(n, contract.INPUT_UNITS[n][1]) for n in contract.INPUT_NAMES),
        rest_root=k["rest_root"], rest_sole_height=k["rest_sole_height"], rest_angles=k["rest_angles"],
        body_names=k["body_names"],
        body_masses=k["body_masses"], joint_axes=k["joint_axes"], joint_armature=k["joint_armature"],
        joint_damping=k["joint_damping"],
        joint_stiffness=tuple(float(modelmod.PASSIVE_SPRING_NM_PER_RAD) if t.passive_springs else v
                              for v in k["joint_stiffness"]),
        integrator=k["integrator"], gravity=k["gravity"], option_flags=k["option_flags"], model_text=_standalone_text(t.model), note=t.note,
        actuation=k["actuation"], muscle_pos=k["muscle_pos"], muscle_neg=k["muscle_neg"],
    )
