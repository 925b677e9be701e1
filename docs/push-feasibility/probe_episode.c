/* probe_episode.c: the harness's episode loop (sim_harness/harness_sim.c's hs_step, which is
 * runtime_c's ont_episode_run operation for operation) with one addition: an open-loop offset,
 * per control frame and DoF, added to the network's target angles (then clamped to the joint
 * range, the targets the network could itself output). Two objective accumulators, as the
 * harness: the controller's training task (its reach state machine drives the `reach` input,
 * the run goes on after its failure rules fire, as the harness without --stop-on-failure) and
 * the fall task (the standing module's com_low / foot_high / feet_apart), whose first firing is
 * the verdict. Built and loaded by probe.py against hierarchies/libontogeny.so. */
#include <math.h>

#include "ont_sim.h"

/* per control frame: t, COM offset (2), COM height error, sole heights (2), feet apart,
 * right sole xy, left sole xy, COM xy (world), fall rule, then the sensed COM velocity along
 * the heading (forward, left; m/s: the network's vel_forward and vel_left inputs times their scale) */
#define PROBE_TRACE 16

int probe_episode(ont_sim* sim, const ont_task* task, const ont_task* fall_task, const ont_net* net,
                  const ont_perturb* perturb, const double* offset, int offset_frames, int stop_on_fall,
                  int* fall_step, double* trace) {
  const ont_character* c = &sim->character;
  const mjModel* m = sim->model;
  mjData* d = mj_makeData(m);
  if (!d) return -1;
  ont_objectives o, fo;
  ont_objectives_reset(&o, task, c->rest_hand);
  ont_objectives_reset(&fo, fall_task, c->rest_hand);
  mj_resetDataKeyframe(m, d, c->rest_key);
  mj_markStack(d);
  mjtNum* value = mj_stackAllocNum(d, (size_t)net->nnode);
  double in[ONT_NINPUT], s[ONT_MAX_DOF], target[ONT_MAX_DOF], tau[ONT_MAX_DOF];
  ont_frame f;
  int fall = 0;
  *fall_step = -1;
  for (int step = 0; step < task->nstep; step++) {
    ont_push_apply(perturb->push, perturb->npush, (double)step * m->opt.timestep, d);
    mj_step1(m, d);
    if (step % task->control_every == 0) {
      const int k = step / task->control_every;
      ont_character_measure(c, m, d, &f);
      (void)ont_objectives_frame(&o, &f);
      int r = ont_objectives_frame(&fo, &f);
      if (trace) {
        double* t = trace + (long)k * PROBE_TRACE;
        const double* sr = d->site_xpos + 3 * c->foot_site[0];
        const double* sl = d->site_xpos + 3 * c->foot_site[1];
        t[0] = step * m->opt.timestep, t[1] = f.com_offset[0], t[2] = f.com_offset[1];
        t[3] = f.com_height_error, t[4] = f.foot_height[0], t[5] = f.foot_height[1], t[6] = f.feet_apart;
        t[7] = sr[0], t[8] = sr[1], t[9] = sl[0], t[10] = sl[1];
        t[11] = d->subtree_com[3 * c->root_body], t[12] = d->subtree_com[3 * c->root_body + 1];
        t[13] = r;
      }
      if (r && !fall) {
        fall = r, *fall_step = step;
        if (stop_on_fall) break;
      }
      ont_character_inputs(c, m, d, ont_objectives_reach_input(&o), in);
      if (trace) {
        double* t = trace + (long)k * PROBE_TRACE;
        t[14] = in[ONT_IN_VEL_FORWARD] * ONT_SCALE_VEL, t[15] = in[ONT_IN_VEL_LEFT] * ONT_SCALE_VEL;
      }
      ont_net_eval(net, 0xFFFFFFFFu, in, value, s);
      for (int j = 0; j < c->ndof; j++) {
        target[j] = ont_output_to_angle(s[j], c->lo[j], c->hi[j]);
        if (k < offset_frames) {
          target[j] += offset[(long)k * c->ndof + j];
          target[j] = target[j] < c->lo[j] ? c->lo[j] : (target[j] > c->hi[j] ? c->hi[j] : target[j]);
        }
      }
    }
    for (int j = 0; j < c->ndof; j++)
      tau[j] = ont_pd(task->kp[j], task->kv[j], target[j], d->qpos[c->qpos[j]], d->qvel[c->dof[j]], task->tau_max);
    ont_character_ctrl(c, m, d, tau, d->ctrl);
    ont_objectives_torque(&o, tau, c->ndof);
    mj_step2(m, d);
    if (ont_diverged(m, d)) {
      if (!fall) fall = ONT_END_DIVERGED, *fall_step = step;
      break;
    }
  }
  mj_freeStack(d);
  mj_deleteData(d);
  return fall;
}
