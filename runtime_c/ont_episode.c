#include "ont_episode.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static void set_goal(ont_objectives* o) { ont_reach_goal(o->state, o->rest_hand, o->task->reach_offset, o->goal); }

void ont_objectives_reset(ont_objectives* o, const ont_task* task, const double rest_hand[3]) {
  memset(o, 0, sizeof(*o));
  o->task = task;
  for (int k = 0; k < 3; k++) o->rest_hand[k] = rest_hand[k];
  set_goal(o);
  o->result.min_com_height = INFINITY;
}

void ont_objectives_toggle(ont_objectives* o) {
  o->state = !o->state;
  o->state_frames = 0;
  set_goal(o);
}

double ont_objectives_reach_input(const ont_objectives* o) { return o->state ? 1.0 : 0.0; }

/* Squared pose error over J on this frame; the right arm is left out while reaching. */
static double pose_error(const ont_objectives* o, const ont_frame* f, int* count) {
  const ont_task* t = o->task;
  double sum = 0.0;
  int n = 0;
  for (int j = 0; j < t->ndof; j++) {
    if (!t->pose_dof[j] || (t->reach && o->state && t->reach_dof[j])) continue;
    double e = f->theta[j] - t->rest[j];
    sum += e * e;
    n++;
  }
  *count = n;
  return sum;
}

int ont_objectives_frame(ont_objectives* o, const ont_frame* f) {
  const ont_task* t = o->task;
  ont_result* r = &o->result;
  int n;
  double pose = pose_error(o, f, &n);
  o->rest_sum += pose;
  if (n > 0) o->rest_norm_sum += pose / n / (t->scale[ONT_OBJ_REST] * t->scale[ONT_OBJ_REST]);
  o->reach_sum += ont_sense_dist3(f->hand, o->goal) / t->scale[ONT_OBJ_REACH];
  o->frames++;
  o->last = *f;
  if (f->com_height_error < r->min_com_height) r->min_com_height = f->com_height_error;
  for (int s = 0; s < 2; s++)
    if (f->foot_height[s] > r->max_foot_height) r->max_foot_height = f->foot_height[s];
  if (f->feet_apart > r->max_feet_apart) r->max_feet_apart = f->feet_apart;

  if (t->reach) { /* the state machine (ont_sense): toggle once a goal is held for long enough */
    int reached = ont_reach_frame(&o->state, &o->state_frames, o->goal, o->rest_hand, t->reach_offset,
                                  t->reach_tol, t->reach_hold_frames, f->hand);
    if (reached == 1) r->reaches++;
    else if (reached == 2 && r->reaches > 0) r->returns++;
  }

  if ((t->fail & ONT_FAIL_POSE) && o->rest_sum > t->pose_limit) return ONT_END_POSE;
  if ((t->fail & ONT_FAIL_COM_LOW) && f->com_height_error < -t->com_drop) return ONT_END_COM_LOW;
  if ((t->fail & ONT_FAIL_FOOT_HIGH) &&
      (f->foot_height[0] > t->foot_high || f->foot_height[1] > t->foot_high))
    return ONT_END_FOOT_HIGH;
  if ((t->fail & ONT_FAIL_FEET_APART) && f->feet_apart > t->feet_apart) return ONT_END_FEET_APART;
  if ((t->fail & ONT_FAIL_ARM) && f->arm_penetration > t->arm_penetration) return ONT_END_ARM;
  return 0;
}

void ont_objectives_torque(ont_objectives* o, const double* tau, int n) {
  for (int j = 0; j < n; j++) o->torque_sum += tau[j] * tau[j];
  o->torque_count += n;
}

const ont_result* ont_objectives_finish(ont_objectives* o, int reason) {
  const ont_task* t = o->task;
  ont_result* r = &o->result;
  int T = (t->nstep + t->control_every - 1) / t->control_every;
  r->frames_target = T;
  r->reason = reason;
  /* the failing frame does not count as survived */
  r->frames = reason == ONT_DONE ? o->frames : (o->frames > 0 ? o->frames - 1 : 0);
  double* x = r->error;
  const ont_frame* f = &o->last;
  x[ONT_OBJ_REST] = o->frames ? o->rest_norm_sum / o->frames : 0.0;
  int n;
  double pose_end = o->frames ? pose_error(o, f, &n) : 0.0;
  x[ONT_OBJ_REST_END] = o->frames && n ? pose_end / n / (t->scale[ONT_OBJ_REST_END] * t->scale[ONT_OBJ_REST_END]) : 0.0;
  double c2 = f->com_offset[0] * f->com_offset[0] + f->com_offset[1] * f->com_offset[1] +
              f->com_height_error * f->com_height_error;
  x[ONT_OBJ_COM] = c2 / (t->scale[ONT_OBJ_COM] * t->scale[ONT_OBJ_COM]);
  double y2 = f->foot_height[0] * f->foot_height[0] + f->foot_height[1] * f->foot_height[1];
  x[ONT_OBJ_FEET] = y2 / (t->scale[ONT_OBJ_FEET] * t->scale[ONT_OBJ_FEET]);
  x[ONT_OBJ_REACH] = o->frames ? o->reach_sum / o->frames : 0.0;
  x[ONT_OBJ_TORQUE] = o->torque_count ? o->torque_sum / (double)o->torque_count /
                                            (t->scale[ONT_OBJ_TORQUE] * t->scale[ONT_OBJ_TORQUE])
                                      : 0.0;
  r->hand_error = o->frames ? ont_sense_dist3(f->hand, o->goal) : 0.0;
  if (o->frames == 0) r->min_com_height = 0.0;

  double prod = 1.0, prod_max = 1.0;
  for (int k = 0; k < ONT_NOBJ; k++) {
    if (t->weight[k] <= 0.0) continue;
    prod *= 1.0 + t->weight[k] / (1.0 + x[k]);
    prod_max *= 1.0 + t->weight[k];
  }
  double bonus_max = t->reach ? t->bonus * (double)T / (double)t->reach_hold_frames : 0.0;
  r->fitness_max = 100.0 * prod_max + bonus_max;
  if (reason == ONT_END_DIVERGED || reason == ONT_END_BAD_NETWORK) {
    r->fitness = 0.0;
  } else {
    r->fitness = 100.0 * ((double)r->frames / (double)T) * prod + t->bonus * (r->reaches + r->returns);
  }
  return r;
}

static int fail_msg(char* error, int error_sz, const char* msg) {
  if (error) snprintf(error, (size_t)error_sz, "%s", msg);
  return -1;
}

int ont_task_check(const ont_task* t, const ont_character* c, char* error, int error_sz) {
  if (t->ndof != c->ndof) {
    if (error) snprintf(error, (size_t)error_sz, "task has %d DoF, the model %d", t->ndof, c->ndof);
    return -1;
  }
  if (t->nstep < 1) return fail_msg(error, error_sz, "nstep must be >= 1");
  if (t->control_every < 1) return fail_msg(error, error_sz, "control_every must be >= 1");
  if (!(t->tau_max > 0.0)) return fail_msg(error, error_sz, "tau_max must be > 0");
  for (int j = 0; j < t->ndof; j++)
    if (!isfinite(t->kp[j]) || !isfinite(t->kv[j]) || t->kp[j] < 0 || t->kv[j] < 0 || !isfinite(t->rest[j]))
      return fail_msg(error, error_sz, "kp, kv must be finite and >= 0, rest finite");
  for (int k = 0; k < ONT_NOBJ; k++)
    if (!(t->scale[k] > 0.0) || !isfinite(t->scale[k]) || !(t->weight[k] >= 0.0) || !isfinite(t->weight[k]))
      return fail_msg(error, error_sz, "every scale must be finite and > 0, every weight finite and >= 0");
  if (t->reach && t->reach_hold_frames < 1) return fail_msg(error, error_sz, "reach_hold_frames must be >= 1");
  return 0;
}

int ont_diverged(const mjModel* m, const mjData* d) {
  if (d->warning[mjWARN_BADQPOS].number || d->warning[mjWARN_BADQVEL].number ||
      d->warning[mjWARN_BADQACC].number)
    return 1;
  for (mjtSize i = 0; i < m->nq; i++)
    if (!isfinite(d->qpos[i])) return 1;
  for (mjtSize i = 0; i < m->nv; i++)
    if (!isfinite(d->qvel[i])) return 1;
  return 0;
}

void ont_perturb_none(ont_perturb* p) {
  memset(p, 0, sizeof(*p));
  p->mass_scale = p->friction_scale = 1.0;
}

int ont_perturb_changes_model(const ont_perturb* p) { return p->mass_scale != 1.0 || p->friction_scale != 1.0; }

int ont_perturb_check(const ont_perturb* p, const mjModel* m, char* error, int error_sz) {
  if (p->npush < 0 || p->npush > ONT_MAX_PUSH) return fail_msg(error, error_sz, "npush must be in 0..ONT_MAX_PUSH");
  for (int k = 0; k < p->npush; k++) {
    const ont_push* q = &p->push[k];
    if (q->body < 0 || q->body >= m->nbody) return fail_msg(error, error_sz, "a push names no body of the model");
    if (!isfinite(q->force[0]) || !isfinite(q->force[1]) || !isfinite(q->force[2]) || !isfinite(q->start) ||
        !isfinite(q->end))
      return fail_msg(error, error_sz, "push forces and times must be finite");
  }
  if (!(p->mass_scale > 0.0) || !isfinite(p->mass_scale) || !(p->friction_scale > 0.0) || !isfinite(p->friction_scale))
    return fail_msg(error, error_sz, "mass_scale and friction_scale must be finite and > 0");
  return 0;
}

void ont_perturb_model(const ont_perturb* p, const mjModel* base, mjModel* m, mjData* d) {
  for (mjtSize b = 0; b < m->nbody; b++) {
    m->body_mass[b] = base->body_mass[b] * p->mass_scale;
    for (int k = 0; k < 3; k++) m->body_inertia[3 * b + k] = base->body_inertia[3 * b + k] * p->mass_scale;
  }
  for (mjtSize g = 0; g < m->ngeom; g++) m->geom_friction[3 * g] = base->geom_friction[3 * g] * p->friction_scale;
  mj_setConst(m, d);
}

int ont_push_apply(const ont_push* push, int npush, double t, mjData* d) {
  int any = 0;
  for (int k = 0; k < npush; k++) /* clear, then add every active push */
    for (int i = 0; i < 6; i++) d->xfrc_applied[6 * push[k].body + i] = 0.0;
  for (int k = 0; k < npush; k++) {
    if (t < push[k].start || t >= push[k].end) continue;
    for (int i = 0; i < 3; i++) d->xfrc_applied[6 * push[k].body + i] += push[k].force[i];
    any = 1;
  }
  return any;
}

void ont_episode_run(const ont_character* c, const mjModel* m, mjData* d, const ont_net* net,
                     uint32_t mask, const ont_task* task, const ont_perturb* perturb, ont_result* out,
                     double* ctrl_log) {
  ont_objectives o;
  ont_objectives_reset(&o, task, c->rest_hand);
  if (ont_net_check(net, NULL) != ONT_NET_OK || net->ninput < ONT_NINPUT_THESIS || net->ninput > ONT_NINPUT ||
      net->noutput != c->ndof) {
    *out = *ont_objectives_finish(&o, ONT_END_BAD_NETWORK);
    return;
  }
  mj_resetDataKeyframe(m, d, c->rest_key);
  mj_markStack(d);
  mjtNum* value = mj_stackAllocNum(d, (size_t)net->nnode);
  double in[ONT_NINPUT], s[ONT_MAX_DOF], target[ONT_MAX_DOF], tau[ONT_MAX_DOF];
  ont_frame f;
  int reason = ONT_DONE;
  const int npush = perturb ? perturb->npush : 0;
  for (int step = 0; step < task->nstep; step++) {
    if (npush) ont_push_apply(perturb->push, npush, (double)step * m->opt.timestep, d);
    mj_step1(m, d);
    if (step % task->control_every == 0) {
      ont_character_measure(c, m, d, &f);
      if ((reason = ont_objectives_frame(&o, &f)) != 0) break;
      ont_character_inputs(c, m, d, ont_objectives_reach_input(&o), in);
      ont_net_eval(net, mask, in, value, s);
      for (int j = 0; j < c->ndof; j++) target[j] = ont_output_to_angle(s[j], c->lo[j], c->hi[j]);
    }
    for (int j = 0; j < c->ndof; j++) {
      tau[j] = ont_pd(task->kp[j], task->kv[j], target[j], d->qpos[c->qpos[j]], d->qvel[c->dof[j]], task->tau_max);
    }
    if (c->motor) ont_character_motor_ctrl(c, d, target, d->ctrl); /* the evolved layer: targets -> excitations */
    else ont_character_ctrl(c, m, d, tau, d->ctrl);
    if (ctrl_log)
      for (int j = 0; j < c->ndof; j++) ctrl_log[(long)step * c->ndof + j] = tau[j];
    ont_objectives_torque(&o, tau, c->ndof);
    mj_step2(m, d);
    if (ont_diverged(m, d)) {
      reason = ONT_END_DIVERGED;
      break;
    }
  }
  mj_freeStack(d);
  *out = *ont_objectives_finish(&o, reason);
}
