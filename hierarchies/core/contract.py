"""The controller's I/O contract and PD law in Python: the twins of runtime_c/ont_control.h.

The C header is the definition; these mirror it operation for operation so that Python,
the interpreter and the generated C agree to the last bit (tests/test_runtime.py checks).
"""

from __future__ import annotations

import math

# Figure 4.3's seven, then the recovery inputs (issue 15; ont_control.h says what each is). A
# network reads the first NINPUT_THESIS or all NINPUT: a spec whose modules name none of the
# recovery inputs trains a network of the seven, as before they existed.
INPUT_NAMES = ("com_forward", "com_left", "vel_forward", "vel_left", "com_height", "reach", "bias",
               "tilt_forward", "tilt_left", "spin_forward", "spin_left", "feet_forward", "feet_left",
               "sole_r_height", "sole_l_height")
BALANCE_INPUTS = INPUT_NAMES[:5]
NINPUT_THESIS = 7
THESIS_INPUTS = INPUT_NAMES[:NINPUT_THESIS]
RECOVERY_INPUTS = INPUT_NAMES[NINPUT_THESIS:]
NINPUT = len(INPUT_NAMES)
INPUT_COUNTS = (NINPUT_THESIS, NINPUT)  # the input counts a network may have
# (unit, physical units per unit of input) of every input: ont_sense_scale in runtime_c
INPUT_UNITS = {"com_forward": ("m", 0.1), "com_left": ("m", 0.1), "vel_forward": ("m/s", 0.5),
               "vel_left": ("m/s", 0.5), "com_height": ("m", 0.1), "reach": ("", 1.0), "bias": ("", 1.0),
               "tilt_forward": ("", 0.1), "tilt_left": ("", 0.1), "spin_forward": ("rad/s", 1.0),
               "spin_left": ("rad/s", 1.0), "feet_forward": ("m", 0.1), "feet_left": ("m", 0.1),
               "sole_r_height": ("m", 0.05), "sole_l_height": ("m", 0.05)}


def input_count(names) -> int:
    """The network's input count for modules that read these inputs: the seven, or all."""
    return NINPUT if any(n in RECOVERY_INPUTS for n in names) else NINPUT_THESIS
SIGMOID_SLOPE = 4.924273  # Eq. 2.1
TAU_MAX = 200.0  # Nm, section 3.3.3


def sigmoid(x: float) -> float:
    """Eq. 2.1 with the argument clamped to +-60 after scaling, as ont_sigmoid."""
    z = SIGMOID_SLOPE * x
    z = 60.0 if z > 60.0 else (-60.0 if z < -60.0 else z)
    return 1.0 / (1.0 + math.exp(-z))


def output_to_angle(s: float, lo: float, hi: float) -> float:
    """Network output in [0,1] -> target angle in [lo,hi], linearly (ont_output_to_angle)."""
    return lo + s * (hi - lo)


def pd(kp: float, kv: float, theta_d: float, theta: float, dtheta: float, tau_max: float = TAU_MAX) -> float:
    """Eq. 3.2 with zero target velocity, clamped; 0 for any non-finite operand."""
    tau = kp * (theta_d - theta) - kv * dtheta
    if not math.isfinite(tau):
        return 0.0
    return tau_max if tau > tau_max else (-tau_max if tau < -tau_max else tau)


# Default proportional gains per anatomical joint (Nm/rad), kv = 2 sqrt(kp).
# The thesis took its gains from Al Borno et al. 2012 (not public). These follow DeepMimic's
# humanoid3d (chest 1000, hips and knees 500, ankles and shoulders 400, elbows 300); toes and
# wrists, which DeepMimic lacks, get light gains. With them the rest pose held by PD alone
# topples within seconds (the ankles cannot hold the body's toppling stiffness), so standing
# needs the balance feedback that the standing module has to learn.
DEFAULT_KP = {
    "lumbar": 1000.0,
    "hip": 500.0,
    "knee": 500.0,
    "ankle": 400.0,
    "mtp": 100.0,
    "shoulder": 400.0,
    "elbow": 300.0,
    "wrist": 100.0,
}


def default_kp(dof_name: str) -> float:
    return DEFAULT_KP[dof_name.split("_")[0]]


def critical_kv(kp: float) -> float:
    """kv = 2 sqrt(kp): critically damped (section 3.3.3)."""
    return 2.0 * math.sqrt(kp)
