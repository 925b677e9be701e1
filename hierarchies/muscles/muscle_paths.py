"""The second muscle humanoid: models/humanoid27_muscles_spatial.xml, muscles on spatial tendons.

humanoid27.xml's skeleton, masses, joints, contacts and keyframe again (muscle_model.py's rules:
no motor default, MuJoCo's muscle curves and time constants, actearly), but the legs' muscles
run along paths of sites, wrapping round a cylinder at the knee (the patella in front, the
femoral condyles behind) and in front of the ankle (the extensor retinaculum), so their moment
arms change with the angle and a muscle may span several DoF:

  one-joint  iliopsoas (hip flexion), gluteus maximus (hip extension), gluteus medius and minimus
             (abduction), the adductors, vasti (knee extension), biceps femoris short head (knee
             flexion), soleus and the deep plantarflexors, the dorsiflexors;
  two-joint  hamstrings (hip extension + knee flexion), rectus femoris (hip flexion + knee
             extension), gastrocnemius (knee flexion + ankle plantarflexion).

A spatial path crosses every hinge between its bodies, so a hip muscle also has moment arms about
hip adduction and rotation (listed by `ontogeny model-info --muscles`). Where a path adds nothing
the DoF keep muscle_model.py's fixed-tendon antagonist pair: the lumbar spine, shoulders, elbows,
wrists, hip rotation and toes (single lumped groups whose path through many small muscles a few
sites would not represent better than a moment arm). Each muscle appears once, so the forces are
the members' sums without the double counting of the lumped per-DoF table (gait2392, Delp et al.
1990: the members and their F_max are named in the MJCF's comments).

Site positions are in the body frames of humanoid27.xml (x forward, y left; right side given,
the left mirrored in y, as the left hinges' axes are) and put the paths about where the
anatomy has them: moment arms at rest 4-6 cm at the hip, 3-5 cm at the knee, 4-5 cm at the ankle.
The wrapping geoms and sites carry no mass and collide with nothing. Length ranges (MuJoCo's
normalisation of the fibre length, operating range 0.75-1.05) are the extremes of each tendon's
length over a grid of 7 angles per leg DoF in the joint ranges, computed by MuJoCo here and
written into the file, so loading it runs no length-range search.
"""

from __future__ import annotations

import itertools

from ontogeny.muscles.muscle_model import CURVES, MUSCLES, RANGE, TIMECONST, _num, dof_kind, fixed_pairs
from ontogeny.core.paths import DEFAULT_MODEL, MODELS_DIR

SPATIAL_MODEL = MODELS_DIR / "humanoid27_muscles_spatial.xml"

# The DoF kinds whose muscles are spatial here; the others keep muscle_model.MUSCLES' fixed pairs.
SPATIAL_KINDS = ("hip_flexion", "hip_adduction", "knee_flexion", "ankle_dorsiflexion")

# Wrapping cylinders (axis y): name, body, centre, radius, half length; side sites: name, body, pos.
WRAPS = (("hip", "pelvis", (0.0, -0.09, -0.08), 0.045, 0.06), ("knee", "femur", (0.0, 0.0, -0.42), 0.04, 0.06),
         ("ankle", "tibia", (0.0, 0.0, -0.42), 0.03, 0.05))
SIDES = (("hip_front", "pelvis", (0.08, -0.09, -0.08)),
         ("knee_front", "femur", (0.06, 0.0, -0.48)), ("knee_back", "femur", (-0.08, 0.0, -0.42)),
         ("ankle_front", "tibia", (0.07, 0.0, -0.42)))

_G = "gait2392"
# name, what it does, members (gait2392 name, F_max N), path: (body, x, y, z) sites, or ("wrap", geom, side site)
LEG = (
    ("iliopsoas", "hip flexion", [("iliacus", 1073), ("psoas", 1113)],
     [("pelvis", 0.02, -0.05, 0.06), ("wrap", "hip", "hip_front"), ("femur", 0.01, 0.015, -0.07)]),
    ("gluteus_maximus", "hip extension", [("glut_max1", 573), ("glut_max2", 819), ("glut_max3", 552)],
     [("pelvis", -0.10, -0.04, 0.03), ("pelvis", -0.07, -0.11, -0.10), ("femur", -0.02, -0.04, -0.14)]),
    ("gluteus_medius", "hip abduction", [("glut_med1-3", 2045), ("glut_min1-3", 878)],
     [("pelvis", -0.01, -0.14, 0.07), ("femur", -0.01, -0.07, -0.05)]),
    ("adductors", "hip adduction", [("add_long", 627), ("add_brev", 429), ("add_mag1-3", 1212), ("pect", 266)],
     [("pelvis", 0.02, -0.03, -0.12), ("femur", -0.01, 0.02, -0.24)]),
    ("hamstrings", "hip extension + knee flexion", [("semimem", 1288), ("semiten", 410), ("bifemlh", 896)],
     [("pelvis", -0.06, -0.07, -0.12), ("femur", -0.05, 0.0, -0.30), ("wrap", "knee", "knee_back"),
      ("tibia", -0.03, 0.0, -0.08)]),
    ("rectus_femoris", "hip flexion + knee extension", [("rect_fem", 1169)],
     [("pelvis", 0.05, -0.09, -0.03), ("femur", 0.055, 0.0, -0.34), ("wrap", "knee", "knee_front"),
      ("tibia", 0.05, 0.0, -0.07)]),
    ("vasti", "knee extension", [("vas_med", 1294), ("vas_int", 1365), ("vas_lat", 1871)],
     [("femur", 0.04, 0.0, -0.18), ("femur", 0.055, 0.0, -0.34), ("wrap", "knee", "knee_front"),
      ("tibia", 0.05, 0.0, -0.07)]),
    ("biceps_femoris_sh", "knee flexion", [("bifemsh", 804)],
     [("femur", -0.03, -0.02, -0.22), ("wrap", "knee", "knee_back"), ("tibia", -0.02, -0.03, -0.05)]),
    ("gastrocnemius", "knee flexion + ankle plantarflexion", [("med_gas", 1558), ("lat_gas", 683)],
     [("femur", -0.03, 0.0, -0.37), ("wrap", "knee", "knee_back"), ("tibia", -0.04, 0.0, -0.15),
      ("talus", -0.05, 0.0, -0.03)]),
    ("soleus", "ankle plantarflexion", [("soleus", 3549), ("tib_post", 1588), ("flex_dig", 310), ("flex_hal", 322),
                                        ("per_brev", 435), ("per_long", 943)],
     [("tibia", -0.03, 0.0, -0.15), ("talus", -0.05, 0.0, -0.03)]),
    ("dorsiflexors", "ankle dorsiflexion", [("tib_ant", 905), ("ext_dig", 512), ("ext_hal", 162), ("per_tert", 180)],
     [("tibia", 0.03, 0.0, -0.12), ("wrap", "ankle", "ankle_front"), ("talus", 0.045, 0.0, -0.02)]),
)

GRID = 7  # angles per leg DoF for the length ranges
_SITE_STYLE = 'size="0.006" rgba="0.8 0.3 0.3 0.6"'
_WRAP_STYLE = 'contype="0" conaffinity="0" mass="0" group="3" rgba="0.5 0.5 0.8 0.3"'


def _v(x, y, z, side):
    return f"{_num(x)} {_num(y if side == 'r' else -y)} {_num(z)}"


def _body(body: str, side: str) -> str:
    return body if body == "pelvis" else f"{body}_{side}"


def leg_muscle_names() -> list[str]:
    return [f"{name}_{side}" for side in "rl" for name, *_ in LEG]


def _parts(lengthranges: dict | None):
    """(per body: extra XML lines, tendon lines, actuator lines)."""
    extra: dict[str, list[str]] = {}
    tendons, actuators = [], []
    for side in "rl":
        for name, body, c, radius, half in WRAPS:
            extra.setdefault(_body(body, side), []).append(
                f'<geom name="{name}_{side}_wrap" type="cylinder" pos="{_v(*c, side)}" zaxis="0 1 0" '
                f'size="{_num(radius)} {_num(half)}" {_WRAP_STYLE}/>')
        for name, body, p in SIDES:
            extra.setdefault(_body(body, side), []).append(f'<site name="{name}_{side}" pos="{_v(*p, side)}" size="0.004"/>')
        for name, action, members, path in LEG:
            mname = f"{name}_{side}"
            elements = []
            k = 0
            for el in path:
                if el[0] == "wrap":
                    elements.append(f'<geom geom="{el[1]}_{side}_wrap" sidesite="{el[2]}_{side}"/>')
                    continue
                site = f"{mname}_{k}"
                k += 1
                extra.setdefault(_body(el[0], side), []).append(f'<site name="{site}" pos="{_v(*el[1:], side)}" {_SITE_STYLE}/>')
                elements.append(f'<site site="{site}"/>')
            tendons.append(f'    <spatial name="{mname}" width="0.005">' + "".join(elements) + "</spatial>")
            force = sum(f for _, f in members)
            names = ", ".join(f"{n} {f:g}" for n, f in members)
            a, b = lengthranges[mname] if lengthranges else (0.0, 1.0)
            actuators.append(f"    <!-- {name.replace('_', ' ')}, {action} ({_G}): {names} -->")
            prm = f"{RANGE} {_num(force)} {CURVES}"
            actuators.append(f'    <general name="{mname}" tendon="{mname}" gainprm="{prm}" biasprm="{prm}" '
                             f'lengthrange="{_num(a)} {_num(b)}"/>')
    return extra, tendons, actuators


# The header is part of the model's bytes (its sha256 is in every controller trained on it): it
# keeps the module paths of when it was written (now hierarchies/muscles/, ontogeny.muscles).
_HEADER = """<!--
  Ontogeny's second muscle humanoid: humanoid27.xml's skeleton, masses, joints, contacts and keyframe,
  the legs' muscles on spatial tendons (sites, wrapping cylinders at the knees and ankles) with
  moment arms that change with the angle, the two-joint hamstrings, rectus femoris and
  gastrocnemius among them; the other DoF keep humanoid27_muscles.xml's fixed-tendon pairs.
  Written by hierarchies/muscle_paths.py (python -m ontogeny.muscle_model, option write): edit that,
  not this file; its docstring gives the design and the sources. F_max: OpenSim gait2392
  (Delp et al. 1990) for the legs and trunk, Holzbaur et al. 2005 for the arms, named per muscle.
  ctrl is the excitation in [0, 1]; each actuator is a <general> with MuJoCo's muscle dynamics,
  gain and bias and actearly="true". Wrapping geoms: group 3, massless, no contacts.
-->"""


def _assemble(lengthranges: dict | None) -> str:
    from ontogeny.muscles.muscle_model import HINGE

    base = DEFAULT_MODEL.read_text()
    joints = HINGE.findall(base)
    extra, leg_tendons, leg_actuators = _parts(lengthranges)
    fixed_tendons, fixed_actuators = fixed_pairs(joints, SPATIAL_KINDS, "fixed tendon, ")  # the DoF without paths here
    _, rest = base.split("-->", 1)
    for body, lines in extra.items():
        geom = f'<geom name="{body}" '
        start = rest.index(geom)
        end = rest.index("\n", start) + 1
        indent = rest[rest.rindex("\n", 0, start) + 1:start]
        rest = rest[:end] + "".join(f"{indent}{line}\n" for line in lines) + rest[end:]
    rest = rest.replace('    <motor gear="1" ctrlrange="-200 200" forcerange="-200 200"/>\n',
                        '    <general dyntype="muscle" gaintype="muscle" biastype="muscle" actearly="true"\n'
                        f'             dynprm="{TIMECONST} 0" ctrlrange="0 1" gainprm="{RANGE} -1 {CURVES}"\n'
                        f'             biasprm="{RANGE} -1 {CURVES}"/>\n')
    rest = rest.replace('<mujoco model="ontogeny_humanoid27">', '<mujoco model="ontogeny_humanoid27_muscles_spatial">')
    start, end = rest.index("  <actuator>"), rest.index("</actuator>") + len("</actuator>")
    block = ("  <tendon>\n" + "\n".join(fixed_tendons + leg_tendons) + "\n  </tendon>\n\n  <actuator>\n" +
             "\n".join(fixed_actuators + leg_actuators) + "\n  </actuator>")
    return _HEADER + rest[:start] + block + rest[end:]


def length_ranges(text: str) -> dict:
    """Each leg muscle's (min, max) tendon length over a GRID^5 grid of hip, knee and ankle angles
    (both legs at once, the same angles), m."""
    import mujoco
    import numpy as np

    m = mujoco.MjModel.from_xml_string(text)
    d = mujoco.MjData(m)
    kinds = ("hip_{}_flexion", "hip_{}_adduction", "hip_{}_rotation", "knee_{}_flexion", "ankle_{}_dorsiflexion")
    adr = [[int(m.jnt_qposadr[m.joint(k.format(s)).id]) for s in "rl"] for k in kinds]
    grids = [np.linspace(*m.jnt_range[m.joint(k.format("r")).id], GRID) for k in kinds]
    names = leg_muscle_names()
    ids = [m.tendon(n).id for n in names]
    lo, hi = np.full(len(ids), np.inf), np.full(len(ids), -np.inf)
    mujoco.mj_resetDataKeyframe(m, d, m.key("rest").id)
    for angles in itertools.product(*grids):
        for (ar, al), q in zip(adr, angles):
            d.qpos[ar] = d.qpos[al] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_tendon(m, d)
        length = d.ten_length[ids]
        lo, hi = np.minimum(lo, length), np.maximum(hi, length)
    return {n: (float(a), float(b)) for n, a, b in zip(names, lo, hi)}


def render() -> str:
    """models/humanoid27_muscles_spatial.xml from models/humanoid27.xml and the table above."""
    return _assemble(length_ranges(_assemble(None)))
