/* ont_offset: see ont_offset.h. */
#include "ont_offset.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Everything an episode carries from one physics step to the next. */
typedef struct offset_state_ {
  mjData* d;
  ont_objectives o, fo;               /* the controller's task, the fall task */
  double target[ONT_MAX_DOF];         /* the targets of the last control frame */
  int step;                           /* the next physics step */
  int fall, fall_step;                /* the first fall rule that fired, and when */
  double work;                        /* J: sum of |torque x joint speed| x timestep so far */
  ont_step_state stepper;             /* the stepper's state (ont_offset_episode_step) */
} offset_state;

struct ont_offset_snapshot_ {
  offset_state state;
  double time; /* s: no push may start before this */
};

/* 0, or the ont_offset_episode refusal for this net and perturbation. */
static int offset_check(const ont_sim* sim, const ont_net* net, const ont_perturb* perturb) {
  if (ont_perturb_changes_model(perturb)) return -2;
  if (net->noutput != sim->character.ndof || ont_net_check(net, NULL) != ONT_NET_OK) return -4;
  return 0;
}

static void offset_reset(ont_sim* sim, const ont_task* task, const ont_task* fall_task, offset_state* s) {
  const ont_character* c = &sim->character;
  ont_objectives_reset(&s->o, task, c->rest_hand);
  ont_objectives_reset(&s->fo, fall_task, c->rest_hand);
  mj_resetDataKeyframe(sim->model, s->d, c->rest_key);
  memset(s->target, 0, sizeof s->target);
  s->step = 0, s->fall = 0, s->fall_step = -1;
  s->work = 0.0;
  ont_step_reset(&s->stepper);
}

/* Physics steps from s->step up to (not including) end, or to the fall (stop_on_fall) or a
 * divergence; the offset applies to control frames below offset_frames. value: nnode scratch. */
static void offset_run(ont_sim* sim, const ont_task* task, const ont_net* net, const ont_perturb* perturb,
                       offset_state* s, int end, const double* offset, int offset_frames,
                       const ont_step_config* stepper, int stop_on_fall, double* value, double* trace,
                       double* step_trace) {
  const ont_character* c = &sim->character;
  const mjModel* m = sim->model;
  mjData* d = s->d;
  double in[ONT_NINPUT], out[ONT_MAX_DOF], tau[ONT_MAX_DOF];
  ont_frame f;
  for (; s->step < end; s->step++) {
    const int step = s->step;
    ont_push_apply(perturb->push, perturb->npush, (double)step * m->opt.timestep, d);
    mj_step1(m, d);
    if (step % task->control_every == 0) {
      const int k = step / task->control_every;
      ont_character_measure(c, m, d, &f);
      (void)ont_objectives_frame(&s->o, &f);
      const int r = ont_objectives_frame(&s->fo, &f);
      double* t = trace ? trace + (long)k * ONT_OFFSET_TRACE : NULL;
      if (t) {
        const double* sr = d->site_xpos + 3 * c->foot_site[0];
        const double* sl = d->site_xpos + 3 * c->foot_site[1];
        t[0] = step * m->opt.timestep, t[1] = f.com_offset[0], t[2] = f.com_offset[1];
        t[3] = f.com_height_error, t[4] = f.foot_height[0], t[5] = f.foot_height[1], t[6] = f.feet_apart;
        t[7] = sr[0], t[8] = sr[1], t[9] = sl[0], t[10] = sl[1];
        t[11] = d->subtree_com[3 * c->root_body], t[12] = d->subtree_com[3 * c->root_body + 1];
        t[13] = r;
        t[16] = atan2(d->xmat[9 * c->root_body + 3], d->xmat[9 * c->root_body]); /* the pelvis x axis's yaw */
        t[17] = s->work;
      }
      if (r && !s->fall) {
        s->fall = r, s->fall_step = step;
        if (stop_on_fall) return;
      }
      ont_character_inputs(c, m, d, ont_objectives_reach_input(&s->o), in);
      if (t) t[14] = in[ONT_IN_VEL_FORWARD] * ONT_SCALE_VEL, t[15] = in[ONT_IN_VEL_LEFT] * ONT_SCALE_VEL;
      ont_net_eval(net, 0xFFFFFFFFu, in, value, out);
      for (int j = 0; j < c->ndof; j++) {
        double a = ont_output_to_angle(out[j], c->lo[j], c->hi[j]);
        const double add = k < offset_frames ? offset[(long)k * c->ndof + j] : NAN;
        if (!isnan(add)) { /* NaN: no offset here, and the network's target is left unclamped */
          a += add;
          a = a < c->lo[j] ? c->lo[j] : (a > c->hi[j] ? c->hi[j] : a);
        }
        s->target[j] = a;
      }
      if (stepper) { /* the stepper, after the network: <prefix>_step_control's operations */
        double x[ONT_NSTEP_READ], net[ONT_NSTEP_OFF], off[ONT_NSTEP_OFF];
        x[0] = in[ONT_IN_COM_FORWARD] * ONT_SCALE_COM, x[1] = in[ONT_IN_COM_LEFT] * ONT_SCALE_COM;
        x[2] = in[ONT_IN_VEL_FORWARD] * ONT_SCALE_VEL, x[3] = in[ONT_IN_VEL_LEFT] * ONT_SCALE_VEL;
        x[4] = in[ONT_IN_FEET_FORWARD] * ONT_SCALE_FEET, x[5] = in[ONT_IN_FEET_LEFT] * ONT_SCALE_FEET;
        x[6] = in[ONT_IN_SOLE_R_HEIGHT] * ONT_SCALE_SOLE, x[7] = in[ONT_IN_SOLE_L_HEIGHT] * ONT_SCALE_SOLE;
        x[8] = in[ONT_IN_TILT_FORWARD] * ONT_SCALE_TILT, x[9] = in[ONT_IN_TILT_LEFT] * ONT_SCALE_TILT;
        x[10] = in[ONT_IN_SPIN_FORWARD] * ONT_SCALE_SPIN, x[11] = in[ONT_IN_SPIN_LEFT] * ONT_SCALE_SPIN;
        double cmd[3] = {0.0, 0.0, 0.0}; /* the schedule's command of now */
        for (int i = 0; i < stepper->ncommand && i < ONT_NCOMMAND; i++)
          if (stepper->command[i][0] <= (double)step * m->opt.timestep)
            cmd[0] = stepper->command[i][1], cmd[1] = stepper->command[i][2], cmd[2] = stepper->command[i][3];
        for (int i = 0; i < ONT_NSTEP_OFF; i++) net[i] = stepper->joint[i] >= 0 ? s->target[stepper->joint[i]] : 0.0;
        ont_step_frame(&s->stepper, stepper->param, stepper->hz, x, cmd, net, off);
        ont_step_add(off, stepper->joint, c->lo, c->hi, s->target);
        if (step_trace) {
          double* u = step_trace + (long)k * ONT_STEP_TRACE;
          for (int i = 0; i < ONT_NINPUT; i++) u[i] = in[i];
          for (int i = 0; i < ONT_NSTEP_OFF; i++) u[ONT_NINPUT + i] = off[i];
          u[ONT_NINPUT + ONT_NSTEP_OFF] = s->stepper.phase, u[ONT_NINPUT + ONT_NSTEP_OFF + 1] = s->stepper.swing;
          u[ONT_NINPUT + ONT_NSTEP_OFF + 2] = s->stepper.steps, u[ONT_NINPUT + ONT_NSTEP_OFF + 3] = s->stepper.taken;
          for (int i = 0; i < ONT_NSTEP_OFF; i++) u[ONT_NINPUT + ONT_NSTEP_OFF + 4 + i] = net[i];
          u[ONT_NINPUT + 2 * ONT_NSTEP_OFF + 4] = cmd[0], u[ONT_NINPUT + 2 * ONT_NSTEP_OFF + 5] = cmd[1];
          u[ONT_NINPUT + 2 * ONT_NSTEP_OFF + 6] = cmd[2];
        }
      }
    }
    for (int j = 0; j < c->ndof; j++)
      tau[j] = ont_pd(task->kp[j], task->kv[j], s->target[j], d->qpos[c->qpos[j]], d->qvel[c->dof[j]], task->tau_max);
    if (c->motor) ont_character_motor_ctrl(c, d, s->target, d->ctrl); /* the evolved layer, as ont_episode_run */
    else ont_character_ctrl(c, m, d, tau, d->ctrl);
    ont_objectives_torque(&s->o, tau, c->ndof);
    for (int j = 0; j < c->ndof; j++) s->work += fabs(tau[j] * d->qvel[c->dof[j]]) * m->opt.timestep;
    mj_step2(m, d);
    if (ont_diverged(m, d)) {
      if (!s->fall) s->fall = ONT_END_DIVERGED, s->fall_step = step;
      s->step = end; /* nothing after a divergence */
      return;
    }
  }
}

ont_offset_snapshot* ont_offset_snapshot_make(ont_sim* sim, const ont_task* task, const ont_task* fall_task,
                                              const ont_net* net, const ont_perturb* perturb, int frame) {
  const int frames = (task->nstep + task->control_every - 1) / task->control_every;
  if (offset_check(sim, net, perturb) || frame < 0 || frame > frames) return NULL;
  ont_offset_snapshot* snap = calloc(1, sizeof *snap);
  double* value = malloc(sizeof(double) * (size_t)(net->nnode > 0 ? net->nnode : 1));
  if (snap) snap->state.d = mj_makeData(sim->model);
  if (!snap || !value || !snap->state.d) {
    free(value);
    ont_offset_snapshot_free(snap);
    return NULL;
  }
  offset_reset(sim, task, fall_task, &snap->state);
  /* no offset before the snapshot, and the run goes on past a fall (the episode decides) */
  offset_run(sim, task, net, perturb, &snap->state, frame * task->control_every, NULL, 0, NULL, 0, value, NULL, NULL);
  snap->time = (double)(frame * task->control_every) * sim->model->opt.timestep;
  free(value);
  return snap;
}

void ont_offset_snapshot_free(ont_offset_snapshot* s) {
  if (!s) return;
  if (s->state.d) mj_deleteData(s->state.d);
  free(s);
}

static int offset_episode(ont_sim* sim, const ont_task* task, const ont_task* fall_task, const ont_net* net,
                          const ont_perturb* perturb, const ont_offset_snapshot* from, const double* offset,
                          int offset_frames, const ont_step_config* step, int stop_on_fall, int* fall_step,
                          double* stance, double* trace, double* step_trace, int* taken) {
  *fall_step = -1;
  const int bad = offset_check(sim, net, perturb);
  if (bad) return bad;
  if (from)
    for (int i = 0; i < perturb->npush; i++)
      if (perturb->push[i].start < from->time) return -3;
  offset_state s;
  double* value = malloc(sizeof(double) * (size_t)(net->nnode > 0 ? net->nnode : 1));
  s.d = mj_makeData(sim->model);
  if (!value || !s.d) {
    free(value);
    if (s.d) mj_deleteData(s.d);
    return -1;
  }
  if (from) {
    mjData* d = s.d;
    s = from->state;
    s.d = d;
    mj_copyData(s.d, sim->model, from->state.d);
    s.o.task = task, s.fo.task = fall_task;
  } else {
    offset_reset(sim, task, fall_task, &s);
  }
  if (!(s.fall && stop_on_fall))
    offset_run(sim, task, net, perturb, &s, task->nstep, offset, offset_frames, step, stop_on_fall, value, trace,
               step_trace);
  if (stance) {
    stance[0] = s.fo.last.com_offset[0], stance[1] = s.fo.last.com_offset[1];
    stance[2] = s.fo.last.feet_apart;
  }
  *fall_step = s.fall_step;
  if (taken) *taken = s.stepper.taken;
  free(value);
  mj_deleteData(s.d);
  return s.fall;
}

int ont_offset_episode(ont_sim* sim, const ont_task* task, const ont_task* fall_task, const ont_net* net,
                       const ont_perturb* perturb, const ont_offset_snapshot* from, const double* offset,
                       int offset_frames, int stop_on_fall, int* fall_step, double* stance, double* trace) {
  return offset_episode(sim, task, fall_task, net, perturb, from, offset, offset_frames, NULL, stop_on_fall,
                        fall_step, stance, trace, NULL, NULL);
}

int ont_offset_episode_step(ont_sim* sim, const ont_task* task, const ont_task* fall_task, const ont_net* net,
                            const ont_perturb* perturb, const double* offset, int offset_frames,
                            const ont_step_config* step, int stop_on_fall, int* fall_step, double* stance,
                            double* trace, double* step_trace, int* taken) {
  return offset_episode(sim, task, fall_task, net, perturb, NULL, offset, offset_frames, step, stop_on_fall,
                        fall_step, stance, trace, step_trace, taken);
}
