// gen_two_types: two generated controller types in one MuJoCo scene, the way their adapters'
// comments say (C++17): humanoids a_ (st, the standing controller) and b_ (g, the reaching one)
// in a scene built with MJCF <attach>; each type's prepare and init by prefix, rest poses (b_
// turned by 1.2 rad), mj_forward, resets; every tick mj_step1, each type's *_mj_control_all,
// mj_step2. Prints
// "a fell F faults K resets R" and "b fell F faults K resets R reaches N".
//
//   gen_two_types SCENE.xml SECONDS
#include "g_mujoco.h"
#include "st_mujoco.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

static_assert(ST_PHYSICS_HZ == G_PHYSICS_HZ, "one timestep for the whole scene");

int main(int argc, char** argv) {
  char err[1000] = "";
  if (argc != 3) return 2;
  mjModel* m = mj_loadXML(argv[1], nullptr, err, sizeof(err));
  if (!m) {
    std::fprintf(stderr, "%s\n", err);
    return 1;
  }
  st_mj a;
  g_mj b;
  st_mj_prepare_model(m, "a_");
  g_mj_prepare_model(m, "b_");
  if (st_mj_init(&a, m, "a_", err, sizeof(err)) != 0 || g_mj_init(&b, m, "b_", err, sizeof(err)) != 0) {
    std::fprintf(stderr, "init: %s\n", err);
    return 1;
  }
  mjData* d = mj_makeData(m);
  mj_resetData(m, d);
  st_mj_set_rest_pose(&a, m, d, 0.0, 1.5);
  const double turned[7] = {0.0, -1.5, g_mj_rest_root[2], std::cos(0.6), 0.0, 0.0, std::sin(0.6)};  // heading 1.2 rad
  g_mj_set_rest_pose_at(&b, m, d, turned);
  mj_forward(m, d);
  st_mj_reset(&a);
  g_mj_reset(&b);
  const long n = std::lround(std::atof(argv[2]) * G_PHYSICS_HZ);
  for (long k = 0; k < n; k++) {
    mj_step1(m, d);
    st_mj_control_all(&a, 1, m, d);
    g_mj_control_all(&b, 1, m, d);
    mj_step2(m, d);
  }
  std::printf("a fell %u faults %ld resets %ld\n", a.fell, a.faults, a.engine_resets);
  std::printf("b fell %u faults %ld resets %ld reaches %d\n", b.fell, b.faults, b.engine_resets, b.ctl.reaches);
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
