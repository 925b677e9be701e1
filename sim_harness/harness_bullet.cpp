/* harness_bullet.cpp: the Bullet backend's calls (harness_engine.h): reset, the actuators' torques
 * (motors, or muscles from the generated curves: harness_muscle_sim.h), the step with the pushes and
 * the joint limits near their ends, the sensing's body; and hs_engine_bullet, the table the
 * harness-bullet build links in. harness_bullet.h: the model, the files, what maps to what.
 */
#include <cmath>

#include "harness_bullet.h"

namespace hs_bullet {

namespace {

const double kLimitMargin = 0.02;    /* rad: a joint limit is solved within this of the range's end */

void bullet_body(void* ev, const mjModel* m, const ont_character* c, ctl_body* b) {
  (void)m;
  Bullet* e = static_cast<Bullet*>(ev);
  link_state(e);
  fill_body(e, c, b);
}

/* d already mirrors the state of this step */
void bullet_sense(void* ev, const mjModel* m, mjData* d) { (void)ev, (void)m, (void)d; }

/* d holds what mjv_updateScene draws: the mirror of this step */
void bullet_state_for_render(void* ev, const mjModel* m, mjData* d) { (void)ev, (void)m, (void)d; }

}  // namespace

void bullet_reset(void* ev, const mjModel* m, mjData* d) {
  Bullet* e = static_cast<Bullet*>(ev);
  set_state(e, m, d);
  mirror(e, m, d);
  hs_muscle_sim_reset(&e->muscles, m, d);
}

/* actuators as MuJoCo's motors (gear, ctrlrange, forcerange), or muscles from the generated curves
 * at this state (harness_muscle_sim.h), plus the joints' passive torques */
void bullet_apply_torques(void* ev, const mjModel* m, mjData* d, const double* tau) {
  Bullet* e = static_cast<Bullet*>(ev);
  for (int j = 0; j < m->njnt; j++) {
    int l = e->jnt_link[(size_t)j];
    if (l < 0) continue;
    double q = d->qpos[m->jnt_qposadr[j]], v = d->qvel[m->jnt_dofadr[j]];
    e->tau[(size_t)j] = -m->jnt_stiffness[j] * (q - m->qpos_spring[m->jnt_qposadr[j]]) - m->dof_damping[m->jnt_dofadr[j]] * v;
  }
  for (int a = 0; a < m->nu; a++) d->ctrl[a] = tau[a];
  hs_muscle_sim_forces(&e->muscles, d->qpos, d->qvel, d->ctrl, m->opt.timestep, e->tau.data());
  for (int a = 0; a < m->nu; a++) {
    if (m->actuator_gaintype[a] == mjGAIN_MUSCLE) continue; /* done above */
    double u = tau[a];
    if (m->actuator_ctrllimited[a]) u = fmin(fmax(u, m->actuator_ctrlrange[2 * a]), m->actuator_ctrlrange[2 * a + 1]);
    double f = m->actuator_gainprm[mjNGAIN * a] * u; /* a motor: force = gain x ctrl */
    if (m->actuator_forcelimited[a])
      f = fmin(fmax(f, m->actuator_forcerange[2 * a]), m->actuator_forcerange[2 * a + 1]);
    e->tau[(size_t)m->actuator_trnid[2 * a]] += m->actuator_gear[6 * a] * f;
  }
}

/* one step: the torques, the pushes (xfrc_applied at the bodies' COM), Bullet's step, the mirror */
void bullet_step(void* ev, const mjModel* m, mjData* d) {
  Bullet* e = static_cast<Bullet*>(ev);
  btMultiBody* mb = e->mb;
  for (int j = 0; j < m->njnt; j++)
    if (e->jnt_link[(size_t)j] >= 0) mb->addJointTorque(e->jnt_link[(size_t)j], e->tau[(size_t)j]);
  for (int b = 1; b < m->nbody; b++) {
    const mjtNum* f = d->xfrc_applied + 6 * b;
    if (!f[0] && !f[1] && !f[2] && !f[3] && !f[4] && !f[5]) continue;
    int l = e->body_link[(size_t)b];
    if (l == -1) {
      mb->addBaseForce(vec(f));
      mb->addBaseTorque(vec(f + 3));
    } else if (l >= 0) {
      mb->addLinkForce(l, vec(f));
      mb->addLinkTorque(l, vec(f + 3));
    }
  }
  /* joint limits: Bullet solves both rows of every limit constraint in the world each step, the
   * largest cost of a step; a limit is in the world only within reach of its range's ends */
  for (size_t k = 0; k < e->limits.size(); k++) {
    int j = e->limit_jnt[k];
    double q = mb->getJointPos(e->jnt_link[(size_t)j]), v = mb->getJointVel(e->jnt_link[(size_t)j]);
    double reach = kLimitMargin + 4 * fabs(v) * m->opt.timestep;
    int near = q - m->jnt_range[2 * j] < reach || m->jnt_range[2 * j + 1] - q < reach;
    if (near && !e->limit_on[k]) e->world->addMultiBodyConstraint(e->limits[k]);
    if (!near && e->limit_on[k]) e->world->removeMultiBodyConstraint(e->limits[k]);
    e->limit_on[k] = near;
  }
  e->world->stepSimulation(m->opt.timestep, 0, m->opt.timestep);
  mirror(e, m, d);
  hs_muscle_sim_advance(&e->muscles, m, d);
  d->time += m->opt.timestep;
}

}  // namespace hs_bullet

extern "C" const hs_engine hs_engine_bullet = {"bullet",
                                               hs_bullet::bullet_create,
                                               hs_bullet::bullet_reset,
                                               hs_bullet::bullet_sense,
                                               hs_bullet::bullet_apply_torques,
                                               hs_bullet::bullet_step,
                                               hs_bullet::bullet_state_for_render,
                                               hs_bullet::bullet_body,
                                               hs_bullet::bullet_conventions};
