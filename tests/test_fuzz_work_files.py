"""Property-based fuzzing (Hypothesis, derandomized) of the files and options issue 27 names:
reflex-train's work files (settings.json, a finished band, a search checkpoint), the motor
layer file, a controller's reflex schedules, and robustness's options.

Each example takes a good document, replaces, deletes or duplicates one to two things in it
(values of every type, whole entries, keys given twice, the text cut short, bytes that are not
UTF-8), and reads it back. Either it is accepted (and what was read is what the file says), or
it is refused with one line that names the file (or the option), and nothing else is raised: no
traceback, no internal error.
"""

from __future__ import annotations

import copy
import json
import math
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from ontogeny.core import controller, motor_layer as ml, reflex
from ontogeny.core.paths import TRAINED_DIR
from ontogeny.recovery import reflex_search as rs
from ontogeny.recovery import reflex_train as rt
from ontogeny.robustness.settings import RobustnessError, Settings, TOLERANCE_MIN_N, settings_from

FUZZ = settings(derandomize=True, max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
LAYER = TRAINED_DIR / "motor-layer" / "layer.json"
BAND = TRAINED_DIR / "recovery-cma-reflex" / "reflex-train" / "forward-band1.json"
REFLEX_CONTROLLER = TRAINED_DIR / "recovery-cma-reflex" / "controller.json"
HOSTILE = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, -1, 0, 1, 2, 10**9, 2**63, 10**400, -0.0, 0.5, 1e308, True, False,
                     None, "", "x", "forward", "\u00e9\u0000", [], {}, [[]], [1.0] * 3, {"a": 1}]),
    st.integers(min_value=-10, max_value=10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
)


def _paths(doc, prefix=()):
    """Every (path, value) in a JSON document, depth first."""
    yield prefix, doc
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc[:8]):  # the first few rows of a long list are enough
            yield from _paths(v, prefix + (i,))


@st.composite
def mutated_text(draw, doc):
    """A JSON text: doc with one to two edits, or a damaged text of it."""
    kind = draw(st.sampled_from(["edit", "edit", "edit", "delete", "twice", "cut", "bytes", "not an object"]))
    text = json.dumps(doc)
    if kind == "twice":  # a key given twice in the top object
        key = draw(st.sampled_from(sorted(doc)))
        return "{" + json.dumps(key) + ": " + json.dumps(draw(HOSTILE), allow_nan=True) + ", " + text[1:], kind
    if kind == "cut":
        return text[:draw(st.integers(0, len(text) - 1))], kind
    if kind == "bytes":
        return b"\xff\xfe" + text.encode()[:20], kind
    if kind == "not an object":
        return json.dumps(draw(st.sampled_from([[], [doc], 1, "x", None]))), kind
    d = copy.deepcopy(doc)
    for _ in range(draw(st.integers(1, 2))):
        paths = [p for p, _ in _paths(d) if p]
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = d
        for k in path[:-1]:
            parent = parent[k]
        if kind == "delete":
            del parent[path[-1]]
        else:
            parent[path[-1]] = draw(HOSTILE)
    return json.dumps(d, allow_nan=True), kind


def _write(folder: Path, name: str, text) -> Path:
    path = folder / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8", "surrogatepass"))
    return path


def _read(load, error, path, kind: str):
    """load()'s value where it accepts the file, None where it refuses it in one line naming it
    (any other exception fails the example)."""
    try:
        value = load()
    except error as exc:
        message = str(exc)
        assert "\n" not in message and str(path) in message and len(message) < 600, message
        event(f"{kind}: refused")
        return None
    event(f"{kind}: accepted")
    return value


@FUZZ
@given(data=st.data())
def test_motor_layer_files(data):
    text, kind = data.draw(mutated_text(json.loads(LAYER.read_text())))
    with tempfile.TemporaryDirectory() as tmp:
        path = _write(Path(tmp), "layer.json", text)
        layer = _read(lambda: ml.MotorLayer.load(path), ml.MotorLayerError, path, kind)
        if layer is None:
            return
        assert len(layer.params) == len(layer.group_names) and len(layer.groups) == layer.ndof
        assert all(len(p) == ml.NPARAM and all(math.isfinite(v) for v in p) for p in layer.params)


@FUZZ
@given(data=st.data())
def test_reflex_train_band_files(data):
    text, kind = data.draw(mutated_text(json.loads(BAND.read_text())))
    with tempfile.TemporaryDirectory() as tmp:
        path = _write(Path(tmp), "forward-band1.json", text)
        band = _read(lambda: rt.read_band(path), rt.ReflexTrainError, path, kind)
        if band is None:
            return
        assert len(band["stood"]) == len(band["sweep_forces_N"])  # what train_direction reads is there
        assert all(abs(v) <= rs.BOUND for row in band["knots_rad"] for v in row)


def _checkpoint(n: int) -> dict:
    return {"format": rs.STATE_FORMAT, "fitness": [[1.5, 2.0], [1.0, 3.0]], "best": [0.01] * n, "best_f": 1.0,
            "best_scores": [1.0, 2.0], "generations": 2, "evaluations": 40, "seconds": 3.5}


@FUZZ
@given(data=st.data())
def test_reflex_train_search_checkpoints(data):
    n = len(rs.KNOTS_S) * len(rs.DOFS)
    text, kind = data.draw(mutated_text(_checkpoint(n)))
    with tempfile.TemporaryDirectory() as tmp:
        path = _write(Path(tmp), "forward-band1.search.json", text)
        state = _read(lambda: rt.read_checkpoint(path, n), rt.ReflexTrainError, path, kind)
        if state is None:
            return
        assert len(state["best"]) == n and state["generations"] == len(state["fitness"])


@FUZZ
@given(data=st.data())
def test_reflex_train_settings_files(data):
    good = {**{k: rt.DEFAULTS[k] for k in rt.SETTINGS if k in rt.DEFAULTS}, "base_hash": "0" * 64}
    text, kind = data.draw(mutated_text(good))
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp) / "reflex-train"
        work.mkdir()
        path = _write(work, "settings.json", text)
        if _read(lambda: rt._Work(work, good), rt.ReflexTrainError, path, kind) is None:
            return
        old = json.loads(path.read_text())  # accepted: the file holds these very settings
        assert all(old.get(k) == good[k] for k in rt.SETTINGS)


@pytest.fixture(scope="module")
def reflex_doc():
    return json.loads(REFLEX_CONTROLLER.read_text())


@FUZZ
@given(data=st.data())
def test_reflex_schedules_in_a_controller(reflex_doc, data):
    """The controller's reflex section only (the other sections stay good): load refuses or accepts."""
    section, kind = data.draw(mutated_text(reflex_doc["reflex"]))
    with tempfile.TemporaryDirectory() as tmp:
        # the section's text as drawn (a key twice, cut short) in the file's own text
        text = section if isinstance(section, bytes) else \
            json.dumps({**reflex_doc, "reflex": "SECTION"}).replace('"SECTION"', section)
        if kind in ("edit", "delete"):  # re-hashed, so that the section itself is what is judged
            doc = json.loads(text)
            try:
                doc["hash"] = controller.from_json(copy.deepcopy(doc), Path(tmp) / "controller.json", verify_hash=False).hash
            except controller.ControllerError:
                pass  # load refuses it for the same reason
            text = json.dumps(doc, allow_nan=True)
        path = _write(Path(tmp), "controller.json", text)
        ctl = _read(lambda: controller.load(path), controller.ControllerError, path, kind)
        if ctl is None:
            return
        assert ctl.reflex is not None
        reflex.Player(ctl.reflex, ctl.output_names, ctl.control_hz)  # what was accepted plays


ROBUSTNESS_VALUE = st.one_of(
    st.sampled_from(["nan", "inf", "-1", "0", "1", "2", "1e-300", "5e-324", "0.005", "1e400", "1e9", "", ",", "forward,forward",
                     "forward,,left", "mass-0", "gravity-2", "nominal", "mass-1.1", "tail", "thorax", "pelvis", "bullet",
                     "mujoco", "posing", "0.1,0.2", "0x10", "1_0", " 1", "\u00e9"]),
    st.text(max_size=12),
)
OPTIONS = ("threads", "directions", "durations", "variants", "body", "push_at", "window", "tolerance", "max_force",
           "engine", "without")


@FUZZ
@given(values=st.dictionaries(st.sampled_from(OPTIONS), ROBUSTNESS_VALUE, min_size=1, max_size=3))
def test_robustness_options(values):
    try:
        s = settings_from(**values)
    except RobustnessError as exc:
        message = str(exc)
        assert "\n" not in message and message.startswith("--") and len(message) < 600, message
        event("refused")
        return
    event("accepted")
    assert isinstance(s, Settings) and s.threads >= 1 and s.tolerance >= TOLERANCE_MIN_N and s.max_force > s.tolerance
    assert all(d > 0 and math.isfinite(d) for d in s.durations) and len(set(s.directions)) == len(s.directions)
