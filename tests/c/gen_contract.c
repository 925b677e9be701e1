/* gen_contract: the generated controller's sensing and reach state machine (prefix g, double)
 * against runtime_c's ont_sense, bit for bit (a NaN matches any NaN), on random and adversarial
 * bodies, also under ASan/UBSan; NaN bodies;
 * the model check. Prints "failures N".
 *
 *   gen_contract CASES STANDING_COM_HEIGHT   (the runtime's standing COM height, %.17g) */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "g.h"
#include "ont_sense.h"

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static double uniform(double lo, double hi) {
  rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
  return lo + (hi - lo) * (double)(rng >> 11) / 9007199254740992.0;
}

static int failures = 0;
static void check(int ok, const char* what, long k) {
  if (!ok && failures++ < 20) printf("FAIL %s (case %ld)\n", what, k);
}

/* The same bits, or both NaN (a NaN's sign and payload depend on instruction selection). */
static int same(const double* a, const double* b, int n) {
  int i;
  for (i = 0; i < n; i++)
    if (!(isnan(a[i]) && isnan(b[i])) && memcmp(&a[i], &b[i], sizeof(double)) != 0) return 0;
  return 1;
}

static void random_body(g_body* b, long k) {
  double* v = &b->com[0];
  int i, n = (int)(sizeof(*b) / sizeof(double));
  double span = k % 7 == 0 ? 1e6 : 2.0;
  for (i = 0; i < n; i++) v[i] = uniform(-span, span);
  if (k % 11 == 0) b->pelvis_x[0] = b->pelvis_x[1] = uniform(-1e-10, 1e-10); /* vertical pelvis */
  if (k % 13 == 0) v[(int)uniform(0, n - 0.001)] = (k % 2) ? NAN : INFINITY;
}

int main(int argc, char** argv) {
  long cases = argc > 1 ? atol(argv[1]) : 10000, k;
  double standing = argc > 2 ? atof(argv[2]) : G_STANDING_COM_HEIGHT;
  const double scale[15] = {0.1, 0.1, 0.5, 0.5, 0.1, 1.0, 1.0, 0.1, 0.1, 1.0, 1.0, 0.1, 0.1, 0.05, 0.05};
  const double rest_hand[3] = {G_REST_HAND_FORWARD, G_REST_HAND_LEFT, G_REST_HAND_UP};
  const double offset[3] = {G_REACH_OFFSET_FORWARD, G_REACH_OFFSET_LEFT, G_REACH_OFFSET_UP};
  check(standing == G_STANDING_COM_HEIGHT, "standing COM height constant", -1);
  for (k = 0; k < cases; k++) {
    g_body b;
    ont_body o;
    double want[15], reach = (double)(k % 2);
    g_real got[G_NINPUT];
    double gw[3], ow[3], fwd[2], left[2];
    random_body(&b, k);
    memcpy(&o, &b, sizeof(o));
    ont_sense_inputs(&o, standing, scale, reach, want);
    g_sense(&b, reach, got);
    check(same(want, got, G_NINPUT), "g_sense == ont_sense_inputs", k);
    {
      g_state s;
      g_init(&s);
      s.reach_goal[0] = uniform(-1, 1), s.reach_goal[1] = uniform(-1, 1), s.reach_goal[2] = uniform(-1, 1);
      g_reach_goal_world(&s, &b, gw);
      ont_sense_heading(o.pelvis_x, fwd, left);
      ont_sense_from_heading(o.pelvis_pos, fwd, left, s.reach_goal, ow);
      check(same(gw, ow, 3), "g_reach_goal_world", k);
    }
  }
  /* the reach state machine over random hand paths, with the control steps in between */
  for (k = 0; k < 200; k++) {
    g_state s;
    int state = 0, frames = 0, reaches = 0, returns = 0, f;
    double goal[3];
    g_init(&s);
    ont_reach_goal(0, rest_hand, offset, goal);
    for (f = 0; f < 1000; f++) {
      g_body b;
      double fw[2], lf[2], hand[3];
      int r;
      memset(&b, 0, sizeof(b));
      b.com[2] = standing;
      b.pelvis_x[0] = cos(0.01 * f), b.pelvis_x[1] = sin(0.01 * f);
      b.pelvis_pos[2] = 1.0;
      /* the hand near the current goal most of the time */
      ont_sense_heading(b.pelvis_x, fw, lf);
      {
        double near_[3] = {goal[0] + uniform(-0.12, 0.12), goal[1] + uniform(-0.12, 0.12), goal[2] + uniform(-0.12, 0.12)};
        ont_sense_from_heading(b.pelvis_pos, fw, lf, near_, b.hand_r);
      }
      ont_sense_to_heading(b.pelvis_pos, fw, lf, b.hand_r, hand);
      if (G_REACH) {
        r = ont_reach_frame(&state, &frames, goal, rest_hand, offset, G_REACH_TOLERANCE, G_REACH_HOLD_FRAMES, hand);
        if (r == 1) reaches++;
        else if (r == 2 && reaches > 0) returns++;
      }
      g_control_step_body(&s, &b);
      check(s.reach_state == state && s.reach_frames == frames && s.reaches == reaches && s.returns == returns &&
                memcmp(s.reach_goal, goal, sizeof(goal)) == 0, "reach state machine", k * 1000 + f);
    }
    if (G_REACH) check(reaches > 0, "the state machine reaches", k);
  }
  /* NaN in: BAD_INPUT, zero torque, no toggle */
  {
    g_state s;
    g_body b;
    g_real theta[G_NJOINT], dtheta[G_NJOINT], tau[G_NJOINT];
    int j, st;
    double sum = 0;
    g_init(&s);
    memset(&b, 0, sizeof(b));
    b.pelvis_x[0] = 1.0;
    b.com_vel[1] = NAN;
    b.hand_r[0] = NAN;
    st = g_control_step_body(&s, &b);
    check(G_STATUS_KIND(st) == G_BAD_INPUT, "NaN body: BAD_INPUT", st);
    for (j = 0; j < G_NJOINT; j++) theta[j] = 0.3, dtheta[j] = 1.0;
    g_physics_step(&s, theta, dtheta, tau);
    for (j = 0; j < G_NJOINT; j++) sum += fabs(tau[j]);
    check(sum == 0.0 && s.reach_state == 0, "NaN body: zero torque, no toggle", -1);
  }
  /* the whole-body COM from parts */
  {
    g_body b;
    const double mass[2] = {1.0, 3.0}, pos[6] = {0, 0, 0, 4, 8, -4}, vel[6] = {1, 0, 0, 1, 4, 0};
    memset(&b, 0, sizeof(b));
    g_body_set_com(&b, 2, mass, pos, vel);
    check(b.com[0] == 3.0 && b.com[1] == 6.0 && b.com[2] == -3.0 && b.com_vel[0] == 1.0 && b.com_vel[1] == 3.0 &&
              b.com_vel[2] == 0.0, "g_body_set_com", -1);
    g_body_set_com(&b, 0, mass, pos, NULL);
    check(isnan(b.com[0]) && b.com_vel[1] == 3.0, "g_body_set_com, no mass", -1);
  }
  /* the pelvis x axis from a quaternion: a yaw of 0.7 rad, then a pitch */
  {
    g_body b;
    memset(&b, 0, sizeof(b));
    g_body_set_pelvis_quat(&b, cos(0.35), 0.0, 0.0, sin(0.35));
    check(fabs(b.pelvis_x[0] - cos(0.7)) < 1e-15 && fabs(b.pelvis_x[1] - sin(0.7)) < 1e-15 && b.pelvis_x[2] == 0.0,
          "g_body_set_pelvis_quat, yaw", -1);
    g_body_set_pelvis_quat(&b, cos(0.2), 0.0, sin(0.2), 0.0); /* pitch 0.4 about y: x axis tips down */
    check(fabs(b.pelvis_x[0] - cos(0.4)) < 1e-15 && fabs(b.pelvis_x[2] + sin(0.4)) < 1e-15, "pitch", -1);
  }
  /* the model check */
  {
    double lo[G_NJOINT], hi[G_NJOINT];
    int j;
    for (j = 0; j < G_NJOINT; j++) lo[j] = g_joint_lo[j], hi[j] = g_joint_hi[j];
    check(g_check_model(G_NJOINT, lo, hi, G_MODEL_MASS) == G_MODEL_OK, "model ok", -1);
    check(g_check_model(G_NJOINT - 1, lo, hi, G_MODEL_MASS) == G_MODEL_NJOINT, "joint count", -1);
    check(g_check_model(G_NJOINT, lo, hi, G_MODEL_MASS * 1.02) == G_MODEL_MASS_DIFFERS, "mass", -1);
    check(g_check_model(G_NJOINT, lo, hi, NAN) == G_MODEL_MASS_DIFFERS, "NaN mass", -1);
    hi[3] += 0.1;
    check(g_check_model(G_NJOINT, lo, hi, G_MODEL_MASS) == G_MODEL_RANGE + 3, "range", -1);
  }
  { /* axes (direction, sign included) and body masses */
    double axis[3 * G_NJOINT], mass[G_NBODY];
    int j;
    for (j = 0; j < G_NJOINT; j++)
      axis[3 * j] = 2 * g_joint_axis[j][0], axis[3 * j + 1] = 2 * g_joint_axis[j][1], axis[3 * j + 2] = 2 * g_joint_axis[j][2];
    for (j = 0; j < G_NBODY; j++) mass[j] = g_body_mass[j];
    check(g_check_joint_axes(axis) == G_MODEL_OK, "axes ok (any length)", -1);
    check(g_check_body_masses(G_NBODY, mass) == G_MODEL_OK, "masses ok", -1);
    check(g_check_body_masses(G_NBODY - 1, mass) == G_MODEL_NBODY, "body count", -1);
    mass[1] -= 0.02 * G_MODEL_MASS, mass[8] += 0.02 * G_MODEL_MASS; /* the same total */
    check(g_check_body_masses(G_NBODY, mass) == G_MODEL_BODY_MASS + 1, "mass moved", -1);
    axis[3 * G_JOINT_KNEE_R_FLEXION + 1] = -axis[3 * G_JOINT_KNEE_R_FLEXION + 1];
    check(g_check_joint_axes(axis) == G_MODEL_AXIS + G_JOINT_KNEE_R_FLEXION, "axis flipped", -1);
    axis[3 * G_JOINT_KNEE_R_FLEXION + 1] = NAN;
    check(g_check_joint_axes(axis) == G_MODEL_AXIS + G_JOINT_KNEE_R_FLEXION, "NaN axis", -1);
    check(!strcmp(g_body_names[0], "pelvis") && !strcmp(g_model_status_string(G_MODEL_BODY_MASS + 1), "a body's mass differs"),
          "body names, strings", -1);
  }
  { /* NaN anywhere in the body: fallen, whatever the rules */
    g_body b;
    memset(&b, 0, sizeof(b));
    b.com[2] = standing;
    check(g_fallen(&b) == 0, "standing", -1);
    b.com[2] = NAN;
    check(g_fallen(&b) & G_FELL_NOT_FINITE, "NaN COM is fallen", -1);
    b.com[2] = standing, b.hand_r[1] = INFINITY;
    check(g_fallen(&b) == G_FELL_NOT_FINITE, "infinite hand is fallen", -1);
  }
  printf("cases %ld failures %d\n", cases, failures);
  return failures != 0;
}
