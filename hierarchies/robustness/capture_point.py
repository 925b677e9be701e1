"""The capture-point bound of `ontogeny robustness` (the reference in the plot and the table).

With the COM at height z above the floor, omega = sqrt(g / z), an impulse J on a body of mass M
moves the capture point by J / (M omega); the stance can take it without stepping while the
capture point stays in the support polygon (the convex hull of the foot boxes' soles),
J <= M omega d(theta), d the distance from the COM's ground projection to the polygon's edge in
the push's direction. Taken from the unpushed harness run's state at --push-at, on the
controller's model (or --model).
"""

from __future__ import annotations

import math
from pathlib import Path

from ontogeny.harness import driver as harness
from ontogeny.robustness.settings import DIRECTIONS, RobustnessError, Settings


def _hull(points):
    """Convex hull, counter-clockwise (Andrew's monotone chain)."""
    pts = sorted(set(map(tuple, points)))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def _inside(c, hull) -> bool:
    """c within the counter-clockwise hull (on its edge counts)."""
    n = len(hull)
    if n < 3:
        return False
    for i in range(n):
        a, b = hull[i], hull[(i + 1) % n]
        if (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) < -1e-12:
            return False
    return True


def _ray_to_edge(c, u, hull) -> float:
    """Distance from c along the unit vector u to the hull's boundary, for c inside the hull
    (callers check _inside first: from outside, the ray may miss the hull and this is inf)."""
    best = math.inf
    for i in range(len(hull)):
        a, b = hull[i], hull[(i + 1) % len(hull)]
        ex, ey = b[0] - a[0], b[1] - a[1]
        det = u[0] * (-ey) + u[1] * ex
        if abs(det) < 1e-15:
            continue
        rx, ry = a[0] - c[0], a[1] - c[1]
        t = (rx * (-ey) + ry * ex) / det
        w = (u[0] * ry - u[1] * rx) / det
        if t >= 0 and -1e-12 <= w <= 1 + 1e-12:
            best = min(best, t)
    return best


def capture_bound(b: harness.Build, s: Settings, folder: Path) -> dict:
    """J_max(theta) = M omega d(theta) for the stance of the unpushed run at s.push_at."""
    import mujoco
    import numpy as np

    traj = folder / "stance.npy"
    model = ["--model", s.model] if s.model else []
    r = harness.run(b, ["--engine", s.engine, *s.without_args(), "--duration", repr(s.push_at), "--trajectory", traj, "--fps",
                        "50", "--quiet", *model], capture=True)
    if r.returncode != 0:
        raise RobustnessError(f"the harness failed on the unpushed stance run:\n{r.stdout}{r.stderr}")
    rows = np.load(traj)
    traj.unlink()
    m = mujoco.MjModel.from_xml_path(str(s.model or b.tasks.model))
    d = mujoco.MjData(m)
    d.qpos[:] = rows[-1][6:6 + m.nq]
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    corners = []
    for g in range(m.ngeom):
        if m.geom_type[g] != mujoco.mjtGeom.mjGEOM_BOX or m.geom_bodyid[g] == 0:
            continue
        R, size = d.geom_xmat[g].reshape(3, 3), m.geom_size[g]
        for sx in (-1, 1):
            for sy in (-1, 1):
                for sz in (-1, 1):
                    corners.append(d.geom_xpos[g] + R @ (size * [sx, sy, sz]))
    if not corners:
        return {}
    corners = np.array(corners)
    sole = corners[corners[:, 2] < corners[:, 2].min() + 0.01][:, :2]  # the soles: the lowest corners
    hull = _hull(sole.tolist())
    root = 1
    com, mass = d.subtree_com[root], float(m.body_subtreemass[root])
    omega = math.sqrt(-float(m.opt.gravity[2]) / float(com[2]))
    # a stance already falling (the COM's projection outside its soles at push_at) takes no push
    # without a step: its bound is 0 in every direction, and the result says why
    inside = _inside(com[:2], hull)
    out = {"time_s": float(rows[-1][0]), "com_m": [float(x) for x in com], "mass_kg": mass, "omega_per_s": omega,
           "support_polygon_m": [[float(x), float(y)] for x, y in hull], "com_inside_support": inside, "bound_Ns": {}}
    for name, deg in DIRECTIONS.items():
        u = (math.cos(math.radians(deg)), math.sin(math.radians(deg)))
        out["bound_Ns"][name] = mass * omega * _ray_to_edge(com[:2], u, hull) if inside else 0.0
    return out
