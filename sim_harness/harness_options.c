/* harness_options.c: the command line (harness_options.h): defaults, values, and the
 * combinations the harness refuses, each with a one-line message naming the option. */
#define _GNU_SOURCE /* strtok_r */

#include "harness_options.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness_config.h" /* harness_model_path */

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
    "                        direction, s, s); repeatable. FORCE N along the unit vector of (DX,DY,DZ)\n"
    "                        at the body's centre of mass (xfrc_applied; no torque), on physics step k\n"
    "                        (from the reset at 0) when START <= k * timestep < START + DURATION, set\n"
    "                        before the step's physics: at 500 Hz, 2 s for 0.1 s is steps 1000-1049\n"
    "  --command SPEC        T:FORWARD:SIDE:TURN, e.g. 1:0.6:0:0.3: from T s on, walk FORWARD m/s ahead and\n"
    "                        SIDE m/s to the left (heading frame), turning TURN rad/s to the left\n"
    "                        (ctl_set_command, each clamped to +-2); repeatable, T ascending; 0:0:0:0 stands.\n"
    "                        A controller with a stepper only\n"
    "  --goal X,Y,Z          walk to where the reach puts the right hand at this world point (ctl_goal_command\n"
    "                        every control tick), stop, and reach (the reach input 1 from arrival); not\n"
    "                        with --command. A controller with a stepper only\n"
    "  --engine NAME         mujoco (default) or bullet (Bullet's btMultiBody; the harness-bullet build)\n"
    "  --conventions FILE    check the engine's conventions against MuJoCo's (JSON into FILE), then exit\n"
    "  --model FILE          MJCF file (default: the model the controller was trained on)\n"
    "  --mass-scale K        every body's mass and inertia times K (training's randomize.mass_scale)\n"
    "  --friction-scale K    every geom's sliding friction times K (training's randomize.friction_scale)\n"
    "  --json PATH           write the report as JSON (keys: README \"Harness\")\n"
    "  --hold-heading        with --command or --view: hold the heading, the turn rates integrated into the\n"
    "                        heading wanted (ctl_heading_command closes the loop the stepper leaves open)\n"
    "  --stepper-off         a controller with a stepper: the stepper off (the state's step_on 0), the network alone\n"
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

/* "harness: " + the message on stderr; exit status 2 */
static int fail(const char* fmt, const char* a, const char* b) {
  fprintf(stderr, "harness: ");
  fprintf(stderr, fmt, a, b);
  fprintf(stderr, "\n");
  return 2;
}

/* out = TEXT as a finite double, all of it: 0, else -1 */
static int parse_double(const char* text, double* out) {
  char* end;
  errno = 0;
  double v = strtod(text, &end);
  if (end == text || *end || errno || !isfinite(v)) return -1;
  *out = v;
  return 0;
}

/* out = TEXT as a decimal long, all of it: 0, else -1 */
static int parse_long(const char* text, long* out) {
  char* end;
  errno = 0;
  long v = strtol(text, &end, 10);
  if (end == text || *end || errno) return -1;
  *out = v;
  return 0;
}

/* p = BODY:FORCE:DX,DY,DZ:START:DURATION with the direction normalised: 0, else -1 */
static int parse_push(const char* text, hs_push_text* p) {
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

/* c = T:FORWARD:SIDE:TURN, four decimal numbers (each all of its field, finite): 0, else -1 */
static int parse_command(const char* text, double c[4]) {
  char buf[512];
  if (strlen(text) >= sizeof(buf)) return -1;
  strcpy(buf, text);
  int nf = 0;
  char* save = NULL;
  for (char* tok = strtok_r(buf, ":", &save); tok; tok = strtok_r(NULL, ":", &save)) {
    if (nf == 4 || parse_double(tok, &c[nf])) return -1;
    nf++;
  }
  return nf == 4 && text[0] != ':' && text[strlen(text) - 1] != ':' && !strstr(text, "::") ? 0 : -1;
}

/* o = the options of argv with their defaults; 0, -1 after --help, else 2 after a message */
int hs_parse_args(int argc, char** argv, hs_options* o) {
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
    } else if (FLAG("--hold-heading")) {
      o->hold_heading = 1;
    } else if (FLAG("--stepper-off")) {
      o->stepper_off = 1;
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
    } else if (FLAG("--command")) {
      NEED();
      double c[4];
      if (o->ncommand >= HS_MAX_COMMAND) return fail("--command %s: at most 256 commands%s", value, "");
      if (parse_command(value, c) || c[0] < 0)
        return fail("--command %s: expected T:FORWARD:SIDE:TURN (s >= 0, m/s, m/s, rad/s), e.g. 1:0.6:0:0%s",
                    value, "");
      if (o->ncommand && c[0] < o->command[o->ncommand - 1][0])
        return fail("--command %s: T before the last command's; give the schedule in time order%s", value, "");
      for (int i = 0; i < 4; i++) o->command[o->ncommand][i] = c[i];
      o->ncommand++;
    } else if (FLAG("--goal")) {
      NEED();
      char buf[256], *save = NULL;
      int nf = 0;
      if (strlen(value) >= sizeof(buf)) return fail("--goal %s: expected X,Y,Z (m, world), e.g. 3,0,1%s", "(long)", "");
      strcpy(buf, value);
      for (char* tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save))
        if (nf == 3 || parse_double(tok, &o->goal[nf++])) return fail("--goal %s: expected X,Y,Z (m, world), e.g. 3,0,1%s", value, "");
      if (nf != 3 || value[0] == ',' || value[strlen(value) - 1] == ',' || strstr(value, ",,"))
        return fail("--goal %s: expected X,Y,Z (m, world), e.g. 3,0,1%s", value, "");
      o->goal_set = 1;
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

/* mask = the OR of the named modules' bits (or CTL_MASK_ALL for "all") */
int hs_module_mask(const char* list, uint32_t* mask) {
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
