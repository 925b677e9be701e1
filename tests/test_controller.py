"""controller.json: round trip, and refusal of malformed or foreign files."""

import json

import numpy as np
import pytest

from ontogeny import controller, network


def test_round_trip_is_exact(sample_controller_path):
    c = controller.load(sample_controller_path)
    controller.save(c, sample_controller_path.with_name("again.json"))
    d = controller.load(sample_controller_path.with_name("again.json"))
    assert c.hash == d.hash and len(c.hash) == 64
    assert np.array_equal(c.net.link_w, d.net.link_w)
    x = np.linspace(-1, 1, 7)
    assert network.evaluate(c.net, x) == network.evaluate(d.net, x)
    assert c.module_names == ["posing", "standing", "reaching"]
    assert c.mask_of(["posing", "reaching"]) == 0b101


def _edit(path, fn):
    doc = json.loads(path.read_text())
    fn(doc)
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.parametrize("edit,fragment", [
    (lambda d: d.update(format="something-else"), "not an Ontogeny controller"),
    (lambda d: d.update(format_version=99), "unsupported format_version 99"),
    (lambda d: d.pop("outputs"), "missing key 'outputs'"),
    (lambda d: d["rates"].update(control_hz=300.0), "should divide"),
    (lambda d: d["outputs"][3].update(kp="stiff"), r"outputs\[3\].kp' should be float"),
    (lambda d: d["network"]["link_src"].__setitem__(0, 10_000), "network"),
    (lambda d: d["network"]["link_w"].__setitem__(0, d["network"]["link_w"][0] + 1.0), "hash"),
    (lambda d: d["inputs"].reverse(), "inputs"),
])
def test_bad_files_are_refused_with_the_key(sample_controller_path, edit, fragment):
    path = _edit(sample_controller_path, edit)
    with pytest.raises(controller.ControllerError, match=fragment) as err:
        controller.load(path)
    assert str(path) in str(err.value)


def test_not_json_and_missing(tmp_path):
    bad = tmp_path / "c.json"
    bad.write_text("{not json")
    with pytest.raises(controller.ControllerError, match="not valid JSON"):
        controller.load(bad)
    with pytest.raises(controller.ControllerError, match="not found"):
        controller.load(tmp_path / "missing.json")


def test_atomic_write_leaves_no_temporary(tmp_path):
    controller.write_atomic(tmp_path / "x.json", "{}")
    assert [p.name for p in tmp_path.iterdir()] == ["x.json"]
