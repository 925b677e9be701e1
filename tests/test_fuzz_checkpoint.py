"""Property-based fuzzing of `--resume` (Hypothesis, derandomized).

A tiny run is killed in its second module once; each example copies that run folder, replaces
one to two values in its checkpoint (counters, scores, overrides, the current module, genes'
weights and flags, whole entries) with hostile ones, and resumes. Either the resume is refused
with one line naming checkpoint.pkl and a key, leaving the folder byte for byte as it was, or
it is accepted and the run finishes with a controller.json that loads.
"""

from __future__ import annotations

import math
import pickle
import shutil
import tempfile
from pathlib import Path

import pytest
from conftest import run_killed
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from ontogeny.core import controller
from ontogeny.train import trainer as train

TINY = '''
name = "tiny"
[defaults]
population = 6
max_generations = 3
duration_s = 0.1
[[module]]
name = "posing"
topology = { connect = ["bias"] }
weights = { rest = 3.0, rest_end = 1.0 }
threshold = 0.999
[[module]]
name = "standing"
builds_on = ["posing"]
weights = { rest = 1.0, com = 1.0, feet = 1.0 }
threshold = 0.999
neat = { add_node_prob = 0.3, add_link_prob = 0.5 }
'''
HOSTILE = st.one_of(
    st.sampled_from([math.nan, math.inf, -1, 0, 1, 2, 10**9, 2**63, -0.0, 0.5, True, None, "", "posing", "standing",
                     "flying", [], {}, (), {"population": None, "max_generations": None}]),
    st.integers(min_value=-10, max_value=300_000),
    st.floats(allow_nan=True, allow_infinity=True),
)


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    folder = tmp_path_factory.mktemp("killed")
    (folder / "tiny.toml").write_text(TINY)
    with pytest.MonkeyPatch.context() as mp:  # in the second generation of the second module
        run_killed(mp, lambda: train.Trainer(folder / "tiny.toml", folder / "run", seed=4, threads=1, progress=False), 5)
    return folder / "run"


def targets(state):
    """(description, getter of the container, key) for the values a mutation may replace."""
    out = [(("top", k), lambda st: st, k) for k in sorted(state)]
    out += [(("overrides", k), lambda st: st["overrides"], k) for k in ("population", "max_generations")]
    out += [(("completed", k), lambda st: st["completed"]["posing"], k) for k in sorted(state["completed"]["posing"])]
    out += [(("current", k), lambda st: st["current"], k) for k in sorted(state["current"])]
    out += [(("best", k), lambda st: st["current"]["best"], k) for k in sorted(state["current"]["best"])]
    out += [(("gene", "weight"), lambda st: next(iter(st["completed"]["posing"]["genome"].connections.values())).__dict__, "weight"),
            (("gene", "enabled"), lambda st: next(iter(st["current"]["population"].values())).connections[
                next(iter(next(iter(st["current"]["population"].values())).connections))].__dict__, "enabled")]
    return out


def test_resume_refuses_or_finishes(killed):
    base = pickle.loads((killed / "checkpoint.pkl").read_bytes())
    spots = targets(base)
    seen = {"refused": 0, "resumed": 0}

    @settings(max_examples=150, derandomize=True, database=None, deadline=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(st.lists(st.tuples(st.integers(0, len(spots) - 1), HOSTILE), min_size=1, max_size=2))
    def check(edits):
        with tempfile.TemporaryDirectory() as tmp:
            run = Path(tmp) / "run"
            shutil.copytree(killed, run)
            state = pickle.loads((killed / "checkpoint.pkl").read_bytes())
            for k, value in edits:
                _, container, key = spots[k]
                try:
                    container(state)[key] = value
                except (TypeError, KeyError, AttributeError, StopIteration):
                    pass  # an earlier edit removed what this one reaches through
            (run / "checkpoint.pkl").write_bytes(pickle.dumps(state))
            before = {p.name: p.read_bytes() for p in run.iterdir()}
            try:
                ctl = train.Trainer(None, run, threads=1, progress=False).run(resume=True)
            except train.TrainError as err:
                msg = str(err)
                assert "\n" not in msg and msg.startswith(f"{run / 'checkpoint.pkl'}: ") and "key '" in msg, msg
                assert {p.name: p.read_bytes() for p in run.iterdir()} == before
                seen["refused"] += 1
                event("refused")
                return
            assert controller.load(run / "controller.json").hash == ctl.hash
            seen["resumed"] += 1
            event("resumed")

    check()
    print(seen)
    assert seen["refused"] >= 20 and seen["resumed"] >= 10, seen
