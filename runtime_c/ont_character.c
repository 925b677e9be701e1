#include "ont_character.h"

#include <stdio.h>
#include <string.h>

static int find(const mjModel* m, int type, const char* name, const char* what, char* error,
                int error_sz) {
  int id = mj_name2id(m, type, name);
  if (id < 0 && error) snprintf(error, (size_t)error_sz, "model has no %s named '%s'", what, name);
  return id;
}

/* The body's world-frame points (ont_sense) from d: positions and, for com_vel, mj_subtreeVel's
 * velocities (as computed; call mj_subtreeVel first where the velocity is used). */
void ont_character_body(const ont_character* c, const mjData* d, ont_body* b) {
  int k;
  for (k = 0; k < 3; k++) {
    b->com[k] = d->subtree_com[3 * c->root_body + k];
    b->com_vel[k] = d->subtree_linvel[3 * c->root_body + k];
    b->pelvis_pos[k] = d->xpos[3 * c->root_body + k];
    b->pelvis_x[k] = d->xmat[9 * c->root_body + 3 * k];
    b->sole_r[k] = d->site_xpos[3 * c->foot_site[0] + k];
    b->sole_l[k] = d->site_xpos[3 * c->foot_site[1] + k];
    b->hand_r[k] = d->site_xpos[3 * c->hand_site + k];
    b->pelvis_z[k] = d->xmat[9 * c->root_body + 3 * k + 2];
    b->pelvis_angvel[k] = d->cvel[6 * c->root_body + k];
  }
}

/* The right hand in the heading frame, relative to the pelvis. */
static void hand_in_heading(const ont_body* b, double out[3]) {
  double fwd[2], left[2];
  ont_sense_heading(b->pelvis_x, fwd, left);
  ont_sense_to_heading(b->pelvis_pos, fwd, left, b->hand_r, out);
}

static int muscle_fail(char* error, int error_sz, int a, const char* what) {
  if (error) snprintf(error, (size_t)error_sz, "actuator %d: %s", a, what);
  return -1;
}

static void copy_muscle(ont_muscle* mu, const mjModel* m, int a) {
  for (int k = 0; k < 2; k++) mu->lengthrange[k] = m->actuator_lengthrange[2 * a + k];
  for (int k = 0; k < 9; k++) mu->prm[k] = m->actuator_gainprm[mjNGAIN * a + k];
  for (int k = 0; k < 3; k++) mu->dynprm[k] = m->actuator_dynprm[mjNDYN * a + k];
  mu->acc0 = m->actuator_acc0[a];
}

void ont_character_moments(const ont_character* c, const mjModel* m, const mjData* d, int* rownnz, int* rowadr,
                           int* colind, double* moment) {
  int n = 0;
  (void)m;
  for (int a = 0; a < c->nmuscle; a++) {
    rowadr[a] = n;
    for (int k = d->moment_rowadr[a]; k < d->moment_rowadr[a] + d->moment_rownnz[a]; k++) {
      int dof = c->dof_of_qvel[d->moment_colind[k]];
      if (dof < 0 || n == ONT_MAX_MOMENT) continue;
      colind[n] = dof;
      moment[n++] = d->actuator_moment[k];
    }
    rownnz[a] = n - rowadr[a];
  }
}

/* The general layer's model: every actuator a muscle on a tendon (any kind), the hinges' DoF
 * found through the qvel addresses; at the rest keyframe every hinge must have a muscle pulling
 * it up and one pulling it down (moment arm -d length / d angle > 0 and < 0). */
static int muscles_general_init(ont_character* c, const mjModel* m, char* error, int error_sz) {
  if (m->nv > ONT_MAX_QVEL) return muscle_fail(error, error_sz, 0, "model has too many DoF for the muscle layer");
  if (m->nJmom > ONT_MAX_MOMENT) return muscle_fail(error, error_sz, 0, "model has too many moment arms");
  for (int v = 0; v < m->nv; v++) c->dof_of_qvel[v] = -1;
  for (int j = 0; j < c->ndof; j++) c->dof_of_qvel[c->dof[j]] = j;
  for (int a = 0; a < c->nmuscle; a++) {
    if (m->actuator_gaintype[a] != mjGAIN_MUSCLE || m->actuator_biastype[a] != mjBIAS_MUSCLE ||
        m->actuator_dyntype[a] != mjDYN_MUSCLE || m->actuator_actnum[a] != 1)
      return muscle_fail(error, error_sz, a, "in a muscle model every actuator must be a <muscle>");
    if (m->actuator_trntype[a] != mjTRN_TENDON)
      return muscle_fail(error, error_sz, a, "a muscle must pull a tendon");
    if (m->actuator_dynprm[mjNDYN * a + 2] != 0.0)
      return muscle_fail(error, error_sz, a, "the muscle layer needs tausmooth 0 (hard switching)");
    ont_muscle* mu = &c->muscle[a];
    mu->dof = -1;
    mu->coef = 0.0;
    copy_muscle(mu, m, a);
    c->muscle_act[a] = (int)m->actuator_actadr[a];
  }
  if (!(m->opt.timestep > 0)) return muscle_fail(error, error_sz, 0, "timestep must be > 0");
  int key = mj_name2id(m, mjOBJ_KEY, "rest");
  mjData* d = key >= 0 ? mj_makeData(m) : NULL;
  if (!d) return 0; /* no rest keyframe: ont_character_init says so */
  mj_resetDataKeyframe(m, d, key);
  mj_forward(m, d);
  int rownnz[ONT_MAX_MUSCLE], rowadr[ONT_MAX_MUSCLE], colind[ONT_MAX_MOMENT];
  double moment[ONT_MAX_MOMENT];
  unsigned up[ONT_MAX_DOF] = {0}, down[ONT_MAX_DOF] = {0};
  ont_character_moments(c, m, d, rownnz, rowadr, colind, moment);
  mj_deleteData(d);
  for (int a = 0; a < c->nmuscle; a++)
    for (int k = rowadr[a]; k < rowadr[a] + rownnz[a]; k++) {
      if (moment[k] < -1e-6) up[colind[k]] = 1;
      if (moment[k] > 1e-6) down[colind[k]] = 1;
    }
  for (int j = 0; j < c->ndof; j++)
    if (!up[j] || !down[j]) {
      if (error)
        snprintf(error, (size_t)error_sz, "hinge '%s' has no muscle pulling it %s at rest",
                 mj_id2name(m, mjOBJ_JOINT, m->dof_jntid[c->dof[j]]), up[j] ? "down" : "up");
      return -1;
    }
  return 0;
}

/* A muscle model: the DoF are the hinges in joint order, every actuator a muscle (MuJoCo's gain,
 * bias and dynamics) on a fixed tendon of one hinge, gear 1 or any, exactly one pulling each
 * hinge up and one down, hard-switching activation dynamics. */
static int muscles_init(ont_character* c, const mjModel* m, char* error, int error_sz) {
  int hinge_of[1024];
  if (m->njnt > 1024) return muscle_fail(error, error_sz, 0, "model has too many joints");
  for (int j = 0; j < m->njnt; j++) {
    hinge_of[j] = -1;
    if (m->jnt_type[j] != mjJNT_HINGE) continue;
    if (c->ndof == ONT_MAX_DOF) return muscle_fail(error, error_sz, 0, "model has too many hinges");
    hinge_of[j] = c->ndof;
    c->qpos[c->ndof] = (int)m->jnt_qposadr[j];
    c->dof[c->ndof] = (int)m->jnt_dofadr[j];
    c->lo[c->ndof] = m->jnt_range[2 * j];
    c->hi[c->ndof] = m->jnt_range[2 * j + 1];
    c->muscle_pos[c->ndof] = c->muscle_neg[c->ndof] = -1;
    c->ndof++;
  }
  if (m->nu > ONT_MAX_MUSCLE) return muscle_fail(error, error_sz, 0, "model has too many muscles");
  c->nmuscle = (int)m->nu;
  c->muscle_general = 0;
  for (int a = 0; a < c->nmuscle; a++) { /* any tendon that is not a fixed tendon of one hinge: general */
    int t = m->actuator_trnid[2 * a];
    if (m->actuator_trntype[a] == mjTRN_TENDON &&
        (m->tendon_num[t] != 1 || m->wrap_type[m->tendon_adr[t]] != mjWRAP_JOINT))
      c->muscle_general = 1;
  }
  if (c->muscle_general) return muscles_general_init(c, m, error, error_sz);
  for (int a = 0; a < c->nmuscle; a++) {
    int t = m->actuator_trnid[2 * a];
    if (m->actuator_gaintype[a] != mjGAIN_MUSCLE || m->actuator_biastype[a] != mjBIAS_MUSCLE ||
        m->actuator_dyntype[a] != mjDYN_MUSCLE || m->actuator_actnum[a] != 1)
      return muscle_fail(error, error_sz, a, "in a muscle model every actuator must be a <muscle>");
    if (m->actuator_trntype[a] != mjTRN_TENDON || m->tendon_num[t] != 1 ||
        m->wrap_type[m->tendon_adr[t]] != mjWRAP_JOINT || hinge_of[m->wrap_objid[m->tendon_adr[t]]] < 0)
      return muscle_fail(error, error_sz, a, "a muscle must pull a fixed tendon of one hinge");
    if (m->actuator_dynprm[mjNDYN * a + 2] != 0.0)
      return muscle_fail(error, error_sz, a, "the muscle layer needs tausmooth 0 (hard switching)");
    ont_muscle* mu = &c->muscle[a];
    int dof = hinge_of[m->wrap_objid[m->tendon_adr[t]]];
    mu->dof = dof;
    mu->coef = m->wrap_prm[m->tendon_adr[t]] * m->actuator_gear[6 * a];
    for (int k = 0; k < 2; k++) mu->lengthrange[k] = m->actuator_lengthrange[2 * a + k];
    for (int k = 0; k < 9; k++) mu->prm[k] = m->actuator_gainprm[mjNGAIN * a + k];
    for (int k = 0; k < 3; k++) mu->dynprm[k] = m->actuator_dynprm[mjNDYN * a + k];
    mu->acc0 = m->actuator_acc0[a];
    c->muscle_act[a] = (int)m->actuator_actadr[a];
    int* side = mu->coef < 0 ? &c->muscle_pos[dof] : &c->muscle_neg[dof];
    if (!(mu->coef != 0.0) || *side >= 0)
      return muscle_fail(error, error_sz, a, "each hinge needs exactly one muscle pulling it up and one down");
    *side = a;
  }
  for (int j = 0; j < c->ndof; j++)
    if (c->muscle_pos[j] < 0 || c->muscle_neg[j] < 0) {
      if (error) snprintf(error, (size_t)error_sz, "hinge %d has no antagonist pair of muscles", j);
      return -1;
    }
  if (!(m->opt.timestep > 0)) return muscle_fail(error, error_sz, 0, "timestep must be > 0");
  return 0;
}

void ont_character_ctrl(const ont_character* c, const mjModel* m, const mjData* d, const double* tau,
                        double* ctrl) {
  if (!c->nmuscle) {
    for (int j = 0; j < c->ndof; j++) ctrl[j] = tau[j];
    return;
  }
  double theta[ONT_MAX_DOF], dtheta[ONT_MAX_DOF], act[ONT_MAX_MUSCLE];
  for (int j = 0; j < c->ndof; j++) {
    theta[j] = d->qpos[c->qpos[j]];
    dtheta[j] = d->qvel[c->dof[j]];
  }
  for (int a = 0; a < c->nmuscle; a++) act[a] = d->act[c->muscle_act[a]];
  if (c->muscle_general) {
    int rownnz[ONT_MAX_MUSCLE], rowadr[ONT_MAX_MUSCLE], colind[ONT_MAX_MOMENT];
    double moment[ONT_MAX_MOMENT], work[ONT_MUSCLE_SOLVE_WORK(ONT_MAX_MUSCLE, ONT_MAX_DOF)];
    ont_character_moments(c, m, d, rownnz, rowadr, colind, moment);
    ont_muscle_solve(c->muscle, c->nmuscle, c->ndof, d->actuator_length, d->actuator_velocity, rownnz, rowadr,
                     colind, moment, tau, act, m->opt.timestep, work, ctrl);
    return;
  }
  ont_muscle_activations(c->muscle, c->muscle_pos, c->muscle_neg, c->ndof, tau, theta, dtheta, act,
                         ONT_MUSCLE_COCONTRACTION, m->opt.timestep, ctrl);
}

int ont_character_init(ont_character* c, const mjModel* m, char* error, int error_sz) {
  memset(c, 0, sizeof(*c));
  if (error && error_sz > 0) error[0] = '\0';
  if (m->nu > 0 && m->actuator_gaintype[0] == mjGAIN_MUSCLE) {
    if (muscles_init(c, m, error, error_sz) != 0) return -1;
  } else {
    if (m->nu > ONT_MAX_DOF) {
      if (error) snprintf(error, (size_t)error_sz, "model has %lld actuators, at most %d supported",
                          (long long)m->nu, ONT_MAX_DOF);
      return -1;
    }
    c->ndof = (int)m->nu;
    for (int a = 0; a < c->ndof; a++) {
      int j = m->actuator_trnid[2 * a];
      if (m->actuator_trntype[a] != mjTRN_JOINT || m->jnt_type[j] != mjJNT_HINGE) {
        if (error) snprintf(error, (size_t)error_sz, "actuator %d does not drive a hinge joint", a);
        return -1;
      }
      c->qpos[a] = (int)m->jnt_qposadr[j];
      c->dof[a] = (int)m->jnt_dofadr[j];
      c->lo[a] = m->jnt_range[2 * j];
      c->hi[a] = m->jnt_range[2 * j + 1];
    }
  }
  if ((c->root_body = find(m, mjOBJ_BODY, "pelvis", "body", error, error_sz)) < 0 ||
      (c->foot_site[0] = find(m, mjOBJ_SITE, "foot_r", "site", error, error_sz)) < 0 ||
      (c->foot_site[1] = find(m, mjOBJ_SITE, "foot_l", "site", error, error_sz)) < 0 ||
      (c->hand_site = find(m, mjOBJ_SITE, "hand_r", "site", error, error_sz)) < 0 ||
      (c->humerus_geom = find(m, mjOBJ_GEOM, "humerus_r", "geom", error, error_sz)) < 0 ||
      (c->thorax_geom = find(m, mjOBJ_GEOM, "thorax", "geom", error, error_sz)) < 0 ||
      (c->rest_key = find(m, mjOBJ_KEY, "rest", "keyframe", error, error_sz)) < 0)
    return -1;

  mjData* d = mj_makeData(m);
  if (!d) {
    if (error) snprintf(error, (size_t)error_sz, "could not allocate mjData");
    return -1;
  }
  mj_resetDataKeyframe(m, d, c->rest_key);
  mj_forward(m, d);
  for (int a = 0; a < c->ndof; a++) c->rest[a] = d->qpos[c->qpos[a]];
  double sole = d->site_xpos[3 * c->foot_site[0] + 2];
  double sole_l = d->site_xpos[3 * c->foot_site[1] + 2];
  if (sole_l < sole) sole = sole_l;
  c->standing_com_height = d->subtree_com[3 * c->root_body + 2] - sole;
  ont_body b;
  ont_character_body(c, d, &b);
  hand_in_heading(&b, c->rest_hand);
  mj_deleteData(d);
  return 0;
}

void ont_character_measure(const ont_character* c, const mjModel* m, mjData* d, ont_frame* f) {
  ont_body b;
  ont_character_body(c, d, &b);
  ont_character_measure_body(c, m, d, &b, f);
}

void ont_character_measure_body(const ont_character* c, const mjModel* m, mjData* d, const ont_body* b,
                                ont_frame* f) {
  for (int a = 0; a < c->ndof; a++) f->theta[a] = d->qpos[c->qpos[a]];
  double fwd[2], left[2];
  ont_sense_heading(b->pelvis_x, fwd, left);
  ont_sense_com_offset(b->com, b->sole_r, b->sole_l, fwd, left, f->com_offset);
  f->com_height_error = b->com[2] - c->standing_com_height;
  f->foot_height[0] = b->sole_r[2];
  f->foot_height[1] = b->sole_l[2];
  f->feet_apart = ont_sense_feet_apart(b->sole_r, b->sole_l);
  hand_in_heading(b, f->hand);
  mjtNum dist = mj_geomDistance(m, d, c->humerus_geom, c->thorax_geom, 0.05, NULL);
  f->arm_penetration = dist < 0 ? -dist : 0.0;
}

const double ont_sense_scale[ONT_NINPUT] = {ONT_SCALE_COM,  ONT_SCALE_COM,  ONT_SCALE_VEL,  ONT_SCALE_VEL,
                                           ONT_SCALE_COM,  1.0,            1.0,            ONT_SCALE_TILT,
                                           ONT_SCALE_TILT, ONT_SCALE_SPIN, ONT_SCALE_SPIN, ONT_SCALE_FEET,
                                           ONT_SCALE_FEET, ONT_SCALE_SOLE, ONT_SCALE_SOLE};

void ont_character_inputs(const ont_character* c, const mjModel* m, mjData* d, double reach,
                          double in[ONT_NINPUT]) {
  mj_subtreeVel(m, d);
  ont_body b;
  ont_character_body(c, d, &b);
  ont_sense_inputs(&b, c->standing_com_height, ont_sense_scale, reach, in);
}
