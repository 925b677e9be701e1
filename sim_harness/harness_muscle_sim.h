/* harness_muscle_sim.h: muscles simulated from the generated controller's curves, for an engine
 * without MuJoCo's muscles (the Bullet backend).
 *
 * Issue 17's promise: the generated code carries MuJoCo's muscle curves (ctl_muscle_gain, _bias,
 * _dynamics: mju_muscleGain, mju_muscleBias, mju_muscleDynamics operation for operation) "so an
 * engine without MuJoCo's muscles can still drive it". This is that engine-side half, for
 * muscles on FIXED tendons: per physics step, at the engine's joint angles q and velocities q̇,
 *
 *   length_i   = gear_i * sum_k coef_ik q_k          (MuJoCo's ten_length times the gear)
 *   velocity_i = sum_k (gear_i coef_ik) q̇_k         (MuJoCo's actuator_velocity: moment · qvel)
 *   act_next_i = act_i + dt * ctl_muscle_dynamics(clamp(ctrl_i), act_i), clipped if actlimited
 *   force_i    = ctl_muscle_gain(length_i, velocity_i) * (actearly ? act_next_i : act_i)
 *                + ctl_muscle_bias(length_i), clipped if forcelimited
 *   torque_k  += gear_i coef_ik force_i              (MuJoCo's qfrc_actuator)
 *
 * and after the step act = act_next (MuJoCo's Euler update of act). The parameters (tendon
 * coefficients, gear, gainprm, biasprm, dynprm, lengthrange, acc0, the clamps) are read once from
 * the compiled mjModel; nothing of MuJoCo's runs per step, nothing is allocated. A spatial
 * tendon (a path whose moment arms change with the pose) is refused: its geometry is not done.
 * hs_muscle_sim_conventions checks it against MuJoCo's actuator_force, qfrc_actuator and act (harness
 * --conventions on a muscle model; tests/test_bullet.py).
 */
#ifndef HARNESS_MUSCLE_SIM_H
#define HARNESS_MUSCLE_SIM_H

#include <stdio.h>

#include <mujoco/mujoco.h>

#include "ctl.h"
#include "ont_muscle.h" /* ONT_MAX_MUSCLE */

#ifdef __cplusplus
extern "C" {
#endif

#define HS_MUSCLE_MAX_ENTRY 1024 /* (muscle, joint) pairs over all fixed tendons */

typedef struct hs_muscle_sim {
  int n;                                /* muscles; 0: the model has none (torque motors) */
  int actuator[ONT_MAX_MUSCLE];         /* muscle i is actuator actuator[i] */
  int act_adr[ONT_MAX_MUSCLE];          /* its activation in d->act */
  ctl_muscle gain[ONT_MAX_MUSCLE];      /* the curves' parameters: gainprm, and biasprm below */
  ctl_muscle bias[ONT_MAX_MUSCLE];
  int actearly[ONT_MAX_MUSCLE];
  int ctrllimited[ONT_MAX_MUSCLE], actlimited[ONT_MAX_MUSCLE], forcelimited[ONT_MAX_MUSCLE];
  double ctrlrange[2 * ONT_MAX_MUSCLE], actrange[2 * ONT_MAX_MUSCLE], forcerange[2 * ONT_MAX_MUSCLE];
  double gear[ONT_MAX_MUSCLE];
  int entry[ONT_MAX_MUSCLE + 1];        /* muscle i's tendon entries: entry[i] .. entry[i + 1] - 1 */
  int jnt[HS_MUSCLE_MAX_ENTRY];         /* the hinge of each entry */
  int qpos[HS_MUSCLE_MAX_ENTRY], dof[HS_MUSCLE_MAX_ENTRY];
  double coef[HS_MUSCLE_MAX_ENTRY];     /* the tendon's coefficient (m/rad) */
  /* the state and this step's results */
  double act[ONT_MAX_MUSCLE], act_next[ONT_MAX_MUSCLE];
  double length[ONT_MAX_MUSCLE], velocity[ONT_MAX_MUSCLE], force[ONT_MAX_MUSCLE];
} hs_muscle_sim;

/* The model's muscles (actuators with MuJoCo's muscle dynamics, gain and bias) into s. Returns 0
 * (s->n = 0 where there are none), or -1 with one line in error naming the actuator or tendon:
 * a muscle on anything but a fixed tendon of hinges, a tendon with limits, springs, damping,
 * friction, armature or force limits (not simulated), a partly-muscle actuator, too many. */
int hs_muscle_sim_init(hs_muscle_sim* s, const mjModel* m, char* error, int error_sz);

/* act = d->act (after mj_resetDataKeyframe) */
void hs_muscle_sim_reset(hs_muscle_sim* s, const mjModel* m, const mjData* d);

/* This step's forces from the angles qpos, velocities qvel (MuJoCo's layout) and the excitations
 * ctrl (actuator order), one step dt: length, velocity, act_next, force; the joint torques are
 * added into torque[] (indexed by joint id, njnt long). */
void hs_muscle_sim_forces(hs_muscle_sim* s, const double* qpos, const double* qvel, const double* ctrl, double dt,
                          double* torque);

/* After the step: act = act_next, into d->act too (what the muscle layer reads next step), and
 * d's actuator_length, _velocity, _force as MuJoCo would have them. */
void hs_muscle_sim_advance(hs_muscle_sim* s, const mjModel* m, mjData* d);

/* The check against MuJoCo's own muscles on 200 random states (MuJoCo's actuator_length,
 * _velocity, _force, qfrc_actuator after mj_forward and act after mj_step, against
 * hs_muscle_sim_forces on the same qpos, qvel, act, ctrl): one JSON member "muscles" into f.
 * Overwrites s's state. */
void hs_muscle_sim_conventions(hs_muscle_sim* s, const mjModel* m, FILE* f);

#ifdef __cplusplus
}
#endif

#endif /* HARNESS_MUSCLE_SIM_H */
