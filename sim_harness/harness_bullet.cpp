/* harness_bullet.cpp: the Bullet backend (harness_engine.h): the character as one Featherstone
 * btMultiBody in a btMultiBodyDynamicsWorld (Bullet 3.24, double precision: Debian's
 * libbullet-dev, pkg-config bullet-float64), built from the mjModel the harness loaded, so the
 * MJCF is read once, through MuJoCo's compiler, and there is one model, not two.
 *
 * What is taken from m, and how it maps:
 *   root body (free joint)   the multibody's floating base: its mass, principal inertia, COM
 *   each hinge               one revolute link (MuJoCo's axis, anchor and range); a body with k
 *                            hinges is a chain of k links: the first k-1 weigh 1 g (1e-6 kg m²,
 *                            at the anchor, Bullet has no multi-axis joint of MuJoCo's kind) and
 *                            the last carries the body's mass and inertia (body_ipos, iquat)
 *   armature                 Bullet has none. Added as link inertia it is wrong where it matters
 *                            (link inertia turns with the parent: it does not add to the relative
 *                            motion of a hinge whose parent moves, the free-floating pelvis above
 *                            all: a torque at lumbar flexion accelerated 2.1x as fast as in MuJoCo)
 *                            and explicit PD goes unstable. So each hinge with armature gets a
 *                            rotor: a link on the hinge's parent, about the same axis and pivot,
 *                            isotropic inertia armature/N² (N = 30), tied to the hinge by one
 *                            row (RotorGear: rotor speed = -N x hinge speed): its kinetic energy is
 *                            armature·q̇²/2 as MuJoCo's, plus a coupling with the parent's rotation
 *                            of 1/N of it that MuJoCo does not have (the torque response differs
 *                            by up to 3.0 % at N = 30, 8.5 % at N = 10, 0.9 % at N = 100)
 *   links without geoms      get a 1 mm sphere that collides with nothing (group and mask 0):
 *                            Bullet's solver leaves out a constraint whose link has no collider
 *                            (the torque response check found it: those gears bound nothing)
 *   joint limits             btMultiBodyJointLimitConstraint (hard; MuJoCo's are soft)
 *   stiffness, damping       explicit torques -k (q - qpos_spring) - b q̇ (MuJoCo: implicit)
 *   actuators                motors: torque = gear · clamp(ctrl, ctrlrange), clamped to forcerange;
 *                            muscles on fixed tendons: simulated from the generated controller's
 *                            curves (harness_muscle_sim.h: activation, length, velocity, force,
 *                            torque = coef · gear · force), nothing of MuJoCo's muscles per step
 *   capsules, boxes,         btCapsuleShapeZ, btBoxShape (margin 1 mm), btSphereShape,
 *   spheres, cylinders       btCylinderShapeZ, per body a compound in the link's COM frame
 *   plane                    btStaticPlaneShape
 *   friction                 the sliding coefficient; pairs combine by the larger, as MuJoCo
 *                            (Bullet multiplies by default: gCalculateCombinedFrictionCallback)
 *   contact filtering        as MuJoCo: no contact between a body and its parent (an overlap
 *                            filter on the MuJoCo body ids), contype/conaffinity as the mask
 *   contacts                 with the floor a spring-damper (kFloorStiffness, kFloorDamping: MuJoCo's
 *                            are soft), limb on limb Bullet's hard contacts; split impulse
 * The sensing reads Bullet's own links (bullet_body: the generated ctl_body, ctl_body_set_com,
 * ctl_body_set_pelvis_quat). The state is also mirrored into d after every step (qpos, qvel,
 * then mj_kinematics, mj_comPos, mj_comVel) for the PD's angles, the arm-in-thorax measure, the
 * viewer and the report.
 */
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "harness_engine.h"
#include "harness_muscle_sim.h"

namespace {

const double kRotorGear = 30.0;      /* N: rotor speed over hinge speed */
const double kLinkMass = 1e-3;       /* kg, the links between the hinges of one body, and rotors */
const double kLinkInertia = 1e-6;    /* kg m², the links between the hinges of one body */
const int kSolverIterations = 10;   /* 30 cost 15-25 % more a step for push limits within 0.8 N s */
/* passes over the gear and limit rows in each iteration: the 27 gears couple through the tree
 * (one pass left the torque response 7.4 % off MuJoCo's, three 3.0 %, as 30 iterations) */
const int kGearIterations = 3;
/* the floor's contacts, N/m and N s/m: Bullet's contacts are hard; MuJoCo's soft ones (solref 0.02,
 * solimp 0.9-0.95) give a little under a sudden load. Calibrated on the shipped standing
 * controller's push limits (README "A second engine: Bullet"): hard, it survived 25 % more to the
 * left than in MuJoCo; at 1e5 and 2e3, 7-19 % less; at 3e5 and 3e3 within 9 % in the 4 directions
 * tried. Bullet makes them an ERP of dt kp / (dt kp + kd) = 0.17 and a CFM of 1 / (dt (dt kp + kd)). */
const double kFloorStiffness = 3e5;
const double kFloorDamping = 3e3;
const double kLimitMargin = 0.02;    /* rad: a joint limit is solved within this of the range's end */
const double kBoxMargin = 1e-3;      /* m, Bullet's collision margin on boxes (0.04 by default) */

btQuaternion quat(const mjtNum* q) { return btQuaternion(q[1], q[2], q[3], q[0]); } /* MuJoCo w,x,y,z */
btVector3 vec(const mjtNum* v) { return btVector3(v[0], v[1], v[2]); }

/* friction of a contact pair: the larger, as MuJoCo */
btScalar friction_max(const btCollisionObject* a, const btCollisionObject* b) {
  return a->getFriction() > b->getFriction() ? a->getFriction() : b->getFriction();
}

/* collision filtering: MuJoCo's rules (not body and parent; contype & conaffinity) */
struct Filter : public btOverlapFilterCallback {
  const mjModel* m = nullptr;
  bool needBroadphaseCollision(btBroadphaseProxy* p0, btBroadphaseProxy* p1) const override {
    if (!(p0->m_collisionFilterGroup & p1->m_collisionFilterMask) &&
        !(p1->m_collisionFilterGroup & p0->m_collisionFilterMask))
      return false;
    const btCollisionObject* a = static_cast<const btCollisionObject*>(p0->m_clientObject);
    const btCollisionObject* b = static_cast<const btCollisionObject*>(p1->m_clientObject);
    int ba = a->getUserIndex(), bb = b->getUserIndex();
    if (ba == bb) return false;
    if (ba > 0 && bb > 0 && (m->body_parentid[ba] == bb || m->body_parentid[bb] == ba)) return false;
    return true;
  }
};

struct Bullet {
  const mjModel* m;
  btDefaultCollisionConfiguration* config;
  btCollisionDispatcher* dispatcher;
  btDbvtBroadphase* broadphase;
  btMultiBodyConstraintSolver* solver;
  btMultiBodyDynamicsWorld* world;
  btMultiBody* mb;
  Filter filter;
  int root;                       /* the root body (free joint) */
  std::vector<int> body_link;     /* body -> link carrying its mass (-1: the base, -2: none) */
  std::vector<int> jnt_link;      /* joint -> its revolute link (-1: not a hinge) */
  std::vector<int> jnt_rotor;     /* joint -> its rotor link (-1: no armature) */
  std::vector<double> tau;        /* joint torques of this step, per joint */
  hs_muscle_sim muscles;          /* a muscle model's muscles (muscles.n = 0: motors) */
  std::vector<btCollisionShape*> shapes;
  std::vector<btCollisionObject*> objects;
  std::vector<btMultiBodyConstraint*> constraints;   /* in the world always (gears) */
  std::vector<btMultiBodyJointLimitConstraint*> limits; /* in the world near their limits only */
  std::vector<int> limit_jnt, limit_on;
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  /* the sensing's scratch (sized once): per link + 1 (0: the base) its COM frame in the world and
   * its COM velocity; per MuJoCo body of the character its mass, COM and COM velocity */
  std::vector<btQuaternion> link_rot;
  std::vector<btVector3> link_pos, link_vel, link_omega;
  std::vector<double> body_mass, body_pos, body_vel;
};

/* the pose of a link in its body's coordinates at zero angles: orientation and COM */
struct Frame {
  btQuaternion q;
  btVector3 c;
};

btCollisionShape* geom_shape(const mjModel* m, int g, char* error, int error_sz) {
  const mjtNum* s = m->geom_size + 3 * g;
  switch (m->geom_type[g]) {
    case mjGEOM_CAPSULE: return new btCapsuleShapeZ(s[0], 2 * s[1]);
    case mjGEOM_SPHERE: return new btSphereShape(s[0]);
    case mjGEOM_BOX: {
      btBoxShape* box = new btBoxShape(btVector3(s[0], s[1], s[2]));
      box->setMargin(kBoxMargin);
      return box;
    }
    case mjGEOM_CYLINDER: {
      btCylinderShapeZ* cyl = new btCylinderShapeZ(btVector3(s[0], s[0], s[1]));
      cyl->setMargin(kBoxMargin);
      return cyl;
    }
    case mjGEOM_PLANE: return new btStaticPlaneShape(btVector3(0, 0, 1), 0);
    default:
      snprintf(error, (size_t)error_sz, "geom %d (type %d): Bullet's backend takes planes, spheres, capsules, "
               "boxes and cylinders", g, (int)m->geom_type[g]);
      return nullptr;
  }
}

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

/* colliders of body b on link (-1: base) whose COM frame in body coordinates is f */
int add_colliders(Bullet* e, int b, int link, const Frame& f, char* error, int error_sz) {
  const mjModel* m = e->m;
  btCompoundShape* compound = nullptr;
  double mu = 0;
  int group = 0, mask = 0;
  btTransform link_in_body(f.q, f.c), to_link = link_in_body.inverse();
  for (int g = 0; g < m->ngeom; g++) {
    if (m->geom_bodyid[g] != b || (!m->geom_contype[g] && !m->geom_conaffinity[g])) continue;
    btCollisionShape* s = geom_shape(m, g, error, error_sz);
    if (!s) return -1;
    e->shapes.push_back(s);
    if (!compound) {
      compound = new btCompoundShape();
      e->shapes.push_back(compound);
    }
    compound->addChildShape(to_link * btTransform(quat(m->geom_quat + 4 * g), vec(m->geom_pos + 3 * g)), s);
    if (m->geom_friction[3 * g] > mu) mu = m->geom_friction[3 * g];
    group |= m->geom_contype[g];
    mask |= m->geom_conaffinity[g];
  }
  if (!compound) return 0;
  btMultiBodyLinkCollider* col = new btMultiBodyLinkCollider(e->mb, link);
  col->setCollisionShape(compound);
  col->setFriction(mu);
  col->setRestitution(0);
  col->setUserIndex(b);
  e->objects.push_back(col);
  /* MuJoCo: a pair collides if contype of one & conaffinity of the other */
  e->world->addCollisionObject(col, group, mask);
  if (link < 0) e->mb->setBaseCollider(col);
  else e->mb->getLink(link).m_collider = col;
  return 0;
}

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

/* every link without a collider gets one that collides with nothing: Bullet's solver leaves out
 * a gear constraint on a link without a collider (found by the torque response check) */
void add_placeholder_colliders(Bullet* e) {
  btMultiBody* mb = e->mb;
  btSphereShape* dot = new btSphereShape(1e-3);
  e->shapes.push_back(dot);
  for (int l = 0; l < mb->getNumLinks(); l++) {
    if (mb->getLink(l).m_collider) continue;
    btMultiBodyLinkCollider* col = new btMultiBodyLinkCollider(mb, l);
    col->setCollisionShape(dot);
    col->setUserIndex(-1);
    e->objects.push_back(col);
    e->world->addCollisionObject(col, 0, 0); /* group and mask 0 */
    mb->getLink(l).m_collider = col;
  }
}

/* the world body's geoms, static; 0 or -1 with a message */
int add_world_geoms(Bullet* e, char* error, int error_sz) {
  const mjModel* m = e->m;
  for (int g = 0; g < m->ngeom; g++) {
    if (m->geom_bodyid[g] != 0) continue;
    btCollisionShape* s = geom_shape(m, g, error, error_sz);
    if (!s) return -1;
    e->shapes.push_back(s);
    btCollisionObject* o = new btCollisionObject();
    o->setCollisionShape(s);
    o->setWorldTransform(btTransform(quat(m->geom_quat + 4 * g), vec(m->geom_pos + 3 * g)));
    o->setFriction(m->geom_friction[3 * g]);
    o->setRestitution(0);
    o->setUserIndex(0);
    o->setContactStiffnessAndDamping(kFloorStiffness, kFloorDamping);
    e->objects.push_back(o);
    e->world->addCollisionObject(o, m->geom_contype[g], m->geom_conaffinity[g]);
  }
  return 0;
}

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

void bullet_body(void* ev, const mjModel* m, const ont_character* c, ctl_body* b) {
  (void)m;
  Bullet* e = static_cast<Bullet*>(ev);
  link_state(e);
  fill_body(e, c, b);
}

void bullet_reset(void* ev, const mjModel* m, mjData* d) {
  Bullet* e = static_cast<Bullet*>(ev);
  set_state(e, m, d);
  mirror(e, m, d);
  hs_muscle_sim_reset(&e->muscles, m, d);
}

/* d already mirrors the state of this step */
void bullet_sense(void* ev, const mjModel* m, mjData* d) { (void)ev, (void)m, (void)d; }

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

void bullet_state_for_render(void* ev, const mjModel* m, mjData* d) { (void)ev, (void)m, (void)d; }

/* --- conventions: Bullet against MuJoCo on the same model ------------------------------ */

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

}  // namespace

extern "C" const hs_engine hs_engine_bullet = {"bullet",     bullet_create, bullet_reset, bullet_sense, bullet_apply_torques,
                                               bullet_step, bullet_state_for_render, bullet_body, bullet_conventions};
