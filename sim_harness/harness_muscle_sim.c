/* harness_muscle_sim.c: muscles on fixed tendons simulated from the generated curves
 * (harness_muscle_sim.h says what and why). The per-step code follows MuJoCo's mj_transmission,
 * mj_fwdActuation and mj_nextActivation in their order of operations, with the generated
 * ctl_muscle_gain / _bias / _dynamics in place of MuJoCo's. */
#include "harness_muscle_sim.h"

#include <math.h>
#include <stdio.h>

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
