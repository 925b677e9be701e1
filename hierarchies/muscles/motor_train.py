"""Training the evolved lower motor layer (ontogeny.core.motor_layer defines it).

Per DoF a fixed-topology network (4 inputs, 4 tanh units, 2 logistic outputs: runtime_c/ont_motor.h
says what it computes) maps the target angle's error, the angular velocity and the pair's two
activations to the pair's excitations, in place of the PD law and the hand-written torque ->
excitation layer. DoF alike share weights: the left and right of each joint DoF form one group
(15 groups for 27 DoF), so a module is one joint DoF of the anatomy, as in the thesis.

Training (`python -m ontogeny.muscles.motor_train train`): the thesis's first stage, a fixed-pelvis
tracking task. The pelvis is welded 1 m above its standing height (the free joint removed, so the
feet hang clear of the floor); every DoF gets random target steps (every 0.5 s; every other one anywhere in the
inner 80 % of its range, the others near its rest angle, where standing works) and a random constant load torque (up to LOAD of the resisting muscle's r * F_max) per segment,
so a module learns to hold a pose under load, not only to swing a hanging limb. One CMA-ES (the
`cma` package) per group, all stepping together: episode k of a generation runs candidate k of every
group at once, and each group's fitness is only its own DoF's tracking error (a shared episode,
separate fitnesses: 15 optimisations for the price of one population of episodes). The fitness is
Eq. 4.1 with one error term, as a fraction of its maximum:
    f = (1 + W / (1 + x)) / (1 + W),   x = RMS(target - theta) / ERR_SCALE_RAD,
the RMS over the episode from SETTLE_S after each step (convergence and holding: what posing needs).
Every physics step the layer runs in runtime_c (ont_motor_excitations through ctypes), the same C
the trainer's episodes and the harness run; motor_module / excitations below are its Python
reference (the same bits in double, tests/test_motor_layer.py).
"""

from __future__ import annotations

import ctypes as ct
import sys
import time
from pathlib import Path

import numpy as np

from ontogeny.core.motor_layer import NHID, NIN, NPARAM, MotorLayer
from ontogeny.core.front_door import Parser

SEGMENT_S = 0.5  # a new target and load every 0.5 s
EPISODE_S = 4.0
LOAD = 0.25  # load torque, fraction of r * F_max of the muscle that resists it
SETTLE_S = 0.2  # the error counts from 0.2 s after each step: convergence and holding, not the swing
NEAR_RAD = 0.15  # every other target: the rest angle + N(0, 0.15 rad)
ERR_SCALE_RAD = 0.035  # x = 1 at an RMS error of 2 degrees (posing's 95 % of max is about 2 degrees)
W = 1.0


# --- the fixed-pelvis tracking task -----------------------------------------------------------

def welded_model(xml: Path, lift: float = 1.0):
    """The muscle model with the pelvis welded `lift` m above its rest height (free joint removed)."""
    import mujoco

    if not Path(xml).is_file():  # a device or folder: MuJoCo would leave a MUJOCO_LOG.TXT about it
        raise ValueError(f"{xml}: not an MJCF file (missing, a folder, a device or another special file)")
    spec = mujoco.MjSpec.from_file(str(xml))
    model0 = spec.compile()
    data0 = mujoco.MjData(model0)
    mujoco.mj_resetDataKeyframe(model0, data0, 0)
    pelvis = spec.body("pelvis")
    free = [j for j in pelvis.joints if j.type == mujoco.mjtJoint.mjJNT_FREE]
    for j in free:
        spec.delete(j)
    pelvis.pos = [float(data0.qpos[0]), float(data0.qpos[1]), float(data0.qpos[2]) + lift]
    pelvis.quat = [float(v) for v in data0.qpos[3:7]]
    rest = np.array(data0.qpos[7:])
    for k in list(spec.keys):
        spec.delete(k)
    # welded, the pelvis is part of the world body, whose children MuJoCo's parent-child filter
    # does not exclude: the free model's exclusions, restored
    for child in pelvis.bodies:
        spec.add_exclude(bodyname1="pelvis", bodyname2=child.name)
    return spec.compile(), rest


class Tracker:
    """The tracking episode, the layer in runtime_c: evaluate weights (a list of per-group params)."""

    def __init__(self, xml: Path, seed: int, episodes: int = 1):
        import mujoco

        from ontogeny.core import muscles, runtime

        self.xml = xml
        self.model, self.rest = welded_model(xml)
        self.data = mujoco.MjData(self.model)
        ms = muscles.from_model(self.model)
        self.dof_names = ms.dof_names
        self.layer = MotorLayer.for_model(ms.dof_names)
        m = self.model
        hinges = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
        self.qadr = np.array([m.jnt_qposadr[j] for j in hinges])
        self.vadr = np.array([m.jnt_dofadr[j] for j in hinges])
        self.lo, self.hi = m.jnt_range[hinges, 0].copy(), m.jnt_range[hinges, 1].copy()
        self.pos = (ct.c_int * len(hinges))(*ms.pos)
        self.neg = (ct.c_int * len(hinges))(*ms.neg)
        fmax = np.array([mu.prm[2] * abs(mu.coef) for mu in ms.muscles])
        self.tup, self.tdown = fmax[ms.pos], fmax[ms.neg]  # r * F_max of each side
        self.nstep = int(round(EPISODE_S / m.opt.timestep))
        seg = int(round(SEGMENT_S / m.opt.timestep))
        self.seg, self.settle = seg, int(round(SETTLE_S / m.opt.timestep))
        self.counted = (self.nstep // seg) * (seg - self.settle)
        rng = np.random.default_rng(seed)
        n, nseg = len(hinges), self.nstep // seg
        span = self.hi - self.lo
        self.plans = []
        for _ in range(episodes):
            tg = self.lo + span * (0.1 + 0.8 * rng.random((nseg, n)))  # anywhere in the range
            near = np.clip(self.rest + NEAR_RAD * rng.standard_normal((nseg, n)), self.lo + 0.1 * span, self.hi - 0.1 * span)
            tg[1::2] = near[1::2]  # every other segment near the rest pose, where standing works
            tg[0] = self.rest  # first segment: hold the rest pose
            u = rng.random((nseg, n))  # a load the up muscle resists (< 0) or the down one (> 0)
            load = LOAD * np.where(u < 0.5, -self.tup * (1 - 2 * u), self.tdown * (2 * u - 1))
            self.plans.append((np.repeat(tg, seg, axis=0), np.repeat(load, seg, axis=0)))
        self.lib = runtime.lib()

    def run(self, params, plan=0, record=False):
        """Per-DoF RMS tracking error (rad) of one episode with these per-group weights."""
        self.layer.params = params
        s = self.layer.struct()
        sref, fn = ct.byref(s), self.lib.ont_motor_excitations
        dp = ct.POINTER(ct.c_double)
        ptrs = None

        def control(tgt, th, dth, act, ctrl):
            nonlocal ptrs
            if ptrs is None:  # the episode's buffers, the same arrays every step
                ptrs = [a.ctypes.data_as(dp) for a in (tgt, th, dth, self.lo, self.hi, act, ctrl)]
            fn(sref, self.pos, self.neg, *ptrs)

        return self._episode(plan, control, record)

    def run_handwritten(self, plan=0):
        """The same episode through the PD law (contract.pd with the project's default gains,
        critically damped, Task().tau_max) and the hand-written pair layer (runtime_c's
        ont_muscle_activations)."""
        from ontogeny.core import contract, runtime
        from ontogeny.train.task import Task

        L = self.lib
        L.ont_muscle_activations.argtypes = [ct.c_void_p, ct.POINTER(ct.c_int), ct.POINTER(ct.c_int), ct.c_int,
                                             *[ct.POINTER(ct.c_double)] * 4, ct.c_double, ct.c_double,
                                             ct.POINTER(ct.c_double)]
        if not hasattr(self, "_sim"):
            self._sim = runtime.Simulator(self.xml)
        mus = L.ont_sim_character(self._sim._ptr).contents.muscle
        kp = [contract.default_kp(nm) for nm in self.dof_names]
        kv = [contract.critical_kv(k) for k in kp]
        tau_max = Task().tau_max
        n, dt = len(self.qadr), self.model.opt.timestep
        tau = np.zeros(n)
        dp = ct.POINTER(ct.c_double)

        def control(tgt, th, dth, act, ctrl):
            for j in range(n):
                tau[j] = contract.pd(kp[j], kv[j], tgt[j], th[j], dth[j], tau_max)
            L.ont_muscle_activations(mus, self.pos, self.neg, n, tau.ctypes.data_as(dp), th.ctypes.data_as(dp),
                                     dth.ctypes.data_as(dp), act.ctypes.data_as(dp), 0.05, dt, ctrl.ctypes.data_as(dp))

        return self._episode(plan, control)[0]

    def _episode(self, plan, control, record=False):
        """One fixed-pelvis tracking episode: plan `plan`'s targets and loads, `control(target,
        angle, velocity, activation, ctrl)` filling ctrl between mj_step1 and mj_step2; the per-DoF
        RMS error (rad) once each step has had SETTLE_S to converge (inf if the state diverges),
        and the angles per step when `record`."""
        import mujoco

        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[self.qadr] = self.rest
        mujoco.mj_forward(m, d)
        targets, loads = self.plans[plan]
        n = len(self.qadr)
        th, dth, tgt = np.zeros(n), np.zeros(n), np.zeros(n)
        act, ctrl = np.zeros(m.nu), np.zeros(m.nu)
        err2 = np.zeros(n)
        qfrc = np.zeros(m.nv)
        trace = [] if record else None
        for step in range(self.nstep):
            tgt[:] = targets[step]
            qfrc[self.vadr] = loads[step]
            d.qfrc_applied[:] = qfrc
            mujoco.mj_step1(m, d)
            np.take(d.qpos, self.qadr, out=th)
            np.take(d.qvel, self.vadr, out=dth)
            act[:] = d.act
            control(tgt, th, dth, act, ctrl)
            d.ctrl[:] = ctrl
            mujoco.mj_step2(m, d)
            if step % self.seg >= self.settle:
                e = tgt - th
                err2 += e * e
            if record:
                trace.append(th.copy())
            if not np.all(np.isfinite(d.qpos)):
                return np.full(n, np.inf), trace
        return np.sqrt(err2 / self.counted), trace


def fitness_fraction(rms_rad) -> np.ndarray:
    """Eq. 4.1 with one error term, as a fraction of its maximum."""
    x = np.asarray(rms_rad) / ERR_SCALE_RAD
    return (1 + W / (1 + x)) / (1 + W)


def train(xml: Path, seed: int, generations: int, popsize: int, sigma: float, out: Path, log=print,
          episodes: int = 1) -> MotorLayer:
    import cma

    t0, c0 = time.time(), time.process_time()
    tr = Tracker(xml, seed, episodes)
    layer = tr.layer
    ng = len(layer.group_names)
    members = [[j for j, g in enumerate(layer.groups) if g == k] for k in range(ng)]
    es = [cma.CMAEvolutionStrategy(_initial(), sigma, {"popsize": popsize, "seed": seed * 1000 + k + 1,
                                                       "verbose": -9, "CMA_diagonal": False})
          for k in range(ng)]
    best = [(-1.0, _initial()) for _ in range(ng)]
    evals = 0
    history = []
    for gen in range(generations):
        cands = [e.ask() for e in es]
        losses = [[0.0] * popsize for _ in range(ng)]
        for i in range(popsize):
            runs = [tr.run([list(cands[k][i]) for k in range(ng)], plan)[0] for plan in range(episodes)]
            evals += episodes
            rms = np.max(runs, axis=0)  # inf where any episode diverged
            frac = np.mean([fitness_fraction(r) for r in runs], axis=0)
            for k in range(ng):
                f = float(np.mean(frac[members[k]])) if np.all(np.isfinite(rms[members[k]])) else 0.0
                losses[k][i] = -f
                if f > best[k][0]:
                    best[k] = (f, list(cands[k][i]))
        for k in range(ng):
            es[k].tell(cands[k], losses[k])
        mean_best = float(np.mean([b[0] for b in best]))
        history.append(mean_best)
        log(f"generation {gen}: mean over groups of the best fraction {mean_best:.4f} "
            f"(worst group {min(b[0] for b in best):.4f}), {evals} episodes, {time.process_time() - c0:.0f} s CPU")
    layer.params = [b[1] for b in best]
    rms, _ = tr.run(layer.params)
    layer.meta = {"seed": seed, "generations": generations, "popsize": popsize, "sigma": sigma,
                  "sequences_per_evaluation": episodes, "episodes": evals,
                  "cpu_s": round(time.process_time() - c0, 1), "wall_s": round(time.time() - t0, 1),
                  "task": {"episode_s": EPISODE_S, "segment_s": SEGMENT_S, "settle_s": SETTLE_S, "near_rad": NEAR_RAD,
                           "load": LOAD, "err_scale_rad": ERR_SCALE_RAD},
                  "fitness_per_group": {layer.group_names[k]: round(best[k][0], 5) for k in range(ng)},
                  "rms_rad_per_dof": {layer.dof_names[j]: round(float(rms[j]), 5) for j in range(layer.ndof)},
                  "history": [round(h, 5) for h in history],
                  "command": f"python -m ontogeny.muscles.motor_train train --seed {seed} --generations {generations} "
                             f"--popsize {popsize} --sigma {sigma} --sequences {episodes} --out {out}"}
    layer.save(out)
    return layer


def _initial() -> list:
    """CMA-ES's start: a PD-like module, one unit h = tanh(x0 - 5 x1) (error, damped), pulling the
    up muscle with +3 h and the down one with -3 h, both at excitation 0.12 when h = 0."""
    p = [0.0] * NPARAM
    p[0], p[1] = 1.0, -5.0  # W[0][0], W[0][1]
    v = NHID * (NIN + 1)
    p[v], p[v + NHID] = 3.0, -3.0  # V[0][0], V[1][0]
    p[-2] = p[-1] = -2.0
    return p


def main(argv=None) -> int:
    from ontogeny.core.paths import MODELS_DIR

    ap = Parser(prog="python -m ontogeny.muscles.motor_train")
    sub = ap.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("train", help="evolve the lower motor layer on the fixed-pelvis tracking task")
    t.add_argument("--model", type=Path, default=MODELS_DIR / "humanoid27_muscles.xml")
    t.add_argument("--seed", type=int, default=1)
    t.add_argument("--generations", type=int, default=60)
    t.add_argument("--popsize", type=int, default=12)
    t.add_argument("--sigma", type=float, default=1.0)
    t.add_argument("--sequences", type=int, default=1, help="target and load sequences per evaluation")
    t.add_argument("--out", type=Path, required=True)
    c = sub.add_parser("compare", help="tracking error of a layer against PD + the hand-written layer, fresh seeds")
    c.add_argument("layer", type=Path)
    c.add_argument("--model", type=Path, default=MODELS_DIR / "humanoid27_muscles.xml")
    c.add_argument("--seeds", type=int, nargs="+", default=[101, 102, 103])
    a = ap.parse_args(argv)
    if a.cmd == "train":
        if a.sequences < 1 or a.generations < 1 or a.popsize < 2:
            ap.error("--sequences and --generations must be >= 1, --popsize >= 2")
        train(a.model, a.seed, a.generations, a.popsize, a.sigma, a.out, episodes=a.sequences)
    else:
        compare(MotorLayer.load(a.layer), a.model, a.seeds)
    return 0


def compare(layer: MotorLayer, xml: Path, seeds, log=print) -> dict:
    """Tracking on fresh target and load sequences: the evolved layer against PD + the pair layer."""
    rows = {"evolved": [], "hand-written": []}
    for seed in seeds:
        tr = Tracker(xml, seed)
        rows["evolved"].append(tr.run(layer.params)[0])
        rows["hand-written"].append(tr.run_handwritten())
    out = {}
    for name, r in rows.items():
        r = np.array(r)
        out[name] = {"fraction": float(fitness_fraction(r).mean()), "rms_deg": float(np.degrees(np.sqrt((r ** 2).mean())))}
        log(f"{name:>13}: fitness {out[name]['fraction']:.4f} of max, RMS error {out[name]['rms_deg']:.2f} deg "
            f"(seeds {', '.join(map(str, seeds))}, from {SETTLE_S} s after each step)")
    return out


if __name__ == "__main__":  # one line for a refusal or a bug, as `ontogeny` does
    from ontogeny.core import front_door

    sys.exit(front_door.guarded("python -m ontogeny.muscles.motor_train", main))
