/* gen_scene: several humanoids in one MuJoCo scene through g_mujoco.h (prefixed names), the
 * way <prefix>_mujoco.h's comment says: init each by prefix, rest pose, mj_forward, reset; then
 * every tick mj_step1, g_mj_control_all, mj_step2. Prints one line per character:
 * "PREFIX fell F reaches R returns N faults K", then "allocations A" (during the stepping; -1
 * without the counting interposer preloaded).
 *
 *   gen_scene SCENE.xml SECONDS SPACING PREFIX...    ("-" for the empty prefix) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "g_mujoco.h"

#define MAXC 8

long gen_malloc_calls(void) __attribute__((weak)); /* tests/c/gen_malloc_count.so, preloaded */

int main(int argc, char** argv) {
  char err[1000] = "";
  g_mj ch[MAXC];
  int n = argc - 4, i;
  long k, nstep, a0;
  mjModel* m;
  mjData* d;
  if (argc < 5 || n > MAXC) return 2;
  m = mj_loadXML(argv[1], NULL, err, sizeof(err));
  if (!m) {
    fprintf(stderr, "%s\n", err);
    return 1;
  }
  for (i = 0; i < n; i++) {
    const char* prefix = strcmp(argv[4 + i], "-") ? argv[4 + i] : "";
    g_mj_prepare_model(m, prefix);
    if (g_mj_init(&ch[i], m, prefix, err, sizeof(err)) != 0) {
      fprintf(stderr, "%s\n", err);
      return 1;
    }
  }
  d = mj_makeData(m);
  for (i = 0; i < n; i++) g_mj_set_rest_pose(&ch[i], m, d, 0.0, atof(argv[3]) * i);
  mj_forward(m, d);
  for (i = 0; i < n; i++) g_mj_reset(&ch[i]);
  nstep = (long)(atof(argv[2]) * G_PHYSICS_HZ + 0.5);
  a0 = gen_malloc_calls ? gen_malloc_calls() : -1;
  for (k = 0; k < nstep; k++) {
    mj_step1(m, d);
    g_mj_control_all(ch, n, m, d);
    mj_step2(m, d);
  }
  a0 = gen_malloc_calls ? gen_malloc_calls() - a0 : -1;
  for (i = 0; i < n; i++)
    printf("%s fell %u reaches %d returns %d faults %ld\n", argv[4 + i], ch[i].fell, ch[i].ctl.reaches,
           ch[i].ctl.returns, ch[i].faults);
  printf("allocations %ld\n", a0);
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
