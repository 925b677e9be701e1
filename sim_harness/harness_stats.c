/* harness_stats.c: per-tick samples (a ring buffer each) and their summaries
 * (harness_stats.h). hs_sample runs inside the loop and allocates nothing. */
#include "harness_stats.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* the ring += v, overwriting the oldest when full; nothing without a ring */
void hs_sample(hs_samples* s, uint32_t v) {
  if (!s->v) return;
  s->v[s->i] = v;
  if (++s->i == s->cap) s->i = 0; /* a ring: the last cap samples */
  s->n++;
}

/* qsort's order for uint32_t: -1, 0, 1 */
static int cmp_u32(const void* a, const void* b) {
  uint32_t x = *(const uint32_t*)a, y = *(const uint32_t*)b;
  return x < y ? -1 : x > y;
}

/* v[ceil(q n) - 1] of sorted v: the nearest-rank q-quantile */
static uint32_t rank(const uint32_t* v, long n, double q) {
  long k = (long)ceil(q * (double)n) - 1;
  if (k < 0) k = 0;
  if (k >= n) k = n - 1;
  return v[k];
}

/* count, p50, p99, p99.9, max and mean of the samples kept */
hs_stats hs_summarise(hs_samples* s) {
  hs_stats r;
  memset(&r, 0, sizeof(r));
  long n = s->n < s->cap ? s->n : s->cap;
  r.count = n;
  if (n <= 0) return r;
  qsort(s->v, (size_t)n, sizeof(uint32_t), cmp_u32);
  double sum = 0;
  for (long i = 0; i < n; i++) sum += s->v[i];
  r.mean = sum / (double)n;
  r.p50 = rank(s->v, n, 0.50);
  r.p99 = rank(s->v, n, 0.99);
  r.p999 = rank(s->v, n, 0.999);
  r.max = s->v[n - 1];
  return r;
}

/* a zeroed ring of cap samples (at least 1) */
int hs_samples_alloc(hs_samples* s, long cap) {
  s->n = s->i = 0;
  s->cap = cap < 1 ? 1 : cap;
  s->v = (uint32_t*)calloc((size_t)s->cap, sizeof(uint32_t));
  return s->v ? 0 : -1;
}
