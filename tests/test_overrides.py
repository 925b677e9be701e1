"""Spec overrides (`--set KEY=VALUE`): where a key points, what the spec's validation says of a
value, and `ontogeny train --set` recording a run its command reproduces."""

from __future__ import annotations

import json
import shlex
import tomllib

import pytest

from ontogeny import cli
from ontogeny.train import overrides, spec


@pytest.fixture(scope="module")
def standing():
    return spec.load("standing")


def _apply(base, *pairs):
    return overrides.apply(base.text, base.path, base.name, [overrides.split_assignment(p) for p in pairs])


def test_one_module_every_module_and_defaults(standing):
    text = _apply(standing, "standing.neat.add_node_prob=0.05", "population=16", "defaults.duration_s=3")
    doc = tomllib.loads(text)
    posing, stand = doc["module"]
    assert stand["neat"] == {"add_node_prob": 0.05} and "neat" not in posing
    assert posing["population"] == stand["population"] == 16
    assert doc["defaults"]["duration_s"] == 3 and posing["duration_s"] == 2.0  # a module's own key stays
    s = spec.from_dict(doc, standing.path, text)
    assert s.module("standing").neat["add_node_prob"] == 0.05 and s.module("posing").population == 16
    # the file's comments stay, and its first lines say which overrides made it
    assert text.startswith("# standing with these overrides") and "# --set population=16\n" in text
    assert "closed-form answer" in text


def test_a_table_key_keeps_what_the_module_inherits(standing):
    doc = tomllib.loads(_apply(standing, "standing.scales.com=0.1"))
    assert doc["module"][1]["scales"] == {"rest": 0.2, "rest_end": 0.2, "com": 0.1}  # [defaults] scales + com


def test_values_are_toml_or_bare_words(standing):
    assert overrides.parse_value("0.5") == 0.5 and overrides.parse_value("[1, 2]") == [1, 2]
    assert overrides.parse_value("cma") == "cma" and overrides.parse_value("true") is True
    assert overrides.split_values('0.1,[1, 2],"a,b"', "k") == ["0.1", "[1, 2]", '"a,b"']
    with pytest.raises(overrides.OverrideError, match="separated by commas"):
        overrides.split_values("0.1,,0.2", "k")


@pytest.mark.parametrize("key, value, message", [
    ("standing.neat.add_node_probb", "0.1", "unknown key 'add_node_probb' of neat"),
    ("stand.population", "8", "unknown key 'stand'"),
    ("standing.kp.hipp", "400", "unknown key 'hipp' of kp"),
    ("population.x", "8", "has no sub-key 'x'"),
    ("standing", "1", "names a module, not a key"),
    ("name", "x", "unknown key 'name'"),
    ("standing.neat.add_node_prob", "2", "key 'module[1].neat.add_node_prob' should be a finite number >= 0 and <= 1, got 2"),
    ("optimizer", "cmaa", "key 'module[0].optimizer' should be one of neat, cma"),
    ("standing.kp.hip", "450", "all modules share one PD loop"),
    ("standing.pushes.start_s", "[1, 2]", "has no sub-key 'start_s' (set the whole value: pushes={ ... })"),
])
def test_refusals_name_the_override_and_the_key(standing, key, value, message):
    with pytest.raises(overrides.OverrideError) as exc:
        _apply(standing, f"{key}={value}")
    text = str(exc.value)
    assert text.startswith(f"option --set {key}") and message in text and "\n" not in text


def test_a_key_set_twice_is_refused_and_order_does_not_matter(standing):
    with pytest.raises(overrides.OverrideError, match="option --set population: given twice"):
        _apply(standing, "population=4", "population=8")
    # 0.5 s episodes are refused while the pushes start later, whichever of the two comes first
    pushes = 'standing.pushes={ body = "thorax", force = [40.0, 100.0], duration_s = 0.1, start_s = [0.1, 0.3] }'
    assert _apply(standing, "standing.duration_s=0.5", pushes).count("0.5") >= 1
    assert _apply(standing, pushes, "standing.duration_s=0.5").count("0.5") >= 1
    with pytest.raises(overrides.OverrideError, match="option --set standing.duration_s=0.5: .*pushes.start_s"):
        _apply(standing, "standing.duration_s=0.5")


def test_train_set_records_a_command_that_reproduces_the_run(tmp_path):
    sets = ["population=8", "standing.duration_s=0.5", ('standing.pushes={ body = "thorax", directions = [0, 120, 240], force = [40.0, 100.0], duration_s = 0.1, '
                                                   'start_s = [0.1, 0.3] }'), "standing.max_generations=2",
            "standing.threshold=1", "standing.neat.weight_mutate_power=0.5"]
    argv = ["train", "standing", "--out", str(tmp_path / "a"), "--quiet"] + [x for s in sets for x in ("--set", s)]
    assert cli.main(argv) == 0
    run = json.loads((tmp_path / "a" / "run.json").read_text())
    assert run["set"] == sets
    again = shlex.split(run["command"])[1:]
    again[again.index("--out") + 1] = str(tmp_path / "b")
    assert cli.main(again) == 0
    a, b = (json.loads((tmp_path / x / "controller.json").read_text()) for x in "ab")
    assert a["network"] == b["network"] and a["spec"] == b["spec"]
    assert tomllib.loads(a["spec"]["text"])["module"][1]["neat"] == {"weight_mutate_power": 0.5}
    # a resume keeps the overrides (the run's spec.toml is the spec they made) and refuses others
    assert cli.main(["train", "--resume", "--out", str(tmp_path / "a"), "--set", "population=9"]) == 2


_KEY_PARTS = ["standing", "posing", "defaults", "neat", "kp", "scales", "topology", "population", "threshold",
              "add_node_prob", "hip", "com", "connect", "name", "module", "passive_springs", "", "x"]
_VALUES = ["0", "1", "-1", "0.5", "1e400", "nan", "inf", "true", "\"cma\"", "cma", "[1, 2]", "[", "{a = 1}", "",
           "\"\\u0000\"", "[[1]]", "99999999999999999999", "rest_pose", "\"all\""]


def test_fuzz_any_override_is_a_valid_spec_or_one_refusal(standing):
    """Random keys and values: the result is a spec the validation pass accepts (and tomllib reads),
    or one OverrideError line naming --set; never another exception."""
    from hypothesis import given, settings
    from hypothesis import strategies as st

    key = st.lists(st.sampled_from(_KEY_PARTS), min_size=1, max_size=4).map(".".join)
    value = st.one_of(st.sampled_from(_VALUES), st.text(max_size=12))

    @settings(max_examples=60, deadline=None, derandomize=True, database=None)
    @given(st.lists(st.tuples(key, value), min_size=1, max_size=3))
    def check(pairs):
        try:
            text = overrides.apply(standing.text, standing.path, standing.name, pairs)
        except overrides.OverrideError as exc:
            line = str(exc)
            assert line.startswith("option --set ") and "\n" not in line
            return
        spec.from_dict(tomllib.loads(text), standing.path, text)  # what apply accepted, the spec accepts

    check()
