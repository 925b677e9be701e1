/* The shipped humanoid through MuJoCo's C API: it loads, has the thesis's sizes, and 10 s of
 * passive simulation from the `rest` keyframe stay finite. Built and run by `make test`.
 *
 *   test_model_c MODEL.xml
 */
#include <math.h>
#include <stdio.h>

#include <mujoco/mujoco.h>

static int g_passed, g_failed;

#define CHECK(cond, ...)                                             \
  do {                                                               \
    if (cond) {                                                      \
      g_passed++;                                                    \
    } else {                                                         \
      g_failed++;                                                    \
      fprintf(stderr, "FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond); \
      fprintf(stderr, __VA_ARGS__);                                  \
      fputc('\n', stderr);                                           \
    }                                                                \
  } while (0)

int main(int argc, char** argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: %s MODEL.xml\n", argv[0]);
    return 2;
  }
  char error[1000] = "";
  mjModel* m = mj_loadXML(argv[1], NULL, error, sizeof(error));
  if (!m) {
    fprintf(stderr, "FAIL: could not load %s: %s\n", argv[1], error);
    return 1;
  }
  printf("MuJoCo %s, %s\n", mj_versionString(), argv[1]);

  CHECK(m->nbody == 17, "nbody %lld, want 16 bodies + world", (long long)m->nbody);
  CHECK(m->njnt == 28, "njnt %lld, want free root + 27 hinges", (long long)m->njnt);
  CHECK(m->nv == 33, "nv %lld, want 6 + 27", (long long)m->nv);
  CHECK(m->nu == 27 && m->nactuator == 27, "nu %lld nactuator %lld, want 27", (long long)m->nu,
        (long long)m->nactuator);
  mjtNum mass = 0;
  for (mjtSize b = 0; b < m->nbody; b++) mass += m->body_mass[b];
  CHECK(fabs(mass - 75.16) < 1e-6, "total mass %.6f kg, want 75.16", mass);
  for (mjtSize a = 0; a < m->nu; a++) {
    CHECK(m->actuator_ctrlrange[2 * a] == -200 && m->actuator_ctrlrange[2 * a + 1] == 200,
          "actuator %lld ctrlrange", (long long)a);
  }

  int key = mj_name2id(m, mjOBJ_KEY, "rest");
  CHECK(key >= 0, "no keyframe 'rest'");
  mjData* d = mj_makeData(m);
  mj_resetDataKeyframe(m, d, key < 0 ? 0 : key);
  int steps = (int)(10.0 / m->opt.timestep + 0.5);
  for (int i = 0; i < steps; i++) mj_step(m, d);
  int finite = 1;
  for (mjtSize i = 0; i < m->nq; i++) finite &= isfinite(d->qpos[i]) ? 1 : 0;
  for (mjtSize i = 0; i < m->nv; i++) finite &= isfinite(d->qvel[i]) ? 1 : 0;
  CHECK(finite, "state not finite after %d steps", steps);
  CHECK(fabs(d->time - 10.0) < 1e-9, "time %.6f after %d steps", d->time, steps);
  int warned = 0;
  for (int w = 0; w < mjNWARNING; w++) warned += d->warning[w].number;
  CHECK(warned == 0, "%d MuJoCo warnings during passive simulation", warned);

  mj_deleteData(d);
  mj_deleteModel(m);
  printf("test_model_c: %d passed, %d failed\n", g_passed, g_failed);
  return g_failed ? 1 : 0;
}
