/* ont_control: the controller's I/O contract and the PD law, engine-agnostic.
 *
 * Inputs (ONT_NINPUT, Figure 4.3 of the thesis): the balance sensors, the reach-control
 * input and the bias. The balance sensors are the centre of mass relative to a balanced
 * target, expressed in the pelvis heading frame (x forward, y left, z up) and scaled so
 * that a standing character sees values of order one:
 *   com_forward, com_left   COM minus the midpoint of the feet, in ground plane, / 0.1 m
 *   vel_forward, vel_left   COM velocity in the ground plane, / 0.5 m/s
 *   com_height              COM height minus its standing height, / 0.1 m
 *   reach                   the reaching state machine: 0 rest, 1 reach
 *   bias                    always 1.0
 * After them the recovery inputs (issue 15), which no thesis module reads: a controller's
 * network takes the first ONT_NINPUT_THESIS inputs or all ONT_NINPUT (controller.json's list):
 *   tilt_forward, tilt_left       the pelvis's z axis along the heading's forward and left
 *                                 (the sine of its lean), / 0.1
 *   spin_forward, spin_left       the pelvis's angular velocity about the forward and the left
 *                                 axis, rad/s / 1 (spin_left > 0: pitching forward)
 *   feet_forward, feet_left       the right sole minus the left, ground plane, heading frame, / 0.1 m
 *   sole_r_height, sole_l_height  the soles' heights above z = 0 (contact: near 0), / 0.05 m
 * Which points, which frame and when to sample: ont_sense.h (the sensing itself, which the
 * generated controllers carry too).
 * Outputs: one target angle per actuated DoF. A network output s in [0,1] maps linearly onto
 * the joint's range, lo at 0 and hi at 1. A new network with small weights sits in the middle
 * of the sigmoid, so it starts at mid-range: holding the rest pose (from the bias input) is
 * what the posing module has to learn, as in the thesis.
 *
 * PD (Eq. 3.2) with a zero target velocity: tau = kp (theta_d - theta) - kv dtheta,
 * clamped to +-tau_max. A non-finite operand gives zero torque, never a full-torque command.
 */
#ifndef ONT_CONTROL_H
#define ONT_CONTROL_H

#include <math.h>

#ifdef __cplusplus
extern "C" {
#endif

enum {
  ONT_IN_COM_FORWARD = 0,
  ONT_IN_COM_LEFT,
  ONT_IN_VEL_FORWARD,
  ONT_IN_VEL_LEFT,
  ONT_IN_COM_HEIGHT,
  ONT_IN_REACH,
  ONT_IN_BIAS,
  ONT_NINPUT_THESIS, /* Figure 4.3's seven end here */
  ONT_IN_TILT_FORWARD = ONT_NINPUT_THESIS,
  ONT_IN_TILT_LEFT,
  ONT_IN_SPIN_FORWARD,
  ONT_IN_SPIN_LEFT,
  ONT_IN_FEET_FORWARD,
  ONT_IN_FEET_LEFT,
  ONT_IN_SOLE_R_HEIGHT,
  ONT_IN_SOLE_L_HEIGHT,
  ONT_NINPUT
};

#define ONT_SCALE_COM 0.1    /* m: COM offset and height error per unit input */
#define ONT_SCALE_VEL 0.5    /* m/s: COM velocity per unit input */
#define ONT_SCALE_TILT 0.1   /* pelvis lean (sine) per unit input */
#define ONT_SCALE_SPIN 1.0   /* rad/s: pelvis angular velocity per unit input */
#define ONT_SCALE_FEET 0.1   /* m: right sole minus left per unit input */
#define ONT_SCALE_SOLE 0.05  /* m: sole height per unit input */
#define ONT_TAU_MAX 200.0    /* Nm: the clamp of section 3.3.3 */

extern const char* const ont_input_names[ONT_NINPUT];

/* Network output s in [0,1] -> target angle in [lo,hi]. */
static inline double ont_output_to_angle(double s, double lo, double hi) { return lo + s * (hi - lo); }

/* Eq. 3.2 for one DoF, clamped; zero torque when any operand is not finite. */
static inline double ont_pd(double kp, double kv, double theta_d, double theta, double dtheta,
                            double tau_max) {
  double tau = kp * (theta_d - theta) - kv * dtheta;
  if (!isfinite(tau)) return 0.0;
  return tau > tau_max ? tau_max : (tau < -tau_max ? -tau_max : tau);
}

#ifdef __cplusplus
}
#endif
#endif /* ONT_CONTROL_H */
