/* harness_bench.h: --bench (harness_bench.c): the harness against plain mj_step on the same
 * torques. */
#ifndef HARNESS_BENCH_H
#define HARNESS_BENCH_H

#include "harness_options.h"
#include "harness_report.h"
#include "harness_sim.h"
#include "harness_stats.h"

/* o->bench repeats of the run (as fast as possible, to its length), each followed by plain
 * mj_step on the torques it logged (s->ctrl_log); the best rates of both, the median of the
 * paired ratios and whether the replay reproduced the run, into r's bench fields. Leaves s
 * at the last replay: the caller restores its snapshot. */
void hs_bench(hs_sim* s, long nstep, const hs_options* o, hs_record* rec, hs_report* r);

#endif /* HARNESS_BENCH_H */
