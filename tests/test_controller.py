"""controller.json: round trip, and refusal of malformed or foreign files."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from ontogeny.core import controller, network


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
    (lambda d: d.update(format_version=99), "format_version. should be 1, got 99: unsupported"),
    (lambda d: d.pop("outputs"), "missing key 'outputs'"),
    (lambda d: d["rates"].update(control_hz=300.0), "should divide"),
    (lambda d: d["outputs"][3].update(kp="stiff"), r"outputs\[3\].kp' should be a finite number"),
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


def test_atomic_write_refuses_to_replace_a_device_and_writes_through_a_link(tmp_path):
    from ontogeny.core.controller import write_atomic

    (tmp_path / "dev").symlink_to("/dev/null")
    with pytest.raises(OSError, match="not a regular file"):
        write_atomic(tmp_path / "dev", "x")
    with pytest.raises(OSError, match="not a regular file"):
        write_atomic(Path("/dev/null"), "x")
    assert Path("/dev/null").is_char_device() and (tmp_path / "dev").is_symlink()
    (tmp_path / "file").write_text("old")
    (tmp_path / "link").symlink_to(tmp_path / "file")
    write_atomic(tmp_path / "link", "new")
    assert (tmp_path / "link").is_symlink() and (tmp_path / "file").read_text() == "new"


def test_atomic_write_leaves_no_temporary(tmp_path):
    controller.write_atomic(tmp_path / "x.json", "{}")
    assert [p.name for p in tmp_path.iterdir()] == ["x.json"]


# --- one refusal per kind of bad value: exit status 2, one line naming the file and the key ---

def _set(*path_value):
    *path, value = path_value

    def edit(doc):
        node = doc
        for p in path[:-1]:
            node = node[p]
        node[path[-1]] = value
    return edit


def _delete(*path):
    def edit(doc):
        node = doc
        for p in path[:-1]:
            node = node[p]
        del node[path[-1]]
    return edit


def _cycle_modules(doc):
    doc["modules"][0]["depends_on"] = [doc["modules"][2]["name"]]


NAN, INF = float("nan"), float("inf")
BAD = [
    # the document
    (_set("format_version", True), "format_version"),
    (_set("format_version", 1.0), "format_version"),
    (_set("hash", 5), "hash"),
    (_set("hash", "ABC"), "hash"),
    (_set("versions", "0.1.0"), "versions"),
    (_set("versions", None), "versions"),
    (_set("versions", {"ontogeny": 1}), "versions.ontogeny"),
    (_set("versions", {"ontogeny": "0.1\n"}), "versions.ontogeny"),
    (_set("versions", {f"v{k}": "1" for k in range(33)}), "versions"),
    (_delete("model"), "model"),
    (_set("model", "humanoid27.xml"), "model"),
    (_set("model", "file", "../x.xml"), "model.file"),
    (_set("model", "sha256", "abc"), "model.sha256"),
    (_set("spec", None), "spec"),
    (_set("spec", {"name": "x", "sha256": "0" * 64, "text": 5}), "spec.text"),
    # rates and constants
    (_set("rates", "physics_hz", INF), "rates.physics_hz"),
    (_set("rates", "physics_hz", 1e30), "rates.physics_hz"),
    (_set("rates", "physics_hz", "500"), "rates.physics_hz"),
    (_set("rates", "physics_hz", -500.0), "rates.physics_hz"),
    (_set("rates", {"physics_hz": 5e-324, "control_hz": 5e-324}), "rates.physics_hz"),  # 1/hz is inf
    (_set("tau_max", 5e-324), "tau_max"),
    (_set("spec", "sha256", "0" * 64), "spec.sha256"),  # not the text's
    (_set("model", "file", "CMakeLists.txt"), "model.file"),
    (_set("rates", "control_hz", 0), "rates.control_hz"),
    (_set("rates", "control_hz", 1e-6), "rates.control_hz"),
    (_set("rates", "control_hz", 300.0), "rates.control_hz"),
    (_set("sigmoid_slope", "4.9"), "sigmoid_slope"),
    (_set("tau_max", NAN), "tau_max"),
    (_set("tau_max", 1e300), "tau_max"),
    (_set("tau_max", 0), "tau_max"),
    # inputs
    (_set("inputs", "all"), "inputs"),
    (_set("inputs", 0, "scale", NAN), "inputs[0].scale"),
    (_set("inputs", 0, "scale", INF), "inputs[0].scale"),
    (_set("inputs", 0, "scale", "0.1"), "inputs[0].scale"),
    (_set("inputs", 0, "scale", 0.0), "inputs[0].scale"),
    (_set("inputs", 1, "unit", 5), "inputs[1].unit"),
    (_set("inputs", 1, "unit", "m\n"), "inputs[1].unit"),
    (_set("inputs", 1, "unit", "m" * 40), "inputs[1].unit"),
    (_delete("inputs", 2, "unit"), "inputs[2].unit"),
    (_set("inputs", 3, "com_left"), "inputs[3]"),
    (_set("inputs", 0, "name", "bias"), "inputs[0].name"),
    # outputs
    (_set("outputs", []), "outputs"),
    (_set("outputs", 0, []), "outputs[0]"),
    (_set("outputs", 0, "name", "x" * 5_000_000), "outputs[0].name"),
    (_set("outputs", 0, "name", "x" * 256), "outputs[0].name"),
    (_set("outputs", 0, "name", ""), "outputs[0].name"),
    (_set("outputs", 0, "name", "a\tb"), "outputs[0].name"),
    (_set("outputs", 0, "name", "\ud800"), "outputs[0].name"),
    (_set("outputs", 0, "name", 7), "outputs[0].name"),
    (_set("outputs", 0, "name", "q"), "outputs[0].name"),  # not the model's DoF 0
    (lambda d: d["outputs"][1].update(name=d["outputs"][0]["name"]), "outputs[1]"),
    (lambda d: d["outputs"][0].update(lo=-1e308, hi=1e308), "outputs[0].lo"),
    (_set("outputs", 0, "hi", 1e308), "outputs[0].hi"),
    (_set("outputs", 0, "kp", True), "outputs[0].kp"),
    (_set("outputs", 0, "kp", "0.5"), "outputs[0].kp"),
    (_set("outputs", 0, "kp", -1.0), "outputs[0].kp"),
    (_set("outputs", 0, "kv", 1e300), "outputs[0].kv"),
    (_set("outputs", 0, "rest", 50.0), "outputs[0].rest"),
    (lambda d: d["outputs"][0].update(lo=1.0, hi=-1.0, rest=0.0), "outputs[0].hi"),
    (_delete("outputs", 4, "kv"), "outputs[4].kv"),
    # modules
    (_set("modules", []), "modules"),
    (_set("modules", 0, "name", "a b"), "modules[0].name"),
    (_set("modules", 0, "name", "x" * 300), "modules[0].name"),
    (lambda d: d["modules"][1].update(name=d["modules"][0]["name"]), "modules[1]"),
    (_set("modules", 0, "index", 32), "modules[0].index"),
    (_set("modules", 0, "index", -1), "modules[0].index"),
    (_set("modules", 0, "index", 1.0), "modules[0].index"),
    (_set("modules", 0, "index", True), "modules[0].index"),
    (_set("modules", 1, "index", 0), "modules[1]"),
    (_set("modules", 1, "depends_on", ["nope"]), "modules[1].depends_on[0]"),
    (_set("modules", 1, "depends_on", "posing"), "modules[1].depends_on"),
    (lambda d: d["modules"][1].update(depends_on=[d["modules"][1]["name"]]), "modules[1].depends_on[0]"),
    (lambda d: d["modules"][1].update(depends_on=["posing", "posing"]), "modules[1].depends_on[1]"),
    (_cycle_modules, "modules[0].depends_on"),
    (_set("modules", 0, "generations", -1), "modules[0].generations"),
    (_set("modules", 0, "wall_s", NAN), "modules[0].wall_s"),
    (_set("modules", 0, "reached", "yes"), "modules[0].reached"),
    # the network
    (_set("network", "link_src", 0, 4294967296), "network.link_src[0]"),
    (_set("network", "link_src", 0, 10**30), "network.link_src[0]"),
    (_set("network", "link_src", 0, -1), "network.link_src[0]"),
    (_set("network", "link_src", 0, True), "network.link_src[0]"),
    (_set("network", "link_w", 0, {}), "network.link_w[0]"),
    (_set("network", "link_w", 0, "0.5"), "network.link_w[0]"),
    (_set("network", "link_w", 0, True), "network.link_w[0]"),
    (_set("network", "link_w", 0, NAN), "network.link_w[0]"),
    (_set("network", "link_w", 0, 1e39), "network.link_w[0]"),
    (_set("network", "link_module", 0, 31), "network.link_module[0]"),
    (_set("network", "link_module", 0, 2**40), "network.link_module[0]"),
    (lambda d: d["network"]["link_w"].pop(), "network.link_w"),
    (_delete("network", "link_w"), "network.link_w"),
    (_set("network", "first_link", []), "network.first_link"),
    (_set("network", "first_link", 0, 1), "network.first_link[0]"),
    (_set("network", "first_link", 2, 10**9), "network.first_link[2]"),
    (_set("network", "ninput", 8), "network.ninput"),
    (_set("network", "noutput", "27"), "network.noutput"),
    (lambda d: d["network"]["output_node"].__setitem__(1, d["network"]["output_node"][0]), "network.output_node[1]"),
    (_set("network", "output_node", 0, 0), "network.output_node[0]"),
    (_set("network", "node_module", 0, 99), "network.node_module[0]"),
    (lambda d: d["network"]["node_module"].pop(), "network.node_module"),
    (_set("network", "node_key", 0, []), "network.node_key[0]"),
    (_set("network", "node_key", 0, 2**40), "network.node_key[0]"),
    (_set("network", "node_key", 0, "a\nb"), "network.node_key[0]"),
    (_set("network", "link_w", 0, 0.123), "hash"),  # valid, but not what the hash says
]


@pytest.mark.parametrize("edit,key", BAD, ids=[f"{k}-{n}" for n, (_, k) in enumerate(BAD)])
def test_every_kind_of_bad_value_is_refused_naming_file_and_key(shipped_copy, tmp_path, capsys, edit, key):
    from ontogeny import cli

    path = _edit(shipped_copy, edit)
    out = tmp_path / "gen"
    assert cli.main(["codegen", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and len(err) < 400, err
    assert f"{path}: " in err and (f"key '{key}'" in err or f"missing key '{key}'" in err), err
    assert not out.exists()


@pytest.mark.parametrize("text,fragment", [
    ("[" * 200_000 + "]" * 200_000, "nested too deeply"),
    ('{"format": "ontogeny-controller", "versions": ' + "[" * 100 + "]" * 100 + "}", "nested more than 64"),
    ("[]", "not a JSON object"),
    ('{"format": "ontogeny-controller", "format_version": ' + "9" * 5000 + "}", "not valid JSON"),
    (b"\xff\xfe{}", "not UTF-8"),
    ('{"format": "ontogeny-controller", "format": "ontogeny-controller"}', "key 'format' given twice"),
])
def test_malformed_documents_are_one_line_refusals(tmp_path, capsys, text, fragment):
    from ontogeny import cli

    path = tmp_path / "controller.json"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    assert cli.main(["codegen", str(path), "--out", str(tmp_path / "gen")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and fragment in err and str(path) in err, err


def test_ranges_admit_every_shipped_controller():
    from ontogeny.core.paths import PACKAGE_DIR

    for path in sorted((PACKAGE_DIR / "trained").glob("*/controller.json")):
        c = controller.load(path)
        assert c.hash == json.loads(path.read_text())["hash"]


@pytest.fixture
def shipped_copy(tmp_path):
    from ontogeny.core.paths import PACKAGE_DIR

    path = tmp_path / "controller.json"
    path.write_text((PACKAGE_DIR / "trained" / "reaching" / "controller.json").read_text())
    return path


@pytest.mark.parametrize("edit,key", [
    (_set("sepc", {}), "sepc"),
    (_set("rates", "physic_hz", 500.0), "rates.physic_hz"),
    (_set("outputs", 2, "kd", 1.0), "outputs[2].kd"),
    (_set("inputs", 0, "units", "m"), "inputs[0].units"),
    (_set("network", "link_weights", []), "network.link_weights"),
    (_set("model", "path", "x"), "model.path"),
])
def test_unknown_keys_are_refused_not_ignored(shipped_copy, edit, key):
    with pytest.raises(controller.ControllerError, match=re.escape(f"key '{key}' should be absent")):
        controller.load(_edit(shipped_copy, edit))


def test_modules_may_carry_other_results(shipped_copy):
    c = controller.load(_edit(shipped_copy, _set("modules", 0, "notes", {"any": ["thing"]})))
    assert c.modules[0]["notes"] == {"any": ["thing"]}


@pytest.mark.parametrize("change", [
    lambda c: c.outputs[0].update(kp=float("nan")),
    lambda c: c.outputs[0].update(hi=1e308),
    lambda c: setattr(c, "physics_hz", 1e30),
])
def test_save_refuses_what_load_would_refuse(sample_controller_path, change):
    c = controller.load(sample_controller_path)
    change(c)
    target = sample_controller_path.with_name("bad.json")
    with pytest.raises(controller.ControllerError, match="bad.json"):
        controller.save(c, target)
    assert not target.exists()
