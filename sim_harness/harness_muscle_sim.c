/* harness_muscle_sim.c: muscles on fixed tendons simulated from the generated curves
 * (harness_muscle_sim.h says what and why). The per-step code follows MuJoCo's mj_transmission,
 * mj_fwdActuation and mj_nextActivation in their order of operations, with the generated
 * ctl_muscle_gain / _bias / _dynamics in place of MuJoCo's. */
#include "harness_muscle_sim.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static int is_muscle(const mjModel* m, int a) {
  return m->actuator_dyntype[a] == mjDYN_MUSCLE || m->actuator_gaintype[a] == mjGAIN_MUSCLE ||
         m->actuator_biastype[a] == mjBIAS_MUSCLE;
}

static const char* name_or(const mjModel* m, int type, int id) {
  const char* n = mj_id2name(m, type, id);
  return n ? n : "(unnamed)";
}

static void curve(ctl_muscle* c, const mjModel* m, int a, const mjtNum* prm) {
  c->dof = -1;
  c->coef = 0.0; /* unused by the curves: the tendon's entries carry the coefficients */
  c->acc0 = m->actuator_acc0[a];
  for (int k = 0; k < 2; k++) c->lengthrange[k] = m->actuator_lengthrange[2 * a + k];
  for (int k = 0; k < 9; k++) c->prm[k] = prm[k];
  for (int k = 0; k < 3; k++) c->dynprm[k] = m->actuator_dynprm[mjNDYN * a + k];
}

int hs_muscle_sim_init(hs_muscle_sim* s, const mjModel* m, char* error, int error_sz) {
  s->n = 0;
  s->entry[0] = 0;
  for (int a = 0; a < (int)m->nu; a++) {
    if (!is_muscle(m, a)) continue;
    const char* an = name_or(m, mjOBJ_ACTUATOR, a);
    if (m->actuator_dyntype[a] != mjDYN_MUSCLE || m->actuator_gaintype[a] != mjGAIN_MUSCLE ||
        m->actuator_biastype[a] != mjBIAS_MUSCLE || m->actuator_actnum[a] != 1) {
      snprintf(error, (size_t)error_sz, "actuator %d ('%s'): a muscle needs MuJoCo's muscle dynamics, gain and bias "
               "together and one activation (a <muscle>)", a, an);
      return -1;
    }
    if (m->actuator_trntype[a] != mjTRN_TENDON) {
      snprintf(error, (size_t)error_sz, "actuator %d ('%s'): a muscle must pull a tendon", a, an);
      return -1;
    }
    int t = m->actuator_trnid[2 * a];
    const char* tn = name_or(m, mjOBJ_TENDON, t);
    if (s->n >= ONT_MAX_MUSCLE) {
      snprintf(error, (size_t)error_sz, "actuator %d ('%s'): more than %d muscles", a, an, ONT_MAX_MUSCLE);
      return -1;
    }
    for (int w = m->tendon_adr[t]; w < m->tendon_adr[t] + m->tendon_num[t]; w++)
      if (m->wrap_type[w] != mjWRAP_JOINT) {
        snprintf(error, (size_t)error_sz, "actuator %d ('%s') pulls spatial tendon '%s': muscles on fixed tendons "
                 "only (a path's moment arms, changing with the pose, are not done for this engine)", a, an, tn);
        return -1;
      }
    if (m->tendon_limited[t] || m->tendon_stiffness[t] != 0 || m->tendon_damping[t] != 0 ||
        m->tendon_frictionloss[t] != 0 || m->tendon_armature[t] != 0 || m->tendon_actfrclimited[t]) {
      snprintf(error, (size_t)error_sz, "tendon '%s' (actuator %d, '%s'): limits, stiffness, damping, friction loss, "
               "armature or force limits on a tendon are not simulated here", tn, a, an);
      return -1;
    }
    int i = s->n++, e = s->entry[i];
    for (int w = m->tendon_adr[t]; w < m->tendon_adr[t] + m->tendon_num[t]; w++) {
      int j = m->wrap_objid[w];
      if (m->jnt_type[j] != mjJNT_HINGE || m->jnt_actfrclimited[j]) {
        snprintf(error, (size_t)error_sz, "tendon '%s' (actuator %d, '%s'): joint '%s' must be a hinge without "
                 "actuator force limits", tn, a, an, name_or(m, mjOBJ_JOINT, j));
        return -1;
      }
      if (e >= HS_MUSCLE_MAX_ENTRY) {
        snprintf(error, (size_t)error_sz, "tendon '%s': more than %d tendon entries over all muscles", tn,
                 HS_MUSCLE_MAX_ENTRY);
        return -1;
      }
      s->jnt[e] = j;
      s->qpos[e] = m->jnt_qposadr[j];
      s->dof[e] = m->jnt_dofadr[j];
      s->coef[e] = m->wrap_prm[w];
      e++;
    }
    s->entry[i + 1] = e;
    s->actuator[i] = a;
    s->act_adr[i] = m->actuator_actadr[a];
    curve(&s->gain[i], m, a, m->actuator_gainprm + mjNGAIN * a);
    curve(&s->bias[i], m, a, m->actuator_biasprm + mjNBIAS * a);
    s->actearly[i] = m->actuator_actearly[a];
    s->ctrllimited[i] = m->actuator_ctrllimited[a];
    s->actlimited[i] = m->actuator_actlimited[a];
    s->forcelimited[i] = m->actuator_forcelimited[a];
    for (int k = 0; k < 2; k++) {
      s->ctrlrange[2 * i + k] = m->actuator_ctrlrange[2 * a + k];
      s->actrange[2 * i + k] = m->actuator_actrange[2 * a + k];
      s->forcerange[2 * i + k] = m->actuator_forcerange[2 * a + k];
    }
    s->gear[i] = m->actuator_gear[6 * a];
  }
  return 0;
}

void hs_muscle_sim_reset(hs_muscle_sim* s, const mjModel* m, const mjData* d) {
  (void)m;
  for (int i = 0; i < s->n; i++) s->act[i] = s->act_next[i] = d->act[s->act_adr[i]];
}

/* mju_clip */
static double clip(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

void hs_muscle_sim_forces(hs_muscle_sim* s, const double* qpos, const double* qvel, const double* ctrl, double dt,
                          double* torque) {
  for (int i = 0; i < s->n; i++) {
    double ten = 0.0, vel = 0.0, g = s->gear[i];
    for (int e = s->entry[i]; e < s->entry[i + 1]; e++) ten += s->coef[e] * qpos[s->qpos[e]];
    for (int e = s->entry[i]; e < s->entry[i + 1]; e++) vel += (g * s->coef[e]) * qvel[s->dof[e]];
    double len = g * ten;
    double u = ctrl[s->actuator[i]];
    if (s->ctrllimited[i]) u = clip(u, s->ctrlrange[2 * i], s->ctrlrange[2 * i + 1]);
    double act_dot = ctl_muscle_dynamics(&s->gain[i], u, s->act[i]);
    double next = s->act[i] + act_dot * dt;
    if (s->actlimited[i]) next = clip(next, s->actrange[2 * i], s->actrange[2 * i + 1]);
    double f = ctl_muscle_gain(&s->gain[i], len, vel) * (s->actearly[i] ? next : s->act[i]);
    f += ctl_muscle_bias(&s->bias[i], len);
    if (s->forcelimited[i]) f = clip(f, s->forcerange[2 * i], s->forcerange[2 * i + 1]);
    s->length[i] = len, s->velocity[i] = vel, s->force[i] = f, s->act_next[i] = next;
    for (int e = s->entry[i]; e < s->entry[i + 1]; e++) torque[s->jnt[e]] += (g * s->coef[e]) * f;
  }
}

void hs_muscle_sim_advance(hs_muscle_sim* s, const mjModel* m, mjData* d) {
  (void)m;
  for (int i = 0; i < s->n; i++) {
    int a = s->actuator[i];
    s->act[i] = s->act_next[i];
    d->act[s->act_adr[i]] = s->act[i];
    d->actuator_length[a] = s->length[i];
    d->actuator_velocity[a] = s->velocity[i];
    d->actuator_force[a] = s->force[i];
  }
}

/* uniform in [0, 1), a fixed LCG: the same states every run */
static double check_uniform(unsigned* s) {
  *s = *s * 1664525u + 1013904223u;
  return (double)(*s >> 8) / 16777216.0;
}

/* The muscles simulated here against MuJoCo's own on random states (harness --conventions on a
 * muscle model): angles up to 20 % past the joints' ranges (muscles past their length range
 * too), velocities up to 3 rad/s, activations in [0, 1] (0 and 1 exactly among them),
 * excitations in [-0.2, 1.2] (the clamp). MuJoCo: mj_forward's actuator_length, _velocity,
 * _force and qfrc_actuator, and act after one mj_step; here hs_muscle_sim_forces on the same
 * qpos, qvel, act and ctrl. */
void hs_muscle_sim_conventions(hs_muscle_sim* ms, const mjModel* m, FILE* f) {
  mjData* d = mj_makeData(m);
  mjData* d2 = mj_makeData(m);
  double* torque = (double*)malloc(sizeof(double) * (size_t)m->njnt); /* a check, not the loop */
  unsigned seed = 777;
  const int trials = 200;
  double len_err = 0, vel_err = 0, force_err = 0, force_max = 0, torque_err = 0, torque_max = 0, act_err = 0;
  for (int trial = 0; trial < trials; trial++) {
    mj_resetData(m, d);
    for (int j = 0; j < m->njnt; j++) {
      if (m->jnt_type[j] != mjJNT_HINGE) continue;
      double lo = m->jnt_range[2 * j], hi = m->jnt_range[2 * j + 1], pad = 0.2 * (hi - lo);
      d->qpos[m->jnt_qposadr[j]] = lo - pad + (hi - lo + 2 * pad) * check_uniform(&seed);
    }
    for (int i = 0; i < m->nv; i++) d->qvel[i] = 6 * check_uniform(&seed) - 3;
    for (int a = 0; a < m->nu; a++) {
      double r = check_uniform(&seed);
      d->ctrl[a] = 1.4 * check_uniform(&seed) - 0.2;
      if (m->actuator_actadr[a] >= 0) d->act[m->actuator_actadr[a]] = r < 0.1 ? 0.0 : (r > 0.9 ? 1.0 : check_uniform(&seed));
    }
    mj_forward(m, d);
    mj_copyData(d2, m, d);
    mj_step(m, d2);
    for (int j = 0; j < m->njnt; j++) torque[j] = 0;
    hs_muscle_sim_reset(ms, m, d);
    hs_muscle_sim_forces(ms, d->qpos, d->qvel, d->ctrl, m->opt.timestep, torque);
    for (int i = 0; i < ms->n; i++) {
      int a = ms->actuator[i];
      len_err = fmax(len_err, fabs(ms->length[i] - d->actuator_length[a]));
      vel_err = fmax(vel_err, fabs(ms->velocity[i] - d->actuator_velocity[a]));
      force_err = fmax(force_err, fabs(ms->force[i] - d->actuator_force[a]));
      force_max = fmax(force_max, fabs(d->actuator_force[a]));
      act_err = fmax(act_err, fabs(ms->act_next[i] - d2->act[ms->act_adr[i]]));
    }
    for (int j = 0; j < m->njnt; j++) {
      if (m->jnt_type[j] != mjJNT_HINGE) continue;
      double mj = d->qfrc_actuator[m->jnt_dofadr[j]];
      torque_err = fmax(torque_err, fabs(torque[j] - mj));
      torque_max = fmax(torque_max, fabs(mj));
    }
  }
  fprintf(f, " \"muscles\": {\"n\": %d, \"states\": %d, \"length_err_m\": %.3g, \"velocity_err_m_s\": %.3g, "
          "\"force_err_n\": %.3g, \"force_max_n\": %.6g, \"torque_err_nm\": %.3g, \"torque_max_nm\": %.6g, "
          "\"act_next_err\": %.3g},\n", ms->n, trials, len_err, vel_err, force_err, force_max, torque_err, torque_max,
          act_err);
  free(torque);
  mj_deleteData(d);
  mj_deleteData(d2);
}
