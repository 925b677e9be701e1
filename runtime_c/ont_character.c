#include "ont_character.h"

#include <stdio.h>
#include <string.h>

static int find(const mjModel* m, int type, const char* name, const char* what, char* error,
                int error_sz) {
  int id = mj_name2id(m, type, name);
  if (id < 0 && error) snprintf(error, (size_t)error_sz, "model has no %s named '%s'", what, name);
  return id;
}

/* Unit forward and left vectors of the pelvis heading (its x axis projected on the floor). */
static void heading(const mjData* d, int body, double fwd[2], double left[2]) {
  const mjtNum* R = d->xmat + 9 * body;
  double fx = R[0], fy = R[3];
  double n = sqrt(fx * fx + fy * fy);
  if (n < 1e-9) {
    fx = 1.0, fy = 0.0, n = 1.0;
  }
  fwd[0] = fx / n, fwd[1] = fy / n;
  left[0] = -fwd[1], left[1] = fwd[0];
}

static void to_heading(const mjData* d, int body, const double* world, double out[3]) {
  double fwd[2], left[2];
  heading(d, body, fwd, left);
  const mjtNum* p = d->xpos + 3 * body;
  double dx = world[0] - p[0], dy = world[1] - p[1];
  out[0] = dx * fwd[0] + dy * fwd[1];
  out[1] = dx * left[0] + dy * left[1];
  out[2] = world[2] - p[2];
}

/* COM minus the midpoint of the soles, in the ground plane, along the heading (fwd, left). */
static void com_offset(const ont_character* c, const mjData* d, const double fwd[2], const double left[2],
                       double out[2]) {
  const mjtNum* com = d->subtree_com + 3 * c->root_body;
  const mjtNum* r = d->site_xpos + 3 * c->foot_site[0];
  const mjtNum* l = d->site_xpos + 3 * c->foot_site[1];
  double dx = com[0] - 0.5 * (r[0] + l[0]), dy = com[1] - 0.5 * (r[1] + l[1]);
  out[0] = dx * fwd[0] + dy * fwd[1];
  out[1] = dx * left[0] + dy * left[1];
}

int ont_character_init(ont_character* c, const mjModel* m, char* error, int error_sz) {
  memset(c, 0, sizeof(*c));
  if (error && error_sz > 0) error[0] = '\0';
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
  to_heading(d, c->root_body, d->site_xpos + 3 * c->hand_site, c->rest_hand);
  mj_deleteData(d);
  return 0;
}

void ont_character_measure(const ont_character* c, const mjModel* m, mjData* d, ont_frame* f) {
  for (int a = 0; a < c->ndof; a++) f->theta[a] = d->qpos[c->qpos[a]];
  const mjtNum* com = d->subtree_com + 3 * c->root_body;
  const mjtNum* r = d->site_xpos + 3 * c->foot_site[0];
  const mjtNum* l = d->site_xpos + 3 * c->foot_site[1];
  double fwd[2], left[2];
  heading(d, c->root_body, fwd, left);
  com_offset(c, d, fwd, left, f->com_offset);
  f->com_height_error = com[2] - c->standing_com_height;
  f->foot_height[0] = r[2];
  f->foot_height[1] = l[2];
  f->feet_apart = sqrt((r[0] - l[0]) * (r[0] - l[0]) + (r[1] - l[1]) * (r[1] - l[1]));
  to_heading(d, c->root_body, d->site_xpos + 3 * c->hand_site, f->hand);
  mjtNum dist = mj_geomDistance(m, d, c->humerus_geom, c->thorax_geom, 0.05, NULL);
  f->arm_penetration = dist < 0 ? -dist : 0.0;
}

void ont_character_inputs(const ont_character* c, const mjModel* m, mjData* d, double reach,
                          double in[ONT_NINPUT]) {
  mj_subtreeVel(m, d);
  const mjtNum* com = d->subtree_com + 3 * c->root_body;
  const mjtNum* vel = d->subtree_linvel + 3 * c->root_body;
  double fwd[2], left[2], off[2];
  heading(d, c->root_body, fwd, left);
  com_offset(c, d, fwd, left, off);
  in[ONT_IN_COM_FORWARD] = off[0] / ONT_SCALE_COM;
  in[ONT_IN_COM_LEFT] = off[1] / ONT_SCALE_COM;
  in[ONT_IN_VEL_FORWARD] = (vel[0] * fwd[0] + vel[1] * fwd[1]) / ONT_SCALE_VEL;
  in[ONT_IN_VEL_LEFT] = (vel[0] * left[0] + vel[1] * left[1]) / ONT_SCALE_VEL;
  in[ONT_IN_COM_HEIGHT] = (com[2] - c->standing_com_height) / ONT_SCALE_COM;
  in[ONT_IN_REACH] = reach;
  in[ONT_IN_BIAS] = 1.0;
}
