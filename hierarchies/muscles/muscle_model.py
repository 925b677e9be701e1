"""The muscle-actuated humanoid: models/humanoid27_muscles.xml, written from humanoid27.xml.

The skeleton, masses, joints, contacts and keyframe are humanoid27.xml's, byte for byte; only
the actuators differ. Each DoF gets an antagonist pair of MuJoCo `<muscle>` actuators, each on a
fixed tendon of that one joint (length = coef * angle, coef = -r for the muscle that pulls the
angle up, +r for the one that pulls it down; r the moment arm). Fixed tendons first, because
with one lumped group per direction a path adds nothing the moment arm does not say (the
model is then scale-invariant in r for fixed r * F_max); spatial tendons with angle-dependent
moment arms and two-joint muscles are the next step (issue 17).

Each muscle stands for a group of human muscles: its maximum isometric force F_max is the sum
of its members' (lower limb and trunk: OpenSim's gait2392 model, after Delp et al. 1990,
IEEE TBME 37(8):757-767, with the trunk actuators of Anderson & Pandy 1999; upper limb:
Holzbaur, Murray & Delp 2005, Ann. Biomed. Eng. 33(6):829-840), transcribed into MUSCLES below
with the members named; a muscle may belong to the group of several DoF (the hamstrings extend
the hip and flex the knee), as a lumped per-DoF model must count it. The moment arms are
representative adult values at the neutral pose (about 5 cm at the hip and ankle, 3-4 cm at
the knee and elbow, 1.5 cm at the wrist). Fibre lengths: MuJoCo's own normalisation, the
operating range [0.75, 1.05] optimal lengths over the joint's range (lengthrange set here from
the joint range, not searched by the compiler). Activation dynamics: MuJoCo's defaults
(10 ms activation, 40 ms deactivation, hard switching), with actearly: the force of a step uses
the activation that step's excitation gives (one step of delay less; measured in README
"Muscles").

The trap: humanoid27.xml's `<default><motor forcerange="-200 200">` sets every actuator's
default, muscles included (all actuator shortcuts share one default), so this file drops it.

The second model, models/humanoid27_muscles_spatial.xml (muscles on spatial tendons, the
two-joint leg muscles), is muscle_paths.py's; `python -m ontogeny.muscles` writes and checks both.

    python -m ontogeny.muscles --write          rewrites models/humanoid27_muscles*.xml
    python -m ontogeny.muscles --check          exit 1 if one is stale (tests/test_muscles*.py)
"""

from __future__ import annotations

import re

from ontogeny.core.paths import DEFAULT_MODEL, MODELS_DIR

MUSCLE_MODEL = MODELS_DIR / "humanoid27_muscles.xml"

# Per DoF kind (the DoF name without its side): (direction, name, moment arm m, members (name, N)).
# "+" pulls the angle up (the movement the DoF is named after), "-" down.
_G = "gait2392"  # OpenSim gait2392 (Delp et al. 1990)
_H = "Holzbaur 2005"
MUSCLES = {
    "lumbar_flexion": (
        ("+", "abdominals", 0.08, _G, [("intobl_r", 900), ("intobl_l", 900), ("extobl_r", 900), ("extobl_l", 900)]),
        ("-", "erector_spinae", 0.05, _G, [("ercspn_r", 2500), ("ercspn_l", 2500)])),
    "lumbar_bending": (
        ("+", "side_flexors_a", 0.08, _G, [("ercspn", 2500), ("intobl", 900), ("extobl", 900)]),
        ("-", "side_flexors_b", 0.08, _G, [("ercspn", 2500), ("intobl", 900), ("extobl", 900)])),
    "lumbar_rotation": (
        ("+", "rotators_a", 0.06, _G, [("intobl", 900), ("extobl (other side)", 900)]),
        ("-", "rotators_b", 0.06, _G, [("intobl", 900), ("extobl (other side)", 900)])),
    "shoulder_flexion": (
        ("+", "flexors", 0.03, _H, [("DELT1", 1142.6), ("PECM1", 364.4), ("CORB", 242.5), ("BIClong", 624.3)]),
        ("-", "extensors", 0.035, _H, [("DELT3", 259.9), ("LAT1-3", 1059.9), ("TMAJ", 425.4), ("TRIlong", 798.5)])),
    "shoulder_adduction": (
        ("+", "adductors", 0.035, _H, [("PECM2", 515.4), ("PECM3", 390.6), ("LAT1-3", 1059.9), ("TMAJ", 425.4)]),
        ("-", "abductors", 0.03, _H, [("DELT2", 1142.6), ("SUPSP", 487.8)])),
    "shoulder_rotation": (
        ("+", "internal_rotators", 0.02, _H, [("SUBSC", 1377.8), ("PECM2", 515.4)]),
        ("-", "external_rotators", 0.02, _H, [("INFSP", 1210.8), ("TMIN", 354.3)])),
    "elbow_flexion": (
        ("+", "flexors", 0.035, _H, [("BIClong", 624.3), ("BICshort", 435.6), ("BRA", 987.3), ("BRD", 261.3)]),
        ("-", "extensors", 0.02, _H, [("TRIlong", 798.5), ("TRIlat", 624.3), ("TRImed", 624.3)])),
    "wrist_flexion": (
        ("+", "flexors", 0.015, _H, [("FCR", 407.9), ("FCU", 479.8)]),
        ("-", "extensors", 0.015, _H, [("ECRL", 337.3), ("ECRB", 252.5), ("ECU", 192.9)])),
    "wrist_deviation": (
        ("+", "ulnar_deviators", 0.015, _H, [("FCU", 479.8), ("ECU", 192.9)]),
        ("-", "radial_deviators", 0.015, _H, [("FCR", 407.9), ("ECRL", 337.3)])),
    "hip_flexion": (
        ("+", "flexors", 0.045, _G, [("iliacus", 1073), ("psoas", 1113), ("rect_fem", 1169), ("sar", 156), ("tfl", 233),
                                      ("pect", 266)]),
        ("-", "extensors", 0.05, _G, [("glut_max1-3", 1944), ("semimem", 1288), ("semiten", 410), ("bifemlh", 896),
                                       ("add_mag1-3", 1212)])),
    "hip_adduction": (
        ("+", "adductors", 0.05, _G, [("add_long", 627), ("add_brev", 429), ("add_mag1-3", 1212), ("grac", 162),
                                       ("pect", 266)]),
        ("-", "abductors", 0.05, _G, [("glut_med1-3", 2045), ("glut_min1-3", 878), ("tfl", 233), ("peri", 444)])),
    "hip_rotation": (
        ("+", "internal_rotators", 0.03, _G, [("glut_med1", 819), ("glut_min1", 270), ("tfl", 233)]),
        ("-", "external_rotators", 0.03, _G, [("quad_fem", 381), ("gem", 164), ("peri", 444), ("glut_med3", 653),
                                               ("glut_min3", 323)])),
    "knee_flexion": (
        ("+", "flexors", 0.03, _G, [("semimem", 1288), ("semiten", 410), ("bifemlh", 896), ("bifemsh", 804),
                                     ("med_gas", 1558), ("lat_gas", 683), ("grac", 162), ("sar", 156)]),
        ("-", "extensors", 0.04, _G, [("vas_med", 1294), ("vas_int", 1365), ("vas_lat", 1871), ("rect_fem", 1169)])),
    "ankle_dorsiflexion": (
        ("+", "dorsiflexors", 0.04, _G, [("tib_ant", 905), ("ext_dig", 512), ("ext_hal", 162), ("per_tert", 180)]),
        ("-", "plantarflexors", 0.05, _G, [("soleus", 3549), ("med_gas", 1558), ("lat_gas", 683), ("tib_post", 1588),
                                            ("flex_dig", 310), ("flex_hal", 322), ("per_brev", 435), ("per_long", 943)])),
    "mtp_extension": (
        ("+", "extensors", 0.02, _G, [("ext_dig", 512), ("ext_hal", 162)]),
        ("-", "flexors", 0.02, _G, [("flex_dig", 310), ("flex_hal", 322)])),
}

# MuJoCo's <muscle> defaults, written out: operating range, then scale, lmin, lmax, vmax, fpmax,
# fvmax; activation and deactivation time constants (s).
RANGE = "0.75 1.05"
CURVES = "200 0.5 1.6 1.5 1.3 1.2"
TIMECONST = "0.01 0.04"

HINGE = re.compile(r'<joint name="([a-z_]+)" axis="[^"]*" range="([-0-9.]+) ([-0-9.]+)"/>')


def dof_kind(dof: str) -> str:
    """'hip_r_flexion' -> 'hip_flexion'; 'lumbar_flexion' stays."""
    parts = dof.split("_")
    return "_".join(p for p in parts if p not in ("r", "l"))


def _num(x: float) -> str:
    return f"{x:.6g}"


def fixed_pairs(joints, skip=frozenset(), note: str = "") -> tuple[list, list]:
    """MJCF lines (tendons, actuators) of the fixed antagonist pair of every hinge in `joints`
    ((name, lo, hi) as HINGE finds them) whose kind is not in `skip`; `note` goes into each
    actuator's comment before r*F_max."""
    tendons, actuators = [], []
    for dof, lo, hi in joints:
        if dof_kind(dof) in skip:
            continue
        lo, hi = float(lo), float(hi)
        for sign, group, r, source, members in MUSCLES[dof_kind(dof)]:
            force = sum(f for _, f in members)
            coef = -r if sign == "+" else r
            a, b = sorted((coef * lo, coef * hi))
            name = f"{dof}_{'pos' if sign == '+' else 'neg'}"
            names = ", ".join(f"{n} {f:g}" for n, f in members)
            tendons.append(f'    <fixed name="{name}"><joint joint="{dof}" coef="{_num(coef)}"/></fixed>')
            actuators.append(f"    <!-- {group} ({source}): {names}; {note}r*F_max {r * force:.0f} Nm -->")
            prm = f"{RANGE} {_num(force)} {CURVES}"
            actuators.append(f'    <general name="{name}" tendon="{name}" gainprm="{prm}" biasprm="{prm}" '
                             f'lengthrange="{_num(a)} {_num(b)}"/>')
    return tendons, actuators


def render() -> str:
    """models/humanoid27_muscles.xml from models/humanoid27.xml."""
    base = DEFAULT_MODEL.read_text()
    tendons, actuators = fixed_pairs(HINGE.findall(base))
    head, rest = base.split("-->", 1)
    # The header is part of the model's bytes, and their sha256 is in every controller trained on
    # it: it keeps the module paths of when it was written (now hierarchies/muscles/, ontogeny.muscles).
    header = ("<!--\n  Ontogeny's muscle-actuated humanoid: humanoid27.xml's skeleton, masses, joints and keyframe\n"
              "  with an antagonist pair of MuJoCo muscles per DoF on fixed tendons (54 muscles).\n"
              "  Written by hierarchies/muscle_model.py (python -m ontogeny.muscle_model, option write): edit that,\n"
              "  not this file; its docstring gives the sources of the forces and moment arms.\n"
              "  Muscle <dof>_pos pulls the angle up (coef -r: it shortens as the angle grows), <dof>_neg\n"
              "  pulls it down; ctrl is the excitation in [0, 1], MuJoCo integrates the activation.\n"
              "  Each actuator is a <general> with MuJoCo's muscle dynamics, gain and bias (what <muscle>\n"
              "  expands to; gainprm = range, F_max, then <muscle>'s defaults) and actearly=\"true\" (the force\n"
              "  uses the activation after this step's update; <muscle> does not take that attribute).\n"
              "  No motor default here: <default><motor forcerange> would cap every muscle too.\n-->")
    rest = rest.replace('    <motor gear="1" ctrlrange="-200 200" forcerange="-200 200"/>\n',
                        '    <general dyntype="muscle" gaintype="muscle" biastype="muscle" actearly="true"\n'
                        f'             dynprm="{TIMECONST} 0" ctrlrange="0 1" gainprm="{RANGE} -1 {CURVES}"\n'
                        f'             biasprm="{RANGE} -1 {CURVES}"/>\n')
    rest = rest.replace('<mujoco model="ontogeny_humanoid27">', '<mujoco model="ontogeny_humanoid27_muscles">')
    start, end = rest.index("  <actuator>"), rest.index("</actuator>") + len("</actuator>")
    block = ("  <tendon>\n" + "\n".join(tendons) + "\n  </tendon>\n\n  <actuator>\n" + "\n".join(actuators) +
             "\n  </actuator>")
    return header + rest[:start] + block + rest[end:]
