/* harness_mujoco.c: the MuJoCo backend (harness_engine.h): mj_step1 before the controller,
 * mj_step2 after it, exactly the trainer's ont_episode_run, so a run reproduces training to the
 * last bit. The state is d itself. */
#include <stdio.h>

#include "harness_engine.h"

/* no state beyond m and d */
static void* mujoco_create(const mjModel* m, char* error, int error_sz) {
  (void)m, (void)error, (void)error_sz;
  static int none;
  return &none;
}

static void mujoco_reset(void* e, const mjModel* m, mjData* d) { (void)e, (void)m, (void)d; }

/* positions and velocities of d's state derived: mj_step1 */
static void mujoco_sense(void* e, const mjModel* m, mjData* d) {
  (void)e;
  mj_step1(m, d);
}

/* ctrl = tau: the actuators (gear, ranges) act in mj_step2 */
static void mujoco_apply_torques(void* e, const mjModel* m, mjData* d, const double* tau) {
  (void)e;
  for (mjtSize j = 0; j < m->nu; j++) d->ctrl[j] = tau[j];
}

/* the rest of the step: mj_step2 */
static void mujoco_step(void* e, const mjModel* m, mjData* d) {
  (void)e;
  mj_step2(m, d);
}

static void mujoco_state_for_render(void* e, const mjModel* m, mjData* d) { (void)e, (void)m, (void)d; }

const hs_engine hs_engine_mujoco = {"mujoco",     mujoco_create, mujoco_reset, mujoco_sense, mujoco_apply_torques,
                                    mujoco_step, mujoco_state_for_render, NULL, NULL};
