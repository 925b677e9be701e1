/* ont_offset: the harness's episode with an open-loop offset on the network's targets, what a
 * step schedule search evaluates (ontogeny.reflex_train, docs/push-feasibility/probe.py).
 *
 * The loop is sim_harness/harness_sim.c's hs_step (runtime_c's ont_episode_run operation for
 * operation, the evolved motor layer included) with one addition: offset[k * ndof + j], for
 * control frames k < offset_frames, is added to the network's target angle of DoF j, then
 * clamped to the joint range, as the step reflex's player does on the outputs it drives; NaN
 * there leaves the network's target as it is (unclamped), as the player leaves the others. Two objective accumulators, as the harness: the
 * controller's task (its reach state machine drives the `reach` input; the run goes on after
 * its failure rules fire, as the harness without --stop-on-failure) and the fall task (the
 * standing module's com_low / foot_high / feet_apart), whose first firing is the verdict.
 *
 * Every candidate of a search shares the seconds before the push: a snapshot holds the state
 * at one control frame, and an episode started from it continues to the bit as the episode
 * from rest would (mj_copyData copies the whole mjData, warm start included), as long as no
 * push starts before that frame (then the snapshot, made without it, would be another run).
 *
 * Pushes only: a perturbation that changes the model (mass or friction scale) is refused. A
 * divergence counts as a fall here (ONT_END_DIVERGED); the harness reports it apart. */
#ifndef ONT_OFFSET_H
#define ONT_OFFSET_H

#include "ont_sim.h"
#include "ont_step.h"

#ifdef __cplusplus
extern "C" {
#endif

/* per control frame of a trace: t, COM offset (2), COM height error, sole heights (2), feet
 * apart, right sole xy, left sole xy, COM xy (world), fall rule, then the sensed COM velocity
 * along the heading (forward, left; m/s: the vel_forward and vel_left inputs times their scale),
 * then the heading's world yaw (the pelvis's x axis, atan2; rad), then the joints' mechanical work
 * so far (J: the sum over physics steps and joints of |torque x joint speed| x timestep, the
 * PD's torques; for the cost of transport) */
#define ONT_OFFSET_TRACE 18

typedef struct ont_offset_snapshot_ ont_offset_snapshot;

/* The state at the start of control frame `frame` of an episode from rest with no offset,
 * under perturb's pushes (those starting before that frame; a search passes none); NULL if it
 * could not allocate, the perturbation changes the model, the net is not the character's
 * (ont_net_check, one output per DoF) or frame is out of 0..frames. Free with
 * ont_offset_snapshot_free. */
ont_offset_snapshot* ont_offset_snapshot_make(ont_sim* sim, const ont_task* task, const ont_task* fall_task,
                                              const ont_net* net, const ont_perturb* perturb, int frame);
void ont_offset_snapshot_free(ont_offset_snapshot* s);

/* One episode, from rest (from == NULL) or from a snapshot made with the same sim, tasks and
 * net, no push of perturb starting before it. Returns the fall (an ont_reason; 0: stood to the end) and sets *fall_step
 * (the physics step it fired on, -1 if none); stop_on_fall ends the run there. stance[3], if
 * not NULL: the last frame's COM offset from the soles' midpoint (x, y; m) and feet apart (m).
 * trace (frames x ONT_OFFSET_TRACE) may be NULL; frames before a snapshot are left alone.
 * -1: could not allocate; -2: the perturbation changes the model; -3: a push starts before the
 * snapshot; -4: the net fails ont_net_check or has not one output per DoF. */
int ont_offset_episode(ont_sim* sim, const ont_task* task, const ont_task* fall_task, const ont_net* net,
                       const ont_perturb* perturb, const ont_offset_snapshot* from, const double* offset,
                       int offset_frames, int stop_on_fall, int* fall_step, double* stance, double* trace);

/* The stepper (ont_step.h; ontogeny.core.stepper) in the episode: its parameter vector, the DoF
 * each of its offsets drives (-1: none), the control rate it runs at (the controller's
 * control_hz, exactly: the generated controller's constant) and a schedule of commands, as an
 * engine calls <prefix>_set_command: command[i] = {from this time (s), forward, to the left
 * (m/s), the turn rate (rad/s to the left)}, times ascending; before the first (or with none)
 * the command is 0, 0, 0 (stand). */
#define ONT_NCOMMAND 16
typedef struct ont_step_config_ {
  double param[ONT_NSTEP_PARAM];
  int joint[ONT_NSTEP_OFF];
  double hz;
  int ncommand;
  double command[ONT_NCOMMAND][4];
} ont_step_config;

/* per control frame of a step trace: the network inputs (ONT_NINPUT), the stepper's offsets
 * (ONT_NSTEP_OFF), then its phase, swing foot, steps in this sequence and steps taken, then the
 * network's targets of its roles (0 where a role drives no joint), then the command (forward,
 * to the left, m/s; the turn rate, rad/s) */
#define ONT_STEP_TRACE (ONT_NINPUT + ONT_NSTEP_OFF + 4 + ONT_NSTEP_OFF + 3)

/* ont_offset_episode from rest with the stepper run on every control frame after the network
 * and the offset, as the generated controller's <prefix>_control_step runs it after the network
 * (step may be NULL: none). step_trace (frames x ONT_STEP_TRACE) may be NULL; *taken, if not
 * NULL, gets the steps taken. The same returns as ont_offset_episode (no snapshot: the stepper
 * runs from the first frame). */
int ont_offset_episode_step(ont_sim* sim, const ont_task* task, const ont_task* fall_task, const ont_net* net,
                            const ont_perturb* perturb, const double* offset, int offset_frames,
                            const ont_step_config* step, int stop_on_fall, int* fall_step, double* stance,
                            double* trace, double* step_trace, int* taken);

#ifdef __cplusplus
}
#endif
#endif /* ONT_OFFSET_H */
