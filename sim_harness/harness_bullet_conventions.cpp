/* harness_bullet_conventions.cpp: --conventions for the Bullet backend: Bullet against MuJoCo on the
 * same model, as JSON (tests/test_bullet.py reads it): the same angles give the same bodies, the
 * mirror gives qpos back, the sensing's points equal MuJoCo's, and one step of the same torque
 * from rest in zero gravity accelerates the same (a motor per DoF).
 */
#include <cmath>
#include <cstdio>

#include "harness_bullet.h"

namespace hs_bullet {

namespace {

double uniform(unsigned* s) {
  *s = *s * 1664525u + 1013904223u;
  return (double)(*s >> 8) / 16777216.0;
}

/* the hinge of the controller's DoF k */
int dof_joint(const mjModel* m, const ont_character* c, int k) {
  for (int j = 0; j < m->njnt; j++)
    if (m->jnt_type[j] == mjJNT_HINGE && m->jnt_qposadr[j] == c->qpos[k]) return j;
  return -1;
}

}  // namespace

int bullet_conventions(const mjModel* m0, FILE* f) {
  char err[1000] = "";
  mjModel* m = mj_copyModel(nullptr, m0);
  mjData* d = mj_makeData(m);
  mjData* db = mj_makeData(m);
  Bullet* e = static_cast<Bullet*>(bullet_create(m, err, sizeof(err)));
  if (!e) {
    fprintf(f, "{\"error\": \"%s\"}\n", err);
    return 1;
  }
  int rj = m->body_jntadr[e->root];
  ont_character c;
  if (ont_character_init(&c, m, err, sizeof(err))) {
    fprintf(f, "{\"error\": \"%s\"}\n", err);
    return 1;
  }
  fprintf(f, "{\n \"engine\": \"bullet\", \"links\": %d, \"rotor_gear\": %g,\n \"joints\": [", e->mb->getNumLinks(),
          kRotorGear);
  for (int k = 0; k < c.ndof; k++) { /* the controller's DoF: actuator order, or a muscle model's hinges */
    int j = dof_joint(m, &c, k);
    fprintf(f, "%s{\"dof\": %d, \"joint\": \"%s\", \"link\": %d, \"rotor\": %d}", k ? ", " : "", k,
            mj_id2name(m, mjOBJ_JOINT, j), e->jnt_link[(size_t)j], e->jnt_rotor[(size_t)j]);
  }
  fprintf(f, "],\n");
  if (e->muscles.n) hs_muscle_sim_conventions(&e->muscles, m, f);
  /* 1. poses: zero angles, then random angles within the ranges, a random root and random
   * velocities */
  unsigned seed = 12345;
  double pos_err = 0, rot_err = 0, zero_pos_err = 0, mirror_err = 0, sense_err = 0, sense_vel_err = 0;
  for (int trial = 0; trial < 20; trial++) {
    mj_resetData(m, d);
    if (trial > 0) {
      for (int j = 0; j < m->njnt; j++) {
        if (m->jnt_type[j] != mjJNT_HINGE) continue;
        double lo = m->jnt_limited[j] ? m->jnt_range[2 * j] : -3.0, hi = m->jnt_limited[j] ? m->jnt_range[2 * j + 1] : 3.0;
        d->qpos[m->jnt_qposadr[j]] = lo + (hi - lo) * uniform(&seed);
      }
      mjtNum* q = d->qpos + m->jnt_qposadr[rj];
      for (int i = 0; i < 3; i++) q[i] = 2 * uniform(&seed) - 1;
      for (int i = 3; i < 7; i++) q[i] = 2 * uniform(&seed) - 1;
      mju_normalize4(q + 3);
      for (int i = 0; i < m->nv; i++) d->qvel[i] = 2 * uniform(&seed) - 1;
    }
    mj_kinematics(m, d);
    set_state(e, m, d);
    link_state(e);
    double worst = 0;
    for (int b = 1; b < m->nbody; b++) {
      /* Bullet's link frame is the body's inertial frame: MuJoCo's xipos, ximat */
      size_t k = (size_t)(e->body_link[(size_t)b] + 1);
      btMatrix3x3 r(e->link_rot[k]);
      for (int i = 0; i < 3; i++) {
        worst = fmax(worst, fabs(e->link_pos[k][i] - d->xipos[3 * b + i]));
        for (int j = 0; j < 3; j++) rot_err = fmax(rot_err, fabs(r[i][j] - d->ximat[9 * b + 3 * i + j]));
      }
    }
    if (trial == 0) zero_pos_err = worst;
    pos_err = fmax(pos_err, worst);
    /* what the sensing reads off Bullet's links (fill_body: the run's own code) against MuJoCo's
     * kinematics on the mirrored state (ont_character_body after mj_subtreeVel) */
    mj_copyData(db, m, d);
    mirror(e, m, db);
    mj_subtreeVel(m, db);
    ctl_body bb;
    ont_body mb;
    fill_body(e, &c, &bb);
    ont_character_body(&c, db, &mb);
    for (int i = 0; i < 3; i++) {
      double pts[6][2] = {{bb.com[i], mb.com[i]}, {bb.pelvis_pos[i], mb.pelvis_pos[i]}, {bb.pelvis_x[i], mb.pelvis_x[i]},
                          {bb.sole_r[i], mb.sole_r[i]}, {bb.sole_l[i], mb.sole_l[i]}, {bb.hand_r[i], mb.hand_r[i]}};
      for (int k = 0; k < 6; k++) sense_err = fmax(sense_err, fabs(pts[k][0] - pts[k][1]));
      sense_vel_err = fmax(sense_vel_err, fabs(bb.com_vel[i] - mb.com_vel[i]));
    }
    /* the mirror gives MuJoCo's qpos back */
    for (int i = 0; i < m->nq; i++) mirror_err = fmax(mirror_err, fabs(db->qpos[i] - d->qpos[i]) * (i >= 3 && i < 7 && db->qpos[3] * d->qpos[3] < 0 ? 0 : 1));
  }
  fprintf(f, " \"zero_angles_body_pos_err_m\": %.3g, \"body_pos_err_m\": %.3g, \"body_rot_err\": %.3g, "
          "\"mirror_qpos_err\": %.3g, \"sensed_points_err_m\": %.3g, \"sensed_com_vel_err_m_s\": %.3g,\n",
          zero_pos_err, pos_err, rot_err, mirror_err, sense_err, sense_vel_err);
  /* 2. the same joint torque from rest in zero gravity, high above the floor: one step each (a
   * motor per DoF; a muscle model's skeleton is the torque model's, tested field by field) */
  if (e->muscles.n) {
    fprintf(f, " \"torque_response\": null\n}\n");
    destroy(e);
    mj_deleteData(d);
    mj_deleteData(db);
    mj_deleteModel(m);
    return 0;
  }
  destroy(e);
  m->opt.gravity[0] = m->opt.gravity[1] = m->opt.gravity[2] = 0;
  e = static_cast<Bullet*>(bullet_create(m, err, sizeof(err)));
  int key = mj_name2id(m, mjOBJ_KEY, "rest");
  if (key < 0) key = 0;
  double acc_err = 0, acc_err_own = 0;
  fprintf(f, " \"torque_response\": [");
  for (int a = 0; a < m->nu; a++) {
    int j = m->actuator_trnid[2 * a], dof = m->jnt_dofadr[j];
    mj_resetDataKeyframe(m, d, key);
    d->qpos[m->jnt_qposadr[rj] + 2] += 3.0;
    mj_forward(m, d);
    mj_copyData(db, m, d);
    double u = 1.0;
    d->ctrl[a] = u;
    mj_step(m, d);
    bullet_reset(e, m, db);
    double tau[64] = {0};
    tau[a] = u;
    bullet_apply_torques(e, m, db, tau);
    bullet_step(e, m, db);
    double scale = 0, worst = 0;
    for (int i = 0; i < m->nv; i++) scale = fmax(scale, fabs(d->qvel[i]));
    for (int i = 0; i < m->nv; i++) worst = fmax(worst, fabs(db->qvel[i] - d->qvel[i]));
    double own = fabs(db->qvel[dof] - d->qvel[dof]) / fabs(d->qvel[dof]);
    acc_err = fmax(acc_err, worst / scale);
    acc_err_own = fmax(acc_err_own, own);
    fprintf(f, "%s{\"joint\": \"%s\", \"mujoco\": %.6g, \"bullet\": %.6g, \"rel_err_own\": %.3g, \"rel_err_all\": %.3g}",
            a ? ", " : "", mj_id2name(m, mjOBJ_JOINT, j), d->qvel[dof] / m->opt.timestep,
            db->qvel[dof] / m->opt.timestep, own, worst / scale);
  }
  fprintf(f, "],\n \"torque_response_rel_err_own\": %.3g, \"torque_response_rel_err_all\": %.3g\n}\n", acc_err_own, acc_err);
  destroy(e);
  mj_deleteData(d);
  mj_deleteData(db);
  mj_deleteModel(m);
  return 0;
}

}  // namespace hs_bullet
