/* harness_trajectory.c: the --trajectory frames and their .npy file (harness_trajectory.h). */
#include "harness_trajectory.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

/* row n = t, reach state, mask, goal (world), qpos, once t reaches the next frame time */
void hs_trajectory_frame(hs_trajectory* tr, const hs_sim* s) {
  if (!tr->v || tr->n >= tr->rows) return;
  double t = (double)s->step * s->dt;
  if (t + 1e-12 < tr->next_t) return;
  double* row = tr->v + tr->n * tr->cols;
  double goal[3];
  hs_goal_world(s, goal);
  row[0] = t;
  row[1] = s->obj.state;
  row[2] = (double)s->mask;
  row[3] = goal[0], row[4] = goal[1], row[5] = goal[2];
  for (mjtSize i = 0; i < s->m->nq; i++) row[6 + i] = s->d->qpos[i];
  tr->n++;
  tr->next_t = (double)tr->n * tr->every_t;
}

/* PATH = the magic, a 64-byte-aligned header (<f8, C order, n x cols) and the rows */
int hs_write_npy(const char* path, const hs_trajectory* tr) {
  FILE* f = fopen(path, "wb");
  if (!f) {
    fprintf(stderr, "harness: --trajectory %s: %s\n", path, strerror(errno));
    return -1;
  }
  char header[256];
  int len = snprintf(header, sizeof(header), "{'descr': '<f8', 'fortran_order': False, 'shape': (%ld, %ld), }",
                     tr->n, tr->cols);
  int total = 10 + len + 1;
  int pad = (64 - total % 64) % 64;
  unsigned short hlen = (unsigned short)(len + pad + 1);
  fwrite("\x93NUMPY\x01\x00", 1, 8, f);
  unsigned char hl[2] = {(unsigned char)(hlen & 0xff), (unsigned char)(hlen >> 8)};
  fwrite(hl, 1, 2, f);
  fwrite(header, 1, (size_t)len, f);
  for (int i = 0; i < pad; i++) fputc(' ', f);
  fputc('\n', f);
  fwrite(tr->v, sizeof(double), (size_t)(tr->n * tr->cols), f); /* x86-64 and arm64: little-endian */
  if (fclose(f) != 0) {
    fprintf(stderr, "harness: --trajectory %s: %s\n", path, strerror(errno));
    return -1;
  }
  return 0;
}
