"""One definition of the sensing and the reach state machine, rendered twice.

CORE below is the C of everything that turns a character's world-frame state into the
controller's inputs (the heading frame, the COM offset over the soles, the scaled inputs,
the feet measurements) and the reach state machine (goal, tolerance, hold, toggle). It uses
no engine types: only world-frame points in double, z up.

It is rendered into
  - runtime_c/ont_sense.c (prefix `ont`, external linkage), which the trainer's MuJoCo adapter
    (ont_character.c), its objectives (ont_episode.c) and the harness call; the file is checked
    in, and tests/test_contract.py fails if it is not this rendering
    (`python -m ontogeny.generator.templates_sensing --write` rewrites it);
  - every generated controller's <prefix>.c (static functions with the prefix), wrapped by the
    public <prefix>_sense / <prefix>_control_step_body / <prefix>_reach_* functions
    (ontogeny.generator.templates_contract).
The same text, compiled with -ffp-contract=off on both sides, gives the same bits: the
generated controller senses exactly as the trainer did. Operation order matters (divide by a
scale, never multiply by its reciprocal), so edit the text here, not its renderings.
"""

from __future__ import annotations

import sys
from pathlib import Path
from ontogeny.core.rendered import write_or_check

# PFX_ is the prefix, LINK the linkage ("static " in generated code, "" in runtime_c).
CORE = """\
/* |a - b| */
LINKdouble PFX_sense_dist3(const double a[3], const double b[3]) {
  double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
  return sqrt(x * x + y * y + z * z);
}

/* Unit forward and left vectors of the heading: the pelvis x axis (world) projected on the
 * floor; +x world when that axis is within 1e-9 of vertical. NaN in, NaN out. */
LINKvoid PFX_sense_heading(const double pelvis_x[3], double fwd[2], double left[2]) {
  double fx = pelvis_x[0], fy = pelvis_x[1];
  double n = sqrt(fx * fx + fy * fy);
  if (n < 1e-9) {
    fx = 1.0, fy = 0.0, n = 1.0;
  }
  fwd[0] = fx / n, fwd[1] = fy / n;
  left[0] = -fwd[1], left[1] = fwd[0];
}

/* out = world - pelvis in the heading frame (forward, left, up), m */
LINKvoid PFX_sense_to_heading(const double pelvis[3], const double fwd[2], const double left[2],
                          const double world[3], double out[3]) {
  double dx = world[0] - pelvis[0], dy = world[1] - pelvis[1];
  out[0] = dx * fwd[0] + dy * fwd[1];
  out[1] = dx * left[0] + dy * left[1];
  out[2] = world[2] - pelvis[2];
}

/* out = heading-frame point p (relative to the pelvis) in world coordinates */
LINKvoid PFX_sense_from_heading(const double pelvis[3], const double fwd[2], const double left[2],
                            const double p[3], double out[3]) {
  out[0] = pelvis[0] + p[0] * fwd[0] + p[1] * left[0];
  out[1] = pelvis[1] + p[0] * fwd[1] + p[1] * left[1];
  out[2] = pelvis[2] + p[2];
}

/* COM minus the midpoint of the soles, in the ground plane, along (fwd, left), m */
LINKvoid PFX_sense_com_offset(const double com[3], const double sole_r[3], const double sole_l[3],
                          const double fwd[2], const double left[2], double out[2]) {
  double dx = com[0] - 0.5 * (sole_r[0] + sole_l[0]), dy = com[1] - 0.5 * (sole_r[1] + sole_l[1]);
  out[0] = dx * fwd[0] + dy * fwd[1];
  out[1] = dx * left[0] + dy * left[1];
}

/* Horizontal distance between the soles, m */
LINKdouble PFX_sense_feet_apart(const double sole_r[3], const double sole_l[3]) {
  return sqrt((sole_r[0] - sole_l[0]) * (sole_r[0] - sole_l[0]) + (sole_r[1] - sole_l[1]) * (sole_r[1] - sole_l[1]));
}

/* The network inputs, in the contract's order (com_forward, com_left, vel_forward, vel_left,
 * com_height, reach, bias, then the recovery inputs tilt_forward, tilt_left, spin_forward,
 * spin_left, feet_forward, feet_left, sole_r_height, sole_l_height): each divided by its
 * scale[i] (scale[5], scale[6] unused). A controller reads the first 7 or all 15. */
LINKvoid PFX_sense_inputs(const PFX_body* b, double standing_com_height, const double scale[15], double reach,
                      double in[15]) {
  double fwd[2], left[2], off[2];
  PFX_sense_heading(b->pelvis_x, fwd, left);
  PFX_sense_com_offset(b->com, b->sole_r, b->sole_l, fwd, left, off);
  in[0] = off[0] / scale[0];
  in[1] = off[1] / scale[1];
  in[2] = (b->com_vel[0] * fwd[0] + b->com_vel[1] * fwd[1]) / scale[2];
  in[3] = (b->com_vel[0] * left[0] + b->com_vel[1] * left[1]) / scale[3];
  in[4] = (b->com[2] - standing_com_height) / scale[4];
  in[5] = reach;
  in[6] = 1.0;
  in[7] = (b->pelvis_z[0] * fwd[0] + b->pelvis_z[1] * fwd[1]) / scale[7];
  in[8] = (b->pelvis_z[0] * left[0] + b->pelvis_z[1] * left[1]) / scale[8];
  in[9] = (b->pelvis_angvel[0] * fwd[0] + b->pelvis_angvel[1] * fwd[1]) / scale[9];
  in[10] = (b->pelvis_angvel[0] * left[0] + b->pelvis_angvel[1] * left[1]) / scale[10];
  in[11] = ((b->sole_r[0] - b->sole_l[0]) * fwd[0] + (b->sole_r[1] - b->sole_l[1]) * fwd[1]) / scale[11];
  in[12] = ((b->sole_r[0] - b->sole_l[0]) * left[0] + (b->sole_r[1] - b->sole_l[1]) * left[1]) / scale[12];
  in[13] = b->sole_r[2] / scale[13];
  in[14] = b->sole_l[2] / scale[14];
}

/* The reach goal of a state (0 rest, 1 reach): the rest hand position, plus the offset while
 * reaching; heading frame relative to the pelvis, m */
LINKvoid PFX_reach_goal(int state, const double rest_hand[3], const double offset[3], double goal[3]) {
  int k;
  for (k = 0; k < 3; k++) goal[k] = rest_hand[k] + (state ? offset[k] : 0.0);
}

/* One control frame of the reach state machine. After at least hold_frames frames in a state
 * (this one counted) with the hand (heading frame) within tol of the goal, the state toggles and
 * the goal moves. Returns 1 when the reach goal was reached, 2 when the rest goal was, else 0.
 * A NaN hand never reaches. */
LINKint PFX_reach_frame(int* state, int* state_frames, double goal[3], const double rest_hand[3],
                    const double offset[3], double tol, int hold_frames, const double hand[3]) {
  int reached;
  (*state_frames)++;
  if (*state_frames >= hold_frames && PFX_sense_dist3(hand, goal) <= tol) {
    reached = *state ? 1 : 2;
    *state = !*state;
    *state_frames = 0;
    PFX_reach_goal(*state, rest_hand, offset, goal);
    return reached;
  }
  return 0;
}
"""

def runtime_file() -> Path:
    from ontogeny.core.paths import RUNTIME_C_DIR

    return RUNTIME_C_DIR / "ont_sense.c"


def core(prefix: str, static: bool) -> str:
    """CORE with this prefix; static functions for generated code, external for runtime_c."""
    text = CORE.replace("PFX_", f"{prefix}_").replace("LINK", "static " if static else "")
    return text


def runtime_source() -> str:
    """runtime_c/ont_sense.c, as it must be checked in."""
    return ("/* ont_sense.c: rendered from generator/templates_sensing.py (CORE); do not edit here.\n"
            " * Every generated controller carries the same text (static, with its prefix), so the\n"
            " * trainer, the harness and the generated controller sense alike, bit for bit.\n"
            " * `python -m ontogeny.generator.templates_sensing --write` rewrites this file;\n"
            " * tests/test_contract.py checks that it is current. See ont_sense.h. */\n"
            "#include \"ont_sense.h\"\n\n#include <math.h>\n\n" + core("ont", static=False))


def main(argv=None) -> int:
    return write_or_check(runtime_file(), runtime_source(), "ontogeny.generator.templates_sensing", argv)


if __name__ == "__main__":  # one line for a refusal or a bug, as `ontogeny` does
    from ontogeny.core import front_door

    sys.exit(front_door.guarded("python -m ontogeny.generator.templates_sensing", main))
