"""Hierarchy specs: the shipped ones load; bad ones fail before training, naming file and key."""

import pytest

from ontogeny import spec
from ontogeny.paths import SPECS_DIR


@pytest.mark.parametrize("name", ["reaching", "reaching-thesis", "standing", "standing-baseline", "reaching-baseline"])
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
    (BASE.replace("threshold = 0.95", "threshold = 1.5"), r"should be in \(0, 1\]"),
    (BASE + 'builds_on = ["flying"]\n', "unknown module 'flying'"),
    (BASE.replace("rest = 3.0", "rest = 3.0, balance = 1.0"), "unknown key 'module[0].weights.balance'"),
    (BASE + "fail = ['tripping']\n", "unknown rule 'tripping'"),
    (BASE + "control_hz = 300\n", "should divide physics_hz"),
    (BASE + "neat = { add_node_prob = 'often' }\n", "add_node_prob' should be a number"),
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
