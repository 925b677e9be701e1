/* gen_adapter_misuse: what g_mujoco.h does when the engine gets things wrong at run time (the
 * trained model, prefix g, double). One line per case, "CASE key value ...":
 *   prepare     what g_mj_prepare_model says it changed: as loaded, a spring added, a timestep
 *   dt_after    the timestep changed after init: the step refuses (G_MJ_TIMESTEP), time stays
 *   nan_qvel    a NaN qvel mid-run: MuJoCo resets mjData; the adapter reports G_MJ_ENGINE_RESET once
 *   user_reset  mj_resetData without g_mj_reset: reported the same way
 *   no_kinematics  g_mj_control on tick 0 straight after the reset, then mj_step each tick
 *   mjstep_only    mj_step, then g_mj_control, every tick
 *   fallen_nan  g_fallen of a body whose COM is NaN
 *
 *   gen_adapter_misuse MODEL.xml */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "g_mujoco.h"

static mjModel* m;

static int start(g_mj* c, mjData** d) {
  char err[1000];
  if (g_mj_init(c, m, "", err, sizeof(err)) != 0) {
    printf("init failed: %s\n", err);
    return -1;
  }
  *d = mj_makeData(m);
  g_mj_reset_data(m, *d);
  g_mj_reset(c);
  return 0;
}

int main(int argc, char** argv) {
  char err[1000] = "";
  g_mj c;
  mjData* d;
  long k;
  if (argc != 2 || !(m = mj_loadXML(argv[1], NULL, err, sizeof(err)))) {
    fprintf(stderr, "usage: gen_adapter_misuse MODEL.xml (%s)\n", err);
    return 2;
  }
  {
    unsigned as_loaded = g_mj_prepare_model(m, ""), spring, timestep;
    double dt = m->opt.timestep;
    m->jnt_stiffness[mj_name2id(m, mjOBJ_JOINT, "lumbar_flexion")] = 30.0;
    spring = g_mj_prepare_model(m, "");
    m->opt.timestep = 0.001;
    timestep = g_mj_prepare_model(m, "");
    printf("prepare as_loaded %u spring %u timestep %u stiffness %g dt %g restored %d\n", as_loaded, spring, timestep,
           m->jnt_stiffness[mj_name2id(m, mjOBJ_JOINT, "lumbar_flexion")], m->opt.timestep, m->opt.timestep == dt);
  }
  { /* the engine sets a fixed 250 Hz after init */
    int st = G_OK, bad = 0;
    double t;
    if (start(&c, &d)) return 1;
    for (k = 0; k < 500; k++) st |= g_mj_step(&c, m, d);
    t = d->time;
    m->opt.timestep = 0.004;
    for (k = 0; k < 10; k++) bad += g_mj_step(&c, m, d) == G_MJ_TIMESTEP;
    printf("dt_after before %d refused %d status %#x time_kept %d string %s\n", st, bad, (unsigned)c.status,
           d->time == t, g_mj_status_string(c.status));
    m->opt.timestep = 1.0 / G_PHYSICS_HZ;
    mj_deleteData(d);
  }
  { /* a NaN velocity mid-run */
    int reported = 0, other = 0, st;
    if (start(&c, &d)) return 1;
    for (k = 0; k < 1000; k++) {
      if (k == 250) d->qvel[c.dof[G_JOINT_KNEE_R_FLEXION]] = NAN;
      st = g_mj_step(&c, m, d);
      reported += st == G_MJ_ENGINE_RESET;
      other += st != G_MJ_ENGINE_RESET && st != G_OK;
    }
    printf("nan_qvel reported %d other %d engine_resets %ld faults %ld string %s\n", reported, other, c.engine_resets,
           c.faults, g_mj_status_string(G_MJ_ENGINE_RESET));
    mj_deleteData(d);
  }
  { /* the game resets the data but not the controller */
    int reported = 0;
    if (start(&c, &d)) return 1;
    for (k = 0; k < 600; k++) {
      if (k == 300) g_mj_reset_data(m, d);
      reported += g_mj_step(&c, m, d) == G_MJ_ENGINE_RESET;
    }
    printf("user_reset reported %d engine_resets %ld\n", reported, c.engine_resets);
    g_mj_reset_data(m, d); /* done right: data and controller, nothing reported */
    g_mj_reset(&c);
    for (reported = 0, k = 0; k < 100; k++) reported += g_mj_step(&c, m, d) != G_OK;
    printf("user_reset_right reported %d engine_resets %ld\n", reported, c.engine_resets);
    mj_deleteData(d);
  }
  { /* control before any kinematics, then mj_step */
    double com_z;
    unsigned fell0;
    if (start(&c, &d)) return 1;
    g_mj_control(&c, m, d);
    com_z = c.body.com[2];
    fell0 = c.fell;
    mj_step(m, d);
    for (k = 1; k < 2500; k++) {
      g_mj_control(&c, m, d);
      mj_step(m, d);
    }
    printf("no_kinematics com_z0 %.6f fell0 %u fell %u faults %ld reaches %d\n", com_z, fell0, c.fell, c.faults,
           c.ctl.reaches);
    mj_deleteData(d);
  }
  { /* mj_step, then control, every tick */
    if (start(&c, &d)) return 1;
    for (k = 0; k < 2500; k++) {
      mj_step(m, d);
      g_mj_control(&c, m, d);
    }
    printf("mjstep_only fell %u faults %ld reaches %d\n", c.fell, c.faults, c.ctl.reaches);
    mj_deleteData(d);
  }
  {
    g_body b;
    memset(&b, 0, sizeof(b));
    b.pelvis_x[0] = 1.0;
    b.com[2] = G_STANDING_COM_HEIGHT;
    printf("fallen_nan standing %#x", g_fallen(&b));
    b.com[2] = NAN;
    printf(" nan %#x not_finite %#x\n", g_fallen(&b), G_FELL_NOT_FINITE);
  }
  mj_deleteModel(m);
  return 0;
}
