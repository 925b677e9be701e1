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
  }
}

/* The right hand in the heading frame, relative to the pelvis. */
static void hand_in_heading(const ont_body* b, double out[3]) {
  double fwd[2], left[2];
  ont_sense_heading(b->pelvis_x, fwd, left);
  ont_sense_to_heading(b->pelvis_pos, fwd, left, b->hand_r, out);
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

const double ont_sense_scale[5] = {ONT_SCALE_COM, ONT_SCALE_COM, ONT_SCALE_VEL, ONT_SCALE_VEL, ONT_SCALE_COM};

void ont_character_inputs(const ont_character* c, const mjModel* m, mjData* d, double reach,
                          double in[ONT_NINPUT]) {
  mj_subtreeVel(m, d);
  ont_body b;
  ont_character_body(c, d, &b);
  ont_sense_inputs(&b, c->standing_com_height, ont_sense_scale, reach, in);
}
