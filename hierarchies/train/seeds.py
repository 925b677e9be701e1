"""Analytic start genomes: a module's first weights computed instead of evolved (spec key `start`).

    random      NEAT's small random weights (Table A.3): nothing here
    rest_pose   bias weights that put every target at its rest angle. The network maps a DoF's
                output s in [0, 1] to lo + s (hi - lo) and s = sigmoid(SLOPE * w) for a bias link
                of weight w (Eq. 2.1, bias input 1), so

                    w_j = logit((rest_j - lo_j) / (hi_j - lo_j)) / SLOPE

                with the fraction clipped to [REST_CLIP, 1 - REST_CLIP] for a rest angle at (or
                past) a range end. Evaluated through posing's own episode it scores 0.9996 of
                posing's maximum in one evaluation; the thesis evolves the same 27 weights.
    reach_pose  for a reaching module above modules that hold the rest pose: weights on the
                links from the `reach` input (1 while the state machine reaches, else 0) that move
                the module's connected outputs from their rest angles to the arm pose putting the
                hand on the reach goal (rest hand + reach_offset, heading frame), found by damped
                least squares on MuJoCo's site Jacobian with the body at its rest keyframe, and
                shifted by the PD law's steady-state error under gravity there (qfrc_bias / kp):

                    w_j = logit(frac(target_j)) / SLOPE - rest_pose_weight(j)

                Balance while the arm is out is still the module's to learn (NEAT adds it).
    step_prior  for a module on a standing-like one: the hand-made capture-point stepping module
                of ontogeny.train.step_prior (two hidden nodes, their links, two links into the right
                hip and knee), its numbers from there (step_prior.STEP, step_prior.module); the
                module's initial links start at 0. A Start with hidden nodes: NEAT grows around
                them, CMA-ES keeps them fixed and evolves every weight.

The weights are a dict {(input key, output key): weight} over the module's initial links; links
that the start does not set (inputs other than the bias) start at 0 for CMA-ES's mean and with
NEAT's initial noise for NEAT. A start with hidden nodes is a Start: its nodes' keys and every
link it makes, the initial links included, in the order the genome makes them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ontogeny.core.contract import SIGMOID_SLOPE

REST_CLIP = 1e-3  # the fraction of a DoF's range kept from either end: |w| <= 1.40


def rest_pose_weight(lo: float, rest: float, hi: float) -> float:
    """The bias weight whose output is the rest angle: logit((rest - lo) / (hi - lo)) / SLOPE."""
    frac = min(1.0 - REST_CLIP, max(REST_CLIP, (rest - lo) / (hi - lo)))
    return math.log(frac / (1.0 - frac)) / SIGMOID_SLOPE


def angle_weight(lo: float, angle: float, hi: float) -> float:
    """The summed input weight whose output is `angle` (the fraction clipped as for rest)."""
    return rest_pose_weight(lo, angle, hi)


def reach_pose_angles(model, dofs: list, outputs: list, offset, kp: list, iterations: int = 50,
                      hold_under_gravity: bool = True) -> list:
    """Target angles of `dofs` that put the right hand (site hand_r) at its rest position plus
    `offset` (forward, left, up in the pelvis's heading frame) with the body held at the rest
    keyframe; only the DoF indices in `outputs` move. The PD law holds an angle short of its
    target by tau / kp under gravity, so each target is the angle plus qfrc_bias / kp there."""
    import mujoco
    import numpy as np

    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "rest"))
    mujoco.mj_forward(model, d)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "hand_r")
    pelvis = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "pelvis")
    x = d.xmat[pelvis].reshape(3, 3)[:, 0]
    fwd = np.array([x[0], x[1], 0.0]) / np.hypot(x[0], x[1])
    left = np.array([-fwd[1], fwd[0], 0.0])
    goal = d.site_xpos[site] + offset[0] * fwd + offset[1] * left + offset[2] * np.array([0.0, 0.0, 1.0])
    cols = [dofs[o].dof for o in outputs]
    jacp = np.zeros((3, model.nv))
    for _ in range(iterations):  # damped least squares, joint limits clipped each step
        err = goal - d.site_xpos[site]
        mujoco.mj_jacSite(model, d, jacp, None, site)
        J = jacp[:, cols]
        step = J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(3), err)
        for o, dq in zip(outputs, step):
            q = dofs[o].qpos
            d.qpos[q] = min(dofs[o].hi, max(dofs[o].lo, d.qpos[q] + dq))
        mujoco.mj_forward(model, d)
    angles = [float(d.qpos[dofs[o].qpos]) for o in range(len(dofs))]
    if hold_under_gravity:
        for o in outputs:
            angles[o] += float(d.qfrc_bias[dofs[o].dof]) / kp[o]
    return angles


@dataclass(frozen=True)
class Start:
    """A start genome with hidden nodes: their keys, and {(source key, target key): weight} over
    every link it makes (sources input keys or hidden keys; targets hidden or output keys)."""

    weights: dict
    hidden: tuple = field(default_factory=tuple)


def as_start(start) -> Start:
    """A Start from start_weights' dict (no hidden nodes), a Start, or None (no start)."""
    return start if isinstance(start, Start) else Start(weights=dict(start or {}))


def start_weights(start: str, links: list, input_keys: dict, lo, rest, hi, reach_angles=None) -> dict | None:
    """The module's start weights over `links` ((input key, output index) pairs), or None.
    `reach_angles` (reach_pose only): the target angle of every DoF while reaching."""
    if start == "random":
        return None
    if start == "rest_pose":
        return {(i, o): rest_pose_weight(lo[o], rest[o], hi[o]) for i, o in links if i == input_keys["bias"]}
    if start == "reach_pose":
        moved = {(i, o): angle_weight(lo[o], reach_angles[o], hi[o]) - rest_pose_weight(lo[o], rest[o], hi[o])
                 for i, o in links if i == input_keys["reach"]}
        still = {(i, o): 0.0 for i, o in links if i == input_keys["bias"]}  # the rest pose is the modules' below
        return {**still, **moved}
    raise ValueError(f"unknown start {start!r}")
