/* harness_sim.c: the simulation, one physics step at a time (harness_sim.h: hs_sim, hs_step).
 *
 * hs_step is ont_episode_run's loop body, operation for operation, with the generated
 * ctl_control_step / ctl_physics_step in place of the interpreter and the physics behind
 * harness_engine.h, so a run in double reproduces the training rollout to the last bit. It
 * times each part of the tick and allocates nothing.
 */
#define _GNU_SOURCE /* clock_gettime */

#include "harness_sim.h"

#include <math.h>
#include <string.h>
#include <time.h>

/* ns since an arbitrary start, CLOCK_MONOTONIC */
int64_t hs_now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

/* the rest keyframe, the controller and the objectives as at t = 0 */
void hs_reset(hs_sim* s) {
  mj_resetDataKeyframe(s->m, s->d, s->c.rest_key);
  s->engine->reset(s->eng, s->m, s->d);
  ctl_init(&s->ctl);
  s->ctl.mask = s->mask;
#ifdef CTL_NSTEP_OFF
  if (s->stepper_off) s->ctl.step_on = 0; /* --stepper-off: the network alone */
#endif
  ont_objectives_reset(&s->obj, &s->task, s->c.rest_hand);
  ont_objectives_reset(&s->fall_obj, &s->fall_task, s->c.rest_hand);
  s->step = 0;
  s->failure = s->fall = s->diverged = 0;
  s->failure_step = s->fall_step = -1;
  s->status = CTL_OK;
  s->bad_status = 0;
  s->reflex_fired = 0;
  s->steps_taken = 0, s->step_taken_last = 0;
  s->hand_travel = 0.0;
  s->pushing = 0;
  for (int k = 0; k < HS_MAX_COMMAND; k++) s->command_seen[k] = 0;
  s->heading_raw = atan2(s->d->xmat[9 * s->c.root_body + 3], s->d->xmat[9 * s->c.root_body]);
  s->heading = s->heading_raw;
  s->heading_want = s->heading;
  s->goal_arrived_t = -1.0, s->goal_hand_min = NAN, s->goal_hand_last = NAN;
}

/* xfrc_applied = the pushes acting at this step's time */
static void apply_pushes(hs_sim* s) {
  s->pushing = ont_push_apply(s->push, s->npush, (double)s->step * s->dt, s->d);
}

/* the generated contract's body as runtime_c's (the same fields: both sense with templates_sensing's CORE) */
static void body_points(const ctl_body* c, ont_body* b) {
  for (int k = 0; k < 3; k++) {
    b->com[k] = c->com[k], b->com_vel[k] = c->com_vel[k], b->pelvis_pos[k] = c->pelvis_pos[k];
    b->pelvis_x[k] = c->pelvis_x[k], b->sole_r[k] = c->sole_r[k], b->sole_l[k] = c->sole_l[k];
    b->hand_r[k] = c->hand_r[k];
    b->pelvis_z[k] = c->pelvis_z[k], b->pelvis_angvel[k] = c->pelvis_angvel[k];
  }
}

/* one physics step, a control tick every s->every: ont_episode_run's loop body */
int hs_step(hs_sim* s, int stop_on_failure) {
  const mjModel* m = s->m;
  mjData* d = s->d;
  const int n = s->c.ndof;
  if (s->npush) apply_pushes(s);
  int64_t t0 = hs_now();
  s->engine->sense(s->eng, m, d);
  int64_t t1 = hs_now(), t2 = t1;
  s->control_tick = 0;
  s->t_sensors = s->t_network = 0;
  if (s->step % s->every == 0) { /* a control tick: ont_episode_run's order */
    s->control_tick = 1;
    ctl_body body; /* an engine with its own kinematics: its points, through the generated sensing */
    if (s->engine->body) {
      s->engine->body(s->eng, m, &s->c, &body);
      ont_body b;
      body_points(&body, &b);
      ont_character_measure_body(&s->c, m, d, &b, &s->frame);
    } else {
      ont_character_measure(&s->c, m, d, &s->frame);
    }
    int reason = ont_objectives_frame(&s->obj, &s->frame);
    int fall = ont_objectives_frame(&s->fall_obj, &s->frame);
    double hx = s->frame.hand[0] - s->c.rest_hand[0], hy = s->frame.hand[1] - s->c.rest_hand[1],
           hz = s->frame.hand[2] - s->c.rest_hand[2], travel = sqrt(hx * hx + hy * hy + hz * hz);
    if (travel > s->hand_travel) s->hand_travel = travel;
    if (fall && !s->fall) s->fall = fall, s->fall_step = s->step;
    if (reason && !s->failure) s->failure = reason, s->failure_step = s->step;
    if (reason && stop_on_failure) {
      s->t_end = hs_now();
      s->t_sensors = hs_clamp_ns(s->t_end - t1);
      s->t_physics = hs_clamp_ns(t1 - t0);
      s->t_tick = hs_clamp_ns(s->t_end - t0);
      s->t_pd = s->t_controller = 0;
      return reason;
    }
    double reach = ont_objectives_reach_input(&s->obj);
#ifdef CTL_NSTEP_OFF
    ctl_body g; /* the body the steering laws read (ctl_goal_command, ctl_heading_command) */
    memset(&g, 0, sizeof(g));
    if (s->engine->body) {
      g = body;
    } else if (s->goal_set || s->hold_heading) { /* MuJoCo's own points: the pelvis is all the laws read */
      ont_body ob;
      ont_character_body(&s->c, d, &ob);
      for (int k = 0; k < 3; k++) g.pelvis_pos[k] = ob.pelvis_pos[k], g.pelvis_x[k] = ob.pelvis_x[k];
    }
    if (s->goal_set) { /* walk to the goal, then reach: the generated law on the body of now */
      double cmd[3];
      const double t = (double)s->step * s->dt;
      if (s->goal_arrived_t < 0 && ctl_goal_command(&g, s->goal, cmd) == 1) s->goal_arrived_t = t;
      if (s->goal_arrived_t >= 0) cmd[0] = cmd[1] = cmd[2] = 0.0; /* arrived: stand and reach */
      (void)ctl_set_command(&s->ctl, cmd[0], cmd[1], cmd[2]);
#ifdef CTL_MODULE_REACHING /* reaching was not trained to walk: masked off on the way, on from arrival */
      s->ctl.mask = s->goal_arrived_t >= 0 ? s->mask : s->mask & ~CTL_MODULE_REACHING;
#endif
      reach = s->goal_arrived_t >= 0 ? 1.0 : 0.0;
      if (s->goal_arrived_t >= 0) {
        const double* h = s->engine->body ? body.hand_r : d->site_xpos + 3 * s->c.hand_site;
        const double dx = h[0] - s->goal[0], dy = h[1] - s->goal[1], dz = h[2] - s->goal[2];
        s->goal_hand_last = sqrt(dx * dx + dy * dy + dz * dz);
        if (!(s->goal_hand_min <= s->goal_hand_last)) s->goal_hand_min = s->goal_hand_last;
      }
    }
#endif
    if (s->engine->body) ctl_sense(&body, reach, s->in);
    else ont_character_inputs(&s->c, m, d, reach, s->in);
    if (s->ncommand) { /* the schedule's command of now (as runtime_c's step episode), and its measure */
      const double t = (double)s->step * s->dt, *com = d->subtree_com + 3 * s->c.root_body;
      const double raw = atan2(d->xmat[9 * s->c.root_body + 3], d->xmat[9 * s->c.root_body]);
      double turned = raw - s->heading_raw; /* the yaw since the last tick, into (-pi, pi]: unwrapped */
      int now = -1;
      turned = turned > M_PI ? turned - 2.0 * M_PI : (turned <= -M_PI ? turned + 2.0 * M_PI : turned);
      s->heading += turned, s->heading_raw = raw;
      for (int k = 0; k < s->ncommand; k++)
        if (s->command[k][0] <= t) now = k;
#ifdef CTL_NSTEP_OFF
      double want[3] = {now < 0 ? 0.0 : s->command[now][1], now < 0 ? 0.0 : s->command[now][2],
                        now < 0 ? 0.0 : s->command[now][3]};
      if (s->hold_heading) { /* the turn rate as a heading held: the generated law closes the loop */
        double cmd[3];
        s->heading_want = want[0] == 0.0 && want[1] == 0.0 && want[2] == 0.0 ? s->heading /* a stand: from here */
                                                                               : s->heading_want + want[2] * s->dt * (double)s->every;
        /* no wind-up: the heading wanted leads the body's by at most CTL_HEADING_LEAD_RAD */
        if (s->heading_want > s->heading + CTL_HEADING_LEAD_RAD) s->heading_want = s->heading + CTL_HEADING_LEAD_RAD;
        if (s->heading_want < s->heading - CTL_HEADING_LEAD_RAD) s->heading_want = s->heading - CTL_HEADING_LEAD_RAD;
        if (ctl_heading_command(&g, s->heading_want, want, cmd) == 0) want[0] = cmd[0], want[1] = cmd[1], want[2] = cmd[2];
      }
      (void)ctl_set_command(&s->ctl, want[0], want[1], want[2]);
#endif
      if (now >= 0 && t >= s->command[now][0] + HS_COMMAND_SETTLE_S) {
        if (!s->command_seen[now])
          s->command_seen[now] = 1, s->command_t[now][0] = t, s->command_com[now][0] = com[0],
          s->command_com[now][1] = com[1], s->command_yaw[now][0] = s->heading;
        s->command_t[now][1] = t, s->command_com[now][2] = com[0], s->command_com[now][3] = com[1];
        s->command_yaw[now][1] = s->heading;
      }
    }
    int64_t ts = hs_now();
    s->status = ctl_control_step(&s->ctl, s->in);
    if (s->status != CTL_OK) s->bad_status++;
#ifdef CTL_NREFLEX
    s->reflex_fired = s->ctl.reflex_fired; /* the generated state's counter */
#endif
#ifdef CTL_NSTEP_OFF /* a controller with a stepper */
    if (s->ctl.step.taken != s->step_taken_last) { /* a new step, or a reset (taken back to 0) */
      if (s->ctl.step.taken > s->step_taken_last) s->steps_taken += s->ctl.step.taken - s->step_taken_last;
      s->step_taken_last = s->ctl.step.taken;
    }
#endif
    t2 = hs_now();
    s->t_sensors = hs_clamp_ns(ts - t1);
    s->t_network = hs_clamp_ns(t2 - ts);
  }
  for (int j = 0; j < n; j++) {
    s->theta[j] = d->qpos[s->c.qpos[j]];
    s->dtheta[j] = d->qvel[s->c.dof[j]];
  }
  ctl_physics_step(&s->ctl, s->theta, s->dtheta, s->tau);
  const double* ctrl = s->tau;
#if CTL_MOTOR_LAYER /* the generated evolved lower motor layer: targets -> excitations, no PD torque */
  for (int a = 0; a < s->c.nmuscle; a++) s->act[a] = d->act[s->c.muscle_act[a]];
  ctl_motor_excitations(s->c.muscle_pos, s->c.muscle_neg, s->ctl.target, s->theta, s->dtheta, s->act, s->excite);
  ctrl = s->excite;
#else
  if (s->c.nmuscle) { /* the generated muscle layer: torques -> excitations */
    for (int a = 0; a < s->c.nmuscle; a++) s->act[a] = d->act[s->c.muscle_act[a]];
    if (s->c.muscle_general) { /* muscles spanning several DoF: the moment arms of this state */
      ont_character_moments(&s->c, m, d, s->mom_rownnz, s->mom_rowadr, s->mom_colind, s->mom);
      ctl_muscle_solve(s->muscle, s->c.nmuscle, d->actuator_length, d->actuator_velocity, s->mom_rownnz,
                       s->mom_rowadr, s->mom_colind, s->mom, s->tau, s->act, m->opt.timestep, &s->muscle_work,
                       s->excite);
    } else {
      ctl_muscle_excitations(s->muscle, s->c.nmuscle, s->c.muscle_pos, s->c.muscle_neg, s->tau, s->theta,
                             s->dtheta, s->act, m->opt.timestep, s->excite);
    }
    ctrl = s->excite;
  }
#endif
  int64_t t3 = hs_now();
  s->engine->apply_torques(s->eng, m, d, ctrl);
  if (s->ctrl_log && s->step < s->ctrl_log_steps)
    for (mjtSize j = 0; j < m->nu; j++) s->ctrl_log[s->step * m->nu + j] = ctrl[j];
  ont_objectives_torque(&s->obj, s->tau, n);
  s->engine->step(s->eng, m, d);
  int64_t t4 = hs_now();
  s->t_pd = hs_clamp_ns(t3 - t2);
  s->t_controller = s->t_network + s->t_pd;
  s->t_physics = hs_clamp_ns((t1 - t0) + (t4 - t3));
  s->t_tick = hs_clamp_ns(t4 - t0);
  s->t_end = t4;
  s->step++;
  if (ont_diverged(m, d)) {
    s->diverged = 1;
    return ONT_END_DIVERGED;
  }
  return 0;
}

/* the reach state machine toggled (the viewer's key) */
void hs_toggle_reach(hs_sim* s) {
  if (!s->task.reach) return;
  ont_objectives_toggle(&s->obj);
}

/* out = the reach goal, heading frame -> world */
void hs_goal_world(const hs_sim* s, double out[3]) {
  ont_body b;
  double fwd[2], left[2];
  ont_character_body(&s->c, s->d, &b);
  ont_sense_heading(b.pelvis_x, fwd, left);
  ont_sense_from_heading(b.pelvis_pos, fwd, left, s->obj.goal, out);
}
