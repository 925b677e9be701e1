"""Benchmarks, measured side by side in one run (`ontogeny bench rollout`).

rollout: physics steps per second of runtime_c's episode (controller, objectives and PD in
the loop) against plain mj_step on the same model and threads (the same torques replayed
open loop, so the physics is identical), and against the same episode as a plain Python loop
with the mujoco bindings and neat-python's activate.
"""

from __future__ import annotations

import ctypes as ct
import math
import random
import time

import numpy as np

from ontogeny.core import contract, model, network, runtime
from ontogeny.train import task


def thesis_standing_genome(config, seed: int = 0, sigma: float = 0.05):
    """The thesis-sized standing network (Table 5.2): the 5 balance inputs fully connected
    to the 27 outputs, 135 links, small random weights; reach and bias unconnected."""
    from neat.innovation import InnovationTracker

    gc = config.genome_config
    if gc.innovation_tracker is None:
        gc.innovation_tracker = InnovationTracker()
    random.seed(seed)
    genome = config.genome_type(seed)
    genome.configure_new(gc)
    genome.connections.clear()
    rng = random.Random(seed)
    innovation = 0
    for i in gc.input_keys[: len(contract.BALANCE_INPUTS)]:
        for o in gc.output_keys:
            innovation += 1
            genome.add_connection(gc, i, o, rng.gauss(0.0, sigma), True, innovation=innovation)
    return genome


def _time(fn, repeat: int = 3) -> float:
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def python_episode(m, data, ffn, t: task.Task, info: model.ModelInfo, sim: runtime.Simulator) -> int:
    """The episode as a plain Python loop: mujoco bindings, neat-python activate, PD in Python.
    Returns physics steps taken. Sensors mirror ont_character_inputs."""
    import mujoco

    mujoco.mj_resetDataKeyframe(m, data, m.key("rest").id)
    pelvis = m.body("pelvis").id
    feet = [m.site("foot_r").id, m.site("foot_l").id]
    arm, thorax = m.geom("humerus_r").id, m.geom("thorax").id
    qadr = [d.qpos for d in info.dofs]
    vadr = [d.dof for d in info.dofs]
    kp = [t.kp_of(d.name) for d in info.dofs]
    kv = [contract.critical_kv(k) for k in kp]
    target = list(sim.rest)
    rest = list(sim.rest)
    every = t.control_every
    pose_sum = torque_sum = 0.0
    for step in range(t.nstep):
        mujoco.mj_step1(m, data)
        if step % every == 0:
            mujoco.mj_subtreeVel(m, data)
            com, vel = data.subtree_com[pelvis], data.subtree_linvel[pelvis]
            r, l = data.site_xpos[feet[0]], data.site_xpos[feet[1]]
            R = data.xmat[pelvis]
            n = math.hypot(R[0], R[3]) or 1.0
            fx, fy = R[0] / n, R[3] / n
            dx, dy = com[0] - 0.5 * (r[0] + l[0]), com[1] - 0.5 * (r[1] + l[1])
            x = [(dx * fx + dy * fy) / 0.1, (-dx * fy + dy * fx) / 0.1, (vel[0] * fx + vel[1] * fy) / 0.5,
                 (-vel[0] * fy + vel[1] * fx) / 0.5, (com[2] - sim.standing_com_height) / 0.1, 0.0, 1.0]
            # the objectives' per-frame work: pose error, feet, arm-thorax distance
            pose_sum += sum((data.qpos[a] - rest[j]) ** 2 for j, a in enumerate(qadr))
            _ = (r[2], l[2], math.hypot(r[0] - l[0], r[1] - l[1]))
            mujoco.mj_geomDistance(m, data, arm, thorax, 0.05, None)
            s = ffn.activate(x)
            target = [contract.output_to_angle(s[j], sim.lo[j], sim.hi[j]) for j in range(len(s))]
        qpos, qvel, ctrl = data.qpos, data.qvel, data.ctrl
        for j in range(len(target)):
            tau = contract.pd(kp[j], kv[j], target[j], qpos[qadr[j]], qvel[vadr[j]])
            ctrl[j] = tau
            torque_sum += tau * tau
        mujoco.mj_step2(m, data)
    return t.nstep


def rollout(threads: int = 2, episodes: int = 16, duration_s: float = 2.0, python_duration_s: float = 1.0) -> dict:
    """Measure and return the figures; see the module docstring."""
    import mujoco
    import neat

    from ontogeny.train import neat_config

    m = model.load()
    info = model.describe(m)
    names = [d.name for d in info.dofs]
    sim = runtime.Simulator()
    config = neat_config.make_config()
    genome = thesis_standing_genome(config)
    gc = config.genome_config
    net = network.merge([(0, genome)], gc.input_keys, gc.output_keys)
    t = task.standing()
    t.duration_s, t.fail = duration_s, ()  # full-length episodes: every run takes the same steps
    ts = t.to_struct(names, sim.rest, sim.timestep)

    L = runtime.lib()
    log = np.zeros(t.nstep * sim.ndof)
    handle = runtime.NetHandle(net)
    res = runtime.ResultStruct()
    err = ct.create_string_buffer(512)
    dp = ct.POINTER(ct.c_double)
    L.ont_bench_record(sim._ptr, ct.byref(ts), ct.byref(handle.struct), log.ctypes.data_as(dp), ct.byref(res), err, 512)

    steps = episodes * t.nstep
    out = {"threads": threads, "episodes": episodes, "episode_steps": t.nstep, "links": net.nlink}
    for nthread in sorted({1, threads}):
        rollout_s = _time(lambda: sim.evaluate(ts, [net] * episodes, threads=nthread))
        raw_s = _time(lambda: L.ont_bench_replay(sim._ptr, log.ctypes.data_as(dp), t.nstep, episodes, nthread, err, 512))
        out[f"rollout_steps_per_s_{nthread}t"] = steps / rollout_s
        out[f"mj_step_steps_per_s_{nthread}t"] = steps / raw_s
        out[f"ratio_{nthread}t"] = raw_s / rollout_s

    ffn = neat.nn.FeedForwardNetwork.create(genome, config)
    tp = task.standing()
    tp.duration_s, tp.fail = python_duration_s, ()
    data = mujoco.MjData(m)
    py_s = _time(lambda: python_episode(m, data, ffn, tp, info, sim), repeat=2)
    out["python_steps_per_s"] = tp.nstep / py_s
    out["c_vs_python_1t"] = out["rollout_steps_per_s_1t"] / out["python_steps_per_s"]
    return out


def format_rollout(r: dict) -> str:
    lines = [
        f"rollout benchmark: standing episodes of {r['episode_steps']} physics steps, "
        f"{r['links']}-link network, {r['episodes']} episodes per batch",
        f"{'':<34}{'1 thread':>14}" + (f"{str(r['threads']) + ' threads':>14}" if r["threads"] != 1 else ""),
    ]
    ts = sorted({1, r["threads"]})
    row = lambda label, key, fmt: f"{label:<34}" + "".join(f"{fmt.format(r[key.format(t)]):>14}" for t in ts)  # noqa: E731
    lines.append(row("C rollout, steps/s", "rollout_steps_per_s_{}t", "{:,.0f}"))
    lines.append(row("plain mj_step (same torques), steps/s", "mj_step_steps_per_s_{}t", "{:,.0f}"))
    lines.append(row("rollout / mj_step (target >= 0.85)", "ratio_{}t", "{:.3f}"))
    lines.append(f"{'Python loop + neat activate, steps/s':<34}{r['python_steps_per_s']:>14,.0f}")
    lines.append(f"{'C rollout / Python loop (target >= 20)':<34}{r['c_vs_python_1t']:>14.1f}x")
    return "\n".join(lines)
