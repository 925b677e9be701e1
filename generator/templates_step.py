"""One definition of the stepper's C (ontogeny.core.stepper), rendered twice.

HEADER is its state struct and parameter indices, CORE its functions: the state machine on the
eight sensed values (physical units) and a parameter vector, with no controller types, so that

  - runtime_c/ont_step.h and ont_step.c (prefix `ont`, external linkage) are this text, which
    the trainer's step episodes run (runtime_c/ont_offset.c, ont_offset_episode_step); both files
    are checked in and tests/test_stepper.py fails if they are not this rendering
    (`python -m ontogeny.generator.templates_step --write` rewrites them, `--check` says);
  - every generated controller whose controller.json has a `step` section carries the same
    text (static, with its prefix), its parameters as a constant table, its state in
    <prefix>_state.step, run by <prefix>_control_step after the network and the reflex
    (state_fields, header and source below).

ontogeny.core.stepper.Stepper is the reference, operation for operation in double; with
-ffp-contract=off on both sides the three agree to the last bit. Only sqrt and fabs from libm
(correctly rounded or exact everywhere): the envelopes are polynomials. Edit the text here,
not its renderings.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ontogeny.core import stepper as stepmod
from ontogeny.core.rendered import write_or_check_all

from .c_text import double as _d

# PFX_ / UPFX_ are the prefix in lower / upper case, LINK the linkage ("static " or "").
HEADER = """\
/* The stepper's parameters: p[UPFX_STEP_<NAME>] (ontogeny.core.stepper.PARAMS) */
enum {
PARAM_ENUM
  UPFX_NSTEP_PARAM
};
enum { UPFX_STEP_QUIET = 0, UPFX_STEP_SWING = 1, UPFX_STEP_RETURN = 2 }; /* PFX_step_state.phase */
#define UPFX_NSTEP_OFF 10 /* offsets: hip flexion, hip adduction, knee flexion, ankle dorsiflexion; right, left;
                          * then the hips' yaws (inward), right, left: turning's */
#define UPFX_STEP_TURN 8 /* off[UPFX_STEP_TURN + leg]: that hip's yaw */
#define UPFX_NSTEP_READ NREAD_VALUE /* the sensed values it reads (ontogeny.core.stepper.READS) */

/* The stepper's state: plain data, reset by PFX_step_reset. */
typedef struct PFX_step_state_ {
  int phase;          /* UPFX_STEP_QUIET, _SWING or _RETURN */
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
  double hold[UPFX_NSTEP_OFF]; /* the targets held at the last touchdown or lift-off, rad */
  double off[UPFX_NSTEP_OFF];  /* this tick's step offsets (what a touchdown holds), rad */
  double out[UPFX_NSTEP_OFF];  /* this tick's offsets, the balance feedback's included: what is added, rad */
  double walk_v[2];   /* the velocity walked at (forward, left, m/s): the command, approached at walk_accel_mps2 */
  double yaw;         /* this step's hip yaw, rad: walk_turn_s x the turn commanded at lift-off */
  double yaw_hold[2]; /* the hips' yaw offsets at the last touchdown (right, left), fading in RETURN, rad */
} PFX_step_state;
"""

CORE = """\
/* Quiet, no step taken, armed again arm_s from now. */
LINKvoid PFX_step_reset(PFX_step_state* s) {
  int k;
  s->phase = UPFX_STEP_QUIET, s->swing = -1, s->frames = 0, s->since = 0, s->fade = 0, s->steps = 0;
  s->cross = 0, s->close = 0, s->lifted = 0, s->walked = 0, s->stopped = 0;
  s->taken = 0;
  s->prev_h[0] = HUGE_VAL, s->prev_h[1] = HUGE_VAL;
  s->init[0] = 0.0, s->init[1] = 0.0, s->target[0] = 0.0, s->target[1] = 0.0;
  for (k = 0; k < UPFX_NSTEP_OFF; k++) s->hold[k] = 0.0, s->off[k] = 0.0, s->out[k] = 0.0;
  s->walk_v[0] = 0.0, s->walk_v[1] = 0.0;
  s->yaw = 0.0, s->yaw_hold[0] = 0.0, s->yaw_hold[1] = 0.0;
}

/* smoothstep on [0, 1] */
static double PFX_step_smooth(double s) {
  s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
  return s * s * (3.0 - 2.0 * s);
}

/* The support box (the soles' bounding box, grown by the support margins), from the midpoint:
 * box = {x0, x1, y0, y1}, m. */
static void PFX_step_box(const double* p, double fx, double fy, double box[4]) {
  double rx = 0.5 * fx, ry = 0.5 * fy, lx = -rx, ly = -ry;
  box[0] = (rx < lx ? rx : lx) - p[UPFX_STEP_SUPPORT_BACK_M];
  box[1] = (rx > lx ? rx : lx) + p[UPFX_STEP_SUPPORT_FRONT_M];
  box[2] = (ry < ly ? ry : ly) - p[UPFX_STEP_SUPPORT_SIDE_M];
  box[3] = (ry > ly ? ry : ly) + p[UPFX_STEP_SUPPORT_SIDE_M];
}

/* A step begins: swing foot leg, lift-off sole measured, the offsets of now held, its hip yaw. */
static void PFX_step_start(PFX_step_state* s, int leg, double fx, double fy, int cross, const double* net, double yaw) {
  double sig = leg == 0 ? 1.0 : -1.0;
  int k;
  s->yaw = yaw;
  s->swing = leg, s->cross = cross, s->close = 0, s->lifted = 0;
  s->phase = UPFX_STEP_SWING, s->frames = 0, s->fade = 0;
  s->steps++;
  s->taken++;
  s->stopped = 0;
  s->init[0] = sig * fx, s->init[1] = -fy;
  for (k = 0; k < UPFX_NSTEP_OFF; k++) s->hold[k] = net[k] + s->off[k]; /* the targets of now, held */
}

/* A hip's targets q = {flexion, adduction} that hold its leg where it is and put share of
 * SIMBICON's torso torque (the pelvis to torso_pitch_rad and upright) on the pelvis, as PD
 * targets: the hip's angles estimated from the COM (dx, dy from its sole; vx, vy) and the
 * pelvis's tilt (x[8], x[9]), leading by hip_lag_s x their speed (spin: x[10], x[11]). sg: the
 * leg's side, right +1. */
static void PFX_step_hip_hold(const double* p, double sg, double share, double dx, double dy, double vx, double vy,
                              const double* x, double q[2]) {
  const double pitch = x[8], roll = x[9], spin_f = x[10], spin_l = x[11], L = p[UPFX_STEP_LEG_LENGTH_M];
  const double kt = p[UPFX_STEP_TORSO_KP], kd = p[UPFX_STEP_TORSO_KD_S], lag = p[UPFX_STEP_HIP_LAG_S];
  const double hold_x = kt * (p[UPFX_STEP_TORSO_PITCH_RAD] - pitch) - kd * spin_l, hold_y = kt * (0.0 - roll) - kd * -spin_f;
  q[0] = -dx / L + pitch + share * hold_x + lag * (-vx / L + spin_l);
  q[1] = sg * ((-dy + sg * p[UPFX_STEP_HIP_HALF_M]) / L + roll) + sg * share * hold_y + lag * sg * (-vy / L + -spin_f);
}

/* The stance legs' balance feedback (ankle and hip strategies), added to this tick's offsets
 * (not held). Both feet down: both legs, xi from the midpoint; in a swing: the stance leg, xi
 * along from the stance sole. */
static void PFX_step_balance(const PFX_step_state* s, const double* p, double xi_x, double xi_y, double fx,
                             double off[UPFX_NSTEP_OFF]) {
  const double ka = p[UPFX_STEP_ANKLE_FB_PER_M], kh = p[UPFX_STEP_HIP_FB_PER_M], ks = p[UPFX_STEP_SIDE_FB_PER_M];
  if (s->phase == UPFX_STEP_SWING) {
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
 * network's targets of the UPFX_NSTEP_OFF roles (0 where a role drives no joint), p the
 * parameters, hz the control rate; writes the offsets (rad) to off and s->out (s->off: the
 * step's share); returns the phase. */
LINKint PFX_step_frame(PFX_step_state* s, const double* p, double hz, const double x[UPFX_NSTEP_READ],
                      const double cmd[3], const double net[UPFX_NSTEP_OFF], double off[UPFX_NSTEP_OFF]) {
  double cx = x[0], cy = x[1], vx = x[2], vy = x[3], fx = x[4], fy = x[5], hr = x[6], hl = x[7], pitch = x[8], roll = x[9];
  const int armed = (double)s->since / hz >= p[UPFX_STEP_ARM_S];
  const double turn = armed ? cmd[2] : 0.0; /* the turn counts at once */
  /* a stand commanded (0, 0, 0); with stop_mode 1 the velocity walked at falls to it at stop_accel_mps2 */
  const int stand = (armed ? cmd[0] : 0.0) == 0.0 && (armed ? cmd[1] : 0.0) == 0.0 && turn == 0.0;
  const int stop = p[UPFX_STEP_STOP_MODE] > 0.5;
  const double dv = (stop && stand ? p[UPFX_STEP_STOP_ACCEL_MPS2] : p[UPFX_STEP_WALK_ACCEL_MPS2]) / hz;
  double kx, ky, ux, uy, omega, xi_x, xi_y, box[4], ex, ey, t, keep, pw[UPFX_NSTEP_PARAM];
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
  s->walked = walk ? 1 : (s->phase == UPFX_STEP_QUIET ? 0 : s->walked);
  s->stopped = walk ? 0 : s->stopped;
  stopping = stop && !walk && s->walked; /* the stop gait, until QUIET */
  ux = vx - kx, uy = vy - ky;    /* the velocity xi and the balance law see: from the commanded one */
  if (walk || s->walked) { /* the parameters of a walking tick: each GAIT one replaced by its walk_ copy */
    for (k = 0; k < UPFX_NSTEP_PARAM; k++) pw[k] = p[k];
GAIT_SWAP
    pw[UPFX_STEP_TORSO_PITCH_RAD] = p[UPFX_STEP_WALK_TORSO_PITCH_RAD] + p[UPFX_STEP_WALK_LEAN_PER_MPS] * kx;
    if (stopping) { /* stopping: each STOP_GAIT one replaced by its stop_ copy, the support margins stop_support_m */
STOP_SWAP
    }
    p = pw;
  }
  omega = sqrt(UPFX_STEP_G / p[UPFX_STEP_COM_HEIGHT_M]);
  xi_x = cx + ux / omega;
  xi_y = cy + uy / omega;
  contact[0] = hr < p[UPFX_STEP_CONTACT_HEIGHT_M] && fabs(hr - s->prev_h[0]) * hz < p[UPFX_STEP_CONTACT_SPEED_MPS];
  contact[1] = hl < p[UPFX_STEP_CONTACT_HEIGHT_M] && fabs(hl - s->prev_h[1]) * hz < p[UPFX_STEP_CONTACT_SPEED_MPS];
  s->prev_h[0] = hr, s->prev_h[1] = hl;
  PFX_step_box(p, fx, fy, box);
  out = xi_x < box[0] || xi_x > box[1] || xi_y < box[2] || xi_y > box[3];
  /* max_steps bounds a recovery, not a walk nor the march after one (its 1000th step, some 260 s
   * on, ended the march and the body fell) */
  more = walk || s->walked || (double)s->steps < p[UPFX_STEP_MAX_STEPS];
  ex = fx - 0.0, ey = fy + p[UPFX_STEP_STANCE_WIDTH_M]; /* the soles from their quiet place */
  apart = ex * ex + ey * ey > p[UPFX_STEP_CLOSE_TOL_M] * p[UPFX_STEP_CLOSE_TOL_M];
  if (s->phase == UPFX_STEP_SWING) {
    s->frames++;
    t = (double)s->frames / hz; /* since lift-off */
    if (!contact[s->swing]) s->lifted = 1;
    landed = s->lifted && contact[s->swing];
    if (t >= p[UPFX_STEP_SWING_MIN_S] && (landed || t >= p[UPFX_STEP_SWING_MAX_S])) { /* touchdown */
      /* stopping: walking's march, no closing step; or (stop_mode 1) RETURN, whence a stop step with the
       * foot the capture point calls for while it is out */
      if ((out || walk || s->walked) && !stopping && more && landed) {
        PFX_step_start(s, 1 - s->swing, fx, fy, 0, net, p[UPFX_STEP_WALK_TURN_S] * turn); /* the next, the other foot */
      } else {
        s->phase = UPFX_STEP_RETURN, s->frames = 0, s->fade = 0;
        for (k = 0; k < UPFX_NSTEP_OFF; k++) s->hold[k] = net[k] + s->off[k];
        s->yaw_hold[0] = s->off[UPFX_STEP_TURN], s->yaw_hold[1] = s->off[UPFX_STEP_TURN + 1];
      }
    }
  } else if (armed && more && (out || walk || (apart && (stopping || !(s->walked || s->stopped))))) { /* which foot: across, near (side step) or far (crossing); else unloaded */
    int cross = 0;
    if (out) {
      ex = xi_x > box[1] ? xi_x - box[1] : (xi_x < box[0] ? xi_x - box[0] : 0.0);
      ey = xi_y > box[3] ? xi_y - box[3] : (xi_y < box[2] ? xi_y - box[2] : 0.0);
      if (fabs(ey) >= fabs(ex)) {
        if (p[UPFX_STEP_SIDE_NEAR] > 0.0) k = ey > 0.0 ? 1 : 0;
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
      PFX_step_start(s, k, fx, fy, cross, net, p[UPFX_STEP_WALK_TURN_S] * turn);
      s->close = out || walk ? 0 : 1;
    }
  }
  if (s->phase != UPFX_STEP_QUIET) s->fade++;
  keep = 1.0 - PFX_step_smooth((double)s->fade / hz / p[UPFX_STEP_RETURN_S]);
  /* the held targets (the network's drift after a step kept out), fading to the network's */
  for (k = 0; k < UPFX_NSTEP_OFF; k++) off[k] = s->phase != UPFX_STEP_QUIET ? keep * (s->hold[k] - net[k]) : 0.0;
  if (s->phase == UPFX_STEP_SWING) {
    const int leg = s->swing, b = 4 * leg, st = 4 * (1 - leg);
    const double sig = leg == 0 ? 1.0 : -1.0, L = p[UPFX_STEP_LEG_LENGTH_M], a = p[UPFX_STEP_AUTHORITY];
    const int lift = (double)s->frames / hz < p[UPFX_STEP_SWING_S]; /* SIMBICON's first state; then the reach */
    double sx, sy, dx, dy, tx, ty, want[4], stance[4];
    sx = -sig * 0.5 * fx, sy = -sig * 0.5 * fy; /* the stance sole, from the midpoint */
    dx = cx - sx, dy = cy - sy;                  /* the COM from the stance sole */
    /* the swing thigh's world angles wanted (forward, to the left): the balance law; or, closing
     * up, the sole beside the stance sole at stance_width_m (the hip: over the COM) */
    if (s->close) {
      tx = (lift ? p[UPFX_STEP_SWING_HIP_A_RAD] - p[UPFX_STEP_SWING_HIP_B_RAD] : 0.0) + (0.0 - dx) / L;
      ty = (-sig * p[UPFX_STEP_STANCE_WIDTH_M] - (dy - sig * p[UPFX_STEP_HIP_HALF_M])) / L;
    } else {
      tx = (lift ? p[UPFX_STEP_SWING_HIP_A_RAD] : p[UPFX_STEP_SWING_HIP_B_RAD]) + p[UPFX_STEP_PLACE_D] * dx +
           p[UPFX_STEP_PLACE_V] * ux;
      ty = -sig * p[UPFX_STEP_SWING_OUT_RAD] + p[UPFX_STEP_PLACE_D_SIDE] * dy + p[UPFX_STEP_PLACE_V_SIDE] * uy;
      if (walk) { /* the stride of the speed wanted (Raibert's neutral point moves with it) */
        tx = tx + p[UPFX_STEP_WALK_PLACE_PER_MPS] * kx;
        ty = ty + p[UPFX_STEP_WALK_PLACE_SIDE_PER_MPS] * ky;
      }
    }
    s->target[0] = tx, s->target[1] = ty;
    want[0] = tx + pitch, want[1] = sig * (ty + roll);
    want[2] = lift ? p[UPFX_STEP_SWING_KNEE_A_RAD] : p[UPFX_STEP_SWING_KNEE_B_RAD];
    want[3] = lift ? p[UPFX_STEP_SWING_ANKLE_A_RAD] : p[UPFX_STEP_SWING_ANKLE_B_RAD];
    PFX_step_hip_hold(p, -sig, 1.0, dx, dy, vx, vy, x, stance); /* the stance hip holds the pelvis, alone */
    stance[2] = p[UPFX_STEP_STANCE_KNEE_RAD], stance[3] = p[UPFX_STEP_STANCE_ANKLE_RAD];
    for (k = 0; k < 4; k++) off[b + k] = (1.0 - a) * off[b + k] + a * (want[k] - net[b + k]);
    for (k = 0; k < 4; k++) off[st + k] = (1.0 - a) * off[st + k] + a * (stance[k] - net[st + k]);
    /* turning (the step's yaw, set at lift-off): the swing foot yaws toward the turn and the pelvis
     * the same way over the stance foot; both are inward yaw for sig (right +1) */
    off[UPFX_STEP_TURN] = off[UPFX_STEP_TURN + 1] = a * (sig * s->yaw);
  } else if (s->phase == UPFX_STEP_RETURN && keep <= 0.0) { /* the offsets are back to 0 */
    if (stopping) s->stopped = 1; /* the stop's stance stays: its own closing step was stop_close_tol_m's */
    s->phase = UPFX_STEP_QUIET, s->frames = 0, s->steps = 0, s->swing = -1, s->cross = 0, s->close = 0;
    for (k = 0; k < UPFX_NSTEP_OFF; k++) s->hold[k] = 0.0, off[k] = 0.0;
    s->yaw = 0.0, s->yaw_hold[0] = 0.0, s->yaw_hold[1] = 0.0;
  } else if (s->phase == UPFX_STEP_RETURN) { /* both feet down: the hips hold the legs where they are and
                                               * share the pelvis's hold (not the touchdown's targets: the
                                               * stance hip's was a torque), fading */
    int leg;
    for (leg = 0; leg < 2; leg++) {
      const double sg = leg == 0 ? 1.0 : -1.0; /* this leg's side: right +1 */
      double q[2];
      PFX_step_hip_hold(p, sg, 0.5, cx - sg * 0.5 * fx, cy - sg * 0.5 * fy, vx, vy, x, q);
      off[4 * leg] = keep * (q[0] - net[4 * leg]);
      off[4 * leg + 1] = keep * (q[1] - net[4 * leg + 1]);
      off[UPFX_STEP_TURN + leg] = keep * s->yaw_hold[leg]; /* the touchdown's yaw, fading (0 unless it turned) */
    }
  }
  for (k = 0; k < UPFX_NSTEP_OFF; k++) s->off[k] = off[k];
  PFX_step_balance(s, p, xi_x, xi_y, fx, off);
  for (k = 0; k < UPFX_NSTEP_OFF; k++) s->out[k] = off[k];
  return s->phase;
}

/* target[joint[k]] += off[k], clamped to [lo, hi] of that joint, for every k with joint[k] >= 0 */
LINKvoid PFX_step_add(const double off[UPFX_NSTEP_OFF], const int joint[UPFX_NSTEP_OFF], const double* lo,
                     const double* hi, double* target) {
  int k, j;
  double v;
  for (k = 0; k < UPFX_NSTEP_OFF; k++) {
    j = joint[k];
    if (j < 0) continue;
    v = target[j] + off[k];
    target[j] = v < lo[j] ? lo[j] : (v > hi[j] ? hi[j] : v);
  }
}
"""


def _param_enum() -> str:
    rows = []
    for k, (name, lo, hi, _default, doc) in enumerate(stepmod.PARAMS):
        rows.append(f"  UPFX_STEP_{name.upper()} = {k}, /* {doc} [{lo:g}, {hi:g}] */")
    return "\n".join(rows)


def render(text: str, prefix: str, static: bool) -> str:
    """HEADER or CORE with this prefix; static functions for generated code, external for runtime_c."""
    swap = "\n".join(f"    pw[UPFX_STEP_{n.upper()}] = p[UPFX_STEP_WALK_{n.upper()}];" for n in stepmod.GAIT)
    stop = "\n".join([f"      pw[UPFX_STEP_{n.upper()}] = p[UPFX_STEP_STOP_{n.upper()}];" for n in stepmod.STOP_GAIT] +
                     [f"      pw[UPFX_STEP_{n.upper()}] = p[UPFX_STEP_STOP_SUPPORT_M];" for n in stepmod.STOP_BOX])
    text = text.replace("PARAM_ENUM", _param_enum()).replace("NREAD_VALUE", str(stepmod.NREAD)).replace("GAIT_SWAP", swap)
    text = text.replace("STOP_SWAP", stop)
    text = text.replace("UPFX_", f"{prefix.upper()}_").replace("PFX_", f"{prefix}_")
    return text.replace("LINK", "static " if static else "")


def runtime_files() -> dict:
    """{path: text} of runtime_c/ont_step.h and ont_step.c, as they must be checked in."""
    from ontogeny.core.paths import RUNTIME_C_DIR

    note = (" * rendered from generator/templates_step.py (HEADER, CORE); do not edit here. Every\n"
            " * generated controller with a `step` section carries the same text (static, with its\n"
            " * prefix), so training episodes and the generated controller step alike, bit for bit.\n"
            " * `python -m ontogeny.generator.templates_step --write` rewrites this file;\n"
            " * tests/test_stepper.py checks that it is current. The state machine: ontogeny.core.stepper. */\n")
    h = ("/* ont_step.h: the stepper (issue 25), a closed-loop stepping state machine on the sensed body;\n" + note +
         "#ifndef ONT_STEP_H\n#define ONT_STEP_H\n\n#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n"
         f"#define ONT_STEP_G {_d(stepmod.G)} /* m/s^2 */\n" + render(HEADER, "ont", False) +
         "\nvoid ont_step_reset(ont_step_state* s);\n"
         "int ont_step_frame(ont_step_state* s, const double* p, double hz, const double x[ONT_NSTEP_READ],\n"
         "                   const double cmd[3], const double net[ONT_NSTEP_OFF], double off[ONT_NSTEP_OFF]);\n"
         "void ont_step_add(const double off[ONT_NSTEP_OFF], const int joint[ONT_NSTEP_OFF], const double* lo,\n"
         "                  const double* hi, double* target);\n"
         "\n#ifdef __cplusplus\n}\n#endif\n#endif /* ONT_STEP_H */\n")
    c = "/* ont_step.c: the stepper;\n" + note + "#include \"ont_step.h\"\n\n#include <math.h>\n\n" + render(CORE, "ont", False)
    return {RUNTIME_C_DIR / "ont_step.h": h, RUNTIME_C_DIR / "ont_step.c": c}


# --- the generated controller ------------------------------------------------------------

def state_fields(spec) -> list:
    if getattr(spec.c, "step", None) is None:
        return []
    P = spec.prefix
    return [
        ("int step_on;", "1 after init: the stepper may step (0: never; a step under way stops)"),
        (f"{P}_step_state step;", "the stepper's state machine (see The stepper)"),
        ("double command[3];", f"the command: forward and to the left, m/s, the turn rate, rad/s to the left ({P}_set_command; 0, 0, 0: stand)"),
    ]


def header_types(spec) -> str:
    """The stepper's enums and state struct, before <prefix>_state (which holds one)."""
    if getattr(spec.c, "step", None) is None:
        return ""
    return f"\n#define {spec.upper}_STEP_G {_d(stepmod.G)} /* m/s^2 */\n" + render(HEADER, spec.prefix, True) + "\n"


def _short(v: float) -> str:
    """A parameter in the header's prose, to 3 significant digits (the table has every digit)."""
    return f"{float(v):.3g}"


def header(spec) -> str:
    c = spec.c
    if getattr(c, "step", None) is None:
        return ""
    P, U = spec.prefix, spec.upper
    p = c.step["params"]
    _s = _short
    p_or = lambda n: p.get(n, stepmod.DEFAULTS[n])  # noqa: E731 (OPTIONAL: absent, its default)
    drives = all(n in c.step["outputs"] for n in stepmod.ROLES[stepmod.TURN:])
    turns = " (this one does)" if drives else " (this one does not: a turn steps in place)"
    untrained = ("" if any(n in p for n in stepmod.OPTIONAL) else
                 "\n * This controller's walk_ parameters are their defaults: it was not trained to walk\n"
                 " * (ontogeny walk-train makes one that is).")
    wp = lambda n: p_or("walk_" + n)  # noqa: E731
    import textwrap

    if p_or("stop_mode") > 0.5:
        stop_text = (f"Back to 0, 0, 0 after a walk (stop_mode 1) the velocity walked at falls to 0 at {_s(p_or('stop_accel_mps2'))} m/s^2 "
                     "and the steps go on with the stop gait (walking's swing, each of {U}_STEP_STOP_* in place of its "
                     f"own: the stride {_s(p_or('stop_place_d'))} rad per m and {_s(p_or('stop_place_v'))} per m/s, the pelvis at "
                     f"{_s(p_or('stop_torso_pitch_rad'))} rad); every touchdown goes to RETURN, whence the next step (the foot as "
                     "a recovery's) while xi is outside the soles' box grown "
                     f"{_s(p_or('stop_support_m'))} m every way, or a closing step in the stop gait if the soles are "
                     f"more than {_s(p_or('stop_close_tol_m'))} m from their quiet place; then QUIET, and the stance it ends in "
                     "is kept (s->step.stopped: no closing step of the recovery's) until a step. From a quiet stance that "
                     "never walked 0, 0, 0 is the recovery, whose parameters walking and stopping leave as they were. "
                     "Experimental: it does not always stop (docs/walking.md, Stopping).")
    else:
        stop_text = ("Back to 0, 0, 0 after a walk it marches in place with walking's gait (it stays where it "
                     "stopped, but steps on: stop_mode 0, no quiet stance); from a quiet stance 0, 0, 0 is the "
                     "recovery, whose parameters walking leaves as they were.")
    stop_text = "\n * ".join(textwrap.wrap(stop_text.replace("{U}", U), 95))
    import textwrap

    driven = "\n * ".join(textwrap.wrap("The offsets add to the targets of " + ", ".join(c.step["outputs"]) +
                                       ", each sum clamped to its joint's range.", 95))
    return f"""
/* ==== The stepper: steps chosen from the capture point, closed loop (ontogeny.core.stepper) ======
 *
 * {P}_control_step runs it after the network (and the step reflex), on every good step, from
 * the inputs alone: com_forward, com_left, vel_forward, vel_left, feet_forward, feet_left,
 * sole_r_height, sole_l_height, tilt_forward, tilt_left, spin_forward, spin_left (each times
 * {P}_input_scale), and the network's targets of the joints it drives. What an engine must
 * provide for contact is in those inputs: the soles' heights above a flat floor at z = 0 (the
 * sole sites foot_r, foot_l; Sensing), sampled every control tick; a sole is in contact when it
 * is below contact_height_m = {_s(p['contact_height_m'])} m and moves less than contact_speed_mps = {_s(p['contact_speed_mps'])} m/s.
 *
 * Every tick: the capture point xi = c + v / omega (c, v: COM minus the soles' midpoint and its
 * velocity, heading frame; omega = sqrt({U}_STEP_G / com_height_m), com_height_m = {_s(p['com_height_m'])}).
 *   QUIET  (s->step.phase {U}_STEP_QUIET) / RETURN: armed ({_s(p['arm_s'])} s after init or a fault) and xi
 *          outside the support box (the soles' bounding box grown {_s(p['support_front_m'])} m ahead, {_s(p['support_back_m'])} m
 *          behind, {_s(p['support_side_m'])} m across): a step starts. If xi left the box more across than
 *          along, with the {'near foot (a side step)' if p['side_near'] > 0 else 'far foot (a crossing: s->step.cross)'}; else with the foot farther across
 *          from xi (the unloaded one); always from the other foot in contact. Or, xi inside
 *          but the soles more than {_s(p['close_tol_m'])} m from their quiet place ({_s(p['stance_width_m'])} m apart across): a closing
 *          step (s->step.close) with the sole farther from xi, placed beside the other at that width.
 *          Up to {int(p['max_steps'])} steps in a row.
 *   SWING  ({U}_STEP_SWING; s->step.swing 0 right, 1 left), SIMBICON's swing (Yin, Loken, van
 *          de Panne 2007): for {_s(p['swing_s'])} s the lift (swing thigh {_s(p['swing_hip_a_rad'])} rad forward of vertical,
 *          knee {_s(p['swing_knee_a_rad'])}, ankle {_s(p['swing_ankle_a_rad'])}), then the reach (thigh {_s(p['swing_hip_b_rad'])}, knee {_s(p['swing_knee_b_rad'])}, ankle {_s(p['swing_ankle_b_rad'])}).
 *          The balance law moves the thigh, in the world frame (the pelvis's tilt taken out):
 *          {_s(p['place_d'])} rad per m of COM ahead of the stance sole and {_s(p['place_v'])} per m/s; across,
 *          {_s(p['swing_out_rad'])} rad outward, {_s(p['place_d_side'])} per m and {_s(p['place_v_side'])} per m/s (s->step.target: the
 *          thigh's angles wanted, forward and to the left). The stance hip holds the pelvis at
 *          {_s(p['torso_pitch_rad'])} rad of lean and upright: its target is its angle, estimated from the COM
 *          over the stance sole, plus {_s(p['torso_kp'])} x the tilt error minus {_s(p['torso_kd_s'])} x the spin, leading by
 *          {_s(p['hip_lag_s'])} s of its estimated speed: SIMBICON's torso torque given as a PD target. The
 *          stance knee: {_s(p['stance_knee_rad'])} rad, the stance ankle {_s(p['stance_ankle_rad'])} rad. The legs' targets move
 *          {_s(p['authority'])} of the way from the network's to these.
 *          Touchdown: the swing sole back in contact (after leaving it) from {_s(p['swing_min_s'])} s after lift-off, or
 *          at {_s(p['swing_max_s'])} s; then, if it landed and xi is still outside the new support box, the next step
 *          with the other foot, else RETURN.
 *   RETURN ({U}_STEP_RETURN): the knee and ankle targets of the touchdown are held (the network's
 *          drift kept out) and fade to the network's over {_s(p['return_s'])} s (smoothstep); the hips hold the legs where
 *          they are (their angles estimated as the stance hip's) and share the pelvis's hold, fading
 *          alike; then QUIET.
 *   Always: the stance legs' balance feedback on the capture point (ankle {_s(p['ankle_fb_per_m'])}, hip {_s(p['hip_fb_per_m'])} rad per m
 *          ahead; hips {_s(p['side_fb_per_m'])} rad per m across with both feet down).
 * {driven}
 * A bad step resets it (QUIET, armed again after the arming time). s->step_on = 0 turns it off;
 * s->step.taken counts the steps taken since init or a fault, s->step.out holds this tick's
 * offsets (s->step.off: the step's share, without the balance feedback). Parameters:
 * {P}_step_param[{U}_STEP_*] (controller.json's step.params).
 * Falls: a stepping character may stand with its feet wide apart or a foot lifted, which the
 * standing module's feet_apart and foot_high rules (an early end for training a stance) call a
 * fall; so this controller's fall rules are the body's alone ({U}_FELL_COM_LOW: the COM below its
 * standing height by {U}_FALL_COM_DROP), in the harness, `ontogeny robustness` and {P}_fallen.
 * Walking: {P}_set_command(s, forward, left, turn) sets the velocity wanted (m/s, heading frame:
 * the frame the inputs are in) and the turn rate (rad/s, to the left). While it is not 0, 0, 0
 * the stepper steps after every step with walking's own gait (each swing, stance and torso
 * parameter replaced by its walk_ copy:
 * {U}_STEP_WALK_*; the pelvis leaning {_s(wp('torso_pitch_rad'))} rad plus {_s(p_or('walk_lean_per_mps'))} per m/s forward), and sees the
 * velocity from the commanded one (the capture point and the balance law on v - the command:
 * SIMBICON's speed regulation), the stride moved {_s(p_or('walk_place_per_mps'))} rad per m/s forward, {_s(p_or('walk_place_side_per_mps'))} to the
 * left. The velocity walked at (s->step.walk_v) approaches the command at {_s(p_or('walk_accel_mps2'))} m/s^2.
 * Turning (open loop: nothing senses yaw): in every swing both hips yaw {_s(p_or('walk_turn_s'))} x the turn rate
 * (rad per rad/s), the swing foot toward the turn and the pelvis over the stance foot the same
 * way, when the section drives hip_r_rotation and hip_l_rotation{turns}.
 * {stop_text}
 * {P}_init sets 0, 0, 0; a fault keeps the command.{untrained}
 */
extern const double {P}_step_param[{U}_NSTEP_PARAM];
#define {U}_COMMAND_MAX 2.0 /* m/s, rad/s: a command's components are clamped to +-this */
/* The velocity wanted, forward and to the left, m/s in the heading frame, and the turn rate,
 * rad/s to the left (0, 0, 0: stand). Each is clamped to +-{U}_COMMAND_MAX; any NaN or infinite:
 * the command becomes 0, 0, 0 and this returns -1 (else 0). */
int {P}_set_command({P}_state* s, double forward_mps, double left_mps, double turn_radps);

/* Walking to a goal: the command for {P}_set_command that brings the reach point (the rest hand
 * plus the reach offset, {U}_REST_HAND_* + {U}_REACH_OFFSET_*: where the hand goes when it
 * reaches, heading frame from the pelvis) onto goal (world, m; its height is the reach's own):
 * turn until the goal lies on the reach point's line; farther than {U}_GOAL_FAR_M, walk to it
 * once facing it within {U}_GOAL_FACING_RAD; nearer, forward or back at most {U}_GOAL_NEAR_MPS
 * (no side steps: they turn the heading). Each speed is {U}_GOAL_GAIN_PER_S per m (or rad) to
 * go, so it slows as it nears. Returns 1 with 0, 0, 0 once
 * the reach point is within {U}_GOAL_TOL_M of the goal along and across: then stop (0, 0, 0)
 * and give the reach input 1; 0 while it walks; -1 with 0, 0, 0 for a goal or body not finite.
 * Call it every control tick with the body of now: it keeps no state. A reaching module was not
 * trained to walk: keep it masked off on the way and switch it on at arrival (--goal does). */
#define {U}_GOAL_SPEED_MPS 0.4  /* the fastest walk toward a goal */
#define {U}_GOAL_NEAR_MPS 0.15
#define {U}_GOAL_TURN_RADPS 0.8 /* the fastest turn toward it */
#define {U}_GOAL_GAIN_PER_S 0.5
#define {U}_GOAL_FACING_RAD 0.4
#define {U}_GOAL_FAR_M 1.5
#define {U}_GOAL_TOL_M 0.1
int {P}_goal_command(const {P}_body* b, const double goal[3], double cmd[3]);

/* Holding a heading: the stepper turns open loop (a yaw per step), so a walk drifts off its
 * heading. For a game that keeps the heading it wants (rad about +z from world +x; integrate the
 * player's turn rate into it every tick), this gives the command for {P}_set_command: want's
 * forward and sideways speeds as they are and its turn rate plus {U}_HEADING_GAIN_PER_S times the
 * heading still to turn (wrapped to +-pi), the sum at most {U}_HEADING_TURN_RADPS (or want's turn
 * rate, if faster: a fast turn told is not made faster). Keep the
 * heading wanted within {U}_HEADING_LEAD_RAD of the body's (no wind-up: a turn faster than the body
 * can follow would otherwise pile up). Want 0, 0, 0 stays 0, 0, 0 (a stand: set the heading wanted
 * to the body's before walking on); walking backward (forward < 0) the command is want as it is
 * (backward, the hips' yaws turn the heading unreliably: closing the loop spun it). Returns 0;
 * -1 with 0, 0, 0 for a heading, want or body not finite. It keeps no state, as {P}_goal_command. */
#define {U}_HEADING_GAIN_PER_S 2.0
#define {U}_HEADING_TURN_RADPS 0.75
#define {U}_HEADING_LEAD_RAD 0.5 /* keep the heading wanted within this of the body's (no wind-up) */
int {P}_heading_command(const {P}_body* b, double heading_rad, const double want[3], double cmd[3]);
"""


def source(spec) -> str:
    c = spec.c
    if getattr(c, "step", None) is None:
        return ""
    P, U, R = spec.prefix, spec.upper, spec.real
    vec = stepmod.vector(c.step)
    joint = stepmod.joints(c.step, c.output_names)
    scale = {i["name"]: float(i.get("scale", 1.0)) for i in c.inputs}
    ident = dict(zip([i["name"] for i in c.inputs], spec.input_idents))
    lo = ", ".join(_d(o["lo"]) for o in c.outputs)
    hi = ", ".join(_d(o["hi"]) for o in c.outputs)
    sense = "\n".join(f"  x[{k}] = (double)input[{U}_IN_{ident[n]}] * {_d(scale[n])};"
                      for k, n in enumerate(stepmod.READS))
    return f"""
/* ---- the stepper (ontogeny.core.stepper.Stepper, operation for operation; runtime_c/ont_step.c) -- */

const double {P}_step_param[{U}_NSTEP_PARAM] = {{{", ".join(_d(v) for v in vec)}}};
/* per offset (right hip flexion, adduction, knee, ankle, then left; the hips' yaws): the joint it drives, or -1 */
static const int {P}_step_joint[{U}_NSTEP_OFF] = {{{", ".join(str(j) for j in joint)}}};
/* the joint ranges in double, as the reference clamps (a float build's {P}_joint_lo is float) */
static const double {P}_step_lo[{U}_NJOINT] = {{{lo}}};
static const double {P}_step_hi[{U}_NJOINT] = {{{hi}}};

{render(CORE, P, True)}
int {P}_goal_command(const {P}_body* b, const double goal[3], double cmd[3]) {{
  const double rx = {U}_REST_HAND_FORWARD + {U}_REACH_OFFSET_FORWARD, ry = {U}_REST_HAND_LEFT + {U}_REACH_OFFSET_LEFT;
  const double pi = 3.14159265358979323846;
  double fwd[2], left[2], g[3], d, turn, ex, ey;
  int k;
  cmd[0] = 0.0, cmd[1] = 0.0, cmd[2] = 0.0;
  for (k = 0; k < 3; k++)
    if (!(goal[k] - goal[k] == 0.0) || !(b->pelvis_pos[k] - b->pelvis_pos[k] == 0.0) ||
        !(b->pelvis_x[k] - b->pelvis_x[k] == 0.0))
      return -1;
  {P}_sense_heading(b->pelvis_x, fwd, left);
  {P}_sense_to_heading(b->pelvis_pos, fwd, left, goal, g);
  ex = g[0] - rx, ey = g[1] - ry; /* the goal from the reach point */
  if (fabs(ex) <= {U}_GOAL_TOL_M && fabs(ey) <= {U}_GOAL_TOL_M) return 1;
  d = sqrt(g[0] * g[0] + g[1] * g[1]);
  /* the turn that puts the goal on the reach point's line: its bearing less asin(ry / d) */
  turn = atan2(g[1], g[0]) - (d > fabs(ry) ? asin(ry / d) : (ry > 0.0 ? 0.5 * pi : -0.5 * pi));
  turn = turn > pi ? turn - 2.0 * pi : (turn < -pi ? turn + 2.0 * pi : turn);
  cmd[2] = {U}_GOAL_GAIN_PER_S * turn; /* face it: the goal on the reach point's line */
  if (d > {U}_GOAL_FAR_M) {{ /* far: walk once facing it */
    const double v = {U}_GOAL_GAIN_PER_S * ex;
    cmd[0] = fabs(turn) >= {U}_GOAL_FACING_RAD ? 0.0 : (v > {U}_GOAL_SPEED_MPS ? {U}_GOAL_SPEED_MPS : (v < 0.0 ? 0.0 : v));
  }} else {{ /* near: forward or back to it, slowly (no side steps: they turn the heading) */
    const double v = {U}_GOAL_GAIN_PER_S * ex;
    cmd[0] = v > {U}_GOAL_NEAR_MPS ? {U}_GOAL_NEAR_MPS : (v < -{U}_GOAL_NEAR_MPS ? -{U}_GOAL_NEAR_MPS : v);
  }}
  cmd[2] = cmd[2] > {U}_GOAL_TURN_RADPS ? {U}_GOAL_TURN_RADPS : (cmd[2] < -{U}_GOAL_TURN_RADPS ? -{U}_GOAL_TURN_RADPS : cmd[2]);
  return 0;
}}

int {P}_heading_command(const {P}_body* b, double heading_rad, const double want[3], double cmd[3]) {{
  const double pi = 3.14159265358979323846;
  double fwd[2], left[2], e, most;
  int k;
  cmd[0] = 0.0, cmd[1] = 0.0, cmd[2] = 0.0;
  if (!(heading_rad - heading_rad == 0.0)) return -1;
  for (k = 0; k < 3; k++)
    if (!(want[k] - want[k] == 0.0) || !(b->pelvis_x[k] - b->pelvis_x[k] == 0.0)) return -1;
  if (want[0] == 0.0 && want[1] == 0.0 && want[2] == 0.0) return 0; /* a stand stays one: no turn in place */
  if (want[0] < 0.0) {{ /* backward, the hips' yaws turn the heading unreliably (docs/walking.md): as told */
    cmd[0] = want[0], cmd[1] = want[1], cmd[2] = want[2];
    return 0;
  }}
  {P}_sense_heading(b->pelvis_x, fwd, left);
  e = fmod(heading_rad - atan2(fwd[1], fwd[0]), 2.0 * pi); /* the heading still to turn, into (-pi, pi] */
  e = e > pi ? e - 2.0 * pi : (e <= -pi ? e + 2.0 * pi : e);
  e = {U}_HEADING_GAIN_PER_S * e;
  most = fabs(want[2]) > {U}_HEADING_TURN_RADPS ? fabs(want[2]) : {U}_HEADING_TURN_RADPS; /* the turn, all told */
  e = want[2] + e;
  cmd[0] = want[0], cmd[1] = want[1], cmd[2] = e > most ? most : (e < -most ? -most : e);
  return 0;
}}

int {P}_set_command({P}_state* s, double forward_mps, double left_mps, double turn_radps) {{
  if (!(forward_mps - forward_mps == 0.0) || !(left_mps - left_mps == 0.0) || !(turn_radps - turn_radps == 0.0)) {{
    s->command[0] = 0.0, s->command[1] = 0.0, s->command[2] = 0.0; /* NaN or infinite */
    return -1;
  }}
  s->command[0] = forward_mps < -{U}_COMMAND_MAX ? -{U}_COMMAND_MAX : (forward_mps > {U}_COMMAND_MAX ? {U}_COMMAND_MAX : forward_mps);
  s->command[1] = left_mps < -{U}_COMMAND_MAX ? -{U}_COMMAND_MAX : (left_mps > {U}_COMMAND_MAX ? {U}_COMMAND_MAX : left_mps);
  s->command[2] = turn_radps < -{U}_COMMAND_MAX ? -{U}_COMMAND_MAX : (turn_radps > {U}_COMMAND_MAX ? {U}_COMMAND_MAX : turn_radps);
  return 0;
}}

/* One control tick, after the network (and the reflex) wrote s->target (a good step). */
static void {P}_step_control({P}_state* s, const {P}_real input[{U}_NINPUT]) {{
  double x[{U}_NSTEP_READ], net[{U}_NSTEP_OFF], off[{U}_NSTEP_OFF], t[{U}_NJOINT];
  int j;
  if (!s->step_on) {{
    {P}_step_reset(&s->step);
    return;
  }}
{sense}
  for (j = 0; j < {U}_NJOINT; j++) t[j] = (double)s->target[j];
  for (j = 0; j < {U}_NSTEP_OFF; j++) net[j] = {P}_step_joint[j] >= 0 ? t[{P}_step_joint[j]] : 0.0;
  {P}_step_frame(&s->step, {P}_step_param, {_d(c.control_hz)}, x, s->command, net, off);
  {P}_step_add(off, {P}_step_joint, {P}_step_lo, {P}_step_hi, t);
  for (j = 0; j < {U}_NJOINT; j++) s->target[j] = ({R})t[j];
}}
"""


def main(argv=None) -> int:
    return write_or_check_all(runtime_files(), "ontogeny.generator.templates_step", argv)


if __name__ == "__main__":
    sys.exit(main())
