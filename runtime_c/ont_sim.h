/* ont_sim: a loaded character and batched episode evaluation on MuJoCo's thread pool.
 *
 * ont_sim_evaluate runs one episode per network through mjb_apply (mjbatch.h): each
 * network's episode starts from mj_resetDataKeyframe and touches only its own result, so a
 * network's result is bit-identical whatever the thread count and the batch order.
 * This is the C API the Python binding (hierarchies/core/runtime.py) calls through ctypes.
 */
#ifndef ONT_SIM_H
#define ONT_SIM_H

#include <stdint.h>

#include "ont_episode.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ONT_PASSIVE_SPRING 30.0 /* Nm/rad, thesis section 5.2.1 */

typedef struct ont_sim_ {
  mjModel* model;
  ont_character character;
  ont_motor motor; /* the evolved lower motor layer's weights, when character.motor points here */
} ont_sim;

/* Load an MJCF file; NULL and a message on failure. */
ont_sim* ont_sim_load(const char* xml, int passive_springs, char* error, int error_sz);
void ont_sim_free(ont_sim* sim);
/* Drive the muscles through the evolved lower motor layer (a copy of motor), or NULL: through the
 * PD law and the hand-written layer again. 0, or -1 with a message. */
int ont_sim_set_motor(ont_sim* sim, const ont_motor* motor, char* error, int error_sz);
const ont_character* ont_sim_character(const ont_sim* sim);
double ont_sim_timestep(const ont_sim* sim);
int ont_sim_nq(const ont_sim* sim); /* sizes of qpos and qvel, for ont_sim_episode_state */
int ont_sim_nv(const ont_sim* sim);
int ont_sim_body_id(const ont_sim* sim, const char* name); /* -1: no such body */

/* Evaluate nnet networks (masks[i] for network i) on nthread threads (<= 0: one per CPU).
 * Returns 0, or -1 with a message when the task or the batch is unusable. A malformed
 * network is not an error: its result has reason ONT_END_BAD_NETWORK and fitness 0. */
int ont_sim_evaluate(ont_sim* sim, const ont_task* task, int nnet, const ont_net* nets,
                     const uint32_t* masks, int nthread, ont_result* out, char* error,
                     int error_sz);

/* The same with perturbations[i] for network i (NULL: none): pushes and model parameters per
 * episode (ont_perturb). Refuses a perturbation that ont_perturb_check refuses. */
int ont_sim_evaluate_perturbed(ont_sim* sim, const ont_task* task, int nnet, const ont_net* nets,
                               const uint32_t* masks, const ont_perturb* perturbs, int nthread,
                               ont_result* out, char* error, int error_sz);

/* Run one episode on the calling thread (perturb may be NULL) and copy the final qpos (nq) and
 * qvel (nv) out. */
int ont_sim_episode_state(ont_sim* sim, const ont_task* task, const ont_net* net, uint32_t mask,
                          const ont_perturb* perturb, ont_result* out, double* qpos, double* qvel,
                          char* error, int error_sz);

/* Benchmark helpers (torque models): record one episode's torques (task->nstep x ndof), then replay them
 * open loop with plain mj_step on nsim simulations: the same physics, no controller. */
int ont_bench_record(ont_sim* sim, const ont_task* task, const ont_net* net, double* ctrl_log,
                     ont_result* out, char* error, int error_sz);
int ont_bench_replay(ont_sim* sim, const double* ctrl_log, int nstep, int nsim, int nthread,
                     char* error, int error_sz);

/* Out-of-line copies of the inline contract functions, for bindings and tests. */
double ont_api_pd(double kp, double kv, double theta_d, double theta, double dtheta, double tau_max);
double ont_api_output_to_angle(double s, double lo, double hi);
const char* ont_api_input_name(int i);
int ont_api_ninput(void);
/* sizeof of the structs a binding mirrors: 0 ont_net, 1 ont_task, 2 ont_result, 3 ont_frame,
 * 4 ont_character, 5 ont_objectives, 6 ont_muscle, 7 ont_perturb; -1 for another index. */
int ont_api_sizeof(int which);

#ifdef __cplusplus
}
#endif
#endif /* ONT_SIM_H */
