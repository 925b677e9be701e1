/* harness_report.c: the report (harness_report.h): the table and the JSON, with the notes. */
#include "harness_report.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness_config.h" /* harness_task_module, harness_passive_springs */

#define HS_REPORT_FORMAT "ontogeny-harness-report"
#define HS_REPORT_VERSION 1

const char* const hs_reason_names[] = {"done", "pose", "com_low", "foot_high", "feet_apart",
                                       "arm", "diverged", "bad_network"};
static const char* const objective_names[ONT_NOBJ] = {"rest", "rest_end", "com", "feet", "reach", "torque"};

/* S as a JSON string: quotes and backslashes escaped, control characters as \u00XX */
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

/* V with 17 significant digits, or null when not finite */
static void json_num(FILE* f, double v) {
  if (isfinite(v)) fprintf(f, "%.17g", v);
  else fputs("null", f);
}

/* "KEY": {p50, p99, p99_9, max, mean, count}, or null when absent or empty */
static void json_stats(FILE* f, const char* key, const hs_stats* st, int present) {
  fprintf(f, "   \"%s\": ", key);
  if (!present || st->count == 0) {
    fputs("null", f);
    return;
  }
  fprintf(f, "{\"p50\": %u, \"p99\": %u, \"p99_9\": %u, \"max\": %u, \"mean\": %.1f, \"count\": %ld}",
          st->p50, st->p99, st->p999, st->max, st->mean, st->count);
}

/* the names of MASK's modules as a JSON list, in the controller's order */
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

/* PATH = the report as JSON, every key always present (null where not measured) */
int hs_write_json(const char* path, const hs_report* r, const hs_sim* s) {
  FILE* f = fopen(path, "w");
  if (!f) {
    fprintf(stderr, "harness: --json %s: %s\n", path, strerror(errno));
    return -1;
  }
  const ont_result* e = r->res;
  const hs_options* o = r->o;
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
  fprintf(f, ", \"stop_on_failure\": %s, \"hold_heading\": %s, \"stepper_off\": %s, \"end\": \"%s\", \"view_frames\": %ld, \"pushes\": [",
          o->stop_on_failure ? "true" : "false", o->hold_heading ? "true" : "false", o->stepper_off ? "true" : "false", r->end,
          r->view_frames);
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
  if (s->fall) json_string(f, hs_reason_names[s->fall]);
  else fputs("null", f);
  fprintf(f, ", \"failure\": ");
  if (s->failure) json_string(f, hs_reason_names[s->failure]);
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
  fprintf(f, ", \"controller_faults\": %ld, \"reflex_fired\": %ld, \"steps_taken\": %ld, \"commands\": [",
          s->bad_status, s->reflex_fired, s->steps_taken);
  for (int k = 0; k < s->ncommand; k++) { /* measured: the COM's mean velocity, world x and y, after settling */
    const double dt = s->command_t[k][1] - s->command_t[k][0];
    fprintf(f, "%s{\"from_s\": %.17g, \"forward_mps\": %.17g, \"left_mps\": %.17g, \"turn_radps\": %.17g, "
            "\"measured_from_s\": ", k ? ", " : "", s->command[k][0], s->command[k][1], s->command[k][2], s->command[k][3]);
    json_num(f, s->command_seen[k] && dt > 0 ? s->command_t[k][0] : NAN);
    fprintf(f, ", \"measured_s\": ");
    json_num(f, s->command_seen[k] && dt > 0 ? dt : NAN);
    fprintf(f, ", \"measured_x_mps\": ");
    json_num(f, s->command_seen[k] && dt > 0 ? (s->command_com[k][2] - s->command_com[k][0]) / dt : NAN);
    fprintf(f, ", \"measured_y_mps\": ");
    json_num(f, s->command_seen[k] && dt > 0 ? (s->command_com[k][3] - s->command_com[k][1]) / dt : NAN);
    fprintf(f, ", \"measured_turn_radps\": ");
    json_num(f, s->command_seen[k] && dt > 0 ? (s->command_yaw[k][1] - s->command_yaw[k][0]) / dt : NAN);
    fputs("}", f);
  }
  fputs("]", f);
  if (s->goal_set) { /* --goal: when it arrived, how close the hand came */
    fprintf(f, ", \"goal\": {\"goal_m\": [%.17g, %.17g, %.17g], \"arrived_s\": ", s->goal[0], s->goal[1], s->goal[2]);
    json_num(f, s->goal_arrived_t >= 0 ? s->goal_arrived_t : NAN);
    fprintf(f, ", \"hand_min_m\": ");
    json_num(f, s->goal_hand_min);
    fprintf(f, ", \"hand_last_m\": ");
    json_num(f, s->goal_hand_last);
    fputs("}", f);
  }
  fputs("},\n", f);
  fprintf(f, " \"episode\": {\"fitness\": %.17g, \"fitness_max\": %.17g, \"fraction\": %.17g, \"frames\": %d, "
          "\"frames_target\": %d, \"reason\": \"%s\", \"reaches\": %d, \"returns\": %d, \"min_com_height\": %.17g, "
          "\"max_foot_height\": %.17g, \"max_feet_apart\": %.17g, \"hand_error\": %.17g, \"error\": {",
          e->fitness, e->fitness_max, e->fitness_max > 0 ? e->fitness / e->fitness_max : 0.0, e->frames,
          e->frames_target, hs_reason_names[e->reason], e->reaches, e->returns, e->min_com_height,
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

/* one row of the timing table: p50, p99, p99.9, max, mean, or "-" when empty */
static void print_stats(const char* label, const hs_stats* st) {
  if (st->count == 0) {
    printf("  %-22s %10s\n", label, "-");
    return;
  }
  printf("  %-22s %10u %10u %10u %10u %10.0f\n", label, st->p50, st->p99, st->p999, st->max, st->mean);
}

/* stdout = the report as a table */
void hs_print_table(const hs_report* r, const hs_sim* s) {
  const ont_result* e = r->res;
  const hs_options* o = r->o;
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
    printf("  behaviour: FELL at %.3f s (%s)", (double)s->fall_step * s->dt, hs_reason_names[s->fall]);
  else
    printf("  behaviour: stood (no fall rule fired)");
  if (s->failure) printf("; training's rule '%s' fired at %.3f s", hs_reason_names[s->failure], (double)s->failure_step * s->dt);
  printf("\n  COM lowest %.3f m (standing %.3f m); feet at most %.3f m high, %.3f m apart\n",
         s->c.standing_com_height + e->min_com_height, s->c.standing_com_height, e->max_foot_height,
         e->max_feet_apart);
  if (s->task.reach)
    printf("  reaching: %d reaches, %d returns; hand %.3f m from its goal at the end, %.3f m on average, "
           "at most %.3f m from its rest position\n", e->reaches, e->returns, e->hand_error,
           e->error[ONT_OBJ_REACH] * s->task.scale[ONT_OBJ_REACH], s->hand_travel);
  for (int k = 0; k < s->ncommand; k++) {
    const double dt = s->command_t[k][1] - s->command_t[k][0];
    printf("  command from %.2f s: forward %.2f, left %.2f m/s, turn %.2f rad/s; ", s->command[k][0], s->command[k][1],
           s->command[k][2], s->command[k][3]);
    if (s->command_seen[k] && dt > 0)
      printf("the COM moved %.2f m/s along x, %.2f along y (world), the heading turned %.2f rad/s, over %.1f s from "
             "%.1f s\n", (s->command_com[k][2] - s->command_com[k][0]) / dt,
             (s->command_com[k][3] - s->command_com[k][1]) / dt, (s->command_yaw[k][1] - s->command_yaw[k][0]) / dt,
             dt, s->command_t[k][0]);
    else
      printf("not measured (shorter than %.0f s)\n", HS_COMMAND_SETTLE_S);
  }
  if (s->goal_set) {
    printf("  goal (%.2f, %.2f, %.2f) m: ", s->goal[0], s->goal[1], s->goal[2]);
    if (s->goal_arrived_t >= 0)
      printf("arrived at %.2f s; the hand came within %.3f m of it, %.3f m at the end\n", s->goal_arrived_t,
             s->goal_hand_min, s->goal_hand_last);
    else
      printf("not reached\n");
  }
  printf("  episode (task '%s'): fitness %.2f of %.2f (%.3f), %d/%d frames, %s\n", harness_task_module,
         e->fitness, e->fitness_max, e->fitness_max > 0 ? e->fitness / e->fitness_max : 0.0, e->frames,
         e->frames_target, hs_reason_names[e->reason]);
  if (r->bench)
    printf("  benchmark: harness %.0f steps/s, plain mj_step %.0f steps/s on the same torques, ratio %.3f "
           "(median of pairs %.3f)%s\n", r->bench_harness, r->bench_mj_step, r->bench_harness / r->bench_mj_step,
           r->bench_ratio_median,
           r->replay_identical ? "" : " (replay diverged from the run!)");
  for (int k = 0; k < r->nnotes; k++) printf("  note: %s\n", r->notes[k]);
}
