"""<prefix>_mujoco.h's start-up check, <prefix>_mj_init: find the character's parts by name and
check the model against the trained one (model_contract's tables: armature, axes, body masses,
stiffness, the standing COM height recomputed from the rest pose, integrator, gravity, the
option flags), naming what differs and the trained value. The muscle part of the check is
templates_mujoco_muscle.init; the rest of the adapter, templates_mujoco.py.
"""

from __future__ import annotations

from . import templates_mujoco_muscle


def init(spec) -> str:
    """Finding the character and checking the model: {P}_mj_init."""
    P, U, k = spec.prefix, spec.upper, spec.contract
    integrators = ("mjINT_EULER", "mjINT_RK4", "mjINT_IMPLICIT", "mjINT_IMPLICITFAST")
    flags = "\n".join(f'    {{{d}, 0x{bit:x}, {int(on)}, "{name}"}},' for name, d, bit, on in k.option_flags) or '    {0, 0, 0, ""},'
    return templates_mujoco_muscle.init(spec) + f"""/* Find the character's parts by name (each name with prefix in front; "" for the model as
 * trained) and check the model against the contract (the list at the top of this file).
 * 0, or -1 with a message in error saying what differs and what was trained. Allocates (one
 * scratch mjData for the COM height) and frees; call {P}_mj_prepare_model first. */
static inline int {P}_mj_init({P}_mj* c, const mjModel* m, const char* prefix, char* error, int error_sz) {{
  const double* armature = {P}_joint_armature; /* the header's expected values ({P}.h, "Engine settings") */
  const double* stiffness = {P}_joint_stiffness;
  const double* gravity = {P}_model_gravity;
  static const char* const integrator[4] = {{"Euler", "RK4", "implicit", "implicitfast"}};
  static const struct {{ int disable, bit, trained; const char* name; }} flag[] = {{ /* mjOption flags that change the dynamics */
{flags}
  }};
  double lo[{U}_NJOINT], hi[{U}_NJOINT], axis[3 * {U}_NJOINT], mass[{U}_NBODY], height, sole;
  int j, a, status, nhinge, nbody, dof, jnt, muscles = 0;
  mjData* t;
  memset(c, 0, sizeof(*c));
  {P}_init(&c->ctl);
  {P}_mj_reset(c);
  c->root_qpos = -1;
  if (error && error_sz > 0) error[0] = '\\0';
  else error_sz = 0;
  if ((c->pelvis = {P}_mj_find(m, mjOBJ_BODY, prefix, "pelvis", "body", error, error_sz)) < 0 ||
      (c->sole_site[0] = {P}_mj_find(m, mjOBJ_SITE, prefix, "foot_r", "site", error, error_sz)) < 0 ||
      (c->sole_site[1] = {P}_mj_find(m, mjOBJ_SITE, prefix, "foot_l", "site", error, error_sz)) < 0 ||
      (c->hand_site = {P}_mj_find(m, mjOBJ_SITE, prefix, "hand_r", "site", error, error_sz)) < 0)
    return -1;
  jnt = m->body_jntadr[c->pelvis];
  if (jnt >= 0 && m->jnt_type[jnt] == mjJNT_FREE) c->root_qpos = m->jnt_qposadr[jnt];
  for (a = 0; a < m->nu; a++) muscles |= {P}_mj_character_tendon(c, m, a); /* tendons: a muscle model */
  for (j = 0; j < {U}_NJOINT; j++) {{
    jnt = {P}_mj_find(m, mjOBJ_JOINT, prefix, {P}_joint_names[j], "joint", error, error_sz);
    if (jnt < 0) return -1;
    if (m->jnt_type[jnt] != mjJNT_HINGE) {{
      if (error_sz) snprintf(error, (size_t)error_sz, "joint '%s%s' is not a hinge", prefix, {P}_joint_names[j]);
      return -1;
    }}
    c->qpos[j] = m->jnt_qposadr[jnt];
    c->dof[j] = dof = m->jnt_dofadr[jnt];
    lo[j] = m->jnt_limited[jnt] ? m->jnt_range[2 * jnt] : -(double)INFINITY;
    hi[j] = m->jnt_limited[jnt] ? m->jnt_range[2 * jnt + 1] : (double)INFINITY;
    for (a = 0; a < 3; a++) axis[3 * j + a] = m->jnt_axis[3 * jnt + a];
    c->actuator[j] = -1;
    for (a = 0; a < m->nu; a++)
      if (m->actuator_trntype[a] == mjTRN_JOINT && m->actuator_trnid[2 * a] == jnt) c->actuator[j] = a;
    if (!muscles && (c->actuator[j] < 0 || m->actuator_gear[6 * c->actuator[j]] != 1.0 ||
        m->actuator_dyntype[c->actuator[j]] != mjDYN_NONE || m->actuator_gaintype[c->actuator[j]] != mjGAIN_FIXED ||
        m->actuator_biastype[c->actuator[j]] != mjBIAS_NONE)) {{
      if (error_sz) snprintf(error, (size_t)error_sz, "joint '%s%s' has no plain torque motor (gear 1) driving it",
                             prefix, {P}_joint_names[j]);
      return -1;
    }}
    if (!(fabs(m->dof_armature[dof] - armature[j]) <= 1e-9 * (1.0 + armature[j]))) {{
      if (error_sz) snprintf(error, (size_t)error_sz, "joint '%s%s' has armature %g kg m^2, trained with %g "
                             "(the explicit PD at 1/{U}_PHYSICS_HZ s needs it)", prefix, {P}_joint_names[j],
                             m->dof_armature[dof], armature[j]);
      return -1;
    }}
    if (!(m->dof_damping[dof] >= 0.0 && m->dof_damping[dof] < (double)INFINITY)) {{
      if (error_sz) snprintf(error, (size_t)error_sz, "joint '%s%s' has damping %g Nm s/rad: negative or not finite "
                             "(any damping >= 0 passes)", prefix, {P}_joint_names[j], m->dof_damping[dof]);
      return -1;
    }}
    if (m->jnt_stiffness[jnt] != stiffness[j]) {{
      if (error_sz) snprintf(error, (size_t)error_sz, "joint '%s%s' has stiffness %g Nm/rad, trained with %g "
                             "(call {P}_mj_prepare_model, which sets it)", prefix, {P}_joint_names[j],
                             m->jnt_stiffness[jnt], stiffness[j]);
      return -1;
    }}
  }}
  if ({P}_mj_init_muscles(c, m, prefix, error, error_sz) != 0) return -1; /* none: motors */
  nhinge = 0; /* the character's hinges and bodies: those in the tree of its pelvis */
  nbody = 0;
  for (a = 0; a < m->njnt; a++)
    if (m->jnt_type[a] == mjJNT_HINGE && m->body_rootid[m->jnt_bodyid[a]] == m->body_rootid[c->pelvis]) nhinge++;
  for (a = 0; a < m->nbody; a++) nbody += m->body_rootid[a] == m->body_rootid[c->pelvis];
  status = {P}_check_model(nhinge, lo, hi, m->body_subtreemass[c->pelvis]);
  if (status == {U}_MODEL_OK) status = {P}_check_joint_axes(axis);
  for (a = 0; status == {U}_MODEL_OK && a < {U}_NBODY; a++) {{
    int b = {P}_mj_find(m, mjOBJ_BODY, prefix, {P}_body_names[a], "body", error, error_sz);
    if (b < 0) return -1;
    mass[a] = m->body_mass[b];
  }}
  if (status == {U}_MODEL_OK) status = {P}_check_body_masses(nbody, mass);
  if (status != {U}_MODEL_OK) {{
    j = {U}_STATUS_INDEX(status);
    if (!error_sz) return -1;
    if ({U}_STATUS_KIND(status) == {U}_MODEL_RANGE)
      snprintf(error, (size_t)error_sz, "joint '%s%s' has range %g..%g, trained with %g..%g", prefix,
               {P}_joint_names[j], lo[j], hi[j], (double){P}_joint_lo[j], (double){P}_joint_hi[j]);
    else if ({U}_STATUS_KIND(status) == {U}_MODEL_AXIS)
      snprintf(error, (size_t)error_sz, "joint '%s%s' has axis (%g %g %g), trained with (%g %g %g) in its body's frame",
               prefix, {P}_joint_names[j], axis[3 * j], axis[3 * j + 1], axis[3 * j + 2], {P}_joint_axis[j][0],
               {P}_joint_axis[j][1], {P}_joint_axis[j][2]);
    else if (status == {U}_MODEL_NJOINT)
      snprintf(error, (size_t)error_sz, "the character under %spelvis has %d hinge joints, trained with %d "
               "({P}_joint_names)", prefix, nhinge, {U}_NJOINT);
    else if (status == {U}_MODEL_NBODY)
      snprintf(error, (size_t)error_sz, "the character under %spelvis has %d bodies, trained with %d ({P}_body_names)",
               prefix, nbody, {U}_NBODY);
    else if ({U}_STATUS_KIND(status) == {U}_MODEL_BODY_MASS)
      snprintf(error, (size_t)error_sz, "body '%s%s' has mass %g kg, trained with %g kg (each body within %g kg)",
               prefix, {P}_body_names[j], mass[j], {P}_body_mass[j], {U}_BODY_MASS_TOLERANCE * {U}_MODEL_MASS);
    else
      snprintf(error, (size_t)error_sz, "%s: %g kg under %spelvis, trained with %g kg ({U}_MODEL_MASS)",
               {P}_model_status_string(status), m->body_subtreemass[c->pelvis], prefix, {U}_MODEL_MASS);
    return -1;
  }}
  if (fabs(m->opt.timestep * {U}_PHYSICS_HZ - 1.0) > 1e-9) {{
    if (error_sz) snprintf(error, (size_t)error_sz, "timestep %g s, trained at %g s (call {P}_mj_prepare_model)",
                           m->opt.timestep, 1.0 / {U}_PHYSICS_HZ);
    return -1;
  }}
  if (m->opt.integrator != {k.integrator}) {{
    if (error_sz) snprintf(error, (size_t)error_sz, "the integrator is %s, trained with %s",
                           m->opt.integrator >= 0 && m->opt.integrator < 4 ? integrator[m->opt.integrator] : "unknown",
                           integrator[{integrators.index(k.integrator) if k.integrator in integrators else 0}]);
    return -1;
  }}
  for (a = 0; a < 3; a++)
    if (!(fabs(m->opt.gravity[a] - gravity[a]) <= 1e-9)) {{
      if (error_sz) snprintf(error, (size_t)error_sz, "gravity is (%g %g %g) m/s^2, trained with (%g %g %g)",
                             m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2], gravity[0], gravity[1], gravity[2]);
      return -1;
    }}
  for (a = 0; a < (int)(sizeof(flag) / sizeof(flag[0])); a++)
    if ((((flag[a].disable ? m->opt.disableflags : m->opt.enableflags) & flag[a].bit) != 0) != flag[a].trained) {{
      if (error_sz) snprintf(error, (size_t)error_sz, "the option flag %s is %s, trained %s", flag[a].name,
                             flag[a].trained ? "off" : "on", flag[a].trained ? "on" : "off");
      return -1;
    }}
  /* the standing COM height of this model's rest pose, as {U}_STANDING_COM_HEIGHT was computed */
  t = mj_makeData(m);
  if (!t) {{
    if (error_sz) snprintf(error, (size_t)error_sz, "mj_makeData failed (for the COM height check)");
    return -1;
  }}
  {P}_mj_set_rest_pose(c, m, t, 0.0, 0.0);
  mj_kinematics(m, t);
  mj_comPos(m, t);
  sole = fmin(t->site_xpos[3 * c->sole_site[0] + 2], t->site_xpos[3 * c->sole_site[1] + 2]);
  height = t->subtree_com[3 * c->pelvis + 2] - sole;
  mj_deleteData(t);
  if (!(fabs(height - {U}_STANDING_COM_HEIGHT) <= {U}_MJ_COM_HEIGHT_TOLERANCE)) {{
    if (error_sz) snprintf(error, (size_t)error_sz, "the standing COM height is %.4f m in this model, trained with "
                           "%.4f m ({U}_STANDING_COM_HEIGHT): mass or geometry moved", height, {U}_STANDING_COM_HEIGHT);
    return -1;
  }}
  return 0;
}}

"""
