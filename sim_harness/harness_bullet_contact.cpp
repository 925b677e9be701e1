/* harness_bullet_contact.cpp: the Bullet backend's colliders and contact model: MuJoCo's geoms as
 * Bullet's shapes (a compound per body in its mass link's frame), contact filtering and friction
 * as MuJoCo's, the floor's spring-damper, and the placeholders the gears need on links without
 * geoms (harness_bullet.h: the mapping).
 */
#include <cstdio>

#include "harness_bullet.h"

namespace hs_bullet {

namespace {

/* the floor's contacts, N/m and N s/m: Bullet's contacts are hard; MuJoCo's soft ones (solref 0.02,
 * solimp 0.9-0.95) give a little under a sudden load. Calibrated on the shipped standing
 * controller's push limits (README "A second engine: Bullet"): hard, it survived 25 % more to the
 * left than in MuJoCo; at 1e5 and 2e3, 7-19 % less; at 3e5 and 3e3 within 9 % in the 4 directions
 * tried. Bullet makes them an ERP of dt kp / (dt kp + kd) = 0.17 and a CFM of 1 / (dt (dt kp + kd)). */
const double kFloorStiffness = 3e5;
const double kFloorDamping = 3e3;
const double kBoxMargin = 1e-3;      /* m, Bullet's collision margin on boxes (0.04 by default) */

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

}  // namespace

/* friction of a contact pair: the larger, as MuJoCo */
btScalar friction_max(const btCollisionObject* a, const btCollisionObject* b) {
  return a->getFriction() > b->getFriction() ? a->getFriction() : b->getFriction();
}

bool Filter::needBroadphaseCollision(btBroadphaseProxy* p0, btBroadphaseProxy* p1) const {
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

}  // namespace hs_bullet
