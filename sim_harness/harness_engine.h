/* harness_engine.h: the physics backend behind the harness, one small interface.
 *
 * hs_step (harness_sim.c) drives the character through these four calls and nothing else, so a
 * second engine plugs in beside MuJoCo's without touching the loop, the sensing or the report:
 *
 *   sense          the state of this step is in d: positions, COM and velocities derived
 *                  (what ont_character_measure / ont_character_inputs read)
 *   apply_torques  the actuators' controls (d->ctrl): the joint torques, actuator order, or for a
 *                  muscle model the muscle layer's excitations (the actuators' gear and ranges
 *                  apply; an engine without MuJoCo's muscles simulates them from the generated
 *                  curves, harness_muscle_sim.h, and keeps d->act current), with d->xfrc_applied
 *                  the pushes of this step
 *   step           advance one physics step (m->opt.timestep) under those torques and pushes
 *   state_for_render  d holds what mjv_updateScene draws
 *   body           (NULL for MuJoCo) the world-frame points the sensing reads, from the engine's
 *                  own state: the generated contract's ctl_body (ctl_body_set_com,
 *                  ctl_body_set_pelvis_quat), which the harness feeds to the generated ctl_sense
 *
 * MuJoCo's mjModel is the one model (read once through MuJoCo's compiler) and mjData the one
 * state the rest of the harness reads: an engine other than MuJoCo builds its own bodies from m
 * and mirrors its state into d after every step (qpos, qvel, then mj_kinematics, mj_comPos,
 * mj_comVel), so the PD's joint angles, the arm-in-thorax measure, the report and the viewer are
 * the same code for every engine. The sensing (the controller's inputs, the objectives' and the
 * fall rules' points) comes from the engine's own kinematics through body where it has one.
 *
 *   harness_mujoco.c    hs_engine_mujoco: mj_step1 / mj_step2, the harness as it always was
 *   harness_bullet.cpp  hs_engine_bullet: Bullet's Featherstone btMultiBody (the harness-bullet
 *                       build only; a weak symbol, NULL in the others), with harness_bullet_*.cpp
 *                       (harness_bullet.h lists them)
 */
#ifndef HARNESS_ENGINE_H
#define HARNESS_ENGINE_H

#include <stdio.h>

#include <mujoco/mujoco.h>

#include "ctl.h"
#include "ont_character.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct hs_engine {
  const char* name;                                          /* "mujoco", "bullet" */
  /* Build the engine's world from m; its state, or NULL with a message in error. */
  void* (*create)(const mjModel* m, char* error, int error_sz);
  /* Take d's qpos and qvel as the engine's state (after mj_resetDataKeyframe). */
  void (*reset)(void* e, const mjModel* m, mjData* d);
  void (*sense)(void* e, const mjModel* m, mjData* d);
  void (*apply_torques)(void* e, const mjModel* m, mjData* d, const double* tau);
  void (*step)(void* e, const mjModel* m, mjData* d);
  void (*state_for_render)(void* e, const mjModel* m, mjData* d);
  /* The sensing's world-frame points from the engine's own state (after step), or NULL: from d. */
  void (*body)(void* e, const mjModel* m, const ont_character* c, ctl_body* b);
  /* The engine's own checks against MuJoCo (harness --conventions FILE): JSON into f, or NULL. */
  int (*conventions)(const mjModel* m, FILE* f);
} hs_engine;

extern const hs_engine hs_engine_mujoco;
extern const hs_engine hs_engine_bullet __attribute__((weak));

#ifdef __cplusplus
}
#endif

#endif /* HARNESS_ENGINE_H */
