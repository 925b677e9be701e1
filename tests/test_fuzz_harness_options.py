"""Property-based fuzzing of `ontogeny harness` options (Hypothesis, derandomized).

Each example is a list of harness options built from good and hostile pieces. Python's check
(harness.check_options) must either refuse it with one line naming an option (HarnessError,
never another exception), or accept it, and then the harness binary (tests/c's controller,
built once) must accept it too and finish a short run with exit status 0: the two parsers agree
wherever Python says yes.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from ontogeny.core import controller
from ontogeny.harness import driver as harness
from ontogeny.core.paths import DEFAULT_MODEL

FIXTURE = Path(__file__).resolve().parent / "c" / "gen_trained_controller.json"
NUMBERS = ["0.02", "0.1", "5", "25", "100", "500", "0", "-1", "0.5", "1", "2", "10", "50", "100", "250", "500", "1000", "1e3", "inf", "nan", "-inf", "1e400",
           "0x10", "1_0", " 5", "", "abc", "2147483648", "1e-300"]
MODULES = ["posing", "standing", "all", "posing,standing", "standing,posing", "posing,", ",", "posing,posing",
           "flying", "POSING", ""]
PUSHES = ["thorax:150:1,0,0:0.01:0.02", "pelvis:0:0,0,1:0:0.01", "tail:1:1,0,0:0:1", "thorax:1", "thorax:inf:1,0,0:0:1",
          "thorax:1:0,0,0:0:1", "thorax:1:1,0:0:1", "hand_r:5:0,1,0:0.01:0.01", "thorax:1:1,0,0:-1:1",
          "thorax:1:1,0,0:0:0", "thorax:1:nan,0,0:0:1", "thorax:1e7:1,0,0:0:1"]


@st.composite
def option_lists(draw, tmp: Path):
    paths = [str(tmp / "out.json"), str(tmp), str(tmp / "missing" / "x.json"), "", str(tmp / "t.npy")]
    pieces = st.one_of(
        st.tuples(st.sampled_from(["--duration", "--physics-hz", "--control-hz", "--fps", "--bench"]),
                  st.sampled_from(NUMBERS)),
        st.tuples(st.sampled_from(["--modules", "--without"]), st.sampled_from(MODULES)),
        st.tuples(st.just("--push"), st.sampled_from(PUSHES)),
        st.tuples(st.sampled_from(["--json", "--trajectory"]), st.sampled_from(paths)),
        st.tuples(st.just("--model"), st.sampled_from([str(DEFAULT_MODEL), str(tmp / "renamed.xml"), "/nonexistent.xml"])),
        st.tuples(st.sampled_from(["--stop-on-failure", "--quiet", "--bench", "--realtime", "--frames", "--bogus",
                                   "stray", "--quiet=1"]), st.none()),
    )
    args = []
    for name, value in draw(st.lists(pieces, min_size=1, max_size=5)):
        if value is None:
            args.append(name)
        elif draw(st.booleans()):
            args += [name, value]
        else:
            args.append(f"{name}={value}")
    return args


@pytest.fixture(scope="module")
def built():
    return harness.build(FIXTURE)


def test_python_and_the_harness_agree_on_options(built):
    ctl = controller.load(FIXTURE)
    t = harness.tasks(ctl, FIXTURE)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        seen = {"refused": 0, "ran": 0}
        (tmp / "renamed.xml").write_text(DEFAULT_MODEL.read_text().replace('"knee_r_flexion"', '"knee_r_bend"'))

        @settings(max_examples=300, derandomize=True, database=None, deadline=None,
                  suppress_health_check=[HealthCheck.too_slow])
        @given(option_lists(tmp))
        def check(args):
            try:
                harness.check_options(args, ctl, t)
            except harness.HarnessError as err:
                msg = str(err)
                assert "\n" not in msg and msg.startswith("option "), msg
                event("refused")
                seen["refused"] += 1
                return
            # accepted: the binary must agree, on a short run (the last --duration wins in both)
            run = [*args, "--duration", "0.05", "--quiet"]
            if "--realtime" in args:
                run.append("--no-rt")
            r = harness.run(built, run, capture=True, timeout=120)
            assert r.returncode == 0, (args, r.returncode, r.stderr)
            event("accepted and ran")
            seen["ran"] += 1

        check()
        print(seen)
        assert seen["ran"] >= 20 and seen["refused"] >= 20, seen  # both sides really exercised


STEPPING = Path(__file__).resolve().parents[1] / "hierarchies" / "trained" / "stepping" / "controller.json"
COMMANDS = ["1:0.5:0:0", "0:0:0:0", "0.02:1.2:-0.3:0", "1:0.5:0", "1:0.5:0:0.3", "1:nan:0:0", "-1:0:0:0",
            "1:1e400:0:0", "1:5:0:0", "0x1:0:0:0", "1:0:0:0:0", "0.04:0:0:0", " 1:0:0:0", "1:0:0:0 ", "1::0:0",
            ":1:0:0", "1:0:0:", "1:-0:0:-0", "1e-3:+1:0:0", "1:0:0:inf", "0:0.3:0:-1.5"]


def test_python_and_the_harness_agree_on_commands():
    """--command on a controller with a stepper: Python refuses in one line naming the option, or
    accepts and the binary runs the schedule (exit 0)."""
    built = harness.build(STEPPING)
    ctl = controller.load(STEPPING)
    t = harness.tasks(ctl, STEPPING)
    seen = {"refused": 0, "ran": 0}

    @settings(max_examples=60, derandomize=True, database=None, deadline=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(st.lists(st.sampled_from(COMMANDS), min_size=1, max_size=4))
    def check(commands):
        args = [a for c in commands for a in ("--command", c)]
        try:
            harness.check_options(args, ctl, t)
        except harness.HarnessError as err:
            msg = str(err)
            assert "\n" not in msg and msg.startswith("option --command"), msg
            seen["refused"] += 1
            return
        r = harness.run(built, [*args, "--duration", "0.05", "--quiet"], capture=True, timeout=120)
        assert r.returncode == 0, (args, r.returncode, r.stderr)
        seen["ran"] += 1

    check()
    assert seen["ran"] >= 5 and seen["refused"] >= 5, seen
