/* ont_episode: one evaluation of a controller (thesis 4.1.1): reset to `rest`, run the
 * network at the control rate and the PD at every physics step, accumulate the objectives,
 * apply the module's early-termination rules, drive the reaching state machine, and return
 * the fitness of Eq. 4.1.
 *
 * Objectives (Eqs. 4.2-4.7), each normalised to a dimensionless error x >= 0 so that a
 * controller that does what the thesis means scores x of order 0.01-0.1 and the 95 %
 * thresholds of Table 4.1 are reachable (scale[] holds the unit of each; see README):
 *   REST      mean over frames and DoF in J of (theta - rest)^2 / scale^2      (Eq. 4.2)
 *   REST_END  mean over DoF in J of (theta - rest)^2 / scale^2, last frame     (Eq. 4.3)
 *   COM       |c - c_target|^2 / scale^2, last frame                           (Eq. 4.4)
 *   FEET      (y_r^2 + y_l^2) / scale^2, last frame                            (Eq. 4.5)
 *   REACH     mean over frames of |h - goal| / scale                           (Eq. 4.6)
 *   TORQUE    mean over physics steps and DoF of tau^2 / scale^2               (Eq. 4.7)
 * Fitness f = 100 (frames/T) prod(1 + w/(1+x)) + bonus, over weights w > 0; its maximum is
 * 100 prod(1 + w) + bonus_max, and thresholds are fractions of it.
 */
#ifndef ONT_EPISODE_H
#define ONT_EPISODE_H

#include <stdint.h>

#include "ont_character.h"
#include "ont_net.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { ONT_OBJ_REST = 0, ONT_OBJ_REST_END, ONT_OBJ_COM, ONT_OBJ_FEET, ONT_OBJ_REACH, ONT_OBJ_TORQUE, ONT_NOBJ };

/* Early-termination rules, bits of ont_task.fail. */
enum {
  ONT_FAIL_POSE = 1 << 0,     /* raw sum of (theta - rest)^2 over frames > pose_limit */
  ONT_FAIL_COM_LOW = 1 << 1,  /* COM more than com_drop below its standing height */
  ONT_FAIL_FOOT_HIGH = 1 << 2,/* a sole higher than foot_high */
  ONT_FAIL_FEET_APART = 1 << 3,/* soles further apart than feet_apart */
  ONT_FAIL_ARM = 1 << 4       /* right upper arm deeper than arm_penetration in the thorax */
};

/* Why an episode ended. */
typedef enum ont_reason_ {
  ONT_DONE = 0,       /* ran its full length */
  ONT_END_POSE,
  ONT_END_COM_LOW,
  ONT_END_FOOT_HIGH,
  ONT_END_FEET_APART,
  ONT_END_ARM,
  ONT_END_DIVERGED,   /* MuJoCo warned (bad qpos/qvel/qacc) or the state went non-finite: fitness 0 */
  ONT_END_BAD_NETWORK /* the network failed ont_net_check: fitness 0 */
} ont_reason;

typedef struct ont_task_ {
  int ndof;                        /* must equal the character's */
  int nstep;                       /* physics steps per episode */
  int control_every;               /* physics steps per control frame (>= 1) */
  double kp[ONT_MAX_DOF];          /* PD gains per DoF */
  double kv[ONT_MAX_DOF];
  double tau_max;                  /* torque clamp, Nm */
  double rest[ONT_MAX_DOF];        /* target pose theta-bar */
  unsigned char pose_dof[ONT_MAX_DOF];  /* 1: DoF is in J */
  unsigned char reach_dof[ONT_MAX_DOF]; /* 1: left out of J while reaching (the right arm) */
  double weight[ONT_NOBJ];         /* Table 4.1; 0: objective unused */
  double scale[ONT_NOBJ];          /* normalisation unit of each error (rad, m, m, m, m, Nm) */
  unsigned fail;                   /* ONT_FAIL_* bits */
  double pose_limit;               /* rad^2, 200 pi in the thesis */
  double com_drop, foot_high, feet_apart, arm_penetration; /* m */
  int reach;                       /* 1: drive the reaching state machine */
  double reach_offset[3];          /* goal = rest hand + offset, heading frame, m */
  double reach_tol;                /* m: a goal counts as reached within this distance */
  int reach_hold_frames;           /* i: minimum frames in a state before it toggles */
  double bonus;                    /* fitness per reached goal (100 in the thesis) */
} ont_task;

typedef struct ont_result_ {
  double fitness;          /* Eq. 4.1 plus bonus */
  double fitness_max;      /* theoretical maximum for this task */
  int frames;              /* control frames completed without failing */
  int frames_target;       /* T */
  int reason;              /* ont_reason */
  double error[ONT_NOBJ];  /* normalised errors x */
  int reaches, returns;    /* goals reached by the state machine */
  double min_com_height;   /* lowest COM height error seen, m (negative: below standing) */
  double max_foot_height;  /* m */
  double max_feet_apart;   /* m */
  double hand_error;       /* m: hand to its current goal on the last frame */
} ont_result;

/* Perturbations of one episode (issue 15): pushes during it and model parameters for it. The
 * same draws reach training (ont_sim_evaluate_perturbed, one per episode), the harness (--push,
 * --mass-scale, --friction-scale) and the generated controller's examples through these calls. */
#define ONT_MAX_PUSH 8

typedef struct ont_push_ {
  int body;          /* body id */
  double force[3];   /* N, world frame, at the body's centre of mass (xfrc_applied) */
  double start, end; /* s: acts in the physics steps whose time step * timestep is in [start, end) */
} ont_push;

typedef struct ont_perturb_ {
  int npush;
  ont_push push[ONT_MAX_PUSH];
  double mass_scale;     /* every body's mass and inertia times this; 1: the model's */
  double friction_scale; /* every geom's sliding friction times this; 1: the model's */
} ont_perturb;

/* No pushes, the model as it is. */
void ont_perturb_none(ont_perturb* p);
/* 1 if p changes model parameters (a scale other than 1). */
int ont_perturb_changes_model(const ont_perturb* p);
/* 0, or -1 with a message: npush in 0..ONT_MAX_PUSH, bodies of m, finite forces and times,
 * scales finite and > 0. */
int ont_perturb_check(const ont_perturb* p, const mjModel* m, char* error, int error_sz);
/* Write p's model parameters into m, a copy of base (mj_copyModel: the same sizes): the scaled
 * arrays from base's, then mj_setConst (d any mjData of m; it is left reset) for what the
 * compiler derives from masses (subtree masses, inverse weights). */
void ont_perturb_model(const ont_perturb* p, const mjModel* base, mjModel* m, mjData* d);
/* Zero xfrc_applied of every push's body, then add each push active at time t (s); 1 if one is. */
int ont_push_apply(const ont_push* push, int npush, double t, mjData* d);

/* Objective accumulator and reaching state machine (ont_sense.h: ont_reach_frame, the same text
 * the generated controllers carry), usable on hand-made frames (tests). */
typedef struct ont_objectives_ {
  const ont_task* task;
  int frames;              /* frames seen */
  int state;               /* 0 rest, 1 reaching */
  int state_frames;        /* frames in the current state */
  double rest_sum;         /* raw sum over frames of squared pose error over J */
  double rest_norm_sum;    /* sum over frames of mean squared error / scale^2 */
  double reach_sum;        /* sum over frames of |h - goal| / scale */
  double torque_sum;       /* raw sum of tau^2 */
  long torque_count;       /* DoF-steps in torque_sum */
  double goal[3];          /* current goal position (heading frame) */
  double rest_hand[3];
  ont_frame last;
  ont_result result;
} ont_objectives;

void ont_objectives_reset(ont_objectives* o, const ont_task* task, const double rest_hand[3]);
/* Add one frame; return 0 to go on, else the ont_reason that ends the episode. */
int ont_objectives_frame(ont_objectives* o, const ont_frame* f);
void ont_objectives_torque(ont_objectives* o, const double* tau, int n);
/* The reach-control input for the next control frame (0 or 1). */
double ont_objectives_reach_input(const ont_objectives* o);
/* Toggle the reaching state by hand (the viewer's key): the goal changes, no bonus counts. */
void ont_objectives_toggle(ont_objectives* o);
/* Fill and return the result; reason as given (ONT_DONE for a full episode). */
const ont_result* ont_objectives_finish(ont_objectives* o, int reason);

/* Check a task against a character: 0, or -1 with a message. */
int ont_task_check(const ont_task* t, const ont_character* c, char* error, int error_sz);

/* 1 if MuJoCo warned of a bad qpos/qvel/qacc or the state is not finite: the run diverged. */
int ont_diverged(const mjModel* m, const mjData* d);

/* Run one episode. d is any mjData of m (it is reset). perturb, if not NULL, pushes during it
 * (m already carries its model parameters: ont_perturb_model). ctrl_log, if not NULL, receives
 * the torques of every physics step (nstep x ndof; rows past an early end are left alone). */
void ont_episode_run(const ont_character* c, const mjModel* m, mjData* d, const ont_net* net,
                     uint32_t mask, const ont_task* task, const ont_perturb* perturb, ont_result* out,
                     double* ctrl_log);

#ifdef __cplusplus
}
#endif
#endif /* ONT_EPISODE_H */
