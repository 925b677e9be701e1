/* harness_stats.h: the per-tick samples (harness_stats.c), a ring buffer each, the run's record
 * of them, and their summaries: nearest-rank percentiles, maximum and mean. Plain data: it
 * includes nothing of the harness; the run loop and the viewer fill it, the report reads it. */
#ifndef HARNESS_STATS_H
#define HARNESS_STATS_H

#include <stdint.h>

/* Per-tick samples for the report, a ring buffer over the last cap ticks. */
typedef struct hs_samples {
  uint32_t* v;
  long cap, n, i; /* capacity, samples taken, next slot */
} hs_samples;

typedef struct hs_record {
  hs_samples controller, network, sensors, physics, tick, wake;
  long misses, overruns;
  int64_t wall_ns;
  long view_frames;
  long allocations;         /* -1: not counted */
} hs_record;

/* Take one sample (harness_stats.c; nothing when the ring has no room allocated). */
void hs_sample(hs_samples* s, uint32_t v);

/* a summary of one kind of per-tick sample, ns */
typedef struct hs_stats {
  long count;
  uint32_t p50, p99, p999, max;
  double mean;
} hs_stats;

/* Room for cap samples (at least 1), zeroed: 0, or -1 out of memory. Before the run: it allocates. */
int hs_samples_alloc(hs_samples* s, long cap);

/* The summary of the samples kept (the last cap); sorts them in place. */
hs_stats hs_summarise(hs_samples* s);

#endif /* HARNESS_STATS_H */
