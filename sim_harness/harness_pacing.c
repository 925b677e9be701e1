/* harness_pacing.c: the run loop and its real-time setting (harness_pacing.h). */
#define _GNU_SOURCE /* clock_nanosleep, mlockall, sched_setscheduler, prctl */

#include "harness_pacing.h"

#include <errno.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>
#include <unistd.h>

#include "harness_malloc.h"
#include "harness_notes.h"

/* 256 KiB of stack touched, so the run's first calls do not page-fault */
static void prefault_stack(void) {
  volatile unsigned char buf[256 * 1024];
  memset((void*)buf, 0, sizeof(buf));
}

/* SCHED_FIFO 50, mlockall and 1 ns timer slack, each where permitted, else a note */
void hs_rt_enter(hs_rt_state* rt, char* notes[], int* nnotes) {
  memset(rt, 0, sizeof(*rt));
  rt->slack_ns = -1;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0)
    rt->locked = 1;
  else
    hs_add_note(notes, nnotes, "mlockall not permitted (%s): memory may page during the run%s", strerror(errno), "");
  if (prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) == 0)
    rt->slack_ns = prctl(PR_GET_TIMERSLACK, 0UL, 0UL, 0UL, 0UL);
  else
    hs_add_note(notes, nnotes, "timer slack not set (%s): wake-ups may be up to 50 us late%s", strerror(errno), "");
  struct sched_param sp;
  memset(&sp, 0, sizeof(sp));
  sp.sched_priority = 50;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0)
    rt->fifo = 1;
  else
    hs_add_note(notes, nnotes, "SCHED_FIFO not permitted (%s): running at normal priority, so other work on "
                "this machine can delay ticks%s", strerror(errno), "");
  prefault_stack();
}

/* SCHED_OTHER again and munlockall, where hs_rt_enter obtained them */
void hs_rt_leave(hs_rt_state* rt) {
  if (rt->fifo) {
    struct sched_param sp;
    memset(&sp, 0, sizeof(sp));
    sched_setscheduler(0, SCHED_OTHER, &sp);
  }
  if (rt->locked) munlockall();
}

/* the process's malloc-family calls so far (harness_malloc.so), -1 if not counted */
static long alloc_count(void) { return harness_malloc_calls ? harness_malloc_calls() : -1; }

/* CPU time the hypervisor took from this machine's CPUs (all of them), ms; -1 if unknown. A
 * virtual machine loses ticks to it that no scheduling policy inside can win back. */
double hs_steal_ms(void) {
  FILE* f = fopen("/proc/stat", "r");
  if (!f) return -1.0;
  unsigned long long v[8];
  int n = fscanf(f, "cpu %llu %llu %llu %llu %llu %llu %llu %llu", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                 &v[6], &v[7]);
  fclose(f);
  long hz = sysconf(_SC_CLK_TCK);
  return n == 8 && hz > 0 ? (double)v[7] * 1000.0 / (double)hz : -1.0;
}

/* nstep calls of hs_step, each after its absolute deadline with --realtime; the reason it ended (0: its length) */
int hs_run_loop(hs_sim* s, long nstep, const hs_options* o, hs_record* rec, hs_trajectory* tr) {
  const int64_t period = (int64_t)llround(1e9 * s->dt);
  int reason = 0;
  rec->misses = rec->overruns = 0;
  long a0 = alloc_count();
  int64_t start = hs_now();
  int64_t deadline = start + period;
  hs_trajectory_frame(tr, s);
  for (long k = 0; k < nstep; k++) {
    if (o->realtime) {
      struct timespec ts = {(time_t)(deadline / 1000000000), (long)(deadline % 1000000000)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
      }
      hs_sample(&rec->wake, hs_clamp_ns(hs_now() - deadline));
    }
    reason = hs_step(s, o->stop_on_failure);
    hs_sample(&rec->tick, s->t_tick);
    hs_sample(&rec->physics, s->t_physics);
    hs_sample(&rec->controller, s->t_controller);
    if (s->control_tick) {
      hs_sample(&rec->network, s->t_network);
      hs_sample(&rec->sensors, s->t_sensors);
    }
    if (reason) break;
    hs_trajectory_frame(tr, s);
    if (o->realtime) { /* absolute deadlines; an overrun skips the deadlines it missed */
      deadline += period;
      if (s->t_end > deadline) {
        long missed = (long)((s->t_end - deadline) / period) + 1;
        rec->misses += missed;
        rec->overruns++;
        deadline += (int64_t)missed * period;
      }
    }
  }
  rec->wall_ns = hs_now() - start;
  long a1 = alloc_count();
  rec->allocations = (a0 >= 0 && a1 >= 0) ? a1 - a0 : -1;
  return reason;
}
