"""Hierarchy specs: the shipped ones load; bad ones fail before training, naming file and key."""

import pytest

from ontogeny.train import spec
from ontogeny.core.paths import SPECS_DIR


@pytest.mark.parametrize("name", ["reaching", "reaching-thesis", "reaching-cma", "standing", "standing-baseline", "reaching-baseline"])
def test_shipped_specs_load(name):
    s = spec.load(name)
    assert s.name == name and s.modules
    assert [m.index for m in s.modules] == list(range(len(s.modules)))
    for m in s.modules:
        assert all(s.module(d).index < m.index for d in m.builds_on)


def test_reaching_is_the_thesis_chain():
    s = spec.load("reaching")
    assert [m.name for m in s.modules] == ["posing", "standing", "reaching"]
    assert [m.name for m in s.closure("reaching")] == ["posing", "standing", "reaching"]
    table_4_1 = {"posing": ({"rest": 3, "rest_end": 1}, 0.95),
                 "standing": ({"rest": 1, "rest_end": 1, "com": 1, "feet": 1}, 0.94),
                 "reaching": ({"rest": 1, "rest_end": 1, "com": 1, "feet": 1, "reach": 2, "torque": 1}, 0.55)}
    for m in s.modules:
        weights, threshold = table_4_1[m.name]
        assert m.task.weights == weights and m.threshold == threshold


def test_baselines_use_the_baseline_column():
    for name in ("standing-baseline", "reaching-baseline"):
        (m,) = spec.load(name).modules
        assert m.neat["add_node_prob"] == 0.003 and m.neat["add_link_prob"] == 0.005
        assert m.neat["dropoff_age"] == 64 and m.neat["normalize"] is False


BASE = '''
name = "t"
[[module]]
name = "posing"
weights = { rest = 3.0 }
threshold = 0.95
'''


def write(tmp_path, text):
    p = tmp_path / "spec.toml"
    p.write_text(text)
    return p


def test_branching_hierarchy_is_expressible(tmp_path):
    text = BASE + '''
[[module]]
name = "walking"
builds_on = ["standing"]
weights = { com = 1.0 }
threshold = 0.5
[[module]]
name = "reaching"
builds_on = ["standing"]
weights = { reach = 1.0 }
threshold = 0.5
[[module]]
name = "standing"
builds_on = ["posing"]
weights = { com = 1.0 }
threshold = 0.9
'''
    s = spec.load(write(tmp_path, text))
    assert [m.name for m in s.modules] == ["posing", "standing", "walking", "reaching"]
    assert [m.name for m in s.closure("reaching")] == ["posing", "standing", "reaching"]  # not walking


@pytest.mark.parametrize("text,fragment", [
    (BASE + "colour = 'red'\n", "unknown key 'module[0].colour'"),
    (BASE.replace("threshold = 0.95\n", ""), "key 'module[0].threshold' is missing"),
    (BASE.replace("threshold = 0.95", "threshold = 'high'"), "key 'module[0].threshold' should be a number"),
    (BASE.replace("threshold = 0.95", "threshold = 1.5"), "'module[0].threshold' should be a finite number > 0 and <= 1, got 1.5"),
    (BASE + 'builds_on = ["flying"]\n', "unknown module 'flying'"),
    (BASE.replace("rest = 3.0", "rest = 3.0, balance = 1.0"), "unknown key 'module[0].weights.balance'"),
    (BASE + "fail = ['tripping']\n", "key 'module[0].fail[0]' should be a failure rule"),
    (BASE + "control_hz = 300\n", "key 'module[0].control_hz' should be a whole divisor of physics_hz 500"),
    (BASE + "neat = { add_node_prob = 'often' }\n", "add_node_prob' should be a finite number"),
    (BASE + "neat = { mutation_magic = 1 }\n", "unknown key 'module[0].neat.mutation_magic'"),
    (BASE + "population = 1.5\n", "population' should be an integer"),
    ("name = 't'\n", "key 'module' is missing"),
    ("name = 't'\n[defaults]\nname = 'x'\n" + BASE.split("\n", 2)[2], "unknown key 'defaults.name'"),
    (BASE + "[[module]]\nname='a'\nbuilds_on=['b']\nweights={rest=1.0}\nthreshold=0.5\n"
            "[[module]]\nname='b'\nbuilds_on=['a']\nweights={rest=1.0}\nthreshold=0.5\n", "cycle"),
    (BASE + "[[module]]\nname='posing'\nweights={rest=1.0}\nthreshold=0.5\n", "defined twice"),
    (BASE + "[[module]]\nname='b'\nbuilds_on=['posing']\nweights={rest=1.0}\nthreshold=0.5\ncontrol_hz=50\n", "share one PD loop"),
    ("name = [", "not valid TOML"),
    (BASE + "topology = { connect = ['reach'], inputs = ['bias'] }\n", "which 'inputs' does not allow"),
])
def test_bad_specs_name_file_and_key(tmp_path, text, fragment):
    path = write(tmp_path, text)
    with pytest.raises(spec.SpecError, match=fragment.replace("[", r"\[").replace("]", r"\]") if "\\" not in fragment else fragment) as err:
        spec.load(path)
    assert str(path) in str(err.value)


def test_unknown_spec_name_lists_the_shipped_ones():
    with pytest.raises(spec.SpecError, match="reaching"):
        spec.load("no-such-spec")
    assert (SPECS_DIR / "reaching.toml").is_file()


# --- hostile specs: one validation pass, before anything is trained or written ----------------

import copy  # noqa: E402
import math  # noqa: E402
import tomllib  # noqa: E402

from toml_writer import dumps  # noqa: E402

from ontogeny import cli  # noqa: E402

SHIPPED = {n: tomllib.loads((SPECS_DIR / f"{n}.toml").read_text()) for n in ("standing", "reaching")}
NAN, INF = math.nan, math.inf


def _set(doc, path, value):
    """doc with the value at path (keys and list indices; a missing table is made)."""
    *head, last = path
    node = doc
    for k in head:
        node = node.setdefault(k, {}) if isinstance(node, dict) else node[k]
    node[last] = value
    return doc


def mutated(name, *edits):
    doc = copy.deepcopy(SHIPPED[name])
    for path, value in edits:
        _set(doc, path, value)
    return doc


def defaults_everywhere(key, value, good):
    """defaults.KEY bad while every module sets KEY itself: the default is still checked."""
    doc = mutated("standing", (("defaults", key), value))
    for m in doc["module"]:
        m[key] = good
    return doc


M0, M1, R2 = ("module", 0), ("module", 1), ("module", 2)
# (spec, edits, key path the one-line refusal must name, fragment of what was expected)
BAD_SPECS = [
    # the findings
    (mutated("standing", (M0 + ("physics_hz",), INF)), "module[0].physics_hz", "finite number"),
    (mutated("standing", (M1 + ("duration_s",), INF)), "module[1].duration_s", "finite number"),
    (mutated("standing", (M0 + ("kp",), {"hip": NAN})), "module[0].kp.hip", "finite number"),
    (mutated("standing", (M0 + ("kp",), {"tail": 100})), "module[0].kp.tail", "joint group"),
    (mutated("standing", (M0 + ("pose_joints",), ["tail"])), "module[0].pose_joints[0]", "anatomical joint"),
    (mutated("reaching", (R2 + ("bonus",), NAN)), "module[2].bonus", "finite number"),
    (mutated("reaching", (R2 + ("reach_offset",), [NAN, 0, 0])), "module[2].reach_offset[0]", "finite number"),
    (mutated("reaching", (R2 + ("topology", "outputs"), ["tail_wag"])), "module[2].topology.outputs[0]", "DoF of the model"),
    # numbers: finiteness and range
    (mutated("standing", (M0 + ("threshold",), 0)), "module[0].threshold", "> 0 and <= 1"),
    (mutated("standing", (M0 + ("duration_s",), 1e-9)), "module[0].duration_s", "at least one physics step"),
    (mutated("standing", (M0 + ("duration_s",), 1e9)), "module[0].duration_s", "<= 3600"),
    (mutated("standing", (("defaults", "physics_hz"), 1000)), "defaults.physics_hz", "the model's timestep"),
    (mutated("standing", (("defaults", "control_hz"), 0)), "defaults.control_hz", "> 0"),
    (mutated("standing", (("defaults", "control_hz"), 300)), "defaults.control_hz", "whole divisor"),
    (mutated("standing", (("defaults", "population"), 2**40)), "defaults.population", "integer in 2..100000"),
    (mutated("standing", (("defaults", "population"), 1)), "defaults.population", "integer in 2..100000"),
    (mutated("standing", (M0 + ("max_generations",), 0)), "module[0].max_generations", "integer in 1.."),
    (mutated("standing", (M0 + ("max_generations",), 2.0)), "module[0].max_generations", "integer"),
    (mutated("standing", (M1 + ("weights", "com"), -1)), "module[1].weights.com", ">= 0"),
    (mutated("standing", (M0 + ("weights",), {"rest": 0, "rest_end": 0})), "module[0].weights", "positive weight"),
    (mutated("standing", (("defaults", "scales", "rest"), 0)), "defaults.scales.rest", ">= 1e-06"),
    (mutated("standing", (("defaults", "scales", "rest"), 1e-300)), "defaults.scales.rest", ">= 1e-06"),
    (mutated("reaching", (R2 + ("reach_tol",), INF)), "module[2].reach_tol", "finite number"),
    (mutated("reaching", (R2 + ("reach_hold_s",), -1)), "module[2].reach_hold_s", "> 0"),
    (mutated("standing", (M1 + ("com_drop",), NAN)), "module[1].com_drop", "finite number"),
    (mutated("standing", (M1 + ("pose_limit",), 0)), "module[1].pose_limit", "> 0"),
    (mutated("standing", (M0 + ("kp",), {"hip": 1e300})), "module[0].kp.hip", "<= 1e+06"),
    (mutated("standing", (M0 + ("neat",), {"add_node_prob": 1.5})), "module[0].neat.add_node_prob", "<= 1"),
    (mutated("standing", (M0 + ("neat",), {"newlink_tries": -1})), "module[0].neat.newlink_tries", "integer in 0..10000"),
    (mutated("standing", (M0 + ("neat",), {"dropoff_age": 2**31})), "module[0].neat.dropoff_age", "integer in 0..2147483647"),
    (mutated("standing", (M0 + ("neat",), {"compat_threshold": INF})), "module[0].neat.compat_threshold", "finite number"),
    (mutated("standing", (M0 + ("neat",), {"normalize": 1})), "module[0].neat.normalize", "true or false"),
    (defaults_everywhere("duration_s", INF, 6.0), "defaults.duration_s", "finite number"),
    # names: charset, length, against the model, unique after every transformation
    (mutated("standing", (("name",), "my spec")), "name", "hierarchy name"),
    (mutated("standing", (M0 + ("name",), "pos ing")), "module[0].name", "module name"),
    (mutated("standing", (M0 + ("name",), "p" * 300)), "module[0].name", "module name"),
    (mutated("standing", (M0 + ("name",), "pösing")), "module[0].name", "module name"),
    (mutated("standing", (M0 + ("name",), "all")), "module[0].name", "other than all"),
    (mutated("standing", (M1 + ("name",), "POSING"), (M1 + ("builds_on",), ["posing"])), "module[1].name", "unique"),
    (mutated("standing", (M1 + ("fail",), ["pose", "pose"])), "module[1].fail[1]", "unique"),
    (mutated("standing", (M1 + ("builds_on",), ["posing", "posing"])), "module[1].builds_on[1]", "unique"),
    (mutated("standing", (M0 + ("pose_joints",), ["hip_r", "hip_r"])), "module[0].pose_joints[1]", "unique"),
    (mutated("reaching", (R2 + ("topology", "outputs"), ["elbow_r_flexion", "elbow_r_flexion"])),
     "module[2].topology.outputs[1]", "unique"),
    (mutated("reaching", (R2 + ("topology", "outputs"), [])), "module[2].topology.outputs", "non-empty list"),
    (mutated("standing", (M0 + ("topology", "connect"), ["bias", "bias"])), "module[0].topology.connect[1]", "unique"),
    (mutated("standing", (M0 + ("topology", "inputs"), ["gps"])), "module[0].topology.inputs[0]", "input name"),
    # types and unknown keys
    (mutated("standing", (("passive_springs",), "yes")), "passive_springs", "true or false"),
    (mutated("standing", (("description",), "x" * 5000)), "description", "at most 4096 bytes"),
    (mutated("standing", (("model",), "missing.xml")), "model", "no model file"),
    (mutated("standing", (M0 + ("colour",), "red")), "module[0].colour", "expected one of"),
    (mutated("standing", (M0 + ("weights", "line\nbreak"), 1.0)), r'module[0].weights."line\nbreak"', "expected one of"),
    (mutated("standing", (("defaults", "reach_offset"), [0, 0])), "defaults.reach_offset", "three numbers"),
]


def _ids(case):
    return case[1]


def _check_refusal(capsys, path, key, fragment, code):
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and err.endswith("\n"), f"not one line: {err!r}"
    assert str(path) in err and f"key '{key}'" in err and fragment in err, err
    return err


@pytest.mark.parametrize("doc,key,fragment", BAD_SPECS, ids=[c[1] for c in BAD_SPECS])
def test_hostile_specs_refused_before_anything_is_written(tmp_path, capsys, doc, key, fragment):
    """`ontogeny train BAD --out DIR`: exit 2, one line naming the file and the key; DIR is not
    made, and an existing run folder (even with --force) is left exactly as it was."""
    bad = tmp_path / "bad.toml"
    bad.write_text(dumps(doc))
    out = tmp_path / "new" / "run"
    code = cli.main(["train", str(bad), "--out", str(out), "--quiet"])
    _check_refusal(capsys, bad, key, fragment, code)
    assert not out.parent.exists()
    old = tmp_path / "old"
    old.mkdir()
    (old / "run.json").write_text('{"state": "done"}\n')
    (old / "controller.json").write_text("precious\n")
    code = cli.main(["train", str(bad), "--out", str(old), "--force", "--quiet"])
    _check_refusal(capsys, bad, key, fragment, code)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml", "old"]  # no staging folder left
    assert {p.name: p.read_text() for p in old.iterdir()} == {"run.json": '{"state": "done"}\n',
                                                               "controller.json": "precious\n"}


def test_hostile_spec_through_a_real_process(tmp_path):
    import subprocess
    import sys

    bad = tmp_path / "bad.toml"
    bad.write_text(dumps(mutated("standing", (M0 + ("kp",), {"hip": NAN}))))
    r = subprocess.run([sys.executable, "-m", "ontogeny.cli", "train", str(bad), "--out", str(tmp_path / "r")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert str(bad) in r.stderr and "key 'module[0].kp.hip'" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "r").exists()


def test_shipped_specs_round_trip_through_the_writer():
    for name, doc in SHIPPED.items():
        assert tomllib.loads(dumps(doc)) == doc, name


def test_a_model_that_is_not_a_humanoid(tmp_path):
    (tmp_path / "box.xml").write_text('<mujoco><worldbody><body><freejoint/><geom size="0.1"/></body></worldbody></mujoco>')
    bad = tmp_path / "bad.toml"
    bad.write_text(dumps(mutated("standing", (("model",), "box.xml"))))
    with pytest.raises(spec.SpecError, match="key 'model'") as err:
        spec.load(bad)
    assert str(bad) in str(err.value) and "\n" not in str(err.value)
