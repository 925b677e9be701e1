/* harness_bullet_world.cpp: the Bullet backend's world and its one multibody, built from the mjModel
 * (harness_bullet.h maps m onto it): the floating base, a revolute link per hinge (a body's first
 * hinges on 1 g links), a rotor per hinge with armature tied to it by one gear row, the joint
 * limits, the solver's settings; and their end. The colliders are harness_bullet_contact.cpp's.
 */
#include <cstdio>

#include "harness_bullet.h"

namespace hs_bullet {

namespace {

const double kLinkMass = 1e-3;       /* kg, the links between the hinges of one body, and rotors */
const double kLinkInertia = 1e-6;    /* kg m², the links between the hinges of one body */
const int kSolverIterations = 10;   /* 30 cost 15-25 % more a step for push limits within 0.8 N s */
/* passes over the gear and limit rows in each iteration: the 27 gears couple through the tree
 * (one pass left the torque response 7.4 % off MuJoCo's, three 3.0 %, as 30 iterations) */
const int kGearIterations = 3;

/* A rotor's gear as one row on one multibody: q̇_rotor + N q̇_hinge = 0.
 * Bullet's btMultiBodyGearConstraint takes the rotor and the hinge as two bodies (A and B, here
 * the same multibody), so each step it runs the articulated-body response twice per gear, and
 * its effective mass, jA·M⁻¹·jA + jB·M⁻¹·jB, leaves out the cross term 2 jA·M⁻¹·jB that the
 * two sides of one tree have: the row is solved with the wrong step and needs more iterations.
 * Here the row's Jacobian is the sum (rotor 1, hinge N) on body A alone (B: the fixed body), so
 * one response per row and the exact effective mass (jA + jB)·M⁻¹·(jA + jB). */
struct RotorGear : public btMultiBodyConstraint {
  int hinge;
  double ratio;
  RotorGear(btMultiBody* mb, int rotor, int hinge_link, double n)
      : btMultiBodyConstraint(mb, nullptr, rotor, -1, 1, false, MULTIBODY_CONSTRAINT_GEAR), hinge(hinge_link), ratio(n) {}
  void finalizeMultiDof() override {
    allocateJacobiansMultiDof();
    m_numDofsFinalized = m_jacSizeBoth;
  }
  int getIslandIdA() const override {
    const btMultiBodyLinkCollider* col = m_linkA < 0 ? m_bodyA->getBaseCollider() : m_bodyA->getLink(m_linkA).m_collider;
    return col ? col->getIslandTag() : -1;
  }
  int getIslandIdB() const override { return getIslandIdA(); }
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override {
    if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
    btScalar* jac = jacobianA(0);
    for (int i = 0; i < m_jacSizeA; i++) jac[i] = 0;
    jac[6 + m_bodyA->getLink(m_linkA).m_dofOffset] = 1;
    jac[6 + m_bodyA->getLink(hinge).m_dofOffset] = ratio;
    btMultiBodySolverConstraint& row = rows.expandNonInitializing();
    row.m_solverBodyIdA = row.m_solverBodyIdB = data.m_fixedBodyId; /* B: nothing moves */
    row.m_orgConstraint = this;
    row.m_orgDofIndex = 0;
    const btVector3 zero(0, 0, 0);
    fillMultiBodyConstraint(row, data, jac, nullptr, zero, zero, zero, zero, 0, info, -m_maxAppliedImpulse,
                            m_maxAppliedImpulse, false, 1, false, 0);
  }
  void debugDraw(btIDebugDraw*) override {}
};

/* a gear constraint per rotor (after finalizeMultiDof: they need the dof offsets) */
void add_gears(Bullet* e) {
  const mjModel* m = e->m;
  btMultiBody* mb = e->mb;
  for (int j = 0; j < m->njnt; j++) {
    if (e->jnt_rotor[(size_t)j] < 0) continue;
    RotorGear* gear = new RotorGear(mb, e->jnt_rotor[(size_t)j], e->jnt_link[(size_t)j], kRotorGear);
    gear->setMaxAppliedImpulse(1e6);
    gear->finalizeMultiDof();
    e->constraints.push_back(gear);
  }
  for (btMultiBodyConstraint* c : e->constraints) e->world->addMultiBodyConstraint(c);
}

}  // namespace

void destroy(Bullet* e) {
  if (e->world) {
    for (btMultiBodyConstraint* c : e->constraints) e->world->removeMultiBodyConstraint(c);
    for (size_t k = 0; k < e->limits.size(); k++)
      if (e->limit_on[k]) e->world->removeMultiBodyConstraint(e->limits[k]);
    for (btCollisionObject* o : e->objects) e->world->removeCollisionObject(o);
    if (e->mb) e->world->removeMultiBody(e->mb);
  }
  for (btMultiBodyConstraint* c : e->constraints) delete c;
  for (btMultiBodyConstraint* c : e->limits) delete c;
  for (btCollisionObject* o : e->objects) delete o;
  for (btCollisionShape* s : e->shapes) delete s;
  delete e->mb;
  delete e->world;
  delete e->solver;
  delete e->broadphase;
  delete e->dispatcher;
  delete e->config;
  delete e;
}

void* bullet_create(const mjModel* m, char* error, int error_sz) {
  error[0] = '\0';
  int root = -1, nlink = 0;
  for (int b = 1; b < m->nbody; b++) {
    int nj = m->body_jntnum[b], j0 = m->body_jntadr[b];
    if (m->body_parentid[b] == 0) {
      if (root >= 0 || nj != 1 || m->jnt_type[j0] != mjJNT_FREE) {
        snprintf(error, (size_t)error_sz, "Bullet's backend takes one character: one body on the world, with a free "
                 "joint (body %d)", b);
        return nullptr;
      }
      root = b;
      continue;
    }
    if (nj == 0) nlink++; /* welded to its parent: a fixed link */
    for (int j = j0; j < j0 + nj; j++) {
      if (m->jnt_type[j] != mjJNT_HINGE) {
        snprintf(error, (size_t)error_sz, "joint %d: Bullet's backend takes hinges below the root", j);
        return nullptr;
      }
      nlink += 1 + (m->dof_armature[m->jnt_dofadr[j]] > 0);
    }
  }
  if (root < 0) {
    snprintf(error, (size_t)error_sz, "no root body with a free joint");
    return nullptr;
  }
  Bullet* e = new Bullet();
  e->m = m;
  e->root = root;
  if (hs_muscle_sim_init(&e->muscles, m, error, error_sz)) {
    delete e;
    return nullptr;
  }
  e->config = new btDefaultCollisionConfiguration();
  e->dispatcher = new btCollisionDispatcher(e->config);
  e->broadphase = new btDbvtBroadphase();
  e->solver = new btMultiBodyConstraintSolver();
  e->world = new btMultiBodyDynamicsWorld(e->dispatcher, e->broadphase, e->solver, e->config);
  e->world->setGravity(vec(m->opt.gravity));
  e->filter.m = m;
  e->world->getPairCache()->setOverlapFilterCallback(&e->filter);
  gCalculateCombinedFrictionCallback = friction_max;
  btContactSolverInfo& info = e->world->getSolverInfo();
  info.m_numIterations = kSolverIterations;
  info.m_numNonContactInnerIterations = kGearIterations;

  e->body_link.assign((size_t)m->nbody, -2);
  e->jnt_link.assign((size_t)m->njnt, -1);
  e->jnt_rotor.assign((size_t)m->njnt, -1);
  e->tau.assign((size_t)m->njnt, 0.0);
  btMultiBody* mb = new btMultiBody(nlink, m->body_mass[root], vec(m->body_inertia + 3 * root), false, false);
  e->mb = mb;
  mb->setLinearDamping(0);
  mb->setAngularDamping(0);
  mb->setMaxCoordinateVelocity(1e4); /* rotors turn N times as fast as their hinges */
  mb->setMaxAppliedImpulse(1e4);
  mb->setHasSelfCollision(true);
  mb->setUseGyroTerm(true);
  e->body_link[(size_t)root] = -1;
  std::vector<Frame> mass_frame((size_t)m->nbody); /* body -> its mass link's frame, body coordinates */
  mass_frame[(size_t)root] = {quat(m->body_iquat + 4 * root), vec(m->body_ipos + 3 * root)};
  int link = 0;
  for (int b = 1; b < m->nbody; b++) {
    if (b == root) continue;
    int pb = m->body_parentid[b], plink = e->body_link[(size_t)pb];
    if (plink == -2) {
      snprintf(error, (size_t)error_sz, "body %d: its parent is not part of the character", b);
      destroy(e);
      return nullptr;
    }
    /* the parent's mass link in this body's coordinates (zero angles) */
    btTransform body_in_parent(quat(m->body_quat + 4 * b), vec(m->body_pos + 3 * b));
    btTransform p_in_parent(mass_frame[(size_t)pb].q, mass_frame[(size_t)pb].c);
    btTransform p = body_in_parent.inverse() * p_in_parent;
    Frame parent = {p.getRotation(), p.getOrigin()};
    int nj = m->body_jntnum[b], j0 = m->body_jntadr[b];
    Frame mass = {quat(m->body_iquat + 4 * b), vec(m->body_ipos + 3 * b)};
    if (nj == 0) {
      btQuaternion rot = mass.q.inverse() * parent.q;
      mb->setupFixed(link, m->body_mass[b], vec(m->body_inertia + 3 * b), plink, rot,
                     quatRotate(parent.q.inverse(), btVector3(0, 0, 0) - parent.c),
                     quatRotate(mass.q.inverse(), mass.c), true);
      e->body_link[(size_t)b] = link++;
    }
    for (int j = j0; j < j0 + nj; j++) {
      bool last = j == j0 + nj - 1;
      btVector3 anchor = vec(m->jnt_pos + 3 * j), axis = vec(m->jnt_axis + 3 * j).normalized();
      double arm = m->dof_armature[m->jnt_dofadr[j]];
      Frame self = last ? mass : Frame{btQuaternion::getIdentity(), anchor};
      double mj_mass = last ? m->body_mass[b] : kLinkMass;
      btVector3 inertia = last ? vec(m->body_inertia + 3 * b) : btVector3(kLinkInertia, kLinkInertia, kLinkInertia);
      btQuaternion rot = self.q.inverse() * parent.q; /* Bullet: rotation parent -> this */
      mb->setupRevolute(link, mj_mass, inertia, plink, rot, quatRotate(self.q.inverse(), axis),
                        quatRotate(parent.q.inverse(), anchor - parent.c), quatRotate(self.q.inverse(), self.c - anchor),
                        true);
      e->jnt_link[(size_t)j] = link;
      int hinge = link++;
      if (arm > 0) { /* the rotor: on the parent, the same axis and pivot, isotropic inertia */
        double ir = arm / (kRotorGear * kRotorGear);
        mb->setupRevolute(link, kLinkMass, btVector3(ir, ir, ir), plink, btQuaternion::getIdentity(),
                          quatRotate(parent.q.inverse(), axis), quatRotate(parent.q.inverse(), anchor - parent.c),
                          btVector3(0, 0, 0), true);
        e->jnt_rotor[(size_t)j] = link++;
      }
      if (m->jnt_limited[j]) {
        e->limits.push_back(new btMultiBodyJointLimitConstraint(mb, hinge, m->jnt_range[2 * j], m->jnt_range[2 * j + 1]));
        e->limit_jnt.push_back(j);
        e->limit_on.push_back(0);
      }
      plink = hinge;
      parent = self;
    }
    if (nj > 0) e->body_link[(size_t)b] = plink;
    mass_frame[(size_t)b] = mass;
  }
  mb->finalizeMultiDof();
  e->world->addMultiBody(mb);
  add_gears(e);
  /* colliders: the root on the base, every body on its mass link */
  for (int b = 1; b < m->nbody; b++) {
    int l = e->body_link[(size_t)b];
    if (l == -2) continue;
    Frame f = mass_frame[(size_t)b];
    if (add_colliders(e, b, l, f, error, error_sz)) {
      destroy(e);
      return nullptr;
    }
  }
  add_placeholder_colliders(e);
  if (add_world_geoms(e, error, error_sz)) {
    destroy(e);
    return nullptr;
  }
  e->scratch_q.resize(nlink + 1);
  e->scratch_m.resize(nlink + 1);
  e->link_rot.resize((size_t)nlink + 1);
  e->link_pos.resize((size_t)nlink + 1);
  e->link_vel.resize((size_t)nlink + 1);
  e->link_omega.resize((size_t)nlink + 1);
  e->body_mass.resize((size_t)m->nbody);
  e->body_pos.resize(3 * (size_t)m->nbody);
  e->body_vel.resize(3 * (size_t)m->nbody);
  return e;
}

}  // namespace hs_bullet
