/* harness_bench.c: --bench (harness_bench.h). */
#include "harness_bench.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "harness_pacing.h"

/* steps/s of the harness and of plain mj_step replaying its torques, best of o->bench, and their paired ratios */
void hs_bench(hs_sim* s, long nstep, const hs_options* o, hs_record* rec, hs_report* r) {
  hs_options fast = *o;
  fast.stop_on_failure = 0;
  hs_trajectory none;
  memset(&none, 0, sizeof(none));
  double best_h = INFINITY, best_r = INFINITY;
  static double ratios[1000];
  mjData* d = s->d;
  const int nu = (int)s->m->nu;
  double* qpos_run = (double*)malloc(sizeof(double) * (size_t)s->m->nq);
  r->replay_identical = 1;
  double steal0 = hs_steal_ms();
  int64_t wall0 = hs_now();
  for (int rep = 0; rep < o->bench; rep++) {
    hs_reset(s);
    long steps0 = nstep;
    int reason = hs_run_loop(s, steps0, &fast, rec, &none);
    (void)reason;
    long steps = s->step;
    double th = (double)rec->wall_ns * 1e-9 / (double)(steps > 0 ? steps : 1);
    if (th < best_h) best_h = th;
    for (mjtSize i = 0; i < s->m->nq; i++) qpos_run[i] = d->qpos[i];
    /* plain mj_step on the torques just recorded: the same physics, no controller */
    mj_resetDataKeyframe(s->m, d, s->c.rest_key);
    int64_t t0 = hs_now();
    for (long k = 0; k < steps; k++) {
      const double* u = s->ctrl_log + k * nu;
      for (int j = 0; j < nu; j++) d->ctrl[j] = u[j];
      mj_step(s->m, d);
    }
    double tr = (double)(hs_now() - t0) * 1e-9 / (double)(steps > 0 ? steps : 1);
    if (tr < best_r) best_r = tr;
    ratios[rep] = tr / th; /* this pair, back to back: slow drifts of the machine cancel */
    for (mjtSize i = 0; i < s->m->nq; i++)
      if (d->qpos[i] != qpos_run[i]) r->replay_identical = 0;
  }
  double steal1 = hs_steal_ms();
  r->bench_wall_ms = (double)(hs_now() - wall0) * 1e-6;
  r->bench_steal_ms = steal0 >= 0 && steal1 >= 0 ? steal1 - steal0 : -1.0;
  free(qpos_run);
  for (int i = 1; i < o->bench; i++) /* insertion sort, then the median */
    for (int j = i; j > 0 && ratios[j - 1] > ratios[j]; j--) {
      double t = ratios[j];
      ratios[j] = ratios[j - 1], ratios[j - 1] = t;
    }
  r->bench_ratio_median = o->bench % 2 ? ratios[o->bench / 2]
                                       : 0.5 * (ratios[o->bench / 2 - 1] + ratios[o->bench / 2]);
  r->bench = o->bench;
  r->bench_harness = 1.0 / best_h;
  r->bench_mj_step = 1.0 / best_r;
}
