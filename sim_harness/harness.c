/* harness.c: the generated controller driving the humanoid through MuJoCo's C API at a fixed
 * rate, as fast as possible or paced against the wall clock, with a timing and behaviour
 * report (a table on stdout, JSON with --json). See harness.h and README.md ("Harness").
 *
 *   harness [--duration S] [--physics-hz HZ] [--control-hz HZ] [--realtime] [--modules LIST]
 *           [--without LIST] [--push BODY:FORCE:DX,DY,DZ:START:DURATION] [--model FILE]
 *           [--json PATH] [--stop-on-failure] [--no-rt] [--trajectory FILE] [--fps N]
 *           [--bench [REPEATS]] [--view [--frames N] [--screenshot FILE]] [--quiet]
 *           [--engine mujoco|bullet] [--conventions FILE]
 *
 * The physics sits behind harness_engine.h (MuJoCo: harness_mujoco.c; Bullet, in the
 * harness-bullet build only: harness_bullet.cpp); everything here reads mjData, which every
 * engine keeps current.
 */
#define _GNU_SOURCE /* clock_nanosleep, mlockall, sched_setscheduler, prctl */

#include "harness.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>
#include <unistd.h>

#include "ont_sim.h" /* ONT_PASSIVE_SPRING: the trainer's spring constant */

#define HS_REPORT_FORMAT "ontogeny-harness-report"
#define HS_REPORT_VERSION 1
#define HS_VIEW_RING (1L << 18)
#define HS_MAX_NOTES 16

static const char* const reason_names[] = {"done", "pose", "com_low", "foot_high", "feet_apart",
                                           "arm", "diverged", "bad_network"};
static const char* const objective_names[ONT_NOBJ] = {"rest", "rest_end", "com", "feet", "reach", "torque"};

static const char usage[] =
    "usage: harness [options]   (the generated controller against MuJoCo or Bullet, see README \"Harness\")\n"
    "  --duration S          simulated seconds (default 10; with --view: until the window closes)\n"
    "  --physics-hz HZ       physics rate (default: the controller's)\n"
    "  --control-hz HZ       control rate, a whole divisor of the physics rate (default: the controller's)\n"
    "  --realtime            pace every physics step against the wall clock (absolute deadlines,\n"
    "                        SCHED_FIFO, mlockall and 1 ns timer slack where permitted);\n"
    "                        default: as fast as possible\n"
    "  --modules LIST        modules on, comma-separated names or 'all' (default all)\n"
    "  --without LIST        modules off (after --modules)\n"
    "  --push SPEC           BODY:FORCE:DX,DY,DZ:START:DURATION, e.g. thorax:150:1,0,0:2:0.2 (N, world\n"
    "                        direction, s, s) on the body's centre of mass; repeatable\n"
    "  --engine NAME         mujoco (default) or bullet (Bullet's btMultiBody; the harness-bullet build)\n"
    "  --conventions FILE    check the engine's conventions against MuJoCo's (JSON into FILE), then exit\n"
    "  --model FILE          MJCF file (default: the model the controller was trained on)\n"
    "  --mass-scale K        every body's mass and inertia times K (training's randomize.mass_scale)\n"
    "  --friction-scale K    every geom's sliding friction times K (training's randomize.friction_scale)\n"
    "  --json PATH           write the report as JSON (keys: README \"Harness\")\n"
    "  --stop-on-failure     end at the first failure rule of the training task, as training does\n"
    "  --no-rt               --realtime without SCHED_FIFO, mlockall and timer slack\n"
    "  --trajectory FILE     write time, reach state, mask, goal and qpos at --fps as .npy\n"
    "  --fps N               trajectory frames per second (default 30)\n"
    "  --bench [REPEATS]     also run plain mj_step on the same torques; best of REPEATS (default 5)\n"
    "  --view                open the GLFW viewer (the harness-view build)\n"
    "  --frames N            with --view: close after N frames\n"
    "  --screenshot FILE     with --view and --frames: save the last frame as PNG\n"
    "  --size WxH            viewer window size (default 1280x800)\n"
    "  --quiet               no table on stdout\n"
    "  --help                this text\n";

/* --- small helpers ------------------------------------------------------------------- */

int64_t hs_now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

static uint32_t clamp_ns(int64_t ns) {
  return ns < 0 ? 0u : (ns > (int64_t)UINT32_MAX ? UINT32_MAX : (uint32_t)ns);
}

void hs_sample(hs_samples* s, uint32_t v) {
  if (!s->v) return;
  s->v[s->i] = v;
  if (++s->i == s->cap) s->i = 0; /* a ring: the last cap samples */
  s->n++;
}

static int fail(const char* fmt, const char* a, const char* b) {
  fprintf(stderr, "harness: ");
  fprintf(stderr, fmt, a, b);
  fprintf(stderr, "\n");
  return 2;
}

static int parse_double(const char* text, double* out) {
  char* end;
  errno = 0;
  double v = strtod(text, &end);
  if (end == text || *end || errno || !isfinite(v)) return -1;
  *out = v;
  return 0;
}

static int parse_long(const char* text, long* out) {
  char* end;
  errno = 0;
  long v = strtol(text, &end, 10);
  if (end == text || *end || errno) return -1;
  *out = v;
  return 0;
}

/* --- the simulation ------------------------------------------------------------------ */

void hs_reset(hs_sim* s) {
  mj_resetDataKeyframe(s->m, s->d, s->c.rest_key);
  s->engine->reset(s->eng, s->m, s->d);
  ctl_init(&s->ctl);
  s->ctl.mask = s->mask;
  ont_objectives_reset(&s->obj, &s->task, s->c.rest_hand);
  ont_objectives_reset(&s->fall_obj, &s->fall_task, s->c.rest_hand);
  s->step = 0;
  s->failure = s->fall = s->diverged = 0;
  s->failure_step = s->fall_step = -1;
  s->status = CTL_OK;
  s->bad_status = 0;
  s->hand_travel = 0.0;
  s->pushing = 0;
}

static void apply_pushes(hs_sim* s) {
  s->pushing = ont_push_apply(s->push, s->npush, (double)s->step * s->dt, s->d);
}

/* the generated contract's body as runtime_c's (the same fields: both sense with templates_sensing's CORE) */
static void body_points(const ctl_body* c, ont_body* b) {
  for (int k = 0; k < 3; k++) {
    b->com[k] = c->com[k], b->com_vel[k] = c->com_vel[k], b->pelvis_pos[k] = c->pelvis_pos[k];
    b->pelvis_x[k] = c->pelvis_x[k], b->sole_r[k] = c->sole_r[k], b->sole_l[k] = c->sole_l[k];
    b->hand_r[k] = c->hand_r[k];
    b->pelvis_z[k] = c->pelvis_z[k], b->pelvis_angvel[k] = c->pelvis_angvel[k];
  }
}

int hs_step(hs_sim* s, int stop_on_failure) {
  const mjModel* m = s->m;
  mjData* d = s->d;
  const int n = s->c.ndof;
  if (s->npush) apply_pushes(s);
  int64_t t0 = hs_now();
  s->engine->sense(s->eng, m, d);
  int64_t t1 = hs_now(), t2 = t1;
  s->control_tick = 0;
  s->t_sensors = s->t_network = 0;
  if (s->step % s->every == 0) { /* a control tick: ont_episode_run's order */
    s->control_tick = 1;
    ctl_body body; /* an engine with its own kinematics: its points, through the generated sensing */
    if (s->engine->body) {
      s->engine->body(s->eng, m, &s->c, &body);
      ont_body b;
      body_points(&body, &b);
      ont_character_measure_body(&s->c, m, d, &b, &s->frame);
    } else {
      ont_character_measure(&s->c, m, d, &s->frame);
    }
    int reason = ont_objectives_frame(&s->obj, &s->frame);
    int fall = ont_objectives_frame(&s->fall_obj, &s->frame);
    double hx = s->frame.hand[0] - s->c.rest_hand[0], hy = s->frame.hand[1] - s->c.rest_hand[1],
           hz = s->frame.hand[2] - s->c.rest_hand[2], travel = sqrt(hx * hx + hy * hy + hz * hz);
    if (travel > s->hand_travel) s->hand_travel = travel;
    if (fall && !s->fall) s->fall = fall, s->fall_step = s->step;
    if (reason && !s->failure) s->failure = reason, s->failure_step = s->step;
    if (reason && stop_on_failure) {
      s->t_end = hs_now();
      s->t_sensors = clamp_ns(s->t_end - t1);
      s->t_physics = clamp_ns(t1 - t0);
      s->t_tick = clamp_ns(s->t_end - t0);
      s->t_pd = s->t_controller = 0;
      return reason;
    }
    if (s->engine->body) ctl_sense(&body, ont_objectives_reach_input(&s->obj), s->in);
    else ont_character_inputs(&s->c, m, d, ont_objectives_reach_input(&s->obj), s->in);
    int64_t ts = hs_now();
    s->status = ctl_control_step(&s->ctl, s->in);
    if (s->status != CTL_OK) s->bad_status++;
    t2 = hs_now();
    s->t_sensors = clamp_ns(ts - t1);
    s->t_network = clamp_ns(t2 - ts);
  }
  for (int j = 0; j < n; j++) {
    s->theta[j] = d->qpos[s->c.qpos[j]];
    s->dtheta[j] = d->qvel[s->c.dof[j]];
  }
  ctl_physics_step(&s->ctl, s->theta, s->dtheta, s->tau);
  const double* ctrl = s->tau;
  if (s->c.nmuscle) { /* the generated muscle layer: torques -> excitations */
    for (int a = 0; a < s->c.nmuscle; a++) s->act[a] = d->act[s->c.muscle_act[a]];
    if (s->c.muscle_general) { /* muscles spanning several DoF: the moment arms of this state */
      ont_character_moments(&s->c, m, d, s->mom_rownnz, s->mom_rowadr, s->mom_colind, s->mom);
      ctl_muscle_solve(s->muscle, s->c.nmuscle, d->actuator_length, d->actuator_velocity, s->mom_rownnz,
                       s->mom_rowadr, s->mom_colind, s->mom, s->tau, s->act, m->opt.timestep, &s->muscle_work,
                       s->excite);
    } else {
      ctl_muscle_excitations(s->muscle, s->c.nmuscle, s->c.muscle_pos, s->c.muscle_neg, s->tau, s->theta,
                             s->dtheta, s->act, m->opt.timestep, s->excite);
    }
    ctrl = s->excite;
  }
  int64_t t3 = hs_now();
  s->engine->apply_torques(s->eng, m, d, ctrl);
  if (s->ctrl_log && s->step < s->ctrl_log_steps)
    for (mjtSize j = 0; j < m->nu; j++) s->ctrl_log[s->step * m->nu + j] = ctrl[j];
  ont_objectives_torque(&s->obj, s->tau, n);
  s->engine->step(s->eng, m, d);
  int64_t t4 = hs_now();
  s->t_pd = clamp_ns(t3 - t2);
  s->t_controller = s->t_network + s->t_pd;
  s->t_physics = clamp_ns((t1 - t0) + (t4 - t3));
  s->t_tick = clamp_ns(t4 - t0);
  s->t_end = t4;
  s->step++;
  if (ont_diverged(m, d)) {
    s->diverged = 1;
    return ONT_END_DIVERGED;
  }
  return 0;
}

void hs_toggle_reach(hs_sim* s) {
  if (!s->task.reach) return;
  ont_objectives_toggle(&s->obj);
}

void hs_goal_world(const hs_sim* s, double out[3]) {
  ont_body b;
  double fwd[2], left[2];
  ont_character_body(&s->c, s->d, &b);
  ont_sense_heading(b.pelvis_x, fwd, left);
  ont_sense_from_heading(b.pelvis_pos, fwd, left, s->obj.goal, out);
}

/* --- options ------------------------------------------------------------------------- */

typedef struct push_text_ {
  char body[128];
  double force, dir[3], start, duration;
} push_text;

typedef struct opts_ {
  double duration, physics_hz, control_hz, mass_scale, friction_scale;
  int duration_set;
  int realtime, no_rt, stop_on_failure, quiet, view, bench;
  long frames, fps;
  const char *modules, *without, *model, *json, *trajectory, *screenshot, *engine, *conventions;
  int width, height;
  int npush;
  push_text push[HS_MAX_PUSH];
} opts;

static int parse_push(const char* text, push_text* p) {
  char buf[512];
  if (strlen(text) >= sizeof(buf)) return -1;
  strcpy(buf, text);
  char* field[5];
  int nf = 0;
  char* save = NULL;
  for (char* tok = strtok_r(buf, ":", &save); tok && nf < 6; tok = strtok_r(NULL, ":", &save)) {
    if (nf == 5) return -1;
    field[nf++] = tok;
  }
  if (nf != 5 || strlen(field[0]) >= sizeof(p->body)) return -1;
  strcpy(p->body, field[0]);
  char* comps[3];
  int nc = 0;
  char* save2 = NULL;
  for (char* tok = strtok_r(field[2], ",", &save2); tok; tok = strtok_r(NULL, ",", &save2)) {
    if (nc == 3) return -1;
    comps[nc++] = tok;
  }
  if (nc != 3) return -1;
  for (int i = 0; i < 3; i++)
    if (parse_double(comps[i], &p->dir[i])) return -1;
  if (parse_double(field[1], &p->force) || parse_double(field[3], &p->start) ||
      parse_double(field[4], &p->duration))
    return -1;
  double nrm = sqrt(p->dir[0] * p->dir[0] + p->dir[1] * p->dir[1] + p->dir[2] * p->dir[2]);
  if (!(nrm > 0) || p->force < 0 || p->start < 0 || !(p->duration > 0)) return -1;
  for (int i = 0; i < 3; i++) p->dir[i] /= nrm;
  return 0;
}

/* Returns 0, or the exit status after a message (1 for --help's 0 is returned as -1). */
static int parse_args(int argc, char** argv, opts* o) {
  memset(o, 0, sizeof(*o));
  o->duration = 10.0;
  o->physics_hz = CTL_PHYSICS_HZ;
  o->control_hz = CTL_CONTROL_HZ;
  o->fps = 30;
  o->width = 1280, o->height = 800;
  o->model = harness_model_path;
  o->engine = "mujoco";
  o->mass_scale = o->friction_scale = 1.0;
  for (int i = 1; i < argc; i++) {
    char name[64];
    const char* arg = argv[i];
    const char* value = NULL;
    const char* eq = strchr(arg, '=');
    if (strncmp(arg, "--", 2) != 0 || strlen(arg) >= sizeof(name))
      return fail("unexpected argument '%s' (options start with --; see --help)%s", arg, "");
    if (eq && (size_t)(eq - arg) < sizeof(name)) {
      memcpy(name, arg, (size_t)(eq - arg));
      name[eq - arg] = '\0';
      value = eq + 1;
    } else {
      strcpy(name, arg);
    }
#define FLAG(n) (strcmp(name, n) == 0)
#define NEED()                                                                         \
  do {                                                                                 \
    if (!value) {                                                                      \
      if (i + 1 >= argc) return fail("option %s needs a value (see --help)%s", name, ""); \
      value = argv[++i];                                                               \
    }                                                                                  \
  } while (0)
    if (FLAG("--help") || FLAG("-h")) {
      fputs(usage, stdout);
      return -1;
    } else if (FLAG("--duration")) {
      NEED();
      if (parse_double(value, &o->duration) || !(o->duration > 0))
        return fail("--duration %s: expected a number of seconds > 0%s", value, "");
      o->duration_set = 1;
    } else if (FLAG("--physics-hz")) {
      NEED();
      if (parse_double(value, &o->physics_hz) || !(o->physics_hz > 0))
        return fail("--physics-hz %s: expected a rate in Hz > 0%s", value, "");
    } else if (FLAG("--mass-scale") || FLAG("--friction-scale")) {
      int mass = FLAG("--mass-scale");
      NEED();
      double* v = mass ? &o->mass_scale : &o->friction_scale;
      if (parse_double(value, v) || !(*v > 0))
        return fail("%s %s: expected a scale > 0", mass ? "--mass-scale" : "--friction-scale", value);
    } else if (FLAG("--control-hz")) {
      NEED();
      if (parse_double(value, &o->control_hz) || !(o->control_hz > 0))
        return fail("--control-hz %s: expected a rate in Hz > 0%s", value, "");
    } else if (FLAG("--realtime")) {
      o->realtime = 1;
    } else if (FLAG("--no-rt")) {
      o->no_rt = 1;
    } else if (FLAG("--stop-on-failure")) {
      o->stop_on_failure = 1;
    } else if (FLAG("--quiet")) {
      o->quiet = 1;
    } else if (FLAG("--view")) {
      o->view = 1;
    } else if (FLAG("--bench")) {
      o->bench = 5;
      long r;
      if (value) {
        if (parse_long(value, &r) || r < 1 || r > 1000) return fail("--bench %s: expected a repeat count 1-1000%s", value, "");
        o->bench = (int)r;
      } else if (i + 1 < argc && parse_long(argv[i + 1], &r) == 0) {
        if (r < 1 || r > 1000) return fail("--bench %s: expected a repeat count 1-1000%s", argv[i + 1], "");
        o->bench = (int)r;
        i++;
      }
    } else if (FLAG("--modules")) {
      NEED();
      o->modules = value;
    } else if (FLAG("--without")) {
      NEED();
      o->without = value;
    } else if (FLAG("--engine")) {
      NEED();
      if (strcmp(value, "mujoco") != 0 && strcmp(value, "bullet") != 0)
        return fail("--engine %s: expected mujoco or bullet%s", value, "");
      o->engine = value;
    } else if (FLAG("--conventions")) {
      NEED();
      o->conventions = value;
    } else if (FLAG("--model")) {
      NEED();
      o->model = value;
    } else if (FLAG("--json")) {
      NEED();
      o->json = value;
    } else if (FLAG("--trajectory")) {
      NEED();
      o->trajectory = value;
    } else if (FLAG("--screenshot")) {
      NEED();
      o->screenshot = value;
    } else if (FLAG("--fps")) {
      NEED();
      if (parse_long(value, &o->fps) || o->fps < 1 || o->fps > 10000)
        return fail("--fps %s: expected frames per second, 1-10000%s", value, "");
    } else if (FLAG("--frames")) {
      NEED();
      if (parse_long(value, &o->frames) || o->frames < 1)
        return fail("--frames %s: expected a number of frames >= 1%s", value, "");
    } else if (FLAG("--size")) {
      NEED();
      if (sscanf(value, "%dx%d", &o->width, &o->height) != 2 || o->width < 16 || o->height < 16 ||
          o->width > 8192 || o->height > 8192)
        return fail("--size %s: expected WIDTHxHEIGHT, e.g. 1280x800%s", value, "");
    } else if (FLAG("--push")) {
      NEED();
      if (o->npush >= HS_MAX_PUSH) return fail("--push %s: at most 32 pushes%s", value, "");
      if (parse_push(value, &o->push[o->npush]))
        return fail("--push %s: expected BODY:FORCE:DX,DY,DZ:START:DURATION (N >= 0, a non-zero "
                    "direction, s >= 0, s > 0), e.g. thorax:150:1,0,0:2:0.2%s", value, "");
      o->npush++;
    } else {
      return fail("unknown option '%s' (see --help)%s", name, "");
    }
#undef FLAG
#undef NEED
  }
  double ratio = o->physics_hz / o->control_hz;
  if (fabs(ratio - floor(ratio + 0.5)) > 1e-9 || floor(ratio + 0.5) < 1) {
    fprintf(stderr, "harness: --control-hz %g does not divide --physics-hz %g: the control rate must be a "
            "whole divisor of the physics rate\n", o->control_hz, o->physics_hz);
    return 2;
  }
  if (o->view && o->realtime) return fail("--view runs against the wall clock already; drop --realtime%s%s", "", "");
  if (o->view && o->bench) return fail("--bench times the headless loop; drop --view%s%s", "", "");
  if (o->bench && strcmp(o->engine, "mujoco") != 0)
    return fail("--bench replays the torques through plain mj_step; it is for --engine mujoco (the report's "
                "physics_ns times any engine)%s%s", "", "");
  if (o->bench && o->realtime) return fail("--bench runs as fast as possible; drop --realtime%s%s", "", "");
  if ((o->screenshot || o->frames) && !o->view) return fail("--frames and --screenshot need --view%s%s", "", "");
  if (o->screenshot && !o->frames) return fail("--screenshot needs --frames N (the frame to save)%s%s", "", "");
  return 0;
}

static int module_mask(const char* list, uint32_t* mask) {
  char buf[1024];
  *mask = 0;
  if (strcmp(list, "all") == 0) {
    *mask = CTL_MASK_ALL;
    return 0;
  }
  if (strlen(list) >= sizeof(buf)) return -1;
  strcpy(buf, list);
  char* save = NULL;
  for (char* tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    int found = -1;
    for (int k = 0; k < CTL_NMODULE; k++)
      if (strcmp(tok, ctl_module_names[k]) == 0) found = k;
    if (found < 0) {
      char names[1024] = "";
      for (int k = 0; k < CTL_NMODULE; k++) {
        if (k) strncat(names, ", ", sizeof(names) - strlen(names) - 1);
        strncat(names, ctl_module_names[k], sizeof(names) - strlen(names) - 1);
      }
      fprintf(stderr, "harness: no module named '%s'; the controller has %s\n", tok, names);
      return -1;
    }
    *mask |= ctl_module_bits[found];
  }
  return 0;
}

/* --- set up ---------------------------------------------------------------------------- */

static void add_note(char* notes[], int* n, const char* fmt, const char* a, const char* b);

static int setup(hs_sim* s, const opts* o, char* notes[], int* nnotes) {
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
    if (s->c.nmuscle) {
      fprintf(stderr, "harness: --engine bullet: --model %s has muscles; the Bullet backend drives torque motors "
              "only\n", o->model);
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
  if (o->modules && module_mask(o->modules, &mask)) return 2;
  if (o->without && module_mask(o->without, &off)) return 2;
  s->mask = mask & ~off;
  for (int k = 0; k < o->npush; k++) {
    const push_text* p = &o->push[k];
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
  if (o->physics_hz != CTL_PHYSICS_HZ || o->control_hz != CTL_CONTROL_HZ) {
    char trained[100];
    snprintf(trained, sizeof(trained), "physics %g Hz, control %g Hz", CTL_PHYSICS_HZ, CTL_CONTROL_HZ);
    add_note(notes, nnotes, "rates other than the trained ones (%s): the controller's gains and training's "
             "figures are for those%s", trained, "");
  }
  char given[PATH_MAX], trained_model[PATH_MAX];
  if (!realpath(o->model, given) || !realpath(harness_model_path, trained_model) || strcmp(given, trained_model) != 0)
    add_note(notes, nnotes, "model %s is not the one the controller was trained on (%s)", o->model,
             harness_model_path);
  hs_reset(s);
  return 0;
}

/* --- the loop -------------------------------------------------------------------------- */

typedef struct rt_state_ {
  int fifo, locked;
  long slack_ns;
} rt_state;

static void add_note(char* notes[], int* n, const char* fmt, const char* a, const char* b) {
  if (*n >= HS_MAX_NOTES) return;
  char* text = (char*)malloc(400);
  if (!text) return;
  snprintf(text, 400, fmt, a, b);
  notes[(*n)++] = text;
}

static void prefault_stack(void) {
  volatile unsigned char buf[256 * 1024];
  memset((void*)buf, 0, sizeof(buf));
}

static void rt_enter(rt_state* rt, char* notes[], int* nnotes) {
  memset(rt, 0, sizeof(*rt));
  rt->slack_ns = -1;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0)
    rt->locked = 1;
  else
    add_note(notes, nnotes, "mlockall not permitted (%s): memory may page during the run%s", strerror(errno), "");
  if (prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) == 0)
    rt->slack_ns = prctl(PR_GET_TIMERSLACK, 0UL, 0UL, 0UL, 0UL);
  else
    add_note(notes, nnotes, "timer slack not set (%s): wake-ups may be up to 50 us late%s", strerror(errno), "");
  struct sched_param sp;
  memset(&sp, 0, sizeof(sp));
  sp.sched_priority = 50;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0)
    rt->fifo = 1;
  else
    add_note(notes, nnotes, "SCHED_FIFO not permitted (%s): running at normal priority, so other work on "
             "this machine can delay ticks%s", strerror(errno), "");
  prefault_stack();
}

static void rt_leave(rt_state* rt) {
  if (rt->fifo) {
    struct sched_param sp;
    memset(&sp, 0, sizeof(sp));
    sched_setscheduler(0, SCHED_OTHER, &sp);
  }
  if (rt->locked) munlockall();
}

typedef struct traj_ {
  double* v;
  long rows, cols, n;
  double next_t, every_t;
} traj;

static void traj_frame(traj* tr, const hs_sim* s) {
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

static long alloc_count(void) { return harness_malloc_calls ? harness_malloc_calls() : -1; }

/* CPU time the hypervisor took from this machine's CPUs (all of them), ms; -1 if unknown. A
 * virtual machine loses ticks to it that no scheduling policy inside can win back. */
static double steal_ms(void) {
  FILE* f = fopen("/proc/stat", "r");
  if (!f) return -1.0;
  unsigned long long v[8];
  int n = fscanf(f, "cpu %llu %llu %llu %llu %llu %llu %llu %llu", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                 &v[6], &v[7]);
  fclose(f);
  long hz = sysconf(_SC_CLK_TCK);
  return n == 8 && hz > 0 ? (double)v[7] * 1000.0 / (double)hz : -1.0;
}

/* Run nstep steps from the reset state; returns the reason the run ended (0: its length). */
static int run_loop(hs_sim* s, long nstep, const opts* o, hs_record* rec, traj* tr) {
  const int64_t period = (int64_t)llround(1e9 * s->dt);
  int reason = 0;
  rec->misses = rec->overruns = 0;
  long a0 = alloc_count();
  int64_t start = hs_now();
  int64_t deadline = start + period;
  traj_frame(tr, s);
  for (long k = 0; k < nstep; k++) {
    if (o->realtime) {
      struct timespec ts = {(time_t)(deadline / 1000000000), (long)(deadline % 1000000000)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
      }
      hs_sample(&rec->wake, clamp_ns(hs_now() - deadline));
    }
    reason = hs_step(s, o->stop_on_failure);
    hs_sample(&rec->tick, s->t_tick);
    hs_sample(&rec->physics, s->t_physics);
    hs_sample(&rec->controller, s->t_controller);
    if (s->control_tick) {
      hs_sample(&rec->network, s->t_network);
      hs_sample(&rec->sensors, s->t_sensors);
    }
    if (reason) break;
    traj_frame(tr, s);
    if (o->realtime) { /* absolute deadlines; an overrun skips the deadlines it missed */
      deadline += period;
      if (s->t_end > deadline) {
        long missed = (long)((s->t_end - deadline) / period) + 1;
        rec->misses += missed;
        rec->overruns++;
        deadline += (int64_t)missed * period;
      }
    }
  }
  rec->wall_ns = hs_now() - start;
  long a1 = alloc_count();
  rec->allocations = (a0 >= 0 && a1 >= 0) ? a1 - a0 : -1;
  return reason;
}

/* --- statistics ------------------------------------------------------------------------ */

typedef struct stats_ {
  long count;
  uint32_t p50, p99, p999, max;
  double mean;
} stats;

static int cmp_u32(const void* a, const void* b) {
  uint32_t x = *(const uint32_t*)a, y = *(const uint32_t*)b;
  return x < y ? -1 : x > y;
}

static uint32_t rank(const uint32_t* v, long n, double q) { /* nearest rank */
  long k = (long)ceil(q * (double)n) - 1;
  if (k < 0) k = 0;
  if (k >= n) k = n - 1;
  return v[k];
}

static stats summarise(hs_samples* s) {
  stats r;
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

static int samples_alloc(hs_samples* s, long cap) {
  s->n = s->i = 0;
  s->cap = cap < 1 ? 1 : cap;
  s->v = (uint32_t*)calloc((size_t)s->cap, sizeof(uint32_t));
  return s->v ? 0 : -1;
}

/* --- the report ------------------------------------------------------------------------ */

typedef struct report_ {
  const opts* o;
  const char* mode;
  const char* end;
  long steps, nstep;
  double sim_s, wall_s;
  stats controller, network, sensors, physics, tick, wake;
  int have_wake;
  long misses, overruns;
  double steal_ms;
  rt_state rt;
  long allocations;
  const ont_result* res;
  long view_frames;
  /* benchmark */
  int bench;
  double bench_harness, bench_mj_step, bench_ratio_median, bench_steal_ms, bench_wall_ms;
  int replay_identical;
  char** notes;
  int nnotes;
} report;

static void json_string(FILE* f, const char* s) {
  fputc('"', f);
  for (; *s; s++) {
    unsigned char ch = (unsigned char)*s;
    if (ch == '"' || ch == '\\') fprintf(f, "\\%c", ch);
    else if (ch < 32) fprintf(f, "\\u%04x", ch);
    else fputc(ch, f);
  }
  fputc('"', f);
}

static void json_num(FILE* f, double v) {
  if (isfinite(v)) fprintf(f, "%.17g", v);
  else fputs("null", f);
}

static void json_stats(FILE* f, const char* key, const stats* st, int present) {
  fprintf(f, "   \"%s\": ", key);
  if (!present || st->count == 0) {
    fputs("null", f);
    return;
  }
  fprintf(f, "{\"p50\": %u, \"p99\": %u, \"p99_9\": %u, \"max\": %u, \"mean\": %.1f, \"count\": %ld}",
          st->p50, st->p99, st->p999, st->max, st->mean, st->count);
}

static void json_mask_names(FILE* f, uint32_t mask) {
  fputc('[', f);
  int first = 1;
  for (int k = 0; k < CTL_NMODULE; k++) {
    if (!(mask & ctl_module_bits[k])) continue;
    if (!first) fputs(", ", f);
    json_string(f, ctl_module_names[k]);
    first = 0;
  }
  fputc(']', f);
}

static int write_json(const char* path, const report* r, const hs_sim* s) {
  FILE* f = fopen(path, "w");
  if (!f) {
    fprintf(stderr, "harness: --json %s: %s\n", path, strerror(errno));
    return -1;
  }
  const ont_result* e = r->res;
  const opts* o = r->o;
  double standing = s->c.standing_com_height;
  fprintf(f, "{\n \"format\": \"%s\",\n \"format_version\": %d,\n", HS_REPORT_FORMAT, HS_REPORT_VERSION);
  fprintf(f, " \"controller\": {\"hash\": \"%s\", \"modules\": ", ctl_controller_hash);
  json_mask_names(f, CTL_MASK_ALL);
  fprintf(f, ", \"modules_on\": ");
  json_mask_names(f, s->mask);
  fprintf(f, ", \"mask\": %u, \"task_module\": ", s->mask);
  json_string(f, harness_task_module);
  fprintf(f, ", \"real\": \"%s\", \"physics_hz\": %.17g, \"control_hz\": %.17g},\n",
          sizeof(ctl_real) == sizeof(double) ? "double" : "float", CTL_PHYSICS_HZ, CTL_CONTROL_HZ);
  fprintf(f, " \"model\": {\"file\": ");
  json_string(f, o->model);
  fprintf(f, ", \"timestep\": %.17g, \"nq\": %ld, \"nv\": %ld, \"passive_springs\": %s},\n", s->m->opt.timestep,
          (long)s->m->nq, (long)s->m->nv, harness_passive_springs ? "true" : "false");
  fprintf(f, " \"engine\": \"%s\",\n", s->engine->name);
  /* where the sensed points come from (the engine's own kinematics or MuJoCo's on d) and which
   * rendering of templates_sensing's CORE turned them into the inputs */
  fprintf(f, " \"sensing\": {\"points\": \"%s\", \"inputs\": \"%s\"},\n", s->engine->body ? s->engine->name : "mujoco",
          s->engine->body ? "ctl_sense" : "ont_sense_inputs");
  fprintf(f, " \"run\": {\"mode\": \"%s\", \"physics_hz\": %.17g, \"control_hz\": %.17g, \"control_every\": %d, "
          "\"duration_s\": %.17g, \"steps\": %ld, \"steps_planned\": %ld, \"sim_time_s\": %.17g, "
          "\"wall_time_s\": %.9f, \"real_time_factor\": ", r->mode, o->physics_hz, o->control_hz, s->every,
          o->duration, r->steps, r->nstep, r->sim_s, r->wall_s);
  json_num(f, r->wall_s > 0 ? r->sim_s / r->wall_s : NAN);
  fprintf(f, ", \"steps_per_s\": ");
  json_num(f, r->wall_s > 0 ? (double)r->steps / r->wall_s : NAN);
  fprintf(f, ", \"steal_ms\": ");
  json_num(f, r->steal_ms >= 0 ? r->steal_ms : NAN);
  fprintf(f, ", \"stop_on_failure\": %s, \"end\": \"%s\", \"view_frames\": %ld, \"pushes\": [",
          o->stop_on_failure ? "true" : "false", r->end, r->view_frames);
  for (int k = 0; k < s->npush; k++) {
    const hs_push* p = &s->push[k];
    fprintf(f, "%s{\"body\": ", k ? ", " : "");
    json_string(f, mj_id2name(s->m, mjOBJ_BODY, p->body));
    fprintf(f, ", \"force\": [%.17g, %.17g, %.17g], \"start_s\": %.17g, \"end_s\": %.17g}", p->force[0],
            p->force[1], p->force[2], p->start, p->end);
  }
  fprintf(f, "]},\n");
  fprintf(f, " \"realtime\": {\"paced\": %s, \"deadline_misses\": %ld, \"overruns\": %ld, \"sched_fifo\": %s, "
          "\"mlockall\": %s, \"timer_slack_ns\": ", o->realtime ? "true" : "false", r->misses, r->overruns,
          r->rt.fifo ? "true" : "false", r->rt.locked ? "true" : "false");
  if (r->rt.slack_ns >= 0) fprintf(f, "%ld", r->rt.slack_ns);
  else fputs("null", f);
  fprintf(f, "},\n \"timing\": {\n");
  json_stats(f, "controller_ns", &r->controller, 1);
  fputs(",\n", f);
  json_stats(f, "network_ns", &r->network, 1);
  fputs(",\n", f);
  json_stats(f, "sensors_ns", &r->sensors, 1);
  fputs(",\n", f);
  json_stats(f, "physics_ns", &r->physics, 1);
  fputs(",\n", f);
  json_stats(f, "tick_ns", &r->tick, 1);
  fputs(",\n", f);
  json_stats(f, "wake_latency_ns", &r->wake, r->have_wake);
  fprintf(f, "\n },\n \"allocations\": ");
  if (r->allocations >= 0) fprintf(f, "%ld", r->allocations);
  else fputs("null", f);
  fprintf(f, ",\n \"behaviour\": {\"fell\": %s, \"fall_time_s\": ", s->fall ? "true" : "false");
  json_num(f, s->fall ? (double)s->fall_step * s->dt : NAN);
  fprintf(f, ", \"fall_rule\": ");
  if (s->fall) json_string(f, reason_names[s->fall]);
  else fputs("null", f);
  fprintf(f, ", \"failure\": ");
  if (s->failure) json_string(f, reason_names[s->failure]);
  else fputs("null", f);
  fprintf(f, ", \"failure_time_s\": ");
  json_num(f, s->failure ? (double)s->failure_step * s->dt : NAN);
  fprintf(f, ", \"diverged\": %s, \"min_com_height_m\": ", s->diverged ? "true" : "false");
  json_num(f, s->obj.frames ? standing + e->min_com_height : NAN);
  fprintf(f, ", \"standing_com_height_m\": %.17g, \"max_foot_height_m\": ", standing);
  json_num(f, e->max_foot_height);
  fprintf(f, ", \"max_feet_apart_m\": ");
  json_num(f, e->max_feet_apart);
  fprintf(f, ", \"final_foot_height_m\": [");
  json_num(f, s->obj.last.foot_height[0]);
  fputs(", ", f);
  json_num(f, s->obj.last.foot_height[1]);
  fprintf(f, "], \"final_feet_apart_m\": ");
  json_num(f, s->obj.last.feet_apart);
  fprintf(f, ", \"reaches\": %d, \"returns\": %d, \"reach_cycles\": %d, \"hand_error_m\": ", e->reaches,
          e->returns, e->reaches < e->returns ? e->reaches : e->returns);
  json_num(f, e->hand_error);
  fprintf(f, ", \"hand_error_mean_m\": ");
  json_num(f, e->error[ONT_OBJ_REACH] * s->task.scale[ONT_OBJ_REACH]);
  fprintf(f, ", \"hand_travel_max_m\": ");
  json_num(f, s->hand_travel);
  fprintf(f, ", \"controller_faults\": %ld},\n", s->bad_status);
  fprintf(f, " \"episode\": {\"fitness\": %.17g, \"fitness_max\": %.17g, \"fraction\": %.17g, \"frames\": %d, "
          "\"frames_target\": %d, \"reason\": \"%s\", \"reaches\": %d, \"returns\": %d, \"min_com_height\": %.17g, "
          "\"max_foot_height\": %.17g, \"max_feet_apart\": %.17g, \"hand_error\": %.17g, \"error\": {",
          e->fitness, e->fitness_max, e->fitness_max > 0 ? e->fitness / e->fitness_max : 0.0, e->frames,
          e->frames_target, reason_names[e->reason], e->reaches, e->returns, e->min_com_height,
          e->max_foot_height, e->max_feet_apart, e->hand_error);
  for (int k = 0; k < ONT_NOBJ; k++) fprintf(f, "%s\"%s\": %.17g", k ? ", " : "", objective_names[k], e->error[k]);
  fprintf(f, "}},\n \"final_state\": {\"time\": %.17g, \"qpos\": [", s->d->time);
  for (mjtSize i = 0; i < s->m->nq; i++) fprintf(f, "%s%.17g", i ? ", " : "", s->d->qpos[i]);
  fprintf(f, "], \"qvel\": [");
  for (mjtSize i = 0; i < s->m->nv; i++) fprintf(f, "%s%.17g", i ? ", " : "", s->d->qvel[i]);
  fprintf(f, "]},\n \"benchmark\": ");
  if (r->bench) {
    fprintf(f, "{\"repeats\": %d, \"steps\": %ld, \"harness_steps_per_s\": %.1f, \"mj_step_steps_per_s\": %.1f, "
            "\"ratio\": %.4f, \"ratio_median_paired\": %.4f, \"replay_identical\": %s, \"wall_ms\": %.1f, "
            "\"steal_ms\": ", r->bench, r->steps, r->bench_harness, r->bench_mj_step,
            r->bench_mj_step > 0 ? r->bench_harness / r->bench_mj_step : 0.0, r->bench_ratio_median,
            r->replay_identical ? "true" : "false", r->bench_wall_ms);
    json_num(f, r->bench_steal_ms >= 0 ? r->bench_steal_ms : NAN);
    fputc('}', f);
  } else {
    fputs("null", f);
  }
  fprintf(f, ",\n \"notes\": [");
  for (int k = 0; k < r->nnotes; k++) {
    if (k) fputs(", ", f);
    json_string(f, r->notes[k]);
  }
  fprintf(f, "]\n}\n");
  if (fclose(f) != 0) {
    fprintf(stderr, "harness: --json %s: %s\n", path, strerror(errno));
    return -1;
  }
  return 0;
}

static void print_stats(const char* label, const stats* st) {
  if (st->count == 0) {
    printf("  %-22s %10s\n", label, "-");
    return;
  }
  printf("  %-22s %10u %10u %10u %10u %10.0f\n", label, st->p50, st->p99, st->p999, st->max, st->mean);
}

static void print_table(const report* r, const hs_sim* s) {
  const ont_result* e = r->res;
  const opts* o = r->o;
  printf("harness: controller %.12s, modules on: ", ctl_controller_hash);
  int first = 1;
  for (int k = 0; k < CTL_NMODULE; k++) {
    if (!(s->mask & ctl_module_bits[k])) continue;
    printf("%s%s", first ? "" : ", ", ctl_module_names[k]);
    first = 0;
  }
  if (first) printf("none");
  printf(" (of %d)\n", CTL_NMODULE);
  printf("  engine %s, ", s->engine->name);
  printf("%s, physics %g Hz, control %g Hz, %.3f s simulated (%ld steps), %s, ended: %s\n", o->model,
         o->physics_hz, o->control_hz, r->sim_s, r->steps, r->mode, r->end);
  printf("  %-22s %10s %10s %10s %10s %10s\n", "per tick, ns", "p50", "p99", "p99.9", "max", "mean");
  print_stats("controller (generated)", &r->controller);
  print_stats("  network (control)", &r->network);
  print_stats("sensors+objectives", &r->sensors);
  print_stats(strcmp(s->engine->name, "mujoco") == 0 ? "physics (mj_step1+2)" : "physics (bullet+mirror)", &r->physics);
  print_stats("whole tick", &r->tick);
  if (r->have_wake) print_stats("wake latency", &r->wake);
  printf("  real-time factor %.2f (%.3f s wall", r->wall_s > 0 ? r->sim_s / r->wall_s : 0.0, r->wall_s);
  if (r->steal_ms >= 0) printf(", %.0f ms stolen by the hypervisor", r->steal_ms);
  printf(")");
  if (o->realtime)
    printf(", deadline misses %ld in %ld overruns; SCHED_FIFO %s, mlockall %s", r->misses, r->overruns,
           r->rt.fifo ? "on" : "off", r->rt.locked ? "on" : "off");
  printf("\n  allocations during the run: ");
  if (r->allocations >= 0) printf("%ld\n", r->allocations);
  else printf("not counted (harness_malloc.so not preloaded)\n");
  if (s->fall)
    printf("  behaviour: FELL at %.3f s (%s)", (double)s->fall_step * s->dt, reason_names[s->fall]);
  else
    printf("  behaviour: stood (no fall rule fired)");
  if (s->failure) printf("; training's rule '%s' fired at %.3f s", reason_names[s->failure], (double)s->failure_step * s->dt);
  printf("\n  COM lowest %.3f m (standing %.3f m); feet at most %.3f m high, %.3f m apart\n",
         s->c.standing_com_height + e->min_com_height, s->c.standing_com_height, e->max_foot_height,
         e->max_feet_apart);
  if (s->task.reach)
    printf("  reaching: %d reaches, %d returns; hand %.3f m from its goal at the end, %.3f m on average, "
           "at most %.3f m from its rest position\n", e->reaches, e->returns, e->hand_error,
           e->error[ONT_OBJ_REACH] * s->task.scale[ONT_OBJ_REACH], s->hand_travel);
  printf("  episode (task '%s'): fitness %.2f of %.2f (%.3f), %d/%d frames, %s\n", harness_task_module,
         e->fitness, e->fitness_max, e->fitness_max > 0 ? e->fitness / e->fitness_max : 0.0, e->frames,
         e->frames_target, reason_names[e->reason]);
  if (r->bench)
    printf("  benchmark: harness %.0f steps/s, plain mj_step %.0f steps/s on the same torques, ratio %.3f "
           "(median of pairs %.3f)%s\n", r->bench_harness, r->bench_mj_step, r->bench_harness / r->bench_mj_step,
           r->bench_ratio_median,
           r->replay_identical ? "" : " (replay diverged from the run!)");
  for (int k = 0; k < r->nnotes; k++) printf("  note: %s\n", r->notes[k]);
}

/* --- trajectory ------------------------------------------------------------------------ */

static int write_npy(const char* path, const traj* tr) {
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

/* --- benchmark ------------------------------------------------------------------------- */

static void bench(hs_sim* s, long nstep, const opts* o, hs_record* rec, report* r) {
  opts fast = *o;
  fast.stop_on_failure = 0;
  traj none;
  memset(&none, 0, sizeof(none));
  double best_h = INFINITY, best_r = INFINITY;
  static double ratios[1000];
  mjData* d = s->d;
  const int nu = (int)s->m->nu;
  double* qpos_run = (double*)malloc(sizeof(double) * (size_t)s->m->nq);
  r->replay_identical = 1;
  double steal0 = steal_ms();
  int64_t wall0 = hs_now();
  for (int rep = 0; rep < o->bench; rep++) {
    hs_reset(s);
    long steps0 = nstep;
    int reason = run_loop(s, steps0, &fast, rec, &none);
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
  double steal1 = steal_ms();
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

/* --- allocation counting: re-run under the interposer when it was not preloaded --------- */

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

int main(int argc, char** argv) {
  preload_counter(argc, argv);
  opts o;
  int rc = parse_args(argc, argv, &o);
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
  if (samples_alloc(&rec.controller, cap) || samples_alloc(&rec.physics, cap) || samples_alloc(&rec.tick, cap) ||
      samples_alloc(&rec.wake, o.realtime ? cap : 1) || samples_alloc(&rec.network, ccap) ||
      samples_alloc(&rec.sensors, ccap)) {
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
  traj tr;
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
    add_note(notes, &nnotes, "--trajectory is not written with --view%s%s", "", "");
  }
  report r;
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
    if (rec.allocations < 0) add_note(notes, &nnotes, "allocations not counted (harness_malloc.so not preloaded)%s%s", "", "");
    else add_note(notes, &nnotes, "with --view, allocations count the simulation ticks only (the window and "
                  "the GL driver allocate between them)%s%s", "", "");
  } else {
    if (o.realtime && !o.no_rt) rt_enter(&r.rt, notes, &nnotes);
    else if (o.realtime) add_note(notes, &nnotes, "--no-rt: normal priority, memory not locked%s%s", "", "");
    double steal0 = steal_ms();
    reason = run_loop(s, nstep, &o, &rec, &tr);
    double steal1 = steal_ms();
    if (o.realtime && !o.no_rt) rt_leave(&r.rt);
    r.steal_ms = steal0 >= 0 && steal1 >= 0 ? steal1 - steal0 : -1.0;
    if (r.steal_ms > 0.01 * (double)rec.wall_ns * 1e-6 + 10.0 || (r.steal_ms > 0 && rec.misses > 0)) {
      char text[120];
      snprintf(text, sizeof(text), "%.0f ms", r.steal_ms);
      add_note(notes, &nnotes, "the hypervisor took %s of CPU time from this machine during the run (steal "
               "time): ticks it delayed show as latency and misses%s", text, "");
    }
    r.mode = o.realtime ? "realtime" : "fast";
    r.end = reason ? reason_names[reason] : "done";
    if (reason && reason != ONT_END_DIVERGED) r.end = "failure";
    if (rec.allocations < 0)
      add_note(notes, &nnotes, "allocations not counted: harness_malloc.so was not preloaded (it is when it "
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
  r.controller = summarise(&rec.controller);
  r.network = summarise(&rec.network);
  r.sensors = summarise(&rec.sensors);
  r.physics = summarise(&rec.physics);
  r.tick = summarise(&rec.tick);
  r.wake = summarise(&rec.wake);
  /* training's figures: finished with the reason training would give (ONT_DONE when the run
   * went its full length, whatever fired on the way: then they are the whole run's figures) */
  int finish_reason = (o.stop_on_failure || reason == ONT_END_DIVERGED) ? reason : ONT_DONE;
  ont_objectives final = s->obj;
  r.res = ont_objectives_finish(&final, finish_reason);
  ont_result res = *r.res;
  r.res = &res;
  if (s->fall && !o.stop_on_failure)
    add_note(notes, &nnotes, "the character fell (%s) and the run went on; training would have ended there%s",
             reason_names[s->fall], "");
  if (s->bad_status)
    add_note(notes, &nnotes, "the controller refused some inputs (non-finite sensors): torques were 0 then%s%s", "", "");
  /* the final state of the run, before the benchmark reuses the simulation */
  mjData* keep = mj_copyData(NULL, s->m, s->d);
  hs_sim snapshot = *s;
  if (o.bench && !o.view) {
    bench(s, nstep, &o, &rec, &r);
    *s = snapshot;
    mj_copyData(s->d, s->m, keep);
  }
  r.notes = notes;
  r.nnotes = nnotes;
  if (o.trajectory && tr.v && write_npy(o.trajectory, &tr)) return 1;
  if (!o.quiet) print_table(&r, s);
  if (o.json && write_json(o.json, &r, s)) return 1;
  mj_deleteData(keep);
  return 0;
}
