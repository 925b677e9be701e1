/* ont_step.c: the stepper;
 * rendered from generator/templates_step.py (HEADER, CORE); do not edit here. Every
 * generated controller with a `step` section carries the same text (static, with its
 * prefix), so training episodes and the generated controller step alike, bit for bit.
 * `python -m ontogeny.generator.templates_step --write` rewrites this file;
 * tests/test_stepper.py checks that it is current. The state machine: ontogeny.core.stepper. */
#include "ont_step.h"

#include <math.h>

/* Quiet, no step taken, armed again arm_s from now. */
void ont_step_reset(ont_step_state* s) {
  int k;
  s->phase = ONT_STEP_QUIET, s->swing = -1, s->frames = 0, s->since = 0, s->fade = 0, s->steps = 0;
  s->cross = 0, s->close = 0, s->lifted = 0, s->walked = 0, s->stopped = 0;
  s->taken = 0;
  s->prev_h[0] = HUGE_VAL, s->prev_h[1] = HUGE_VAL;
  s->init[0] = 0.0, s->init[1] = 0.0, s->target[0] = 0.0, s->target[1] = 0.0;
  for (k = 0; k < ONT_NSTEP_OFF; k++) s->hold[k] = 0.0, s->off[k] = 0.0, s->out[k] = 0.0;
  s->walk_v[0] = 0.0, s->walk_v[1] = 0.0;
  s->yaw = 0.0, s->yaw_hold[0] = 0.0, s->yaw_hold[1] = 0.0;
}

/* smoothstep on [0, 1] */
static double ont_step_smooth(double s) {
  s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
  return s * s * (3.0 - 2.0 * s);
}

/* The support box (the soles' bounding box, grown by the support margins), from the midpoint:
 * box = {x0, x1, y0, y1}, m. */
static void ont_step_box(const double* p, double fx, double fy, double box[4]) {
  double rx = 0.5 * fx, ry = 0.5 * fy, lx = -rx, ly = -ry;
  box[0] = (rx < lx ? rx : lx) - p[ONT_STEP_SUPPORT_BACK_M];
  box[1] = (rx > lx ? rx : lx) + p[ONT_STEP_SUPPORT_FRONT_M];
  box[2] = (ry < ly ? ry : ly) - p[ONT_STEP_SUPPORT_SIDE_M];
  box[3] = (ry > ly ? ry : ly) + p[ONT_STEP_SUPPORT_SIDE_M];
}

/* A step begins: swing foot leg, lift-off sole measured, the offsets of now held, its hip yaw. */
static void ont_step_start(ont_step_state* s, int leg, double fx, double fy, int cross, const double* net, double yaw) {
  double sig = leg == 0 ? 1.0 : -1.0;
  int k;
  s->yaw = yaw;
  s->swing = leg, s->cross = cross, s->close = 0, s->lifted = 0;
  s->phase = ONT_STEP_SWING, s->frames = 0, s->fade = 0;
  s->steps++;
  s->taken++;
  s->stopped = 0;
  s->init[0] = sig * fx, s->init[1] = -fy;
  for (k = 0; k < ONT_NSTEP_OFF; k++) s->hold[k] = net[k] + s->off[k]; /* the targets of now, held */
}

/* A hip's targets q = {flexion, adduction} that hold its leg where it is and put share of
 * SIMBICON's torso torque (the pelvis to torso_pitch_rad and upright) on the pelvis, as PD
 * targets: the hip's angles estimated from the COM (dx, dy from its sole; vx, vy) and the
 * pelvis's tilt (x[8], x[9]), leading by hip_lag_s x their speed (spin: x[10], x[11]). sg: the
 * leg's side, right +1. */
static void ont_step_hip_hold(const double* p, double sg, double share, double dx, double dy, double vx, double vy,
                              const double* x, double q[2]) {
  const double pitch = x[8], roll = x[9], spin_f = x[10], spin_l = x[11], L = p[ONT_STEP_LEG_LENGTH_M];
  const double kt = p[ONT_STEP_TORSO_KP], kd = p[ONT_STEP_TORSO_KD_S], lag = p[ONT_STEP_HIP_LAG_S];
  const double hold_x = kt * (p[ONT_STEP_TORSO_PITCH_RAD] - pitch) - kd * spin_l, hold_y = kt * (0.0 - roll) - kd * -spin_f;
  q[0] = -dx / L + pitch + share * hold_x + lag * (-vx / L + spin_l);
  q[1] = sg * ((-dy + sg * p[ONT_STEP_HIP_HALF_M]) / L + roll) + sg * share * hold_y + lag * sg * (-vy / L + -spin_f);
}

/* The stance legs' balance feedback (ankle and hip strategies), added to this tick's offsets
 * (not held). Both feet down: both legs, xi from the midpoint; in a swing: the stance leg, xi
 * along from the stance sole. */
static void ont_step_balance(const ont_step_state* s, const double* p, double xi_x, double xi_y, double fx,
                             double off[ONT_NSTEP_OFF]) {
  const double ka = p[ONT_STEP_ANKLE_FB_PER_M], kh = p[ONT_STEP_HIP_FB_PER_M], ks = p[ONT_STEP_SIDE_FB_PER_M];
  if (s->phase == ONT_STEP_SWING) {
    const int st = 4 * (1 - s->swing);
    const double sig = s->swing == 0 ? 1.0 : -1.0, ax = xi_x - -sig * 0.5 * fx;
    off[st] = off[st] + kh * ax;
    off[st + 3] = off[st + 3] + ka * ax;
  } else {
    int st;
    for (st = 0; st <= 4; st += 4) {
      off[st] = off[st] + kh * xi_x;
      off[st + 3] = off[st + 3] + ka * xi_x;
    }
    off[1] = off[1] + ks * xi_y;
    off[5] = off[5] - ks * xi_y;
  }
}

/* One control tick: x = the sensed com_forward, com_left, vel_forward, vel_left, feet_forward,
 * feet_left, sole_r_height, sole_l_height, tilt_forward, tilt_left, spin_forward, spin_left
 * (inputs times their scale: m, m/s, the pelvis's up axis, rad/s), cmd = the command (forward,
 * to the left, m/s, heading frame; the turn rate, rad/s to the left; 0, 0, 0: stand), net = the
 * network's targets of the ONT_NSTEP_OFF roles (0 where a role drives no joint), p the
 * parameters, hz the control rate; writes the offsets (rad) to off and s->out (s->off: the
 * step's share); returns the phase. */
int ont_step_frame(ont_step_state* s, const double* p, double hz, const double x[ONT_NSTEP_READ],
                      const double cmd[3], const double net[ONT_NSTEP_OFF], double off[ONT_NSTEP_OFF]) {
  double cx = x[0], cy = x[1], vx = x[2], vy = x[3], fx = x[4], fy = x[5], hr = x[6], hl = x[7], pitch = x[8], roll = x[9];
  const int armed = (double)s->since / hz >= p[ONT_STEP_ARM_S];
  const double turn = armed ? cmd[2] : 0.0; /* the turn counts at once */
  /* a stand commanded (0, 0, 0); with stop_mode 1 the velocity walked at falls to it at stop_accel_mps2 */
  const int stand = (armed ? cmd[0] : 0.0) == 0.0 && (armed ? cmd[1] : 0.0) == 0.0 && turn == 0.0;
  const int stop = p[ONT_STEP_STOP_MODE] > 0.5;
  const double dv = (stop && stand ? p[ONT_STEP_STOP_ACCEL_MPS2] : p[ONT_STEP_WALK_ACCEL_MPS2]) / hz;
  double kx, ky, ux, uy, omega, xi_x, xi_y, box[4], ex, ey, t, keep, pw[ONT_NSTEP_PARAM];
  int contact[2], walk, stopping, out, more, apart, landed, k;
  if (!armed) s->since++;
  /* the command counts once armed (before, no step may start: a stand); the velocity walked at
   * approaches it at walk_accel_mps2 (exactly it once within a tick's change: 0 stands) */
  for (k = 0; k < 2; k++) {
    const double want = armed ? cmd[k] : 0.0, d = want - s->walk_v[k];
    s->walk_v[k] = fabs(d) <= dv ? want : (d > 0.0 ? s->walk_v[k] + dv : s->walk_v[k] - dv);
  }
  kx = s->walk_v[0], ky = s->walk_v[1];
  walk = kx != 0.0 || ky != 0.0 || turn != 0.0; /* walking: a step after every step, walking's gait */
  /* stopping: after a walk the stepper keeps walking's gait and its march, a step at every
   * touchdown and no closing step (the recovery's gait carried the body on; walking's closing step,
   * the soles 0.5 m across, fell), until quiet; from a quiet stance it is the recovery's */
  s->walked = walk ? 1 : (s->phase == ONT_STEP_QUIET ? 0 : s->walked);
  s->stopped = walk ? 0 : s->stopped;
  stopping = stop && !walk && s->walked; /* the stop gait, until QUIET */
  ux = vx - kx, uy = vy - ky;    /* the velocity xi and the balance law see: from the commanded one */
  if (walk || s->walked) { /* the parameters of a walking tick: each GAIT one replaced by its walk_ copy */
    for (k = 0; k < ONT_NSTEP_PARAM; k++) pw[k] = p[k];
    pw[ONT_STEP_SWING_HIP_A_RAD] = p[ONT_STEP_WALK_SWING_HIP_A_RAD];
    pw[ONT_STEP_SWING_KNEE_A_RAD] = p[ONT_STEP_WALK_SWING_KNEE_A_RAD];
    pw[ONT_STEP_SWING_ANKLE_A_RAD] = p[ONT_STEP_WALK_SWING_ANKLE_A_RAD];
    pw[ONT_STEP_SWING_HIP_B_RAD] = p[ONT_STEP_WALK_SWING_HIP_B_RAD];
    pw[ONT_STEP_SWING_KNEE_B_RAD] = p[ONT_STEP_WALK_SWING_KNEE_B_RAD];
    pw[ONT_STEP_SWING_ANKLE_B_RAD] = p[ONT_STEP_WALK_SWING_ANKLE_B_RAD];
    pw[ONT_STEP_PLACE_D] = p[ONT_STEP_WALK_PLACE_D];
    pw[ONT_STEP_PLACE_V] = p[ONT_STEP_WALK_PLACE_V];
    pw[ONT_STEP_PLACE_D_SIDE] = p[ONT_STEP_WALK_PLACE_D_SIDE];
    pw[ONT_STEP_PLACE_V_SIDE] = p[ONT_STEP_WALK_PLACE_V_SIDE];
    pw[ONT_STEP_SWING_OUT_RAD] = p[ONT_STEP_WALK_SWING_OUT_RAD];
    pw[ONT_STEP_STANCE_KNEE_RAD] = p[ONT_STEP_WALK_STANCE_KNEE_RAD];
    pw[ONT_STEP_STANCE_ANKLE_RAD] = p[ONT_STEP_WALK_STANCE_ANKLE_RAD];
    pw[ONT_STEP_TORSO_KP] = p[ONT_STEP_WALK_TORSO_KP];
    pw[ONT_STEP_TORSO_KD_S] = p[ONT_STEP_WALK_TORSO_KD_S];
    pw[ONT_STEP_TORSO_PITCH_RAD] = p[ONT_STEP_WALK_TORSO_PITCH_RAD];
    pw[ONT_STEP_ANKLE_FB_PER_M] = p[ONT_STEP_WALK_ANKLE_FB_PER_M];
    pw[ONT_STEP_HIP_FB_PER_M] = p[ONT_STEP_WALK_HIP_FB_PER_M];
    pw[ONT_STEP_SWING_MIN_S] = p[ONT_STEP_WALK_SWING_MIN_S];
    pw[ONT_STEP_SWING_S] = p[ONT_STEP_WALK_SWING_S];
    pw[ONT_STEP_SWING_MAX_S] = p[ONT_STEP_WALK_SWING_MAX_S];
    pw[ONT_STEP_TORSO_PITCH_RAD] = p[ONT_STEP_WALK_TORSO_PITCH_RAD] + p[ONT_STEP_WALK_LEAN_PER_MPS] * kx;
    if (stopping) { /* stopping: each STOP_GAIT one replaced by its stop_ copy, the support margins stop_support_m */
      pw[ONT_STEP_SWING_HIP_B_RAD] = p[ONT_STEP_STOP_SWING_HIP_B_RAD];
      pw[ONT_STEP_PLACE_D] = p[ONT_STEP_STOP_PLACE_D];
      pw[ONT_STEP_PLACE_V] = p[ONT_STEP_STOP_PLACE_V];
      pw[ONT_STEP_PLACE_D_SIDE] = p[ONT_STEP_STOP_PLACE_D_SIDE];
      pw[ONT_STEP_PLACE_V_SIDE] = p[ONT_STEP_STOP_PLACE_V_SIDE];
      pw[ONT_STEP_SWING_OUT_RAD] = p[ONT_STEP_STOP_SWING_OUT_RAD];
      pw[ONT_STEP_STANCE_KNEE_RAD] = p[ONT_STEP_STOP_STANCE_KNEE_RAD];
      pw[ONT_STEP_TORSO_PITCH_RAD] = p[ONT_STEP_STOP_TORSO_PITCH_RAD];
      pw[ONT_STEP_CLOSE_TOL_M] = p[ONT_STEP_STOP_CLOSE_TOL_M];
      pw[ONT_STEP_RETURN_S] = p[ONT_STEP_STOP_RETURN_S];
      pw[ONT_STEP_ANKLE_FB_PER_M] = p[ONT_STEP_STOP_ANKLE_FB_PER_M];
      pw[ONT_STEP_HIP_FB_PER_M] = p[ONT_STEP_STOP_HIP_FB_PER_M];
      pw[ONT_STEP_SUPPORT_FRONT_M] = p[ONT_STEP_STOP_SUPPORT_M];
      pw[ONT_STEP_SUPPORT_BACK_M] = p[ONT_STEP_STOP_SUPPORT_M];
      pw[ONT_STEP_SUPPORT_SIDE_M] = p[ONT_STEP_STOP_SUPPORT_M];
    }
    p = pw;
  }
  omega = sqrt(ONT_STEP_G / p[ONT_STEP_COM_HEIGHT_M]);
  xi_x = cx + ux / omega;
  xi_y = cy + uy / omega;
  contact[0] = hr < p[ONT_STEP_CONTACT_HEIGHT_M] && fabs(hr - s->prev_h[0]) * hz < p[ONT_STEP_CONTACT_SPEED_MPS];
  contact[1] = hl < p[ONT_STEP_CONTACT_HEIGHT_M] && fabs(hl - s->prev_h[1]) * hz < p[ONT_STEP_CONTACT_SPEED_MPS];
  s->prev_h[0] = hr, s->prev_h[1] = hl;
  ont_step_box(p, fx, fy, box);
  out = xi_x < box[0] || xi_x > box[1] || xi_y < box[2] || xi_y > box[3];
  /* max_steps bounds a recovery, not a walk nor the march after one (its 1000th step, some 260 s
   * on, ended the march and the body fell) */
  more = walk || s->walked || (double)s->steps < p[ONT_STEP_MAX_STEPS];
  ex = fx - 0.0, ey = fy + p[ONT_STEP_STANCE_WIDTH_M]; /* the soles from their quiet place */
  apart = ex * ex + ey * ey > p[ONT_STEP_CLOSE_TOL_M] * p[ONT_STEP_CLOSE_TOL_M];
  if (s->phase == ONT_STEP_SWING) {
    s->frames++;
    t = (double)s->frames / hz; /* since lift-off */
    if (!contact[s->swing]) s->lifted = 1;
    landed = s->lifted && contact[s->swing];
    if (t >= p[ONT_STEP_SWING_MIN_S] && (landed || t >= p[ONT_STEP_SWING_MAX_S])) { /* touchdown */
      /* stopping: walking's march, no closing step; or (stop_mode 1) RETURN, whence a stop step with the
       * foot the capture point calls for while it is out */
      if ((out || walk || s->walked) && !stopping && more && landed) {
        ont_step_start(s, 1 - s->swing, fx, fy, 0, net, p[ONT_STEP_WALK_TURN_S] * turn); /* the next, the other foot */
      } else {
        s->phase = ONT_STEP_RETURN, s->frames = 0, s->fade = 0;
        for (k = 0; k < ONT_NSTEP_OFF; k++) s->hold[k] = net[k] + s->off[k];
        s->yaw_hold[0] = s->off[ONT_STEP_TURN], s->yaw_hold[1] = s->off[ONT_STEP_TURN + 1];
      }
    }
  } else if (armed && more && (out || walk || (apart && (stopping || !(s->walked || s->stopped))))) { /* which foot: across, near (side step) or far (crossing); else unloaded */
    int cross = 0;
    if (out) {
      ex = xi_x > box[1] ? xi_x - box[1] : (xi_x < box[0] ? xi_x - box[0] : 0.0);
      ey = xi_y > box[3] ? xi_y - box[3] : (xi_y < box[2] ? xi_y - box[2] : 0.0);
      if (fabs(ey) >= fabs(ex)) {
        if (p[ONT_STEP_SIDE_NEAR] > 0.0) k = ey > 0.0 ? 1 : 0;
        else k = ey > 0.0 ? 0 : 1, cross = 1;
      } else {
        k = fabs(xi_y - 0.5 * fy) > fabs(xi_y - -(0.5 * fy)) ? 0 : 1;
      }
    } else if (walk) { /* walking on speed: the foot farther across from xi (the unloaded one) */
      k = fabs(xi_y - 0.5 * fy) > fabs(xi_y - -(0.5 * fy)) ? 0 : 1;
    } else { /* captured, the soles apart: the sole farther from xi closes up */
      const double rx = xi_x - 0.5 * fx, ry = xi_y - 0.5 * fy, lx = xi_x + 0.5 * fx, ly = xi_y + 0.5 * fy;
      k = rx * rx + ry * ry > lx * lx + ly * ly ? 0 : 1;
    }
    if (contact[1 - k]) { /* on a stance foot */
      ont_step_start(s, k, fx, fy, cross, net, p[ONT_STEP_WALK_TURN_S] * turn);
      s->close = out || walk ? 0 : 1;
    }
  }
  if (s->phase != ONT_STEP_QUIET) s->fade++;
  keep = 1.0 - ont_step_smooth((double)s->fade / hz / p[ONT_STEP_RETURN_S]);
  /* the held targets (the network's drift after a step kept out), fading to the network's */
  for (k = 0; k < ONT_NSTEP_OFF; k++) off[k] = s->phase != ONT_STEP_QUIET ? keep * (s->hold[k] - net[k]) : 0.0;
  if (s->phase == ONT_STEP_SWING) {
    const int leg = s->swing, b = 4 * leg, st = 4 * (1 - leg);
    const double sig = leg == 0 ? 1.0 : -1.0, L = p[ONT_STEP_LEG_LENGTH_M], a = p[ONT_STEP_AUTHORITY];
    const int lift = (double)s->frames / hz < p[ONT_STEP_SWING_S]; /* SIMBICON's first state; then the reach */
    double sx, sy, dx, dy, tx, ty, want[4], stance[4];
    sx = -sig * 0.5 * fx, sy = -sig * 0.5 * fy; /* the stance sole, from the midpoint */
    dx = cx - sx, dy = cy - sy;                  /* the COM from the stance sole */
    /* the swing thigh's world angles wanted (forward, to the left): the balance law; or, closing
     * up, the sole beside the stance sole at stance_width_m (the hip: over the COM) */
    if (s->close) {
      tx = (lift ? p[ONT_STEP_SWING_HIP_A_RAD] - p[ONT_STEP_SWING_HIP_B_RAD] : 0.0) + (0.0 - dx) / L;
      ty = (-sig * p[ONT_STEP_STANCE_WIDTH_M] - (dy - sig * p[ONT_STEP_HIP_HALF_M])) / L;
    } else {
      tx = (lift ? p[ONT_STEP_SWING_HIP_A_RAD] : p[ONT_STEP_SWING_HIP_B_RAD]) + p[ONT_STEP_PLACE_D] * dx +
           p[ONT_STEP_PLACE_V] * ux;
      ty = -sig * p[ONT_STEP_SWING_OUT_RAD] + p[ONT_STEP_PLACE_D_SIDE] * dy + p[ONT_STEP_PLACE_V_SIDE] * uy;
      if (walk) { /* the stride of the speed wanted (Raibert's neutral point moves with it) */
        tx = tx + p[ONT_STEP_WALK_PLACE_PER_MPS] * kx;
        ty = ty + p[ONT_STEP_WALK_PLACE_SIDE_PER_MPS] * ky;
      }
    }
    s->target[0] = tx, s->target[1] = ty;
    want[0] = tx + pitch, want[1] = sig * (ty + roll);
    want[2] = lift ? p[ONT_STEP_SWING_KNEE_A_RAD] : p[ONT_STEP_SWING_KNEE_B_RAD];
    want[3] = lift ? p[ONT_STEP_SWING_ANKLE_A_RAD] : p[ONT_STEP_SWING_ANKLE_B_RAD];
    ont_step_hip_hold(p, -sig, 1.0, dx, dy, vx, vy, x, stance); /* the stance hip holds the pelvis, alone */
    stance[2] = p[ONT_STEP_STANCE_KNEE_RAD], stance[3] = p[ONT_STEP_STANCE_ANKLE_RAD];
    for (k = 0; k < 4; k++) off[b + k] = (1.0 - a) * off[b + k] + a * (want[k] - net[b + k]);
    for (k = 0; k < 4; k++) off[st + k] = (1.0 - a) * off[st + k] + a * (stance[k] - net[st + k]);
    /* turning (the step's yaw, set at lift-off): the swing foot yaws toward the turn and the pelvis
     * the same way over the stance foot; both are inward yaw for sig (right +1) */
    off[ONT_STEP_TURN] = off[ONT_STEP_TURN + 1] = a * (sig * s->yaw);
  } else if (s->phase == ONT_STEP_RETURN && keep <= 0.0) { /* the offsets are back to 0 */
    if (stopping) s->stopped = 1; /* the stop's stance stays: its own closing step was stop_close_tol_m's */
    s->phase = ONT_STEP_QUIET, s->frames = 0, s->steps = 0, s->swing = -1, s->cross = 0, s->close = 0;
    for (k = 0; k < ONT_NSTEP_OFF; k++) s->hold[k] = 0.0, off[k] = 0.0;
    s->yaw = 0.0, s->yaw_hold[0] = 0.0, s->yaw_hold[1] = 0.0;
  } else if (s->phase == ONT_STEP_RETURN) { /* both feet down: the hips hold the legs where they are and
                                               * share the pelvis's hold (not the touchdown's targets: the
                                               * stance hip's was a torque), fading */
    int leg;
    for (leg = 0; leg < 2; leg++) {
      const double sg = leg == 0 ? 1.0 : -1.0; /* this leg's side: right +1 */
      double q[2];
      ont_step_hip_hold(p, sg, 0.5, cx - sg * 0.5 * fx, cy - sg * 0.5 * fy, vx, vy, x, q);
      off[4 * leg] = keep * (q[0] - net[4 * leg]);
      off[4 * leg + 1] = keep * (q[1] - net[4 * leg + 1]);
      off[ONT_STEP_TURN + leg] = keep * s->yaw_hold[leg]; /* the touchdown's yaw, fading (0 unless it turned) */
    }
  }
  for (k = 0; k < ONT_NSTEP_OFF; k++) s->off[k] = off[k];
  ont_step_balance(s, p, xi_x, xi_y, fx, off);
  for (k = 0; k < ONT_NSTEP_OFF; k++) s->out[k] = off[k];
  return s->phase;
}

/* target[joint[k]] += off[k], clamped to [lo, hi] of that joint, for every k with joint[k] >= 0 */
void ont_step_add(const double off[ONT_NSTEP_OFF], const int joint[ONT_NSTEP_OFF], const double* lo,
                     const double* hi, double* target) {
  int k, j;
  double v;
  for (k = 0; k < ONT_NSTEP_OFF; k++) {
    j = joint[k];
    if (j < 0) continue;
    v = target[j] + off[k];
    target[j] = v < lo[j] ? lo[j] : (v > hi[j] ? hi[j] : v);
  }
}
