/* harness.c: the generated controller driving the humanoid through MuJoCo's C API at a fixed
 * rate, as fast as possible or paced against the wall clock, with a timing and behaviour
 * report (a table on stdout, JSON with --json). See harness.h and README.md ("Harness").
 *
 *   harness [--duration S] [--physics-hz HZ] [--control-hz HZ] [--realtime] [--modules LIST]
 *           [--without LIST] [--push BODY:FORCE:DX,DY,DZ:START:DURATION] [--model FILE]
 *           [--command T:FORWARD:SIDE:TURN] [--hold-heading] [--goal X,Y,Z]
 *           [--json PATH] [--stop-on-failure] [--no-rt] [--trajectory FILE] [--fps N]
 *           [--bench [REPEATS]] [--view [--frames N] [--screenshot FILE]] [--quiet]
 *           [--engine mujoco|bullet] [--conventions FILE]
 *
 * The physics sits behind harness_engine.h (MuJoCo: harness_mujoco.c; Bullet, in the
 * harness-bullet build only: harness_bullet.cpp); everything here reads mjData, which every
 * engine keeps current.
 */
#define _GNU_SOURCE /* realpath, readlink, setenv */

#include "harness.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ont_sim.h" /* ONT_PASSIVE_SPRING: the trainer's spring constant */

#define HS_VIEW_RING (1L << 18)

/* --- set up ---------------------------------------------------------------------------- */

/* s = the model (rates, springs, scales), the character, the engine, the tasks, mask and pushes of O, reset */
static int setup(hs_sim* s, const hs_options* o, char* notes[], int* nnotes) {
  memset(s, 0, sizeof(*s));
  char err[1000] = "";
  s->m = mj_loadXML(o->model, NULL, err, sizeof(err));
  if (!s->m) {
    fprintf(stderr, "harness: --model %s: %s\n", o->model, err[0] ? err : "could not load");
    return 2;
  }
  mjModel* m = s->m;
  if (harness_passive_springs)
    for (mjtSize j = 0; j < m->njnt; j++)
      if (m->jnt_type[j] == mjJNT_HINGE) m->jnt_stiffness[j] = ONT_PASSIVE_SPRING;
  if (fabs(m->opt.timestep * o->physics_hz - 1.0) > 1e-9) m->opt.timestep = 1.0 / o->physics_hz;
  if (ont_character_init(&s->c, m, err, sizeof(err)) != 0) {
    fprintf(stderr, "harness: --model %s: %s\n", o->model, err);
    return 2;
  }
  if (CTL_MOTOR_LAYER && (!s->c.nmuscle || s->c.muscle_general)) {
    fprintf(stderr, "harness: --model %s: the controller drives an evolved lower motor layer, which needs a muscle "
            "model with one antagonist pair per hinge\n", o->model);
    return 2;
  }
  if (s->c.ndof != CTL_NJOINT) {
    fprintf(stderr, "harness: --model %s: %d actuated joints, but the controller drives %d (%s ... %s): "
            "the model does not match the controller\n", o->model, s->c.ndof, CTL_NJOINT, ctl_joint_names[0],
            ctl_joint_names[CTL_NJOINT - 1]);
    return 2;
  }
  for (int a = 0; a < CTL_NJOINT; a++) {
    int jnt = -1; /* the hinge of DoF a: its motor's joint, or in a muscle model the a-th hinge */
    for (mjtSize j = 0; j < m->njnt && jnt < 0; j++)
      if (m->jnt_type[j] == mjJNT_HINGE && m->jnt_qposadr[j] == s->c.qpos[a]) jnt = (int)j;
    const char* jn = jnt >= 0 ? mj_id2name(m, mjOBJ_JOINT, jnt) : NULL;
    if (!jn || strcmp(jn, ctl_joint_names[a]) != 0) {
      fprintf(stderr, "harness: --model %s: %s %d drives joint '%s', but the controller's joint %d is "
              "'%s': the model does not match the controller\n", o->model, s->c.nmuscle ? "DoF" : "actuator", a,
              jn ? jn : "(unnamed)", a, ctl_joint_names[a]);
      return 2;
    }
  }
  for (int a = 0; a < s->c.nmuscle; a++) { /* the generated layer's copy of the muscles */
    const ont_muscle* mu = &s->c.muscle[a];
    ctl_muscle* g = &s->muscle[a];
    g->dof = mu->dof;
    g->coef = mu->coef;
    g->acc0 = mu->acc0;
    for (int k = 0; k < 2; k++) g->lengthrange[k] = mu->lengthrange[k];
    for (int k = 0; k < 9; k++) g->prm[k] = mu->prm[k];
    for (int k = 0; k < 3; k++) g->dynprm[k] = mu->dynprm[k];
  }
  s->d = mj_makeData(m);
  if (!s->d) {
    fprintf(stderr, "harness: could not allocate mjData\n");
    return 1;
  }
  if (o->mass_scale != 1.0 || o->friction_scale != 1.0) { /* as training randomises (ont_perturb) */
    ont_perturb p;
    ont_perturb_none(&p);
    p.mass_scale = o->mass_scale;
    p.friction_scale = o->friction_scale;
    ont_perturb_model(&p, m, m, s->d); /* the character (standing height, rest) stays the model's, as in training */
  }
  s->engine = &hs_engine_mujoco;
  if (strcmp(o->engine, "bullet") == 0) {
    if (!&hs_engine_bullet) {
      fprintf(stderr, "harness: --engine bullet: this binary was built without Bullet; `ontogeny harness RUN "
              "--engine bullet` builds harness-bullet (Debian: libbullet-dev)\n");
      return 2;
    }
    if (s->c.muscle_general) { /* harness_muscle_sim.h: fixed tendons only */
      fprintf(stderr, "harness: --engine bullet: --model %s has muscles on spatial tendons; the Bullet backend "
              "simulates muscles on fixed tendons only (a path's moment arms are not done for it)\n", o->model);
      return 2;
    }
    s->engine = &hs_engine_bullet;
  }
  s->eng = s->engine->create(m, err, sizeof(err));
  if (!s->eng) {
    fprintf(stderr, "harness: --engine %s: %s\n", s->engine->name, err);
    return 2;
  }
  s->dt = m->opt.timestep;
  s->every = (int)floor(o->physics_hz / o->control_hz + 0.5);
  long nstep = (long)llround(o->duration * o->physics_hz);
  if (nstep < 1) nstep = 1;
  if (nstep > 0x7fffffffL) {
    fprintf(stderr, "harness: --duration %g: too many physics steps\n", o->duration);
    return 2;
  }
  const ont_task* bases[2] = {&harness_task, &harness_fall_task};
  ont_task* tasks[2] = {&s->task, &s->fall_task};
  for (int k = 0; k < 2; k++) {
    ont_task* t = tasks[k];
    *t = *bases[k];
    t->ndof = s->c.ndof;
    t->nstep = (int)nstep;
    t->control_every = s->every;
    for (int j = 0; j < s->c.ndof; j++) t->rest[j] = s->c.rest[j];
    if (o->control_hz != CTL_CONTROL_HZ) {
      long hold = lround(harness_reach_hold_s * o->control_hz);
      t->reach_hold_frames = hold < 1 ? 1 : (int)hold;
    }
    if (ont_task_check(t, &s->c, err, sizeof(err)) != 0) {
      fprintf(stderr, "harness: the %s task: %s\n", k ? "fall" : "training", err);
      return 2;
    }
  }
  uint32_t mask = CTL_MASK_ALL, off = 0;
  if (o->modules && hs_module_mask(o->modules, &mask)) return 2;
  if (o->without && hs_module_mask(o->without, &off)) return 2;
  s->mask = mask & ~off;
  for (int k = 0; k < o->npush; k++) {
    const hs_push_text* p = &o->push[k];
    int body = mj_name2id(m, mjOBJ_BODY, p->body);
    if (body < 0) {
      fprintf(stderr, "harness: --push: the model has no body named '%s' (bodies:", p->body);
      for (mjtSize b = 1; b < m->nbody; b++) fprintf(stderr, " %s", mj_id2name(m, mjOBJ_BODY, (int)b));
      fprintf(stderr, ")\n");
      return 2;
    }
    hs_push* q = &s->push[s->npush++];
    q->body = body;
    for (int i = 0; i < 3; i++) q->force[i] = p->force * p->dir[i];
    q->start = p->start;
    q->end = p->start + p->duration;
  }
#ifndef CTL_NSTEP_OFF
  if (o->ncommand || o->goal_set) {
    fprintf(stderr, "harness: %s: this controller has no stepper (controller.json's step section); %s\n",
            o->ncommand ? "--command" : "--goal",
            o->ncommand ? "a command is a velocity for the stepper to walk at" : "it cannot walk to a goal");
    return 2;
  }
#endif
#ifndef CTL_NSTEP_OFF
  if (o->stepper_off) {
    fprintf(stderr, "harness: --stepper-off: this controller has no stepper (controller.json's step section)\n");
    return 2;
  }
#endif
  if (o->hold_heading && !o->ncommand && !o->view) {
    fprintf(stderr, "harness: --hold-heading holds the heading of a --command schedule or the viewer's; give --command or --view too\n");
    return 2;
  }
  if (o->goal_set && o->ncommand) {
    fprintf(stderr, "harness: --goal with --command: the goal sets the command every tick; give one of them\n");
    return 2;
  }
  s->goal_set = o->goal_set;
  s->hold_heading = o->hold_heading;
  s->stepper_off = o->stepper_off;
  for (int k = 0; k < 3; k++) s->goal[k] = o->goal[k];
  s->ncommand = o->ncommand;
  for (int k = 0; k < o->ncommand; k++)
    for (int i = 0; i < 4; i++) s->command[k][i] = o->command[k][i];
  if (o->physics_hz != CTL_PHYSICS_HZ || o->control_hz != CTL_CONTROL_HZ) {
    char trained[100];
    snprintf(trained, sizeof(trained), "physics %g Hz, control %g Hz", CTL_PHYSICS_HZ, CTL_CONTROL_HZ);
    hs_add_note(notes, nnotes, "rates other than the trained ones (%s): the controller's gains and training's "
                "figures are for those%s", trained, "");
  }
  char given[PATH_MAX], trained_model[PATH_MAX];
  if (!realpath(o->model, given) || !realpath(harness_model_path, trained_model) || strcmp(given, trained_model) != 0)
    hs_add_note(notes, nnotes, "model %s is not the one the controller was trained on (%s)", o->model,
                harness_model_path);
  hs_reset(s);
  return 0;
}

/* --- allocation counting: re-run under the interposer when it was not preloaded --------- */

/* this program again under LD_PRELOAD=harness_malloc.so (beside the binary), once; returns if it cannot */
static void preload_counter(int argc, char** argv) {
  (void)argc;
  if (harness_malloc_calls || getenv("HARNESS_NO_PRELOAD")) return;
  char exe[4096];
  ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 64);
  if (n <= 0) return;
  exe[n] = '\0';
  char* slash = strrchr(exe, '/');
  if (!slash) return;
  strcpy(slash + 1, "harness_malloc.so");
  if (access(exe, R_OK) != 0) return;
  const char* old = getenv("LD_PRELOAD");
  char value[8192];
  snprintf(value, sizeof(value), "%s%s%s", exe, old && *old ? ":" : "", old ? old : "");
  setenv("LD_PRELOAD", value, 1);
  setenv("HARNESS_NO_PRELOAD", "1", 1); /* once: no loop if the preload does not take */
  execv("/proc/self/exe", argv);
  /* exec failed: go on without counting */
}

/* --- main ------------------------------------------------------------------------------ */

/* parse, set up, run (headless, paced, or in the viewer), summarise, benchmark, report; the exit status */
int main(int argc, char** argv) {
  preload_counter(argc, argv);
  hs_options o;
  int rc = hs_parse_args(argc, argv, &o);
  if (rc) return rc < 0 ? 0 : rc;
  static hs_sim sim;
  hs_sim* s = &sim;
  char* notes[HS_MAX_NOTES];
  int nnotes = 0;
  if ((rc = setup(s, &o, notes, &nnotes)) != 0) return rc;
  if (o.conventions) {
    if (!s->engine->conventions) {
      fprintf(stderr, "harness: --conventions: engine %s has no convention checks (they compare an engine with "
              "MuJoCo)\n", s->engine->name);
      return 2;
    }
    FILE* f = fopen(o.conventions, "w");
    if (!f) {
      fprintf(stderr, "harness: --conventions %s: %s\n", o.conventions, strerror(errno));
      return 1;
    }
    int bad = s->engine->conventions(s->m, f);
    fclose(f);
    return bad ? 1 : 0;
  }
  if (o.view && !harness_view) {
    fprintf(stderr, "harness: this binary was built without the viewer (no GLFW when it was built); "
            "install libglfw3-dev (make setup does where it can) and run `ontogeny harness RUN --view`, "
            "which builds harness-view\n");
    return 2;
  }
  long nstep = s->task.nstep;
  hs_record rec;
  memset(&rec, 0, sizeof(rec));
  long cap = o.view ? ((o.duration_set && nstep < HS_VIEW_RING) ? nstep : HS_VIEW_RING) : nstep;
  long ccap = cap / s->every + 1;
  if (hs_samples_alloc(&rec.controller, cap) || hs_samples_alloc(&rec.physics, cap) || hs_samples_alloc(&rec.tick, cap) ||
      hs_samples_alloc(&rec.wake, o.realtime ? cap : 1) || hs_samples_alloc(&rec.network, ccap) ||
      hs_samples_alloc(&rec.sensors, ccap)) {
    fprintf(stderr, "harness: out of memory for %ld ticks of samples (--duration %g)\n", cap, o.duration);
    return 1;
  }
  if (o.bench) {
    s->ctrl_log_steps = nstep;
    s->ctrl_log = (double*)calloc((size_t)nstep * (size_t)s->m->nu, sizeof(double));
    if (!s->ctrl_log) {
      fprintf(stderr, "harness: out of memory for the benchmark's torque log\n");
      return 1;
    }
  }
  hs_trajectory tr;
  memset(&tr, 0, sizeof(tr));
  if (o.trajectory && !o.view) {
    tr.rows = (long)ceil(o.duration * (double)o.fps) + 2;
    tr.cols = 6 + (long)s->m->nq;
    tr.every_t = 1.0 / (double)o.fps;
    tr.v = (double*)calloc((size_t)(tr.rows * tr.cols), sizeof(double));
    if (!tr.v) {
      fprintf(stderr, "harness: out of memory for the trajectory\n");
      return 1;
    }
  } else if (o.trajectory) {
    hs_add_note(notes, &nnotes, "--trajectory is not written with --view%s%s", "", "");
  }
  hs_report r;
  memset(&r, 0, sizeof(r));
  r.o = &o;
  r.rt.slack_ns = -1;
  r.steal_ms = -1.0;
  int reason = 0;
  if (o.view) {
    hs_view_opts vo = {o.duration_set ? o.duration : 0.0, (int)o.frames, o.screenshot, o.width, o.height,
                       o.stop_on_failure};
    char err[1000] = "";
    if (harness_view(s, &vo, &rec, err, sizeof(err)) != 0) {
      fprintf(stderr, "harness: --view: %s\n", err);
      return 1;
    }
    r.mode = "view";
    r.end = s->diverged ? "diverged" : "window closed";
    r.view_frames = rec.view_frames;
    if (rec.allocations < 0) hs_add_note(notes, &nnotes, "allocations not counted (harness_malloc.so not preloaded)%s%s", "", "");
    else hs_add_note(notes, &nnotes, "with --view, allocations count the simulation ticks only (the window and "
                     "the GL driver allocate between them)%s%s", "", "");
  } else {
    if (o.realtime && !o.no_rt) hs_rt_enter(&r.rt, notes, &nnotes);
    else if (o.realtime) hs_add_note(notes, &nnotes, "--no-rt: normal priority, memory not locked%s%s", "", "");
    double steal0 = hs_steal_ms();
    reason = hs_run_loop(s, nstep, &o, &rec, &tr);
    double steal1 = hs_steal_ms();
    if (o.realtime && !o.no_rt) hs_rt_leave(&r.rt);
    r.steal_ms = steal0 >= 0 && steal1 >= 0 ? steal1 - steal0 : -1.0;
    if (r.steal_ms > 0.01 * (double)rec.wall_ns * 1e-6 + 10.0 || (r.steal_ms > 0 && rec.misses > 0)) {
      char text[120];
      snprintf(text, sizeof(text), "%.0f ms", r.steal_ms);
      hs_add_note(notes, &nnotes, "the hypervisor took %s of CPU time from this machine during the run (steal "
                  "time): ticks it delayed show as latency and misses%s", text, "");
    }
    r.mode = o.realtime ? "realtime" : "fast";
    r.end = reason ? hs_reason_names[reason] : "done";
    if (reason && reason != ONT_END_DIVERGED) r.end = "failure";
    if (rec.allocations < 0)
      hs_add_note(notes, &nnotes, "allocations not counted: harness_malloc.so was not preloaded (it is when it "
                  "sits beside the binary)%s%s", "", "");
  }
  r.steps = s->step;
  r.nstep = nstep;
  r.sim_s = (double)s->step * s->dt;
  r.wall_s = (double)rec.wall_ns * 1e-9;
  r.misses = rec.misses;
  r.overruns = rec.overruns;
  r.allocations = rec.allocations;
  r.have_wake = o.realtime;
  r.controller = hs_summarise(&rec.controller);
  r.network = hs_summarise(&rec.network);
  r.sensors = hs_summarise(&rec.sensors);
  r.physics = hs_summarise(&rec.physics);
  r.tick = hs_summarise(&rec.tick);
  r.wake = hs_summarise(&rec.wake);
  /* training's figures: finished with the reason training would give (ONT_DONE when the run
   * went its full length, whatever fired on the way: then they are the whole run's figures) */
  int finish_reason = (o.stop_on_failure || reason == ONT_END_DIVERGED) ? reason : ONT_DONE;
  ont_objectives final = s->obj;
  r.res = ont_objectives_finish(&final, finish_reason);
  ont_result res = *r.res;
  r.res = &res;
  if (s->fall && !o.stop_on_failure)
    hs_add_note(notes, &nnotes, "the character fell (%s) and the run went on; training would have ended there%s",
                hs_reason_names[s->fall], "");
  if (s->bad_status)
    hs_add_note(notes, &nnotes, "the controller refused some inputs (non-finite sensors): torques were 0 then%s%s", "", "");
  /* the final state of the run, before the benchmark reuses the simulation */
  mjData* keep = mj_copyData(NULL, s->m, s->d);
  hs_sim snapshot = *s;
  if (o.bench && !o.view) {
    hs_bench(s, nstep, &o, &rec, &r);
    *s = snapshot;
    mj_copyData(s->d, s->m, keep);
  }
  r.notes = notes;
  r.nnotes = nnotes;
  if (o.trajectory && tr.v && hs_write_npy(o.trajectory, &tr)) return 1;
  if (!o.quiet) hs_print_table(&r, s);
  if (o.json && hs_write_json(o.json, &r, s)) return 1;
  mj_deleteData(keep);
  return 0;
}
