/* harness_bullet.h: the Bullet backend's shared parts (harness_engine.h's hs_engine_bullet): the
 * character as one Featherstone btMultiBody in a btMultiBodyDynamicsWorld (Bullet 3.24, double
 * precision: Debian's libbullet-dev, pkg-config bullet-float64), built from the mjModel the harness
 * loaded, so the MJCF is read once, through MuJoCo's compiler, and there is one model, not two.
 * C++ only, internal to these files (the harness sees hs_engine_bullet alone):
 *
 *   harness_bullet.cpp              the engine's calls (reset, torques, step, body) and its table
 *   harness_bullet_world.cpp        the multibody from m: links, rotors, limits; create, destroy
 *   harness_bullet_contact.cpp      the colliders and the contact model: shapes, filtering,
 *                                   friction, the floor's spring-damper
 *   harness_bullet_state.cpp        d's state into the multibody and back (the mirror), and the
 *                                   sensing's points read off Bullet's links
 *   harness_bullet_conventions.cpp  --conventions: Bullet against MuJoCo on the same model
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
#ifndef HARNESS_BULLET_H
#define HARNESS_BULLET_H

#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <cstdio>
#include <vector>

#include "harness_engine.h"
#include "harness_muscle_sim.h"

namespace hs_bullet {

const double kRotorGear = 30.0; /* N: rotor speed over hinge speed */

inline btQuaternion quat(const mjtNum* q) { return btQuaternion(q[1], q[2], q[3], q[0]); } /* MuJoCo w,x,y,z */
inline btVector3 vec(const mjtNum* v) { return btVector3(v[0], v[1], v[2]); }

/* collision filtering: MuJoCo's rules (not body and parent; contype & conaffinity);
 * harness_bullet_contact.cpp */
struct Filter : public btOverlapFilterCallback {
  const mjModel* m = nullptr;
  bool needBroadphaseCollision(btBroadphaseProxy* p0, btBroadphaseProxy* p1) const override;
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

/* harness_bullet_world.cpp: the world and the multibody from m, or NULL with a message; and its end */
void* bullet_create(const mjModel* m, char* error, int error_sz);
void destroy(Bullet* e);

/* harness_bullet_contact.cpp */
btScalar friction_max(const btCollisionObject* a, const btCollisionObject* b);
int add_colliders(Bullet* e, int b, int link, const Frame& f, char* error, int error_sz);
void add_placeholder_colliders(Bullet* e);
int add_world_geoms(Bullet* e, char* error, int error_sz);

/* harness_bullet_state.cpp */
void set_state(Bullet* e, const mjModel* m, const mjData* d);
void mirror(Bullet* e, const mjModel* m, mjData* d);
void link_state(Bullet* e);
void fill_body(Bullet* e, const ont_character* c, ctl_body* b);

/* harness_bullet.cpp: the engine's calls the conventions check drives too */
void bullet_reset(void* ev, const mjModel* m, mjData* d);
void bullet_apply_torques(void* ev, const mjModel* m, mjData* d, const double* tau);
void bullet_step(void* ev, const mjModel* m, mjData* d);

/* harness_bullet_conventions.cpp */
int bullet_conventions(const mjModel* m0, FILE* f);

}  // namespace hs_bullet

#endif /* HARNESS_BULLET_H */
