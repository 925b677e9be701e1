"""The step reflex in the generated controller (ontogeny.core.reflex): its tables, its state fields
and <prefix>_reflex_frame, which <prefix>_control_step runs after the network.

ontogeny.core.reflex.Player is the reference: the same operations in the same order, in double, so
a double build's targets equal the reference's to the last bit (tests/test_reflex.py). A
controller without a reflex gets none of this (its files are as before).
"""

from __future__ import annotations

from ontogeny.core import reflex as reflexmod

from .c_text import double as _d  # a double literal (the values are validated finite)


def state_fields(spec) -> list:
    if spec.c.reflex is None:
        return []
    return [
        ("int reflex_on;", "1 after init: the step reflex may fire (0: never; a playing one stops)"),
        ("int reflex_active;", "the reflex schedule playing, or -1"),
        ("int reflex_phase;", "control frames since it fired (1 on that frame)"),
        ("int reflex_frames;", "control frames since init or a fault, up to the arming time"),
        ("double reflex_prev_vel[2];", "the last frame's sensed COM velocity (forward, left), m/s"),
        ("double reflex_prev_jump;", "the last frame's larger velocity jump, m/s"),
        ("int reflex_fired;", "schedules fired since init (like reaches; a fault's reset keeps it)"),
    ]


def header(spec) -> str:
    c = spec.c
    if c.reflex is None:
        return ""
    P, U = spec.prefix, spec.upper
    rows = []
    for i, s in enumerate(c.reflex["schedules"]):
        rows.append(f" *   {i}: {s['direction']:8s} jump > {_d(s['threshold'])} m/s, {len(s['knots_s'])} knots to "
                    f"{_d(s['end_s'])} s, on {len(s['outputs'])} outputs")
    table = "\n".join(rows)
    return f"""
/* ==== The step reflex: recorded steps, played when a push is felt (ontogeny.core.reflex) ==========
 *
 * {P}_control_step runs it after the network, on every good step: the jump of the sensed COM
 * velocity (input[{U}_IN_VEL_FORWARD], input[{U}_IN_VEL_LEFT] times their scale) since the last
 * frame fires a schedule when it is over the schedule's threshold along its direction, the body
 * was quiet the frame before (both jumps under {U}_REFLEX_QUIET m/s), {U}_REFLEX_ARM_FRAMES frames
 * have passed since init and none is playing; the largest threshold over wins. The schedule then
 * adds its offsets (linear between knots) to the targets it names, clamped to the joint range,
 * for its duration, then arms again {U}_REFLEX_ARM_FRAMES frames later (a step's landing jumps the
 * velocity too). A bad step resets it (armed again {U}_REFLEX_ARM_FRAMES good frames later).
 * s->reflex_on = 0 turns it off; s->reflex_active says which schedule plays; s->reflex_fired
 * counts the schedules fired since {P}_init (a bad step's reset keeps the count, as reaches).
{table}
 */
#define {U}_NREFLEX {len(c.reflex['schedules'])}
#define {U}_REFLEX_ARM_FRAMES {reflexmod.Player(c.reflex, c.output_names, c.control_hz).arm_frames}
#define {U}_REFLEX_QUIET {_d(c.reflex['quiet'])}
extern const char {P}_reflex_directions[{U}_NREFLEX][9]; /* each schedule's: forward, backward, left, right */
"""


def source(spec) -> str:
    c = spec.c
    if c.reflex is None:
        return ""
    P, U, R = spec.prefix, spec.upper, spec.real
    tab = reflexmod.table(c.reflex, c.output_names)
    nt = max(len(t[3]) for t in tab)
    scale = {i["name"]: float(i.get("scale", 1.0)) for i in c.inputs}

    def rows_of(values, indent="  "):
        return ",\n".join(indent + "{" + ", ".join(_d(v) for v in r) + "}" for r in values)

    times = [t[3] + [t[3][-1]] * (nt - len(t[3])) for t in tab]  # padded: never read past ntime
    offs = []
    for t in tab:
        rows = t[4] + [[0.0] * len(c.outputs)] * (nt - len(t[4]))
        offs.append("  {\n" + rows_of(rows, "    ") + "\n  }")
    lo = ", ".join(_d(o["lo"]) for o in c.outputs)
    hi = ", ".join(_d(o["hi"]) for o in c.outputs)
    used = ",\n".join("  {" + ", ".join("1" if u else "0" for u in t[5]) + "}" for t in tab)
    return f"""
/* ---- the step reflex (ontogeny.core.reflex.Player, operation for operation) -------------------- */

#define {U}_REFLEX_NTIME {nt}
static const int {P}_reflex_axis[{U}_NREFLEX] = {{{", ".join(str(t[0]) for t in tab)}}};  /* 0 forward, 1 left */
static const double {P}_reflex_sign[{U}_NREFLEX] = {{{", ".join(_d(t[1]) for t in tab)}}};
static const double {P}_reflex_threshold[{U}_NREFLEX] = {{{", ".join(_d(t[2]) for t in tab)}}};  /* m/s */
static const int {P}_reflex_ntime[{U}_NREFLEX] = {{{", ".join(str(len(t[3])) for t in tab)}}};
static const double {P}_reflex_vel_scale[2] = {{{_d(scale['vel_forward'])}, {_d(scale['vel_left'])}}};
/* per schedule: the knot times (0, the knots, the end), s, and the offsets there, rad */
static const double {P}_reflex_time[{U}_NREFLEX][{U}_REFLEX_NTIME] = {{
{rows_of(times)}
}};
static const double {P}_reflex_offset[{U}_NREFLEX][{U}_REFLEX_NTIME][{U}_NJOINT] = {{
{",{}".format(chr(10)).join(offs)}
}};
static const unsigned char {P}_reflex_used[{U}_NREFLEX][{U}_NJOINT] = {{
{used}
}};
const char {P}_reflex_directions[{U}_NREFLEX][9] = {{{", ".join('"' + s["direction"] + '"' for s in c.reflex["schedules"])}}};
/* the joint ranges in double, as the reference clamps (a float build's {P}_joint_lo is float) */
static const double {P}_reflex_lo[{U}_NJOINT] = {{{lo}}};
static const double {P}_reflex_hi[{U}_NJOINT] = {{{hi}}};

static void {P}_reflex_reset({P}_state* s) {{
  s->reflex_active = -1;
  s->reflex_phase = 0;
  s->reflex_frames = 0;
  s->reflex_prev_vel[0] = 0.0;
  s->reflex_prev_vel[1] = 0.0;
  s->reflex_prev_jump = HUGE_VAL;
}}

/* One control frame, after the network wrote s->target (a good step). */
static void {P}_reflex_frame({P}_state* s, const {P}_real input[{U}_NINPUT]) {{
  double vel[2], dv[2], jump, t, v0, v1, x;
  int i, j, k, a, pick = -1;
  vel[0] = (double)input[{U}_IN_VEL_FORWARD] * {P}_reflex_vel_scale[0];
  vel[1] = (double)input[{U}_IN_VEL_LEFT] * {P}_reflex_vel_scale[1];
  dv[0] = vel[0] - s->reflex_prev_vel[0];
  dv[1] = vel[1] - s->reflex_prev_vel[1];
  jump = fabs(dv[0]) >= fabs(dv[1]) ? fabs(dv[0]) : fabs(dv[1]);
  if (s->reflex_frames >= {U}_REFLEX_ARM_FRAMES && s->reflex_active < 0 && s->reflex_prev_jump < {U}_REFLEX_QUIET) {{
    for (i = 0; i < {U}_NREFLEX; i++)
      if ({P}_reflex_sign[i] * dv[{P}_reflex_axis[i]] > {P}_reflex_threshold[i] &&
          (pick < 0 || {P}_reflex_threshold[i] > {P}_reflex_threshold[pick]))
        pick = i;
    if (pick >= 0 && s->reflex_on) {{ /* fired (Player.fire) */
      s->reflex_active = pick;
      s->reflex_phase = 0;
      s->reflex_fired++;
    }}
  }}
  s->reflex_prev_vel[0] = vel[0];
  s->reflex_prev_vel[1] = vel[1];
  s->reflex_prev_jump = jump;
  if (s->reflex_frames < {U}_REFLEX_ARM_FRAMES) s->reflex_frames++;
  if (s->reflex_active < 0 || !s->reflex_on) {{
    s->reflex_active = -1;
    return;
  }}
  a = s->reflex_active;
  s->reflex_phase++;
  t = (double)s->reflex_phase / {_d(c.control_hz)};
  if (t >= {P}_reflex_time[a][{P}_reflex_ntime[a] - 1]) {{ /* done: armed again after the arming time */
    s->reflex_active = -1;
    s->reflex_frames = 0;
    return;
  }}
  k = 0;
  while ({P}_reflex_time[a][k + 1] <= t) k++;
  for (j = 0; j < {U}_NJOINT; j++) {{
    if (!{P}_reflex_used[a][j]) continue;
    v0 = {P}_reflex_offset[a][k][j];
    v1 = {P}_reflex_offset[a][k + 1][j];
    x = (double)s->target[j] + (v0 + (v1 - v0) * (t - {P}_reflex_time[a][k]) / ({P}_reflex_time[a][k + 1] - {P}_reflex_time[a][k]));
    s->target[j] = ({R})(x < {P}_reflex_lo[j] ? {P}_reflex_lo[j] : (x > {P}_reflex_hi[j] ? {P}_reflex_hi[j] : x));
  }}
}}
"""
