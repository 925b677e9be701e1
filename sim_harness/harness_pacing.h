/* harness_pacing.h: the run loop, as fast as possible or paced against the wall clock
 * (harness_pacing.c): absolute deadlines, SCHED_FIFO, mlockall and 1 ns timer slack where
 * permitted, the hypervisor's steal time, and the allocations counted over the run. */
#ifndef HARNESS_PACING_H
#define HARNESS_PACING_H

#include "harness_options.h"
#include "harness_sim.h"
#include "harness_stats.h"
#include "harness_trajectory.h"

/* what --realtime obtained: SCHED_FIFO, mlockall, the timer slack (-1: not set) */
typedef struct hs_rt_state {
  int fifo, locked;
  long slack_ns;
} hs_rt_state;

/* Real-time scheduling on (what is permitted: each refusal becomes a note), the stack prefaulted. */
void hs_rt_enter(hs_rt_state* rt, char* notes[], int* nnotes);

/* Back to normal scheduling, memory unlocked (what hs_rt_enter obtained). */
void hs_rt_leave(hs_rt_state* rt);

/* CPU time the hypervisor took from this machine's CPUs (all of them), ms; -1 if unknown. */
double hs_steal_ms(void);

/* Run nstep steps from the reset state (samples into rec, frames into tr); returns the reason
 * the run ended (0: its length). Allocates nothing. */
int hs_run_loop(hs_sim* s, long nstep, const hs_options* o, hs_record* rec, hs_trajectory* tr);

#endif /* HARNESS_PACING_H */
