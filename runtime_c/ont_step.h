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
  ONT_STEP_GAIN_FORWARD = 7, /* swing sole target along the heading per m of capture point past the stance sole [-5, 5] */
  ONT_STEP_GAIN_SIDE = 8, /* the same across, outward [-5, 5] */
  ONT_STEP_SIDE_NEAR = 9, /* a side step with the near foot if > 0, else a crossing with the far foot [-1, 1] */
  ONT_STEP_WIDTH_MIN_M = 10, /* the target never closer across to the stance sole than this [0, 1] */
  ONT_STEP_REACH_MAX_M = 11, /* nor farther along or across than this [0.05, 2] */
  ONT_STEP_AUTHORITY = 12, /* in a swing, the swing leg's targets move this share of the way from the network's to the stepper's [0, 1] */
  ONT_STEP_LEG_LENGTH_M = 13, /* hip to sole: the swing leg's angle to its target is (target - hip) / this [0.3, 2] */
  ONT_STEP_HIP_HALF_M = 14, /* the swing hip's joint, this far outward of the COM [0, 0.5] */
  ONT_STEP_FEEDBACK_PER_M = 15, /* rad of swing leg angle per m between the target and the measured swing sole [-20, 20] */
  ONT_STEP_LIFT_KNEE_RAD = 16, /* swing knee flexion at mid swing [-2.5, 2.5] */
  ONT_STEP_LIFT_HIP_RAD = 17, /* swing hip flexion at mid swing (toe clearance) [-2.5, 2.5] */
  ONT_STEP_ANKLE_LEVEL = 18, /* swing ankle dorsiflexion per rad of (knee flexion - the leg's forward angle): the sole level [-2, 2] */
  ONT_STEP_STANCE_SHIFT_RAD = 19, /* stance hip adduction (swing hip: minus) once the weight has moved [-1, 1] */
  ONT_STEP_STANCE_KNEE_RAD = 20, /* stance knee flexion at the end of the swing: the hip lowers, the swing sole lands [-1, 1] */
  ONT_STEP_TORSO_GAIN = 21, /* stance hip flexion and adduction against the pelvis's tilt (rad per unit of tilt) [-5, 5] */
  ONT_STEP_SHIFT_S = 22, /* the weight moves onto the stance foot over this long before the swing sole lifts [0, 2] */
  ONT_STEP_ANKLE_FB_PER_M = 23, /* stance ankle dorsiflexion per m of capture point ahead (of the midpoint; in a swing, of the stance sole) [-20, 20] */
  ONT_STEP_HIP_FB_PER_M = 24, /* stance hip flexion per m of capture point ahead (the same) [-20, 20] */
  ONT_STEP_SIDE_FB_PER_M = 25, /* hip adduction, right plus and left minus, per m of capture point to the left (both feet down) [-20, 20] */
  ONT_STEP_SWING_MIN_S = 26, /* a touchdown counts from this long after lift-off (shift_s after the step began) [0, 5] */
  ONT_STEP_SWING_S = 27, /* the lift and the placement ramp last this long [0.02, 5] */
  ONT_STEP_SWING_MAX_S = 28, /* touchdown by this long after lift-off at the latest [0.02, 10] */
  ONT_STEP_RETURN_S = 29, /* the targets held at touchdown fade to the network's over this [0.01, 10] */
  ONT_STEP_MAX_STEPS = 30, /* steps in a row before the offsets must return (a whole number) [1, 8] */
  ONT_NSTEP_PARAM
};
enum { ONT_STEP_QUIET = 0, ONT_STEP_SWING = 1, ONT_STEP_RETURN = 2 }; /* ont_step_state.phase */
#define ONT_NSTEP_OFF 8 /* offsets: hip flexion, hip adduction, knee flexion, ankle dorsiflexion; right, left */
#define ONT_NSTEP_READ 10 /* the sensed values it reads (ontogeny.core.stepper.READS) */

/* The stepper's state: plain data, reset by ont_step_reset. */
typedef struct ont_step_state_ {
  int phase;          /* ONT_STEP_QUIET, _SWING or _RETURN */
  int swing;          /* the swing foot: 0 right, 1 left; -1 none (QUIET) */
  int cross;          /* 1: this step crosses (its target may pass the stance foot) */
  int lifted;         /* 1: the swing sole has left contact since lift-off */
  int frames;         /* control ticks since this phase (or this step) began */
  int since;          /* ticks since the reset, up to arm_s */
  int fade;           /* ticks since the held offsets began to fade */
  int steps;          /* steps in this sequence (back to 0 in QUIET) */
  int taken;          /* steps since the reset */
  double prev_h[2];   /* the last tick's sole heights (right, left), m */
  double init[2];     /* the swing sole at lift-off, relative to the stance sole: along, outward, m */
  double target[2];   /* its target there, m */
  double hold[ONT_NSTEP_OFF]; /* the targets held at the last touchdown or lift-off, rad */
  double off[ONT_NSTEP_OFF];  /* this tick's step offsets (what a touchdown holds), rad */
  double out[ONT_NSTEP_OFF];  /* this tick's offsets, the balance feedback's included: what is added, rad */
} ont_step_state;

void ont_step_reset(ont_step_state* s);
int ont_step_frame(ont_step_state* s, const double* p, double hz, const double x[ONT_NSTEP_READ],
                   const double net[ONT_NSTEP_OFF], double off[ONT_NSTEP_OFF]);
void ont_step_add(const double off[ONT_NSTEP_OFF], const int joint[ONT_NSTEP_OFF], const double* lo,
                  const double* hi, double* target);

#ifdef __cplusplus
}
#endif
#endif /* ONT_STEP_H */
