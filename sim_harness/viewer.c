/* viewer.c: the harness's GLFW window (harness-view), rendering with MuJoCo's mjv_/mjr_.
 *
 * The simulation is hs_step, the same as the headless harness, paced against the wall clock
 * (at most 1/15 s of simulated time per frame: a slow machine shows slow motion rather than
 * a burst). The overlay shows the modules on, the reach state, the real-time factor and the
 * controller's time per tick. Keys:
 *   1-9    toggle module 1-9                 P / O   push the thorax forward / to the left
 *   Space  pause                              Right   one physics step while paused
 *   S      step the reach state machine       R       reset to the rest pose
 *   Up / Down  walk 0.1 m/s faster / slower   Left / Right (running)  turn 0.1 rad/s more to the left / right
 *   Shift + Left / Right  0.1 m/s more to the left / right
 *   K      stand (the command 0, 0, 0)        H       help on or off; Esc, Q  quit
 * (the arrows and K set the stepper's command, ctl_set_command: a controller with a stepper;
 * with --hold-heading the turn rate steers a heading held, ctl_heading_command, not the hips' yaw alone)
 * Mouse: left drag rotates, right drag moves, scroll or middle drag zooms.
 */
#define _GNU_SOURCE /* nanosleep */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <GLFW/glfw3.h>

#include "harness_config.h" /* harness_task_module */
#include "harness_malloc.h"
#include "harness_view.h"

#define PUSH_FORCE 250.0   /* N */
#define PUSH_TIME 0.2      /* s */

typedef struct view_ {
  hs_sim* s;
  const hs_view_opts* o;
  hs_record* rec;
  mjvCamera cam;
  mjvOption opt;
  mjvScene scn;
  mjrContext con;
  int paused, step_once, help, quit;
  int left, middle, right;
  double lastx, lasty;
  int push_slot, push_body;
  double wall_anchor;
  long step_anchor;
  /* overlay figures */
  double ctl_ns, net_ns, phys_ns; /* running means */
  double rtf, rtf_wall, rtf_sim;
  char message[200];
  long allocations;
} view;

static char glfw_error[512];

static void on_glfw_error(int code, const char* text) {
  snprintf(glfw_error, sizeof(glfw_error), "GLFW error %d: %s", code, text ? text : "");
}

static double sim_time(const hs_sim* s) { return (double)s->step * s->dt; }

/* --- PNG (stored deflate blocks: no zlib needed) ------------------------------------- */

static uint32_t crc_table[256];

static void crc_init(void) {
  for (uint32_t n = 0; n < 256; n++) {
    uint32_t c = n;
    for (int k = 0; k < 8; k++) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    crc_table[n] = c;
  }
}

static uint32_t crc_update(uint32_t crc, const unsigned char* p, size_t n) {
  for (size_t i = 0; i < n; i++) crc = crc_table[(crc ^ p[i]) & 0xff] ^ (crc >> 8);
  return crc;
}

static void put32(unsigned char* p, uint32_t v) {
  p[0] = (unsigned char)(v >> 24), p[1] = (unsigned char)(v >> 16), p[2] = (unsigned char)(v >> 8),
  p[3] = (unsigned char)v;
}

static void chunk(FILE* f, const char* type, const unsigned char* data, size_t n) {
  unsigned char len[4], crc[4];
  put32(len, (uint32_t)n);
  fwrite(len, 1, 4, f);
  fwrite(type, 1, 4, f);
  if (n) fwrite(data, 1, n, f);
  uint32_t c = crc_update(0xffffffffu, (const unsigned char*)type, 4);
  c = crc_update(c, data, n) ^ 0xffffffffu;
  put32(crc, c);
  fwrite(crc, 1, 4, f);
}

/* rgb: width x height, bottom row first (OpenGL's order). */
static int write_png(const char* path, const unsigned char* rgb, int width, int height) {
  size_t row = (size_t)width * 3 + 1, raw_n = row * (size_t)height;
  size_t nblock = raw_n / 65535 + 1;
  size_t z_n = 2 + raw_n + nblock * 5 + 4;
  unsigned char* raw = (unsigned char*)malloc(raw_n);
  unsigned char* z = (unsigned char*)malloc(z_n);
  FILE* f = fopen(path, "wb");
  if (!raw || !z || !f) {
    free(raw), free(z);
    if (f) fclose(f);
    return -1;
  }
  for (int y = 0; y < height; y++) {
    raw[row * (size_t)y] = 0; /* filter: none */
    memcpy(raw + row * (size_t)y + 1, rgb + (size_t)(height - 1 - y) * (size_t)width * 3, (size_t)width * 3);
  }
  size_t k = 0;
  z[k++] = 0x78, z[k++] = 0x01;
  uint32_t a = 1, b = 0;
  for (size_t off = 0; off < raw_n || off == 0;) {
    size_t n = raw_n - off > 65535 ? 65535 : raw_n - off;
    z[k++] = off + n >= raw_n ? 1 : 0;
    z[k++] = (unsigned char)(n & 0xff), z[k++] = (unsigned char)(n >> 8);
    z[k++] = (unsigned char)(~n & 0xff), z[k++] = (unsigned char)((~n >> 8) & 0xff);
    memcpy(z + k, raw + off, n);
    for (size_t i = 0; i < n; i++) {
      a = (a + raw[off + i]) % 65521;
      b = (b + a) % 65521;
    }
    k += n;
    off += n;
    if (n == 0) break;
  }
  put32(z + k, (b << 16) | a);
  k += 4;
  unsigned char ihdr[13];
  put32(ihdr, (uint32_t)width);
  put32(ihdr + 4, (uint32_t)height);
  ihdr[8] = 8, ihdr[9] = 2, ihdr[10] = 0, ihdr[11] = 0, ihdr[12] = 0; /* 8-bit RGB */
  crc_init();
  fwrite("\x89PNG\r\n\x1a\n", 1, 8, f);
  chunk(f, "IHDR", ihdr, sizeof(ihdr));
  chunk(f, "IDAT", z, k);
  chunk(f, "IEND", NULL, 0);
  free(raw), free(z);
  return fclose(f) == 0 ? 0 : -1;
}

/* --- input ----------------------------------------------------------------------------- */

/* Pace from now on; with restart, the real-time factor's window starts again too (after a
 * pause or a reset). */
static void reanchor(view* v, int restart) {
  v->wall_anchor = glfwGetTime();
  v->step_anchor = v->s->step;
  if (restart) {
    v->rtf_wall = v->wall_anchor;
    v->rtf_sim = sim_time(v->s);
  }
}

static void push(view* v, int sideways) {
  hs_sim* s = v->s;
  if (v->push_slot < 0) return;
  const mjtNum* R = s->d->xmat + 9 * s->c.root_body;
  double fx = R[0], fy = R[3], n = sqrt(fx * fx + fy * fy);
  if (n < 1e-9) fx = 1.0, fy = 0.0, n = 1.0;
  fx /= n, fy /= n;
  double dx = sideways ? -fy : fx, dy = sideways ? fx : fy;
  hs_push* p = &s->push[v->push_slot];
  p->body = v->push_body;
  p->force[0] = PUSH_FORCE * dx, p->force[1] = PUSH_FORCE * dy, p->force[2] = 0.0;
  p->start = sim_time(s);
  p->end = p->start + PUSH_TIME;
  snprintf(v->message, sizeof(v->message), "push: %.0f N %s for %.1f s", PUSH_FORCE, sideways ? "left" : "forward",
           PUSH_TIME);
}

/* The walking command, changed by the arrow keys (forward, left, turn += df, dl, dt) or set to
 * 0, 0, 0 (stop): the harness's schedule becomes this one command, set on the controller every
 * control tick. */
static void steer(view* v, double df, double dl, double dt, int stop) {
#ifdef CTL_NSTEP_OFF
  hs_sim* s = v->s;
  double c[3];
  for (int i = 0; i < 3; i++) {
    double x = stop ? 0.0 : (s->ncommand ? s->command[s->ncommand - 1][1 + i] : 0.0) + (i == 0 ? df : i == 1 ? dl : dt);
    x = x > CTL_COMMAND_MAX ? CTL_COMMAND_MAX : (x < -CTL_COMMAND_MAX ? -CTL_COMMAND_MAX : x);
    c[i] = fabs(x) < 1e-9 ? 0.0 : x; /* sums of 0.1s back to 0 stand */
  }
  s->ncommand = 1;
  s->command[0][0] = 0.0, s->command[0][1] = c[0], s->command[0][2] = c[1], s->command[0][3] = c[2];
  snprintf(v->message, sizeof(v->message), "walk: %.1f m/s forward, %.1f m/s to the left, turn %.1f rad/s", c[0], c[1],
           c[2]);
#else
  (void)df, (void)dl, (void)dt, (void)stop;
  snprintf(v->message, sizeof(v->message), "this controller has no stepper: it does not walk");
#endif
}

static void on_key(GLFWwindow* w, int key, int scancode, int act, int mods) {
  (void)scancode;
  view* v = (view*)glfwGetWindowUserPointer(w);
  hs_sim* s = v->s;
  if (act == GLFW_RELEASE) return;
  if (key >= GLFW_KEY_1 && key <= GLFW_KEY_9) {
    int k = key - GLFW_KEY_1;
    if (k < CTL_NMODULE) {
      s->mask ^= ctl_module_bits[k];
      s->ctl.mask = s->mask;
      snprintf(v->message, sizeof(v->message), "module %s %s", ctl_module_names[k],
               (s->mask & ctl_module_bits[k]) ? "on" : "off");
    }
    return;
  }
  switch (key) {
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q: glfwSetWindowShouldClose(w, GLFW_TRUE); break;
    case GLFW_KEY_SPACE:
      v->paused = !v->paused;
      if (!v->paused) reanchor(v, 1);
      break;
    case GLFW_KEY_RIGHT:
      if (v->paused) v->step_once = 1;
      else if (mods & GLFW_MOD_SHIFT) steer(v, 0.0, -0.1, 0.0, 0);
      else steer(v, 0.0, 0.0, -0.1, 0);
      break;
    case GLFW_KEY_LEFT:
      if (mods & GLFW_MOD_SHIFT) steer(v, 0.0, 0.1, 0.0, 0);
      else steer(v, 0.0, 0.0, 0.1, 0);
      break;
    case GLFW_KEY_UP: steer(v, 0.1, 0.0, 0.0, 0); break;
    case GLFW_KEY_DOWN: steer(v, -0.1, 0.0, 0.0, 0); break;
    case GLFW_KEY_K: steer(v, 0.0, 0.0, 0.0, 1); break;
    case GLFW_KEY_R:
    case GLFW_KEY_BACKSPACE:
      hs_reset(s);
      if (v->push_slot >= 0) s->push[v->push_slot].start = s->push[v->push_slot].end = -1.0;
      reanchor(v, 1);
      snprintf(v->message, sizeof(v->message), "reset");
      break;
    case GLFW_KEY_S:
      if (s->task.reach) {
        hs_toggle_reach(s);
        snprintf(v->message, sizeof(v->message), "reach state machine: %s", s->obj.state ? "reach" : "rest");
      } else {
        snprintf(v->message, sizeof(v->message), "the task '%s' has no reaching state machine", harness_task_module);
      }
      break;
    case GLFW_KEY_P: push(v, 0); break;
    case GLFW_KEY_O: push(v, 1); break;
    case GLFW_KEY_H: v->help = !v->help; break;
    default: break;
  }
}

static void on_button(GLFWwindow* w, int button, int act, int mods) {
  (void)button, (void)act, (void)mods;
  view* v = (view*)glfwGetWindowUserPointer(w);
  v->left = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
  v->middle = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
  v->right = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
  glfwGetCursorPos(w, &v->lastx, &v->lasty);
}

static void on_move(GLFWwindow* w, double x, double y) {
  view* v = (view*)glfwGetWindowUserPointer(w);
  if (!v->left && !v->middle && !v->right) return;
  double dx = x - v->lastx, dy = y - v->lasty;
  v->lastx = x, v->lasty = y;
  int width, height;
  glfwGetWindowSize(w, &width, &height);
  int shift = glfwGetKey(w, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS || glfwGetKey(w, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
  int action = v->right ? (shift ? mjMOUSE_MOVE_H : mjMOUSE_MOVE_V)
                        : v->left ? (shift ? mjMOUSE_ROTATE_H : mjMOUSE_ROTATE_V) : mjMOUSE_ZOOM;
  mjv_moveCamera(v->s->m, action, dx / height, dy / height, &v->cam);
}

static void on_scroll(GLFWwindow* w, double xoff, double yoff) {
  (void)xoff;
  view* v = (view*)glfwGetWindowUserPointer(w);
  mjv_moveCamera(v->s->m, mjMOUSE_ZOOM, 0, -0.05 * yoff, &v->cam);
}

/* --- simulation and overlay -------------------------------------------------------------- */

static int tick(view* v) {
  hs_sim* s = v->s;
  long a0 = harness_malloc_thread_calls ? harness_malloc_thread_calls() : -1;
  int reason = hs_step(s, v->o->stop_on_failure);
  if (a0 >= 0) v->allocations += harness_malloc_thread_calls() - a0;
  hs_record* r = v->rec;
  hs_sample(&r->tick, s->t_tick);
  hs_sample(&r->physics, s->t_physics);
  hs_sample(&r->controller, s->t_controller);
  const double k = 0.002;
  v->ctl_ns += k * ((double)s->t_controller - v->ctl_ns);
  v->phys_ns += k * ((double)s->t_physics - v->phys_ns);
  if (s->control_tick) {
    hs_sample(&r->network, s->t_network);
    hs_sample(&r->sensors, s->t_sensors);
    v->net_ns += 10 * k * ((double)s->t_network - v->net_ns);
  }
  if (reason) {
    v->paused = 1;
    snprintf(v->message, sizeof(v->message), "%s at %.2f s: paused (R resets)",
             reason == ONT_END_DIVERGED ? "the simulation diverged" : "a failure rule of the training task fired",
             sim_time(s));
  }
  if (v->o->duration > 0 && sim_time(s) >= v->o->duration) v->quit = 1;
  return reason;
}

static void overlay(view* v, mjrRect rect) {
  hs_sim* s = v->s;
  char titles[600], values[1200], mods[600] = "";
  for (int k = 0; k < CTL_NMODULE; k++) {
    char one[CTL_NAME_MAX + 24]; /* the name, its index (up to 2 digits) and state: gcc -Wformat-truncation */
    snprintf(one, sizeof(one), "%s[%d] %.*s %s", k ? "  " : "", k + 1, CTL_NAME_MAX - 1, ctl_module_names[k],
             (s->mask & ctl_module_bits[k]) ? "ON" : "off");
    strncat(mods, one, sizeof(mods) - strlen(mods) - 1);
  }
  char reach[160];
  if (s->task.reach)
    snprintf(reach, sizeof(reach), "%s, %d reaches, %d returns", s->obj.state ? "reaching" : "rest",
             s->obj.result.reaches, s->obj.result.returns);
  else
    snprintf(reach, sizeof(reach), "(task '%s' has none)", harness_task_module);
  char state[200];
  if (s->fall)
    snprintf(state, sizeof(state), "FELL (%s) at %.2f s", s->fall == ONT_END_COM_LOW ? "COM low"
             : s->fall == ONT_END_FOOT_HIGH ? "foot high" : "feet apart", (double)s->fall_step * s->dt);
  else
    snprintf(state, sizeof(state), "standing");
#ifdef CTL_NREFLEX /* a controller with a step reflex (ontogeny.reflex): which schedule plays */
  if (s->ctl.reflex_active >= 0)
    snprintf(state + strlen(state), sizeof(state) - strlen(state), ", stepping (reflex: %s)",
             ctl_reflex_directions[s->ctl.reflex_active]);
#endif
  snprintf(titles, sizeof(titles), "Modules\nReach\nTime\nReal-time factor\nController\nPhysics\nState%s",
           v->message[0] ? "\nLast" : "");
  snprintf(values, sizeof(values), "%s\n%s\n%.2f s%s\n%.2f\n%.2f us per tick (network %.2f us)\n%.1f us per step\n%s%s%s",
           mods, reach, sim_time(s), v->paused ? " (paused)" : "", v->rtf, v->ctl_ns * 1e-3, v->net_ns * 1e-3,
           v->phys_ns * 1e-3, state, v->message[0] ? "\n" : "", v->message);
  mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, rect, titles, values, &v->con);
  if (v->help)
    mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMRIGHT, rect,
                "1-9\nP / O\nUp / Down\nLeft / Right\nShift + Left / Right\nK\nSpace\nRight\nS\nR\nMouse\nH\nEsc, Q",
                "toggle a module\npush forward / left\nwalk faster / slower\nturn to the left / right\n"
                "walk to the left / right\nstand\n"
                "pause\none step (paused)\nstep the reach state machine\n"
                "reset\nrotate, move, zoom\nhelp off\nquit",
                &v->con);
  else
    mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMRIGHT, rect, "H", "help", &v->con);
}

static void add_goal(view* v) {
  hs_sim* s = v->s;
  if (!s->task.reach || v->scn.ngeom >= v->scn.maxgeom) return;
  double pos[3], size[3] = {0.04, 0, 0};
  hs_goal_world(s, pos);
  float rgba[4] = {0.2f, 0.9f, 0.2f, s->obj.state ? 0.9f : 0.35f};
  mjv_initGeom(&v->scn.geoms[v->scn.ngeom++], mjGEOM_SPHERE, size, pos, NULL, rgba);
}

static void add_push_arrows(view* v) {
  hs_sim* s = v->s;
  double t = sim_time(s);
  for (int k = 0; k < s->npush && v->scn.ngeom < v->scn.maxgeom; k++) {
    const hs_push* p = &s->push[k];
    if (t < p->start || t >= p->end) continue;
    const mjtNum* c = s->d->xipos + 3 * p->body;
    double fn = sqrt(p->force[0] * p->force[0] + p->force[1] * p->force[1] + p->force[2] * p->force[2]);
    if (!(fn > 0)) continue;
    double from[3], to[3];
    for (int i = 0; i < 3; i++) to[i] = c[i], from[i] = c[i] - 0.5 * p->force[i] / fn;
    float rgba[4] = {0.95f, 0.2f, 0.1f, 1.0f};
    mjvGeom* g = &v->scn.geoms[v->scn.ngeom++];
    mjv_initGeom(g, mjGEOM_ARROW, NULL, NULL, NULL, rgba);
    mjv_connector(g, mjGEOM_ARROW, 0.03, from, to);
  }
}

int harness_view(hs_sim* s, const hs_view_opts* o, hs_record* rec, char* error, int error_sz) {
  static view v; /* callbacks reach it through the window's user pointer */
  memset(&v, 0, sizeof(v));
  v.s = s, v.o = o, v.rec = rec;
  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit()) {
    snprintf(error, (size_t)error_sz, "cannot start GLFW (%s); a window needs a display: set DISPLAY, or run "
             "under Xvfb (xvfb-run -a ...)", glfw_error[0] ? glfw_error : "no display");
    return -1;
  }
  GLFWwindow* w = glfwCreateWindow(o->width, o->height, "Ontogeny harness", NULL, NULL);
  if (!w) {
    snprintf(error, (size_t)error_sz, "cannot open an OpenGL window (%s)", glfw_error[0] ? glfw_error : "unknown");
    glfwTerminate();
    return -1;
  }
  glfwMakeContextCurrent(w);
  glfwSwapInterval(1);
  mjv_defaultCamera(&v.cam);
  v.cam.type = mjCAMERA_TRACKING;
  v.cam.trackbodyid = s->c.root_body;
  v.cam.distance = 3.2, v.cam.azimuth = 135.0, v.cam.elevation = -12.0;
  mjv_defaultOption(&v.opt);
  mjv_defaultScene(&v.scn);
  mjr_defaultContext(&v.con);
  mjv_makeScene(s->m, &v.scn, 2000);
  mjr_makeContext(s->m, &v.con, o->height < 720 ? mjFONTSCALE_100 : mjFONTSCALE_150);
  mjr_setBuffer(mjFB_WINDOW, &v.con);
  glfwSetWindowUserPointer(w, &v);
  glfwSetKeyCallback(w, on_key);
  glfwSetMouseButtonCallback(w, on_button);
  glfwSetCursorPosCallback(w, on_move);
  glfwSetScrollCallback(w, on_scroll);

  v.push_slot = s->npush < HS_MAX_PUSH ? s->npush++ : -1; /* the keys' push */
  if (v.push_slot >= 0) s->push[v.push_slot].start = s->push[v.push_slot].end = -1.0;
  v.push_body = mj_name2id(s->m, mjOBJ_BODY, "thorax");
  if (v.push_body < 0) v.push_body = s->c.root_body;
  if (v.push_slot >= 0) s->push[v.push_slot].body = v.push_body;
  v.allocations = harness_malloc_thread_calls ? 0 : -1;
  v.rtf = 0.0;
  const long max_steps = (long)ceil(1.0 / 15.0 / s->dt);
  int64_t start = hs_now();
  reanchor(&v, 1);
  unsigned char* shot = NULL;
  int rc = 0;
  while (!glfwWindowShouldClose(w) && !v.quit) {
    double frame_start = glfwGetTime();
    if (!v.paused) {
      double due = frame_start - v.wall_anchor;
      long n = 0;
      while ((double)(s->step - v.step_anchor) * s->dt < due && n < max_steps && !v.paused && !v.quit) {
        tick(&v);
        n++;
      }
      if (n >= max_steps) reanchor(&v, 0); /* behind: slow motion, not a burst */
    } else if (v.step_once) {
      v.step_once = 0;
      tick(&v);
    }
    double now = glfwGetTime();
    if (v.paused) {
      v.rtf_wall = now, v.rtf_sim = sim_time(s);
    } else if (now - v.rtf_wall >= 0.5) {
      v.rtf = (sim_time(s) - v.rtf_sim) / (now - v.rtf_wall);
      v.rtf_wall = now, v.rtf_sim = sim_time(s);
    }
    mjrRect rect = {0, 0, 0, 0};
    glfwGetFramebufferSize(w, &rect.width, &rect.height);
    s->engine->state_for_render(s->eng, s->m, s->d);
    mjv_updateScene(s->m, s->d, &v.opt, NULL, &v.cam, mjCAT_ALL, &v.scn);
    add_goal(&v);
    add_push_arrows(&v);
    mjr_render(rect, &v.scn, &v.con);
    overlay(&v, rect);
    rec->view_frames++;
    if (o->frames > 0 && rec->view_frames >= o->frames) {
      if (o->screenshot) {
        shot = (unsigned char*)malloc((size_t)rect.width * (size_t)rect.height * 3);
        if (!shot) {
          snprintf(error, (size_t)error_sz, "out of memory for the screenshot");
          rc = -1;
        } else {
          mjr_readPixels(shot, NULL, rect, &v.con);
          if (write_png(o->screenshot, shot, rect.width, rect.height) != 0) {
            snprintf(error, (size_t)error_sz, "--screenshot %s: cannot write the file", o->screenshot);
            rc = -1;
          }
          free(shot);
        }
      }
      v.quit = 1;
    }
    glfwSwapBuffers(w);
    glfwPollEvents();
    double spare = 1.0 / 60.0 - (glfwGetTime() - frame_start); /* at most 60 frames/s */
    if (spare > 0.001) {
      struct timespec ts = {0, (long)(spare * 1e9)};
      nanosleep(&ts, NULL);
    }
  }
  rec->wall_ns = hs_now() - start;
  rec->allocations = v.allocations;
  mjr_freeContext(&v.con);
  mjv_freeScene(&v.scn);
  glfwDestroyWindow(w);
  glfwTerminate();
  return rc;
}
