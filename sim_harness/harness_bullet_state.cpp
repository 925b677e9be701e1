/* harness_bullet_state.cpp: the Bullet backend's state: d's qpos and qvel into the multibody and
 * back (the mirror: then MuJoCo's kinematics on it for the PD, the report and the viewer), and the
 * sensing's points read off Bullet's own links into the generated contract's ctl_body.
 */
#include "harness_bullet.h"

namespace hs_bullet {

namespace {

/* body b's frame (origin, rotation) in the world, from its mass link's COM frame */
void body_frame(const Bullet* e, int b, btVector3* origin, btQuaternion* rot) {
  const mjModel* m = e->m;
  size_t k = (size_t)(e->body_link[(size_t)b] + 1);
  *rot = e->link_rot[k] * quat(m->body_iquat + 4 * b).inverse();
  *origin = e->link_pos[k] - quatRotate(*rot, vec(m->body_ipos + 3 * b));
}

void put3(double* out, const btVector3& v) {
  for (int i = 0; i < 3; i++) out[i] = v[i];
}

}  // namespace

/* d's root and hinges -> the multibody */
void set_state(Bullet* e, const mjModel* m, const mjData* d) {
  btMultiBody* mb = e->mb;
  int rj = m->body_jntadr[e->root];
  const mjtNum* q = d->qpos + m->jnt_qposadr[rj];
  const mjtNum* v = d->qvel + m->jnt_dofadr[rj];
  btQuaternion rb = quat(q + 3).normalized(), rc = rb * quat(m->body_iquat + 4 * e->root);
  btVector3 pb = vec(q), pc = pb + quatRotate(rb, vec(m->body_ipos + 3 * e->root));
  btVector3 w = quatRotate(rb, vec(v + 3)), vc = vec(v) + w.cross(pc - pb);
  mb->setBasePos(pc);
  mb->setWorldToBaseRot(rc.inverse());
  mb->setBaseVel(vc);
  mb->setBaseOmega(w);
  for (int j = 0; j < m->njnt; j++) {
    int l = e->jnt_link[j];
    if (l < 0) continue;
    double qj = d->qpos[m->jnt_qposadr[j]], vj = d->qvel[m->jnt_dofadr[j]];
    mb->setJointPos(l, qj);
    mb->setJointVel(l, vj);
    if (e->jnt_rotor[j] >= 0) {
      mb->setJointPos(e->jnt_rotor[j], -kRotorGear * qj);
      mb->setJointVel(e->jnt_rotor[j], -kRotorGear * vj);
    }
  }
  mb->forwardKinematics(e->scratch_q, e->scratch_m);
  mb->updateCollisionObjectWorldTransforms(e->scratch_q, e->scratch_m);
}

/* the multibody -> d's qpos, qvel and the kinematics the sensing reads */
void mirror(Bullet* e, const mjModel* m, mjData* d) {
  btMultiBody* mb = e->mb;
  int rj = m->body_jntadr[e->root];
  mjtNum* q = d->qpos + m->jnt_qposadr[rj];
  mjtNum* v = d->qvel + m->jnt_dofadr[rj];
  btQuaternion rc = mb->getWorldToBaseRot().inverse();
  btQuaternion rb = rc * quat(m->body_iquat + 4 * e->root).inverse();
  btVector3 pc = mb->getBasePos(), pb = pc - quatRotate(rb, vec(m->body_ipos + 3 * e->root));
  btVector3 w = mb->getBaseOmega(), vb = mb->getBaseVel() + w.cross(pb - pc), wl = quatRotate(rb.inverse(), w);
  for (int i = 0; i < 3; i++) q[i] = pb[i], v[i] = vb[i], v[3 + i] = wl[i];
  q[3] = rb.w(), q[4] = rb.x(), q[5] = rb.y(), q[6] = rb.z();
  for (int j = 0; j < m->njnt; j++) {
    int l = e->jnt_link[j];
    if (l < 0) continue;
    d->qpos[m->jnt_qposadr[j]] = mb->getJointPos(l);
    d->qvel[m->jnt_dofadr[j]] = mb->getJointVel(l);
  }
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_comVel(m, d);
}

/* every link's COM frame in the world and its COM velocity, from Bullet's own kinematics: a
 * link's rotation from its parent and the vector between their COMs (what
 * btMultiBody::localPosToWorld walks), the velocities from compTreeLinkVelocities (link frames) */
void link_state(Bullet* e) {
  btMultiBody* mb = e->mb;
  mb->compTreeLinkVelocities(e->link_omega.data(), e->link_vel.data());
  e->link_rot[0] = mb->getWorldToBaseRot().inverse();
  e->link_pos[0] = mb->getBasePos();
  e->link_vel[0] = quatRotate(e->link_rot[0], e->link_vel[0]);
  for (int i = 0; i < mb->getNumLinks(); i++) {
    size_t p = (size_t)(mb->getParent(i) + 1), k = (size_t)i + 1;
    e->link_rot[k] = e->link_rot[p] * mb->getParentToLocalRot(i).inverse();
    e->link_pos[k] = e->link_pos[p] + quatRotate(e->link_rot[k], mb->getRVector(i));
    e->link_vel[k] = quatRotate(e->link_rot[k], e->link_vel[k]);
  }
}

/* the sensing's points read off Bullet's links (after link_state): the whole-body COM and its
 * velocity over MuJoCo's bodies (the 1 g links and the rotors are not the character's), the
 * pelvis's frame, the sites; into the generated contract's body, with its own helpers */
void fill_body(Bullet* e, const ont_character* c, ctl_body* b) {
  const mjModel* m = e->m;
  int n = 0;
  for (int bb = 1; bb < m->nbody; bb++) {
    int l = e->body_link[(size_t)bb];
    if (l == -2) continue;
    e->body_mass[(size_t)n] = m->body_mass[bb];
    put3(&e->body_pos[3 * (size_t)n], e->link_pos[(size_t)l + 1]);
    put3(&e->body_vel[3 * (size_t)n], e->link_vel[(size_t)l + 1]);
    n++;
  }
  ctl_body_set_com(b, n, e->body_mass.data(), e->body_pos.data(), e->body_vel.data());
  btVector3 origin;
  btQuaternion rot;
  body_frame(e, c->root_body, &origin, &rot);
  put3(b->pelvis_pos, origin);
  ctl_body_set_pelvis_quat(b, rot.w(), rot.x(), rot.y(), rot.z());
  size_t pl = (size_t)(e->body_link[(size_t)c->root_body] + 1); /* the recovery inputs' spin: world frame */
  put3(b->pelvis_angvel, quatRotate(e->link_rot[pl], e->link_omega[pl]));
  const int sites[3] = {c->foot_site[0], c->foot_site[1], c->hand_site};
  double* out[3] = {b->sole_r, b->sole_l, b->hand_r};
  for (int i = 0; i < 3; i++) {
    body_frame(e, m->site_bodyid[sites[i]], &origin, &rot);
    put3(out[i], origin + quatRotate(rot, vec(m->site_pos + 3 * sites[i])));
  }
}

}  // namespace hs_bullet
