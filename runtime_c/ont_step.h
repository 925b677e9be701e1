/* ont_step.h: the stepper (issue 25), a closed-loop stepping state machine on the sensed body;
 * rendered from generator/templates_step.py (HEADER, CORE); do not edit here. Every
 * generated controller with a `step` section carries the same text (static, with its
 * prefix), so training episodes and the generated controller step alike, bit for bit.
 * `python -m ontogeny.generator.templates_step --write` rewrites this file;
 * tests/test_stepper.py checks that it is current. The state machine: ontogeny.core.stepper. */
#ifndef ONT_STEP_H
#define ONT_STEP_H

#ifdef __cplusplus
extern "C" {
#endif

#define ONT_STEP_G 9.81 /* m/s^2 */
/* The stepper's parameters: p[ONT_STEP_<NAME>] (ontogeny.core.stepper.PARAMS) */
enum {
  ONT_STEP_COM_HEIGHT_M = 0, /* standing COM height: omega = sqrt(G / this) [0.3, 3] */
  ONT_STEP_ARM_S = 1, /* no step before this long after init or a fault [0, 60] */
  ONT_STEP_SUPPORT_FRONT_M = 2, /* the support box reaches this far ahead of the foremost sole [0, 1] */
  ONT_STEP_SUPPORT_BACK_M = 3, /* and this far behind the hindmost [0, 1] */
  ONT_STEP_SUPPORT_SIDE_M = 4, /* and this far out beside the outer soles [0, 1] */
  ONT_STEP_CONTACT_HEIGHT_M = 5, /* a sole below this height ... [0, 1] */
  ONT_STEP_CONTACT_SPEED_MPS = 6, /* ... moving up or down slower than this is in contact [0, 100] */
  ONT_STEP_SIDE_NEAR = 7, /* a side step with the near foot if > 0, else a crossing with the far foot [-1, 1] */
  ONT_STEP_AUTHORITY = 8, /* in a swing, the legs' targets move this share of the way from the network's to the stepper's [0, 1] */
  ONT_STEP_LEG_LENGTH_M = 9, /* hip to sole: the stance hip's angles are estimated from the COM over the stance sole [0.3, 2] */
  ONT_STEP_HIP_HALF_M = 10, /* the hips' joints, this far outward of the COM [0, 0.5] */
  ONT_STEP_SWING_HIP_A_RAD = 11, /* swing thigh forward of vertical (world frame), first part of the swing: the lift [-2.5, 2.5] */
  ONT_STEP_SWING_KNEE_A_RAD = 12, /* swing knee flexion, the lift [-2.5, 2.5] */
  ONT_STEP_SWING_ANKLE_A_RAD = 13, /* swing ankle dorsiflexion, the lift [-2, 2] */
  ONT_STEP_SWING_HIP_B_RAD = 14, /* swing thigh forward of vertical, second part: the leg reaches for the floor [-2.5, 2.5] */
  ONT_STEP_SWING_KNEE_B_RAD = 15, /* swing knee flexion, the reach [-2.5, 2.5] */
  ONT_STEP_SWING_ANKLE_B_RAD = 16, /* swing ankle dorsiflexion, the reach [-2, 2] */
  ONT_STEP_PLACE_D = 17, /* rad of swing thigh angle per m of COM ahead of the stance sole (SIMBICON's c_d) [-5, 5] */
  ONT_STEP_PLACE_V = 18, /* rad per m/s of COM velocity (SIMBICON's c_v) [-5, 5] */
  ONT_STEP_PLACE_D_SIDE = 19, /* the same across: rad of swing thigh angle to the left per m of COM left of the stance sole [-5, 5] */
  ONT_STEP_PLACE_V_SIDE = 20, /* rad per m/s of COM velocity to the left [-5, 5] */
  ONT_STEP_SWING_OUT_RAD = 21, /* swing thigh outward of vertical (world frame) [-1, 1] */
  ONT_STEP_STANCE_KNEE_RAD = 22, /* stance knee flexion in a swing [-1, 2] */
  ONT_STEP_STANCE_ANKLE_RAD = 23, /* stance ankle dorsiflexion in a swing (before the balance feedback) [-1, 1] */
  ONT_STEP_TORSO_KP = 24, /* stance hip: rad of target per rad of pelvis tilt (a torque on the pelvis of kp x this) [0, 20] */
  ONT_STEP_TORSO_KD_S = 25, /* stance hip: rad of target per rad/s of pelvis spin [0, 5] */
  ONT_STEP_HIP_LAG_S = 26, /* stance hip: the PD's kv / kp, which the target leads by the estimated hip speed [0, 1] */
  ONT_STEP_TORSO_PITCH_RAD = 27, /* the pelvis's forward lean the stance hip holds in a swing [-1, 1] */
  ONT_STEP_ANKLE_FB_PER_M = 28, /* stance ankle dorsiflexion per m of capture point ahead (of the midpoint; in a swing, of the stance sole) [-20, 20] */
  ONT_STEP_HIP_FB_PER_M = 29, /* stance hip flexion per m of capture point ahead (the same) [-20, 20] */
  ONT_STEP_SIDE_FB_PER_M = 30, /* hip adduction, right plus and left minus, per m of capture point to the left (both feet down) [-20, 20] */
  ONT_STEP_STANCE_WIDTH_M = 31, /* the soles' quiet distance across (the right sole to the right of the left), m [0, 1] */
  ONT_STEP_CLOSE_TOL_M = 32, /* captured with the soles farther than this from their quiet place: a closing step [0, 2] */
  ONT_STEP_SWING_MIN_S = 33, /* a touchdown counts from this long after lift-off [0, 5] */
  ONT_STEP_SWING_S = 34, /* the lift lasts this long, then the reach [0.02, 5] */
  ONT_STEP_SWING_MAX_S = 35, /* touchdown by this long after lift-off at the latest [0.02, 10] */
  ONT_STEP_RETURN_S = 36, /* the targets held at touchdown fade to the network's over this [0.01, 10] */
  ONT_STEP_MAX_STEPS = 37, /* steps in a row before the offsets must return (a whole number) [1, 1000] */
  ONT_STEP_WALK_LEAN_PER_MPS = 38, /* walking: more pelvis lean per m/s of forward speed commanded, rad [-1, 1] */
  ONT_STEP_WALK_PLACE_PER_MPS = 39, /* walking: swing thigh forward per m/s commanded forward, rad [-5, 5] */
  ONT_STEP_WALK_PLACE_SIDE_PER_MPS = 40, /* walking: swing thigh to the left per m/s commanded to the left, rad [-5, 5] */
  ONT_STEP_WALK_ACCEL_MPS2 = 41, /* walking: the velocity walked at approaches the commanded one at this rate, m/s^2 [0.01, 100] */
  ONT_STEP_WALK_TURN_S = 42, /* turning: in a swing each hip yaws this x the turn rate commanded (rad per rad/s), the swing foot toward the turn and the pelvis over the stance foot the same way: the heading turns about twice that per step [-1, 1] */
  ONT_STEP_WALK_SWING_HIP_A_RAD = 43, /* walking: swing_hip_a_rad's role [-2.5, 2.5] */
  ONT_STEP_WALK_SWING_KNEE_A_RAD = 44, /* walking: swing_knee_a_rad's role [-2.5, 2.5] */
  ONT_STEP_WALK_SWING_ANKLE_A_RAD = 45, /* walking: swing_ankle_a_rad's role [-2, 2] */
  ONT_STEP_WALK_SWING_HIP_B_RAD = 46, /* walking: swing_hip_b_rad's role [-2.5, 2.5] */
  ONT_STEP_WALK_SWING_KNEE_B_RAD = 47, /* walking: swing_knee_b_rad's role [-2.5, 2.5] */
  ONT_STEP_WALK_SWING_ANKLE_B_RAD = 48, /* walking: swing_ankle_b_rad's role [-2, 2] */
  ONT_STEP_WALK_PLACE_D = 49, /* walking: place_d's role [-5, 5] */
  ONT_STEP_WALK_PLACE_V = 50, /* walking: place_v's role [-5, 5] */
  ONT_STEP_WALK_PLACE_D_SIDE = 51, /* walking: place_d_side's role [-5, 5] */
  ONT_STEP_WALK_PLACE_V_SIDE = 52, /* walking: place_v_side's role [-5, 5] */
  ONT_STEP_WALK_SWING_OUT_RAD = 53, /* walking: swing_out_rad's role [-1, 1] */
  ONT_STEP_WALK_STANCE_KNEE_RAD = 54, /* walking: stance_knee_rad's role [-1, 2] */
  ONT_STEP_WALK_STANCE_ANKLE_RAD = 55, /* walking: stance_ankle_rad's role [-1, 1] */
  ONT_STEP_WALK_TORSO_KP = 56, /* walking: torso_kp's role [0, 20] */
  ONT_STEP_WALK_TORSO_KD_S = 57, /* walking: torso_kd_s's role [0, 5] */
  ONT_STEP_WALK_TORSO_PITCH_RAD = 58, /* walking: torso_pitch_rad's role [-1, 1] */
  ONT_STEP_WALK_ANKLE_FB_PER_M = 59, /* walking: ankle_fb_per_m's role [-20, 20] */
  ONT_STEP_WALK_HIP_FB_PER_M = 60, /* walking: hip_fb_per_m's role [-20, 20] */
  ONT_STEP_WALK_SWING_MIN_S = 61, /* walking: swing_min_s's role [0, 5] */
  ONT_STEP_WALK_SWING_S = 62, /* walking: swing_s's role [0.02, 5] */
  ONT_STEP_WALK_SWING_MAX_S = 63, /* walking: swing_max_s's role [0.02, 10] */
  ONT_STEP_STOP_MODE = 64, /* stopping after a walk: 0, walking's march in place; 1, the stop gait's steps until a touchdown with the capture point inside the stop box, then quiet (a whole number) [0, 1] */
  ONT_STEP_STOP_ACCEL_MPS2 = 65, /* stopping (stop_mode 1, the command 0, 0, 0): the velocity walked at falls to 0 at this rate, m/s^2 [0.01, 100] */
  ONT_STEP_STOP_SUPPORT_M = 66, /* stopping: the support box reaches this far beyond the soles every way [0, 1] */
  ONT_STEP_STOP_SWING_HIP_B_RAD = 67, /* stopping: swing_hip_b_rad's role [-2.5, 2.5] */
  ONT_STEP_STOP_PLACE_D = 68, /* stopping: place_d's role [-5, 5] */
  ONT_STEP_STOP_PLACE_V = 69, /* stopping: place_v's role [-5, 5] */
  ONT_STEP_STOP_PLACE_D_SIDE = 70, /* stopping: place_d_side's role [-5, 5] */
  ONT_STEP_STOP_PLACE_V_SIDE = 71, /* stopping: place_v_side's role [-5, 5] */
  ONT_STEP_STOP_SWING_OUT_RAD = 72, /* stopping: swing_out_rad's role [-1, 1] */
  ONT_STEP_STOP_STANCE_KNEE_RAD = 73, /* stopping: stance_knee_rad's role [-1, 2] */
  ONT_STEP_STOP_TORSO_PITCH_RAD = 74, /* stopping: torso_pitch_rad's role [-1, 1] */
  ONT_STEP_STOP_ANKLE_FB_PER_M = 75, /* stopping: ankle_fb_per_m's role [-20, 20] */
  ONT_STEP_STOP_HIP_FB_PER_M = 76, /* stopping: hip_fb_per_m's role [-20, 20] */
  ONT_STEP_STOP_CLOSE_TOL_M = 77, /* stopping: close_tol_m's role [0, 2] */
  ONT_STEP_STOP_RETURN_S = 78, /* stopping: return_s's role [0.01, 10] */
  ONT_NSTEP_PARAM
};
enum { ONT_STEP_QUIET = 0, ONT_STEP_SWING = 1, ONT_STEP_RETURN = 2 }; /* ont_step_state.phase */
#define ONT_NSTEP_OFF 10 /* offsets: hip flexion, hip adduction, knee flexion, ankle dorsiflexion; right, left;
                          * then the hips' yaws (inward), right, left: turning's */
#define ONT_STEP_TURN 8 /* off[ONT_STEP_TURN + leg]: that hip's yaw */
#define ONT_NSTEP_READ 12 /* the sensed values it reads (ontogeny.core.stepper.READS) */

/* The stepper's state: plain data, reset by ont_step_reset. */
typedef struct ont_step_state_ {
  int phase;          /* ONT_STEP_QUIET, _SWING or _RETURN */
  int swing;          /* the swing foot: 0 right, 1 left; -1 none (QUIET) */
  int cross;          /* 1: this step crosses (its target may pass the stance foot) */
  int close;          /* 1: a closing step (captured, the soles back to their quiet place) */
  int lifted;         /* 1: the swing sole has left contact since lift-off */
  int walked;         /* 1: walking, or stopping (after a walk: walking's march, in place) until QUIET */
  int stopped;        /* 1: quiet where a stop (stop_mode 1) ended: no closing step of the recovery's, until a step */
  int frames;         /* control ticks since this phase (or this step) began */
  int since;          /* ticks since the reset, up to arm_s */
  int fade;           /* ticks since the held offsets began to fade */
  int steps;          /* steps in this sequence (back to 0 in QUIET) */
  int taken;          /* steps since the reset */
  double prev_h[2];   /* the last tick's sole heights (right, left), m */
  double init[2];     /* the swing sole at lift-off, relative to the stance sole: along, outward, m */
  double target[2];   /* the swing thigh's world angles wanted: forward, to the left, rad */
  double hold[ONT_NSTEP_OFF]; /* the targets held at the last touchdown or lift-off, rad */
  double off[ONT_NSTEP_OFF];  /* this tick's step offsets (what a touchdown holds), rad */
  double out[ONT_NSTEP_OFF];  /* this tick's offsets, the balance feedback's included: what is added, rad */
  double walk_v[2];   /* the velocity walked at (forward, left, m/s): the command, approached at walk_accel_mps2 */
  double yaw;         /* this step's hip yaw, rad: walk_turn_s x the turn commanded at lift-off */
  double yaw_hold[2]; /* the hips' yaw offsets at the last touchdown (right, left), fading in RETURN, rad */
} ont_step_state;

void ont_step_reset(ont_step_state* s);
int ont_step_frame(ont_step_state* s, const double* p, double hz, const double x[ONT_NSTEP_READ],
                   const double cmd[3], const double net[ONT_NSTEP_OFF], double off[ONT_NSTEP_OFF]);
void ont_step_add(const double off[ONT_NSTEP_OFF], const int joint[ONT_NSTEP_OFF], const double* lo,
                  const double* hi, double* target);

#ifdef __cplusplus
}
#endif
#endif /* ONT_STEP_H */
