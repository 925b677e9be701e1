"""ctypes binding to runtime_c (libontogeny.so, beside this file): batched episodes from Python.

The library is built by `make setup` and `make lib` in a checkout (hierarchies/libontogeny.so)
and by `pip install` in an installed package (ontogeny/libontogeny.so), with the one recipe in
mujoco_build.build_runtime; nothing compiles at import time. Structures here mirror
runtime_c/ont_episode.h and ont_net.h field for field; tests/test_runtime.py checks the sizes
against the C side.
"""

from __future__ import annotations

import ctypes as ct
import errno
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ontogeny.core import stepper
from ontogeny.core.network import FlatNet
from ontogeny.core.paths import DEFAULT_MODEL, IN_CHECKOUT, RUNTIME_LIBRARY

MAX_DOF = 64
MAX_MUSCLE = 128  # ONT_MAX_MUSCLE
MAX_QVEL = 128  # ONT_MAX_QVEL
MOTOR_NPARAM = 30  # ONT_MOTOR_NPARAM (hierarchies/core/motor_layer.py's NPARAM)
MOTOR_MAX_GROUP = 32  # ONT_MOTOR_MAX_GROUP
MOTOR_MAX_DOF = 64  # ONT_MOTOR_MAX_DOF
NOBJ = 6
NCOMMAND = 16  # ont_offset.h's ONT_NCOMMAND: commands in a step episode's schedule
OFFSET_TRACE = 18  # ont_offset.h's ONT_OFFSET_TRACE: per control frame of an offset episode's trace
OBJECTIVES = ("rest", "rest_end", "com", "feet", "reach", "torque")
REASONS = ("done", "pose", "com_low", "foot_high", "feet_apart", "arm", "diverged", "bad_network")
FAIL_BITS = {"pose": 1, "com_low": 2, "foot_high": 4, "feet_apart": 8, "arm": 16}


class RuntimeError_(RuntimeError):
    """The C runtime refused a request (bad task, batch allocation failed)."""


class NetStruct(ct.Structure):
    _fields_ = [
        ("ninput", ct.c_int),
        ("noutput", ct.c_int),
        ("nnode", ct.c_int),
        ("nlink", ct.c_int),
        ("first_link", ct.POINTER(ct.c_int)),
        ("link_src", ct.POINTER(ct.c_int)),
        ("link_w", ct.POINTER(ct.c_double)),
        ("link_module", ct.POINTER(ct.c_int)),
        ("output_node", ct.POINTER(ct.c_int)),
    ]


class TaskStruct(ct.Structure):
    _fields_ = [
        ("ndof", ct.c_int),
        ("nstep", ct.c_int),
        ("control_every", ct.c_int),
        ("kp", ct.c_double * MAX_DOF),
        ("kv", ct.c_double * MAX_DOF),
        ("tau_max", ct.c_double),
        ("rest", ct.c_double * MAX_DOF),
        ("pose_dof", ct.c_ubyte * MAX_DOF),
        ("reach_dof", ct.c_ubyte * MAX_DOF),
        ("weight", ct.c_double * NOBJ),
        ("scale", ct.c_double * NOBJ),
        ("fail", ct.c_uint),
        ("pose_limit", ct.c_double),
        ("com_drop", ct.c_double),
        ("foot_high", ct.c_double),
        ("feet_apart", ct.c_double),
        ("arm_penetration", ct.c_double),
        ("reach", ct.c_int),
        ("reach_offset", ct.c_double * 3),
        ("reach_tol", ct.c_double),
        ("reach_hold_frames", ct.c_int),
        ("bonus", ct.c_double),
    ]


class StepConfigStruct(ct.Structure):
    """ont_offset.h's ont_step_config: the stepper's parameters, driven DoFs and control rate."""
    _fields_ = [
        ("param", ct.c_double * stepper.NPARAM),
        ("joint", ct.c_int * stepper.NOFF),
        ("hz", ct.c_double),
        ("ncommand", ct.c_int),
        ("command", (ct.c_double * 4) * NCOMMAND),
    ]


class StepStateStruct(ct.Structure):
    """ont_step.h's ont_step_state (ontogeny.core.stepper.Stepper's fields)."""
    _fields_ = [
        ("phase", ct.c_int), ("swing", ct.c_int), ("cross", ct.c_int), ("close", ct.c_int), ("lifted", ct.c_int), ("walked", ct.c_int), ("stopped", ct.c_int), ("frames", ct.c_int), ("since", ct.c_int), ("fade", ct.c_int),
        ("steps", ct.c_int), ("taken", ct.c_int), ("prev_h", ct.c_double * 2), ("init", ct.c_double * 2),
        ("target", ct.c_double * 2), ("hold", ct.c_double * stepper.NOFF), ("off", ct.c_double * stepper.NOFF),
        ("out", ct.c_double * stepper.NOFF), ("walk_v", ct.c_double * 2), ("yaw", ct.c_double),
        ("yaw_hold", ct.c_double * 2),
    ]


STEP_TRACE = 15 + stepper.NOFF + 4 + stepper.NOFF + 3  # ont_offset.h's ONT_STEP_TRACE


def step_config(p, joint, hz: float, commands=()) -> StepConfigStruct:
    """An ont_step_config of a parameter vector (stepper.PARAMS' order), the DoF per offset (-1:
    none), the control rate and a schedule of commands ((from s, forward, left m/s[, turn
    rad/s to the left: 0 when left out]), times ascending, at most NCOMMAND; none: stand)."""
    commands = [tuple(float(v) for v in c) for c in commands]
    if len(commands) > NCOMMAND or any(len(c) not in (3, 4) for c in commands):
        raise ValueError(f"a command schedule is at most {NCOMMAND} (time, forward, left[, turn]) tuples, got {commands!r}")
    commands = [c + (0.0,) * (4 - len(c)) for c in commands]
    if any(b[0] < a[0] for a, b in zip(commands, commands[1:])):
        raise ValueError(f"a command schedule's times ascend, got {[c[0] for c in commands]}")
    cfg = StepConfigStruct()
    cfg.ncommand = len(commands)
    for k, c in enumerate(commands):
        for i in range(4):
            cfg.command[k][i] = c[i]
    for k, v in enumerate(p):
        cfg.param[k] = float(v)
    for k, j in enumerate(joint):
        cfg.joint[k] = int(j)
    cfg.hz = float(hz)
    return cfg


class ResultStruct(ct.Structure):
    _fields_ = [
        ("fitness", ct.c_double),
        ("fitness_max", ct.c_double),
        ("frames", ct.c_int),
        ("frames_target", ct.c_int),
        ("reason", ct.c_int),
        ("error", ct.c_double * NOBJ),
        ("reaches", ct.c_int),
        ("returns", ct.c_int),
        ("min_com_height", ct.c_double),
        ("max_foot_height", ct.c_double),
        ("max_feet_apart", ct.c_double),
        ("hand_error", ct.c_double),
    ]


class FrameStruct(ct.Structure):
    _fields_ = [
        ("theta", ct.c_double * MAX_DOF),
        ("com_offset", ct.c_double * 2),
        ("com_height_error", ct.c_double),
        ("foot_height", ct.c_double * 2),
        ("feet_apart", ct.c_double),
        ("hand", ct.c_double * 3),
        ("arm_penetration", ct.c_double),
    ]


class MuscleStruct(ct.Structure):
    _fields_ = [
        ("dof", ct.c_int),
        ("coef", ct.c_double),
        ("lengthrange", ct.c_double * 2),
        ("prm", ct.c_double * 9),
        ("dynprm", ct.c_double * 3),
        ("acc0", ct.c_double),
    ]


class CharacterStruct(ct.Structure):
    _fields_ = [
        ("ndof", ct.c_int),
        ("qpos", ct.c_int * MAX_DOF),
        ("dof", ct.c_int * MAX_DOF),
        ("lo", ct.c_double * MAX_DOF),
        ("hi", ct.c_double * MAX_DOF),
        ("rest", ct.c_double * MAX_DOF),
        ("root_body", ct.c_int),
        ("foot_site", ct.c_int * 2),
        ("hand_site", ct.c_int),
        ("humerus_geom", ct.c_int),
        ("thorax_geom", ct.c_int),
        ("rest_key", ct.c_int),
        ("standing_com_height", ct.c_double),
        ("rest_hand", ct.c_double * 3),
        ("nmuscle", ct.c_int),
        ("muscle_pos", ct.c_int * MAX_DOF),
        ("muscle_neg", ct.c_int * MAX_DOF),
        ("muscle_act", ct.c_int * MAX_MUSCLE),
        ("muscle", MuscleStruct * MAX_MUSCLE),
        ("muscle_general", ct.c_int),
        ("dof_of_qvel", ct.c_int * MAX_QVEL),
        ("motor", ct.c_void_p),
    ]


class MotorStruct(ct.Structure):
    """ont_motor: the evolved lower motor layer's weights (hierarchies/core/motor_layer.py)."""

    _fields_ = [
        ("ndof", ct.c_int),
        ("ngroup", ct.c_int),
        ("group", ct.c_int * MOTOR_MAX_DOF),
        ("param", (ct.c_double * MOTOR_NPARAM) * MOTOR_MAX_GROUP),
    ]


class ObjectivesStruct(ct.Structure):
    _fields_ = [
        ("task", ct.POINTER(TaskStruct)),
        ("frames", ct.c_int),
        ("state", ct.c_int),
        ("state_frames", ct.c_int),
        ("rest_sum", ct.c_double),
        ("rest_norm_sum", ct.c_double),
        ("reach_sum", ct.c_double),
        ("torque_sum", ct.c_double),
        ("torque_count", ct.c_long),
        ("goal", ct.c_double * 3),
        ("rest_hand", ct.c_double * 3),
        ("last", FrameStruct),
        ("result", ResultStruct),
    ]


MAX_PUSH = 8


class PushStruct(ct.Structure):
    _fields_ = [
        ("body", ct.c_int),
        ("force", ct.c_double * 3),
        ("start", ct.c_double),
        ("end", ct.c_double),
    ]


class PerturbStruct(ct.Structure):
    """ont_perturb: one episode's pushes and model parameters (see ontogeny.train.perturb)."""

    _fields_ = [
        ("npush", ct.c_int),
        ("push", PushStruct * MAX_PUSH),
        ("mass_scale", ct.c_double),
        ("friction_scale", ct.c_double),
    ]


STRUCTS = (NetStruct, TaskStruct, ResultStruct, FrameStruct, CharacterStruct, ObjectivesStruct, MuscleStruct,
           PerturbStruct, MotorStruct)  # in ont_api_sizeof order

_lib = None


def library_path() -> Path:
    return RUNTIME_LIBRARY


def lib() -> ct.CDLL:
    """Load libontogeny.so once; if it is missing, a FileNotFoundError that says what to run."""
    global _lib
    if _lib is None:
        path = library_path()
        if not path.is_file():
            fix = "run `make lib`" if IN_CHECKOUT else "reinstall Ontogeny (pip install), which builds it"
            raise FileNotFoundError(errno.ENOENT, f"the C runtime is not built; {fix}", str(path))
        import mujoco  # noqa: F401 - loads libmujoco.so.<version> under its soname: the library's dependency

        L = ct.CDLL(str(path))
        L.ont_sim_load.restype = ct.c_void_p
        L.ont_sim_load.argtypes = [ct.c_char_p, ct.c_int, ct.c_char_p, ct.c_int]
        L.ont_sim_free.argtypes = [ct.c_void_p]
        L.ont_sim_set_motor.restype = ct.c_int
        L.ont_sim_set_motor.argtypes = [ct.c_void_p, ct.c_void_p, ct.c_char_p, ct.c_int]
        L.ont_motor_excitations.argtypes = [ct.c_void_p] + [ct.POINTER(ct.c_int)] * 2 + [ct.POINTER(ct.c_double)] * 7
        L.ont_motor_module.argtypes = [ct.POINTER(ct.c_double)] * 3
        L.ont_character_motor_ctrl.argtypes = [ct.c_void_p, ct.c_void_p, ct.POINTER(ct.c_double), ct.POINTER(ct.c_double)]
        L.ont_sim_character.restype = ct.POINTER(CharacterStruct)
        L.ont_sim_character.argtypes = [ct.c_void_p]
        L.ont_sim_timestep.restype = ct.c_double
        L.ont_sim_timestep.argtypes = [ct.c_void_p]
        for name in ("ont_sim_nq", "ont_sim_nv"):
            getattr(L, name).restype = ct.c_int
            getattr(L, name).argtypes = [ct.c_void_p]
        L.ont_sim_body_id.restype = ct.c_int
        L.ont_sim_body_id.argtypes = [ct.c_void_p, ct.c_char_p]
        L.ont_sim_evaluate.restype = ct.c_int
        L.ont_sim_evaluate.argtypes = [ct.c_void_p, ct.POINTER(TaskStruct), ct.c_int, ct.POINTER(NetStruct),
                                       ct.POINTER(ct.c_uint32), ct.c_int, ct.POINTER(ResultStruct), ct.c_char_p, ct.c_int]
        L.ont_sim_evaluate_perturbed.restype = ct.c_int
        L.ont_sim_evaluate_perturbed.argtypes = [ct.c_void_p, ct.POINTER(TaskStruct), ct.c_int, ct.POINTER(NetStruct),
                                                 ct.POINTER(ct.c_uint32), ct.POINTER(PerturbStruct), ct.c_int,
                                                 ct.POINTER(ResultStruct), ct.c_char_p, ct.c_int]
        L.ont_sim_episode_state.restype = ct.c_int
        L.ont_sim_episode_state.argtypes = [ct.c_void_p, ct.POINTER(TaskStruct), ct.POINTER(NetStruct), ct.c_uint32,
                                            ct.POINTER(PerturbStruct), ct.POINTER(ResultStruct), ct.POINTER(ct.c_double),
                                            ct.POINTER(ct.c_double), ct.c_char_p, ct.c_int]
        L.ont_net_check.restype = ct.c_int
        L.ont_net_check.argtypes = [ct.POINTER(NetStruct), ct.POINTER(ct.c_int)]
        L.ont_net_error_str.restype = ct.c_char_p
        L.ont_net_error_str.argtypes = [ct.c_int]
        L.ont_net_eval.argtypes = [ct.POINTER(NetStruct), ct.c_uint32, ct.POINTER(ct.c_double),
                                   ct.POINTER(ct.c_double), ct.POINTER(ct.c_double)]
        L.ont_sigmoid.restype = ct.c_double
        L.ont_sigmoid.argtypes = [ct.c_double]
        L.ont_api_pd.restype = ct.c_double
        L.ont_api_pd.argtypes = [ct.c_double] * 6
        L.ont_api_output_to_angle.restype = ct.c_double
        L.ont_api_output_to_angle.argtypes = [ct.c_double] * 3
        L.ont_api_input_name.restype = ct.c_char_p
        L.ont_api_input_name.argtypes = [ct.c_int]
        L.ont_api_ninput.restype = ct.c_int
        L.ont_bench_record.restype = ct.c_int
        L.ont_bench_record.argtypes = [ct.c_void_p, ct.POINTER(TaskStruct), ct.POINTER(NetStruct),
                                       ct.POINTER(ct.c_double), ct.POINTER(ResultStruct), ct.c_char_p, ct.c_int]
        L.ont_bench_replay.restype = ct.c_int
        L.ont_bench_replay.argtypes = [ct.c_void_p, ct.POINTER(ct.c_double), ct.c_int, ct.c_int, ct.c_int,
                                       ct.c_char_p, ct.c_int]
        L.ont_api_sizeof.restype = ct.c_int
        L.ont_api_sizeof.argtypes = [ct.c_int]
        L.ont_objectives_reset.argtypes = [ct.POINTER(ObjectivesStruct), ct.POINTER(TaskStruct), ct.POINTER(ct.c_double)]
        L.ont_objectives_frame.restype = ct.c_int
        L.ont_objectives_frame.argtypes = [ct.POINTER(ObjectivesStruct), ct.POINTER(FrameStruct)]
        L.ont_objectives_torque.argtypes = [ct.POINTER(ObjectivesStruct), ct.POINTER(ct.c_double), ct.c_int]
        L.ont_objectives_reach_input.restype = ct.c_double
        L.ont_objectives_reach_input.argtypes = [ct.POINTER(ObjectivesStruct)]
        L.ont_objectives_finish.restype = ct.POINTER(ResultStruct)
        L.ont_objectives_finish.argtypes = [ct.POINTER(ObjectivesStruct), ct.c_int]
        L.ont_offset_snapshot_make.restype = ct.c_void_p
        L.ont_offset_snapshot_make.argtypes = [ct.c_void_p, ct.POINTER(TaskStruct), ct.POINTER(TaskStruct),
                                               ct.POINTER(NetStruct), ct.POINTER(PerturbStruct), ct.c_int]
        L.ont_offset_snapshot_free.argtypes = [ct.c_void_p]
        L.ont_offset_episode.restype = ct.c_int
        L.ont_offset_episode.argtypes = [ct.c_void_p, ct.POINTER(TaskStruct), ct.POINTER(TaskStruct),
                                         ct.POINTER(NetStruct), ct.POINTER(PerturbStruct), ct.c_void_p,
                                         ct.POINTER(ct.c_double), ct.c_int, ct.c_int, ct.POINTER(ct.c_int),
                                         ct.POINTER(ct.c_double), ct.POINTER(ct.c_double)]
        L.ont_offset_episode_step.restype = ct.c_int
        L.ont_offset_episode_step.argtypes = [ct.c_void_p, ct.POINTER(TaskStruct), ct.POINTER(TaskStruct),
                                              ct.POINTER(NetStruct), ct.POINTER(PerturbStruct),
                                              ct.POINTER(ct.c_double), ct.c_int, ct.POINTER(StepConfigStruct), ct.c_int,
                                              ct.POINTER(ct.c_int), ct.POINTER(ct.c_double), ct.POINTER(ct.c_double),
                                              ct.POINTER(ct.c_double), ct.POINTER(ct.c_int)]
        L.ont_step_reset.argtypes = [ct.POINTER(StepStateStruct)]
        L.ont_step_frame.restype = ct.c_int
        L.ont_step_frame.argtypes = [ct.POINTER(StepStateStruct), ct.POINTER(ct.c_double), ct.c_double,
                                     ct.POINTER(ct.c_double), ct.POINTER(ct.c_double), ct.POINTER(ct.c_double),
                                     ct.POINTER(ct.c_double)]
        _lib = L
    return _lib


class NetHandle:
    """A FlatNet's arrays pinned as C-contiguous buffers, and the ont_net pointing at them."""

    def __init__(self, net: FlatNet):
        self._arrays = [
            np.ascontiguousarray(net.first_link, dtype=np.int32),
            np.ascontiguousarray(net.link_src, dtype=np.int32),
            np.ascontiguousarray(net.link_w, dtype=np.float64),
            np.ascontiguousarray(net.link_module, dtype=np.int32),
            np.ascontiguousarray(net.output_node, dtype=np.int32),
        ]
        first, src, w, mod, out = self._arrays
        self.struct = NetStruct(
            net.ninput, net.noutput, net.ninput + len(first) - 1, len(src),
            first.ctypes.data_as(ct.POINTER(ct.c_int)), src.ctypes.data_as(ct.POINTER(ct.c_int)),
            w.ctypes.data_as(ct.POINTER(ct.c_double)), mod.ctypes.data_as(ct.POINTER(ct.c_int)),
            out.ctypes.data_as(ct.POINTER(ct.c_int)),
        )


def net_check(net: FlatNet) -> tuple[int, str, int]:
    """Run ont_net_check: (code, message, where)."""
    h = NetHandle(net)
    where = ct.c_int(-1)
    code = lib().ont_net_check(ct.byref(h.struct), ct.byref(where))
    return code, lib().ont_net_error_str(code).decode(), where.value


def net_eval(net: FlatNet, inputs, mask: int = 0xFFFFFFFF) -> np.ndarray:
    """ont_net_eval on one input vector."""
    h = NetHandle(net)
    x = np.ascontiguousarray(inputs, dtype=np.float64)
    value = np.zeros(h.struct.nnode)
    out = np.zeros(net.noutput)
    dp = ct.POINTER(ct.c_double)
    lib().ont_net_eval(ct.byref(h.struct), mask, x.ctypes.data_as(dp), value.ctypes.data_as(dp), out.ctypes.data_as(dp))
    return out


@dataclass
class Results:
    """One row per network: fitness, normalised fitness and the raw metrics, as numpy arrays."""

    fitness: np.ndarray
    fitness_max: np.ndarray
    frames: np.ndarray
    frames_target: np.ndarray
    reason: np.ndarray
    error: np.ndarray  # (n, 6) in OBJECTIVES order
    reaches: np.ndarray
    returns: np.ndarray
    min_com_height: np.ndarray
    max_foot_height: np.ndarray
    max_feet_apart: np.ndarray
    hand_error: np.ndarray

    @property
    def fraction(self) -> np.ndarray:
        """Fitness as a fraction of the theoretical maximum (what thresholds compare)."""
        return self.fitness / self.fitness_max

    def reason_names(self) -> list[str]:
        return [REASONS[r] for r in self.reason]

    @classmethod
    def from_structs(cls, rows) -> "Results":
        def col(name, dtype=np.float64):
            return np.array([getattr(r, name) for r in rows], dtype=dtype)

        return cls(
            col("fitness"), col("fitness_max"), col("frames", np.int64), col("frames_target", np.int64),
            col("reason", np.int64), np.array([list(r.error) for r in rows], dtype=np.float64).reshape(len(rows), NOBJ),
            col("reaches", np.int64), col("returns", np.int64), col("min_com_height"),
            col("max_foot_height"), col("max_feet_apart"), col("hand_error"),
        )


class Simulator:
    """A loaded character (ont_sim): evaluate batches of networks on a task."""

    def __init__(self, model_path: str | Path | None = None, passive_springs: bool = False):
        self.model_path = Path(model_path) if model_path is not None else DEFAULT_MODEL
        if not self.model_path.is_file():  # a device or folder: MuJoCo would leave a MUJOCO_LOG.TXT about it
            raise ValueError(f"{self.model_path}: not an MJCF file (missing, a folder, a device or another special file)")
        err = ct.create_string_buffer(1024)
        self._ptr = lib().ont_sim_load(str(self.model_path).encode(), int(passive_springs), err, len(err))
        if not self._ptr:
            raise ValueError(err.value.decode())
        c = lib().ont_sim_character(self._ptr).contents
        self.ndof = c.ndof
        self.lo = np.array(c.lo[: c.ndof])
        self.hi = np.array(c.hi[: c.ndof])
        self.rest = np.array(c.rest[: c.ndof])
        self.standing_com_height = c.standing_com_height
        self.rest_hand = np.array(c.rest_hand[:])
        self.timestep = lib().ont_sim_timestep(self._ptr)

    def close(self):
        if getattr(self, "_ptr", None):
            lib().ont_sim_free(self._ptr)
            self._ptr = None

    __del__ = close

    def set_motor(self, motor) -> None:
        """Drive the muscles through the evolved lower motor layer (a motor_layer.MotorLayer), or
        through the PD law and the hand-written layer again (None)."""
        err = ct.create_string_buffer(1024)
        self._motor = None if motor is None else motor.struct()
        if lib().ont_sim_set_motor(self._ptr, None if motor is None else ct.byref(self._motor), err, len(err)) != 0:
            raise ValueError(f"{self.model_path}: {err.value.decode()}")

    def body_id(self, name: str) -> int:
        i = lib().ont_sim_body_id(self._ptr, name.encode())
        if i < 0:
            raise ValueError(f"{self.model_path}: no body named {name!r}")
        return i

    def evaluate(self, task: TaskStruct, nets: list[FlatNet], masks=None, threads: int = 0,
                 perturbs: list | None = None) -> Results:
        """One episode per network; perturbs[i] (a PerturbStruct, or None for all) perturbs network i's."""
        n = len(nets)
        handles = [NetHandle(net) for net in nets]
        c_nets = (NetStruct * n)(*[h.struct for h in handles])
        masks = [0xFFFFFFFF] * n if masks is None else list(masks)
        if len(masks) != n:
            raise ValueError(f"{len(masks)} masks for {n} networks")
        c_masks = (ct.c_uint32 * n)(*masks)
        out = (ResultStruct * n)()
        err = ct.create_string_buffer(1024)
        if perturbs is None:
            rc = lib().ont_sim_evaluate(self._ptr, ct.byref(task), n, c_nets, c_masks, threads, out, err, len(err))
        else:
            if len(perturbs) != n:
                raise ValueError(f"{len(perturbs)} perturbations for {n} networks")
            c_perturbs = (PerturbStruct * n)(*perturbs)
            rc = lib().ont_sim_evaluate_perturbed(self._ptr, ct.byref(task), n, c_nets, c_masks, c_perturbs, threads,
                                                  out, err, len(err))
        if rc != 0:
            raise RuntimeError_(err.value.decode())
        return Results.from_structs(out)

    def episode_state(self, task: TaskStruct, net: FlatNet, mask: int = 0xFFFFFFFF, perturb=None):
        """One episode on this thread (perturb: a PerturbStruct or None); (Results, final qpos, final qvel)."""
        h = NetHandle(net)
        qpos, qvel = np.zeros(lib().ont_sim_nq(self._ptr)), np.zeros(lib().ont_sim_nv(self._ptr))
        out = ResultStruct()
        err = ct.create_string_buffer(1024)
        dp = ct.POINTER(ct.c_double)
        rc = lib().ont_sim_episode_state(self._ptr, ct.byref(task), ct.byref(h.struct), mask,
                                         ct.byref(perturb) if perturb is not None else None, ct.byref(out),
                                         qpos.ctypes.data_as(dp), qvel.ctypes.data_as(dp), err, len(err))
        if rc != 0:
            raise RuntimeError_(err.value.decode())
        return Results.from_structs([out]), qpos, qvel
