/* harness_report.h: the report (harness_report.c): the table on stdout, the JSON of --json
 * (format "ontogeny-harness-report", version 1; keys: README "Harness") and the notes that
 * both carry. */
#ifndef HARNESS_REPORT_H
#define HARNESS_REPORT_H

#include "harness_notes.h"
#include "harness_options.h"
#include "harness_pacing.h" /* hs_rt_state */
#include "harness_sim.h"
#include "harness_stats.h"

/* ont_reason's names, as the report writes them ("done", "pose", ... "bad_network") */
extern const char* const hs_reason_names[];

/* the run's figures, summarised, for the table and the JSON */
typedef struct hs_report {
  const hs_options* o;
  const char* mode;
  const char* end;
  long steps, nstep;
  double sim_s, wall_s;
  hs_stats controller, network, sensors, physics, tick, wake;
  int have_wake;
  long misses, overruns;
  double steal_ms;
  hs_rt_state rt;
  long allocations;
  const ont_result* res;
  long view_frames;
  /* benchmark */
  int bench;
  double bench_harness, bench_mj_step, bench_ratio_median, bench_steal_ms, bench_wall_ms;
  int replay_identical;
  char** notes;
  int nnotes;
} hs_report;

/* Write the report as JSON into PATH: 0, or -1 after a message. */
int hs_write_json(const char* path, const hs_report* r, const hs_sim* s);

/* Print the report as a table on stdout. */
void hs_print_table(const hs_report* r, const hs_sim* s);

#endif /* HARNESS_REPORT_H */
