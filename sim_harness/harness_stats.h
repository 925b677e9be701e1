/* harness_stats.h: the per-tick samples' summaries (harness_stats.c): nearest-rank
 * percentiles, maximum and mean. The samples themselves (hs_samples, hs_sample) are in
 * harness.h, which the viewer shares. */
#ifndef HARNESS_STATS_H
#define HARNESS_STATS_H

#include "harness.h"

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
