/* harness_options.h: the harness's command line (harness_options.c).
 *
 * hierarchies/harness/driver.py checks the same options before it builds (check_options, its
 * VALUE_OPTIONS and FLAG_OPTIONS follow hs_parse_args option by option); this parser is the
 * last word, with one-line messages on stderr and exit status 2.
 */
#ifndef HARNESS_OPTIONS_H
#define HARNESS_OPTIONS_H

#include <stdint.h>

#include "harness_sim.h" /* HS_MAX_PUSH */

/* a --push as given: the body by name, the force in N along a unit direction, over [start, start + duration) */
typedef struct hs_push_text {
  char body[128];
  double force, dir[3], start, duration;
} hs_push_text;

/* the command line, checked (hs_parse_args fills every field) */
typedef struct hs_options {
  double duration, physics_hz, control_hz, mass_scale, friction_scale;
  int duration_set;
  int realtime, no_rt, stop_on_failure, quiet, view, bench;
  long frames, fps;
  const char *modules, *without, *model, *json, *trajectory, *screenshot, *engine, *conventions;
  int width, height;
  int npush;
  hs_push_text push[HS_MAX_PUSH];
  int ncommand;
  double command[HS_MAX_COMMAND][4]; /* --command T:FORWARD:SIDE:TURN as given: t, forward, left, turn */
  int goal_set;
  double goal[3]; /* --goal X,Y,Z: walk to it and reach for it (world, m) */
  int hold_heading; /* --hold-heading: the --command schedule's turns as a heading held (ctl_heading_command) */
  int stepper_off;  /* --stepper-off: the controller's stepper off (step_on 0) */
} hs_options;

/* Fill o from argv: 0, -1 after --help (printed; exit 0), or 2 after a one-line message. */
int hs_parse_args(int argc, char** argv, hs_options* o);

/* mask = the bits of LIST's modules (comma-separated names or "all"): 0, or -1 after a message
 * naming the controller's modules. */
int hs_module_mask(const char* list, uint32_t* mask);

#endif /* HARNESS_OPTIONS_H */
