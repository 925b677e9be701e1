#include "ont_sim.h"

#include <stdio.h>
#include <stdlib.h>

#include <mujoco/mjbatch.h>

ont_sim* ont_sim_load(const char* xml, int passive_springs, char* error, int error_sz) {
  char mjerr[1000] = "";
  mjModel* m = mj_loadXML(xml, NULL, mjerr, sizeof(mjerr));
  if (!m) {
    if (error) snprintf(error, (size_t)error_sz, "%s: %s", xml, mjerr);
    return NULL;
  }
  if (passive_springs)
    for (mjtSize j = 0; j < m->njnt; j++)
      if (m->jnt_type[j] == mjJNT_HINGE) m->jnt_stiffness[j] = ONT_PASSIVE_SPRING;
  ont_sim* sim = (ont_sim*)calloc(1, sizeof(ont_sim));
  if (!sim) {
    mj_deleteModel(m);
    if (error) snprintf(error, (size_t)error_sz, "out of memory");
    return NULL;
  }
  sim->model = m;
  char cerr[500] = "";
  if (ont_character_init(&sim->character, m, cerr, sizeof(cerr)) != 0) {
    if (error) snprintf(error, (size_t)error_sz, "%s: %s", xml, cerr);
    ont_sim_free(sim);
    return NULL;
  }
  return sim;
}

void ont_sim_free(ont_sim* sim) {
  if (!sim) return;
  mj_deleteModel(sim->model);
  free(sim);
}

int ont_sim_set_motor(ont_sim* sim, const ont_motor* motor, char* error, int error_sz) {
  if (!motor) return ont_character_set_motor(&sim->character, NULL, error, error_sz);
  sim->motor = *motor;
  return ont_character_set_motor(&sim->character, &sim->motor, error, error_sz);
}

const ont_character* ont_sim_character(const ont_sim* sim) { return &sim->character; }
double ont_sim_timestep(const ont_sim* sim) { return sim->model->opt.timestep; }
int ont_sim_nq(const ont_sim* sim) { return (int)sim->model->nq; }
int ont_sim_nv(const ont_sim* sim) { return (int)sim->model->nv; }
int ont_sim_body_id(const ont_sim* sim, const char* name) { return mj_name2id(sim->model, mjOBJ_BODY, name); }

/* Run func once per simulation (0..nsim-1) on a fresh batch of nthread threads. */
static int apply_batch(const ont_sim* sim, int nsim, int nthread, mjfBatchFunc func, void* arg,
                       char* error, int error_sz) {
  mjBatchConfig config;
  mjb_defaultConfig(&config);
  config.nthread = nthread;
  config.persistent = 0; /* one mjData per thread: every episode resets its own */
  mjBatch* b = mjb_makeBatch(sim->model, nsim, &config, error, error_sz);
  if (!b) return -1;
  mjb_apply(b, NULL, nsim, func, arg, 0);
  mjb_deleteBatch(b);
  return 0;
}

typedef struct job_ {
  const ont_sim* sim;
  const ont_task* task;
  const ont_net* nets;
  const uint32_t* masks;
  const ont_perturb* perturbs;
  ont_result* out;
} job;

/* One episode; with model parameters of its own on a private copy of the model (the batch's
 * model is shared by every thread): a copy per episode costs one mj_copyModel and mj_setConst,
 * measured at well under 1 % of a 1 s episode (README), and needs no per-thread bookkeeping. */
static void run_one(const mjModel* m, mjData* d, int i, void* arg) {
  const job* j = (const job*)arg;
  const ont_perturb* p = j->perturbs ? &j->perturbs[i] : NULL;
  if (p && ont_perturb_changes_model(p)) {
    mjModel* own = mj_copyModel(NULL, m);
    if (!own) { /* no memory: the episode cannot run as asked; it counts as diverged */
      ont_objectives o;
      ont_objectives_reset(&o, j->task, j->sim->character.rest_hand);
      j->out[i] = *ont_objectives_finish(&o, ONT_END_DIVERGED);
      return;
    }
    ont_perturb_model(p, m, own, d);
    ont_episode_run(&j->sim->character, own, d, &j->nets[i], j->masks[i], j->task, p, &j->out[i], NULL);
    mj_deleteModel(own);
    return;
  }
  ont_episode_run(&j->sim->character, m, d, &j->nets[i], j->masks[i], j->task, p, &j->out[i], NULL);
}

int ont_sim_evaluate_perturbed(ont_sim* sim, const ont_task* task, int nnet, const ont_net* nets,
                               const uint32_t* masks, const ont_perturb* perturbs, int nthread,
                               ont_result* out, char* error, int error_sz) {
  if (ont_task_check(task, &sim->character, error, error_sz) != 0) return -1;
  if (perturbs)
    for (int i = 0; i < nnet; i++)
      if (ont_perturb_check(&perturbs[i], sim->model, error, error_sz) != 0) return -1;
  if (nnet <= 0) return 0;
  job j = {sim, task, nets, masks, perturbs, out};
  return apply_batch(sim, nnet, nthread, run_one, &j, error, error_sz);
}

int ont_sim_evaluate(ont_sim* sim, const ont_task* task, int nnet, const ont_net* nets,
                     const uint32_t* masks, int nthread, ont_result* out, char* error,
                     int error_sz) {
  return ont_sim_evaluate_perturbed(sim, task, nnet, nets, masks, NULL, nthread, out, error, error_sz);
}

int ont_sim_episode_state(ont_sim* sim, const ont_task* task, const ont_net* net, uint32_t mask,
                          const ont_perturb* perturb, ont_result* out, double* qpos, double* qvel,
                          char* error, int error_sz) {
  if (ont_task_check(task, &sim->character, error, error_sz) != 0) return -1;
  if (perturb && ont_perturb_check(perturb, sim->model, error, error_sz) != 0) return -1;
  mjData* d = mj_makeData(sim->model);
  mjModel* own = perturb && ont_perturb_changes_model(perturb) ? mj_copyModel(NULL, sim->model) : NULL;
  if (!d || (perturb && ont_perturb_changes_model(perturb) && !own)) {
    if (error) snprintf(error, (size_t)error_sz, "could not allocate mjData or the model's copy");
    mj_deleteData(d);
    mj_deleteModel(own);
    return -1;
  }
  if (own) ont_perturb_model(perturb, sim->model, own, d);
  ont_episode_run(&sim->character, own ? own : sim->model, d, net, mask, task, perturb, out, NULL);
  mj_deleteModel(own);
  for (mjtSize i = 0; i < sim->model->nq; i++) qpos[i] = d->qpos[i];
  for (mjtSize i = 0; i < sim->model->nv; i++) qvel[i] = d->qvel[i];
  mj_deleteData(d);
  return 0;
}

double ont_api_pd(double kp, double kv, double theta_d, double theta, double dtheta, double tau_max) {
  return ont_pd(kp, kv, theta_d, theta, dtheta, tau_max);
}
double ont_api_output_to_angle(double s, double lo, double hi) {
  return ont_output_to_angle(s, lo, hi);
}
const char* ont_api_input_name(int i) { return i >= 0 && i < ONT_NINPUT ? ont_input_names[i] : NULL; }
int ont_api_ninput(void) { return ONT_NINPUT; }

int ont_api_sizeof(int which) {
  switch (which) {
    case 0: return (int)sizeof(ont_net);
    case 1: return (int)sizeof(ont_task);
    case 2: return (int)sizeof(ont_result);
    case 3: return (int)sizeof(ont_frame);
    case 4: return (int)sizeof(ont_character);
    case 5: return (int)sizeof(ont_objectives);
    case 6: return (int)sizeof(ont_muscle);
    case 7: return (int)sizeof(ont_perturb);
    case 8: return (int)sizeof(ont_motor);
  }
  return -1;
}

/* --- benchmark: the same physics without the controller ------------------------------- */

typedef struct replay_ {
  const ont_sim* sim;
  const double* ctrl;
  int nstep;
} replay;

static void replay_one(const mjModel* m, mjData* d, int i, void* arg) {
  (void)i;
  const replay* r = (const replay*)arg;
  int nu = r->sim->character.ndof;
  mj_resetDataKeyframe(m, d, r->sim->character.rest_key);
  for (int step = 0; step < r->nstep; step++) {
    for (int j = 0; j < nu; j++) d->ctrl[j] = r->ctrl[(long)step * nu + j];
    mj_step(m, d);
  }
}

int ont_bench_record(ont_sim* sim, const ont_task* task, const ont_net* net, double* ctrl_log,
                     ont_result* out, char* error, int error_sz) {
  if (ont_task_check(task, &sim->character, error, error_sz) != 0) return -1;
  mjData* d = mj_makeData(sim->model);
  if (!d) return -1;
  ont_episode_run(&sim->character, sim->model, d, net, 0xFFFFFFFFu, task, NULL, out, ctrl_log);
  mj_deleteData(d);
  return 0;
}

int ont_bench_replay(ont_sim* sim, const double* ctrl_log, int nstep, int nsim, int nthread,
                     char* error, int error_sz) {
  replay r = {sim, ctrl_log, nstep};
  return apply_batch(sim, nsim, nthread, replay_one, &r, error, error_sz);
}
