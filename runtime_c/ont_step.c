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
  s->cross = 0, s->lifted = 0;
  s->taken = 0;
  s->prev_h[0] = HUGE_VAL, s->prev_h[1] = HUGE_VAL;
  s->init[0] = 0.0, s->init[1] = 0.0, s->target[0] = 0.0, s->target[1] = 0.0;
  for (k = 0; k < ONT_NSTEP_OFF; k++) s->hold[k] = 0.0, s->off[k] = 0.0, s->out[k] = 0.0;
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

/* A step begins: swing foot leg, lift-off sole measured, the offsets of now held. */
static void ont_step_start(ont_step_state* s, int leg, double fx, double fy, int cross, const double* net) {
  double sig = leg == 0 ? 1.0 : -1.0;
  int k;
  s->swing = leg, s->cross = cross, s->lifted = 0;
  s->phase = ONT_STEP_SWING, s->frames = 0, s->fade = 0;
  s->steps++;
  s->taken++;
  s->init[0] = sig * fx, s->init[1] = -fy;
  for (k = 0; k < ONT_NSTEP_OFF; k++) s->hold[k] = net[k] + s->off[k]; /* the targets of now, held */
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
 * feet_left, sole_r_height, sole_l_height, tilt_forward, tilt_left (inputs times their scale: m,
 * m/s, the pelvis's up axis), net = the network's targets of the eight roles (0 where a role
 * drives no joint), p the parameters, hz the control rate; writes the eight offsets (rad) to off
 * and s->out (s->off: the step's share); returns the phase. */
int ont_step_frame(ont_step_state* s, const double* p, double hz, const double x[ONT_NSTEP_READ],
                      const double net[ONT_NSTEP_OFF], double off[ONT_NSTEP_OFF]) {
  double cx = x[0], cy = x[1], vx = x[2], vy = x[3], fx = x[4], fy = x[5], hr = x[6], hl = x[7], pitch = x[8], roll = x[9];
  double omega, xi_x, xi_y, box[4], ex, ey, t, keep;
  int contact[2], armed, out, more, landed, k;
  omega = sqrt(ONT_STEP_G / p[ONT_STEP_COM_HEIGHT_M]);
  xi_x = cx + vx / omega;
  xi_y = cy + vy / omega;
  contact[0] = hr < p[ONT_STEP_CONTACT_HEIGHT_M] && fabs(hr - s->prev_h[0]) * hz < p[ONT_STEP_CONTACT_SPEED_MPS];
  contact[1] = hl < p[ONT_STEP_CONTACT_HEIGHT_M] && fabs(hl - s->prev_h[1]) * hz < p[ONT_STEP_CONTACT_SPEED_MPS];
  s->prev_h[0] = hr, s->prev_h[1] = hl;
  armed = (double)s->since / hz >= p[ONT_STEP_ARM_S];
  if (!armed) s->since++;
  ont_step_box(p, fx, fy, box);
  out = xi_x < box[0] || xi_x > box[1] || xi_y < box[2] || xi_y > box[3];
  more = (double)s->steps < p[ONT_STEP_MAX_STEPS];
  if (s->phase == ONT_STEP_SWING) {
    s->frames++;
    t = (double)s->frames / hz - p[ONT_STEP_SHIFT_S]; /* since lift-off (negative: the weight still moving) */
    if (t > 0.0 && !contact[s->swing]) s->lifted = 1;
    landed = s->lifted && contact[s->swing];
    if (t >= p[ONT_STEP_SWING_MIN_S] && (landed || t >= p[ONT_STEP_SWING_MAX_S])) { /* touchdown */
      if (out && more && landed) {
        ont_step_start(s, 1 - s->swing, fx, fy, 0, net); /* a second step, with the other foot */
      } else {
        s->phase = ONT_STEP_RETURN, s->frames = 0, s->fade = 0;
        for (k = 0; k < ONT_NSTEP_OFF; k++) s->hold[k] = net[k] + s->off[k];
      }
    }
  } else if (armed && out && more) { /* which foot: across, near (side step) or far (crossing); else unloaded */
    int cross = 0;
    ex = xi_x > box[1] ? xi_x - box[1] : (xi_x < box[0] ? xi_x - box[0] : 0.0);
    ey = xi_y > box[3] ? xi_y - box[3] : (xi_y < box[2] ? xi_y - box[2] : 0.0);
    if (fabs(ey) >= fabs(ex)) {
      if (p[ONT_STEP_SIDE_NEAR] > 0.0) k = ey > 0.0 ? 1 : 0;
      else k = ey > 0.0 ? 0 : 1, cross = 1;
    } else {
      k = fabs(xi_y - 0.5 * fy) > fabs(xi_y - -(0.5 * fy)) ? 0 : 1;
    }
    if (contact[1 - k]) ont_step_start(s, k, fx, fy, cross, net); /* on a stance foot */
  }
  if (s->phase != ONT_STEP_QUIET) s->fade++;
  keep = 1.0 - ont_step_smooth((double)s->fade / hz / p[ONT_STEP_RETURN_S]);
  /* the held targets (the network's drift after a step kept out), fading to the network's */
  for (k = 0; k < ONT_NSTEP_OFF; k++) off[k] = s->phase != ONT_STEP_QUIET ? keep * (s->hold[k] - net[k]) : 0.0;
  if (s->phase == ONT_STEP_SWING) {
    const int leg = s->swing, b = 4 * leg, st = 4 * (1 - leg);
    const double sig = leg == 0 ? 1.0 : -1.0, reach = p[ONT_STEP_REACH_MAX_M], L = p[ONT_STEP_LEG_LENGTH_M];
    double sx, sy, ax, au, tx, tu, least, sw, lift, a, mx, mu, fb, lean, hx, hu, leg_x, leg_u, knee, thigh, want[4], ts, w,
        tl, shift, torso, m, px, pu;
    sx = -sig * 0.5 * fx, sy = -sig * 0.5 * fy; /* the stance sole, from the midpoint */
    ax = xi_x - sx;
    au = -sig * (xi_y - sy);
    tx = s->init[0] + p[ONT_STEP_GAIN_FORWARD] * (ax - 0.5 * s->init[0]);
    tx = tx < -reach ? -reach : (tx > reach ? reach : tx);
    tu = s->init[1] + p[ONT_STEP_GAIN_SIDE] * (au - 0.5 * s->init[1]);
    least = s->cross ? -reach : p[ONT_STEP_WIDTH_MIN_M]; /* a crossing may pass the stance foot */
    tu = tu < least ? least : (tu > reach ? reach : tu);
    s->target[0] = tx, s->target[1] = tu;
    t = (double)s->frames / hz;
    ts = p[ONT_STEP_SHIFT_S];
    w = ts > 0.0 ? ont_step_smooth(t / ts) : 1.0; /* the weight shift's share */
    tl = t - ts;
    sw = tl / p[ONT_STEP_SWING_S];
    sw = sw < 0.0 ? 0.0 : (sw > 1.0 ? 1.0 : sw);
    lift = 4.0 * sw * (1.0 - sw);
    a = p[ONT_STEP_AUTHORITY] * ont_step_smooth(2.0 * sw); /* the swing leg's share of the stepper's targets */
    mx = sig * fx, mu = -fy; /* the swing sole, measured */
    fb = tl > 0.0 ? p[ONT_STEP_FEEDBACK_PER_M] : 0.0;
    lean = -sig * roll; /* the pelvis leaning toward the swing side */
    hx = cx - sx; /* the swing hip over the stance sole: the COM, hip_half_m outward of it */
    hu = -sig * (cy - sy) + p[ONT_STEP_HIP_HALF_M];
    m = ont_step_smooth(sw); /* the sole's way from lift-off to the target */
    px = s->init[0] + m * (tx - s->init[0]);
    pu = s->init[1] + m * (tu - s->init[1]);
    leg_x = (px - hx) / L + fb * (px - mx); /* the leg's angles wanted, world frame */
    leg_u = (pu - hu) / L + fb * (pu - mu);
    knee = p[ONT_STEP_LIFT_KNEE_RAD] * lift;
    thigh = leg_x + p[ONT_STEP_LIFT_HIP_RAD] * lift;
    want[0] = thigh + pitch, want[1] = -(leg_u + lean), want[2] = knee;
    want[3] = p[ONT_STEP_ANKLE_LEVEL] * (knee - thigh);
    shift = p[ONT_STEP_STANCE_SHIFT_RAD] * w;
    for (k = 0; k < 4; k++) off[b + k] = (1.0 - a) * off[b + k] + a * (want[k] - net[b + k]);
    off[b + 1] = off[b + 1] - shift * (1.0 - a);
    torso = p[ONT_STEP_TORSO_GAIN];
    off[st] = off[st] - torso * pitch;
    off[st + 1] = off[st + 1] + (shift - torso * lean);
    off[st + 2] = off[st + 2] + p[ONT_STEP_STANCE_KNEE_RAD] * sw;
  } else if (s->phase == ONT_STEP_RETURN && keep <= 0.0) { /* the offsets are back to 0 */
    s->phase = ONT_STEP_QUIET, s->frames = 0, s->steps = 0, s->swing = -1, s->cross = 0;
    for (k = 0; k < ONT_NSTEP_OFF; k++) s->hold[k] = 0.0, off[k] = 0.0;
  } else if (s->phase == ONT_STEP_RETURN) { /* both feet down: both hips hold the pelvis, fading */
    const double hold = p[ONT_STEP_TORSO_GAIN] * keep;
    for (k = 0; k <= 4; k += 4) off[k] = off[k] - hold * pitch;
    off[1] = off[1] + hold * roll;
    off[5] = off[5] - hold * roll;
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
