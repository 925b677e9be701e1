/* harness_sim.h: the simulation (harness_sim.c): one character, its generated controller and
 * runtime_c's objectives, one physics step at a time through the engine of harness_engine.h.
 *
 * hs_step is ont_episode_run's loop body, operation for operation, with the generated
 * ctl_control_step / ctl_physics_step in place of the interpreter, so a run in double
 * reproduces the training rollout to the last bit. It allocates nothing and calls nothing of
 * the harness above it (the loop, the report, the viewer): they call it.
 */
#ifndef HARNESS_SIM_H
#define HARNESS_SIM_H

#include <stdint.h>

#include <mujoco/mujoco.h>

#include "ctl.h"
#include "harness_engine.h"
#include "ont_episode.h"

#define HS_MAX_PUSH 32
#define HS_MAX_COMMAND 256 /* --command schedule entries (5 min of a new command every 2 s: 150) */
#define HS_COMMAND_SETTLE_S 2.0 /* a command's measured speed counts from this long after it starts */

/* --- a scheduled push: a force on a body's centre of mass over [start, end) ------------- */
typedef ont_push hs_push; /* runtime_c's, applied by ont_push_apply as training applies it */

/* --- the simulation: one character, its controller and its objectives ------------------ */
typedef struct hs_sim {
  mjModel* m;
  mjData* d;                /* the state every engine keeps current (see harness_engine.h) */
  const hs_engine* engine;  /* the physics backend */
  void* eng;                /* its state */
  ont_character c;
  ont_task task;            /* objectives, reach state machine, training's failure rules */
  ont_task fall_task;       /* falling: the standing module's rules without the pose limit */
  ont_objectives obj, fall_obj;
  ctl_state ctl;
  uint32_t mask;            /* modules on */
  int every;                /* physics steps per control tick */
  double dt;                /* physics step, s */
  long step;                /* physics steps since the reset */
  int npush;
  hs_push push[HS_MAX_PUSH];
  int ncommand;             /* the --command schedule, set on the controller every control tick */
  double command[HS_MAX_COMMAND][4];  /* from time [0] s on: forward [1], to the left [2], m/s; turn [3], rad/s */
  int command_seen[HS_MAX_COMMAND];   /* 1: the segment ran past its settling time */
  double command_t[HS_MAX_COMMAND][2];   /* the measured part of its segment: from, to (s) */
  double command_com[HS_MAX_COMMAND][4]; /* the COM (world x, y) then and at its end, m */
  double command_yaw[HS_MAX_COMMAND][2]; /* the heading (unwrapped) then and at its end, rad */
  double heading;           /* the pelvis x axis's world yaw, unwrapped since the reset, rad */
  double heading_raw;       /* its last atan2 (-pi, pi] */
  int goal_set;             /* --goal: walk to it (ctl_goal_command) and reach */
  int hold_heading;         /* --hold-heading: the schedule's turns integrated into heading_want, held */
  int stepper_off;          /* --stepper-off: the generated state's step_on 0 from every reset */
  double heading_want;      /* the heading held (unwrapped, rad): the reset's, plus each tick's turn x its period */
  double goal[3];           /* world, m */
  double goal_arrived_t;    /* when ctl_goal_command first said arrived (s; -1 not yet): the reach input is 1 from then */
  double goal_hand_min;     /* the hand's least distance to the goal since arriving, m (NaN before) */
  double goal_hand_last;    /* and at the last control tick */
  int pushing;              /* a push acted on the last step */
  /* what happened */
  int failure;              /* first ont_reason of the training task's rules (0: none) */
  long failure_step;
  int fall;                 /* first ont_reason of the fall rules (0: stood) */
  long fall_step;
  int diverged;
  double hand_travel;       /* m: the furthest the right hand got from its rest position (heading frame) */
  int status;               /* last controller status */
  long bad_status;          /* control ticks whose status was not CTL_OK */
  long reflex_fired;        /* times the step reflex fired: ctl.reflex_fired (ontogeny.reflex; 0 without one) */
  long steps_taken;         /* steps the stepper took (ontogeny.core.stepper; 0 without one), over its resets */
  int step_taken_last;      /* ctl.step.taken at the last tick (it restarts from 0 after a fault) */
  /* per-tick timings of the last hs_step, ns */
  uint32_t t_physics, t_sensors, t_network, t_pd, t_controller, t_tick;
  int64_t t_end;            /* when the last hs_step ended (CLOCK_MONOTONIC, ns) */
  int control_tick;         /* the last step ran the network */
  /* buffers */
  double in[ONT_NINPUT];
  ont_frame frame;
  double theta[ONT_MAX_DOF], dtheta[ONT_MAX_DOF], tau[ONT_MAX_DOF];
  /* a muscle model (c.nmuscle > 0): the generated muscle layer's table, filled from c.muscle */
  ctl_muscle muscle[ONT_MAX_MUSCLE];
  double act[ONT_MAX_MUSCLE], excite[ONT_MAX_MUSCLE];
  /* the general layer (c.muscle_general): the moment arms of each step, its workspace */
  int mom_rownnz[ONT_MAX_MUSCLE], mom_rowadr[ONT_MAX_MUSCLE], mom_colind[ONT_MAX_MOMENT];
  double mom[ONT_MAX_MOMENT];
  ctl_muscle_work muscle_work;
  double* ctrl_log;         /* if not NULL: the ctrl of every step (step x nu), for the benchmark */
  long ctrl_log_steps;
} hs_sim;

/* Nanoseconds on CLOCK_MONOTONIC. */
int64_t hs_now(void);

/* ns clamped to [0, UINT32_MAX]: one per-tick sample */
static inline uint32_t hs_clamp_ns(int64_t ns) {
  return ns < 0 ? 0u : (ns > (int64_t)UINT32_MAX ? UINT32_MAX : (uint32_t)ns);
}

/* Reset to the rest keyframe: controller, objectives, failure state, step 0. */
void hs_reset(hs_sim* s);

/* One physics step (a control tick every s->every steps), as ont_episode_run. Returns 0 to
 * go on, else the ont_reason that a training episode would have ended on (a failure rule
 * of the task, or ONT_END_DIVERGED). With stop_on_failure the step stops where training
 * stops (before the torques of the failing frame); otherwise only divergence stops it. */
int hs_step(hs_sim* s, int stop_on_failure);

/* Toggle the reaching state machine now (the viewer's key): the goal switches. */
void hs_toggle_reach(hs_sim* s);

/* The current reach goal in world coordinates (for drawing). */
void hs_goal_world(const hs_sim* s, double out[3]);

#endif /* HARNESS_SIM_H */
