"""The generator (`ontogeny codegen`): the C it writes, checked by compiling and running it.

Equivalence with runtime_c's interpreter (bit for bit in double, within FLOAT_TOL in
float), every module mask, adversarial inputs, sanitizers, symbols and sections, two
prefixes in one program, the state API, zero allocations over a million steps, the
MuJoCo examples through CMake and make, and refusal of bad controller files with nothing
written. C drivers: tests/c/gen_*.c.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import casadi
import numpy as np
import pytest

from conftest import sample_controller, sh
from ontogeny.generator import casadi_graph, codegen, templates
from ontogeny import cli
from ontogeny.core import controller, model, network
from ontogeny.train import neat_config

REPO = Path(__file__).resolve().parents[1]
RUNTIME = REPO / "runtime_c"
TESTS_C = REPO / "tests" / "c"
TRAINED = TESTS_C / "gen_trained_controller.json"
CC = os.environ.get("CC", "cc")
CXX = os.environ.get("CXX", "g++")
C99 = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
CXX17 = ["-std=c++17", "-Wall", "-Wextra", "-Werror"]
STRICT_C = C99 + ["-Wshadow", "-Wstrict-prototypes", "-Wmissing-prototypes", "-Wcast-qual", "-Wundef"]
FP = ["-ffp-contract=off"]


def _mujoco_cflags():
    from ontogeny.core import mujoco_build

    return mujoco_build.cflags().split()


MUJOCO_CFLAGS = _mujoco_cflags()
LIBM = {"exp", "expf", "fabs", "fabsf", "fmin", "fminf", "fmax", "fmaxf", "sqrt"}  # sqrt: the sensing

# Float builds against the double interpreter on the same inputs (documented in README and
# the generated header): targets within 1e-4 of their joint's range (hi - lo), torques within
# 0.05 Nm of the double PD on the double targets. Measured: 3e-5 and 0.01 Nm at worst on deep
# random networks with inputs up to +-30, 1e-6 and 0.001 Nm on the standing and trained ones.
FLOAT_TOL_S = 1e-4
FLOAT_TOL_TAU = 0.05


def sh_all(cmds, timeout=300):
    """Run commands side by side (compiles: this machine may have few, busy cores)."""
    procs = [subprocess.Popen([str(c) for c in cmd], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for cmd in cmds]
    outs = []
    for cmd, p in zip(cmds, procs):
        out, err = p.communicate(timeout=timeout)
        if p.returncode != 0:
            raise AssertionError(f"{' '.join(map(str, cmd))} -> {p.returncode}\n{out[-4000:]}\n{err[-4000:]}")
        outs.append(out)
    return outs


def compile_and_link(sources, exe: Path, flags, includes=(), libs=("-lm",), jobs=None) -> Path:
    """Compile each source to an object in parallel, then link."""
    jobs = jobs or max(2, os.cpu_count() or 2)
    objs = [exe.parent / f"{exe.name}.{k}.o" for k in range(len(sources))]
    cmds = [[CC, *flags, *[f"-I{i}" for i in includes], "-c", src, "-o", obj] for src, obj in zip(sources, objs)]
    for i in range(0, len(cmds), jobs):
        sh_all(cmds[i:i + jobs])
    sh([CC, *flags, *objs, *libs, "-o", exe])
    return exe


def generate(c, out: Path, prefix: str, real: str = "double") -> Path:
    codegen.write_files(codegen.render(c, prefix=prefix, real=real), out)
    return out


def standing_controller():
    from ontogeny.harness import bench

    info = model.describe(model.load())
    config = neat_config.make_config()
    gc = config.genome_config
    net = network.merge([(0, bench.thesis_standing_genome(config))], gc.input_keys, gc.output_keys)
    return controller.build(net, [{"name": "standing", "index": 0, "depends_on": []}], [d.name for d in info.dofs],
                            [d.lo for d in info.dofs], [0.0] * len(info.dofs), [d.hi for d in info.dofs],
                            [500.0] * len(info.dofs))


@pytest.fixture(scope="session")
def trained():
    try:
        return controller.load(TRAINED)
    except controller.ControllerError as exc:  # the format moved on: regenerate the fixture with `ontogeny train`
        pytest.fail(f"{TRAINED.name} no longer loads ({exc}); regenerate it with `ontogeny train`")


@pytest.fixture(scope="session")
def controllers(growth_config, trained):
    five = ("m0", "m1", "m2", "m3", "m4")
    return {
        "random3": sample_controller(growth_config),
        "random3b": sample_controller(growth_config, seeds=(7, 8, 9)),
        "random5": sample_controller(growth_config, seeds=(41, 42, 43, 44, 45), names=five),
        "standing": standing_controller(),
        "trained": trained,
    }


def _arr(ctype, name, values):
    text = ", ".join(repr(float(v)) if ctype == "double" else str(int(v)) for v in values) or "0"
    return f"static const {ctype} {name}[] = {{{text}}};\n"


def write_cases(folder: Path, cases: dict) -> list[Path]:
    """Generate double and float C for each controller (prefixes c0d, c0f, ...) and
    gen_cases.inc describing them; return the generated .c files."""
    inc = ['#include <stdint.h>\n']
    entries, sources = [], []
    for k, (name, c) in enumerate(cases.items()):
        p = f"c{k}"
        for real in ("double", "float"):
            generate(c, folder, f"{p}{real[0]}", real)
            sources.append(folder / f"{p}{real[0]}.c")
            inc.append(f'#include "{p}{real[0]}.h"\n')
        n = c.net
        o = c.outputs
        mods = sorted(m["index"] for m in c.modules)
        for key, ctype, values in (("first", "int", n.first_link), ("src", "int", n.link_src), ("w", "double", n.link_w),
                                   ("mod", "int", n.link_module), ("out", "int", n.output_node),
                                   ("lo", "double", [x["lo"] for x in o]), ("hi", "double", [x["hi"] for x in o]),
                                   ("rest", "double", [x["rest"] for x in o]), ("kp", "double", [x["kp"] for x in o]),
                                   ("kv", "double", [x["kv"] for x in o])):
            inc.append(_arr(ctype, f"{p}_{key}", values))
        inc.append(f"static const uint32_t {p}_bits[] = {{{', '.join(f'{1 << m}u' for m in mods)}}};\n")
        kinds = ", ".join(f"{p.upper()}D_{k}" for k in ("OK", "BAD_INPUT", "BAD_NETWORK", "BAD_TARGET", "BAD_THETA",
                                                        "BAD_DTHETA", "BAD_TORQUE"))
        entries.append(
            f'  {{"{name}", {{{n.ninput}, {n.noutput}, {n.nnode}, {n.nlink}, {p}_first, {p}_src, {p}_w, {p}_mod, {p}_out}}, '
            f"{p}_lo, {p}_hi, {p}_rest, {p}_kp, {p}_kv, {c.tau_max!r}, {len(mods)}, {p}_bits, {{{kinds}}}, "
            f"{p}d_network, {p}d_pd, {p}f_network, {p}f_pd, {p}f_joint_rest}}")
    inc.append("static const gen_case gen_cases[] = {\n" + ",\n".join(entries) + "\n};\n")
    inc.append(f"#define GEN_NCASES {len(entries)}\n")
    (folder / "gen_cases.inc").write_text("".join(inc))
    return sources


def build_equiv(folder: Path, cases: dict, flags) -> Path:
    sources = write_cases(folder, cases)
    return compile_and_link([TESTS_C / "gen_equiv.c", RUNTIME / "ont_net.c", *sources], folder / "gen_equiv",
                            ["-std=c99", *FP, *flags], includes=(folder, TESTS_C, RUNTIME))


def parse_cases(out: str) -> dict:
    rows = {}
    for line in out.splitlines():
        if line.startswith("case "):
            words = line.split()
            rows[words[1]] = {words[i]: float(words[i + 1]) for i in range(2, len(words) - 1, 2)}
    return rows


# --- equivalence ------------------------------------------------------------------------

def test_equivalence_with_the_interpreter_every_mask(tmp_path, controllers):
    """Bit-identical in double on random and adversarial inputs, every mask; float within
    FLOAT_TOL; the whole cases set is also two (ten) prefixes linked into one program."""
    exe = build_equiv(tmp_path, controllers, ["-O2"])
    out = sh([exe, 400, 150])
    assert "failures 0" in out, out
    rows = parse_cases(out)
    assert set(rows) == set(controllers)
    assert rows["random5"]["masks"] == 32 + 5 and rows["trained"]["masks"] == 4 + 5
    for name, r in rows.items():
        assert r["checked"] > 0 and r["adversarial"] > 0 and r["float_checked"] > 0, name
        assert r["float_err_s"] <= FLOAT_TOL_S, (name, r)
        assert r["float_err_tau"] <= FLOAT_TOL_TAU, (name, r)
    assert sum(r["overflow"] for r in rows.values()) > 0  # huge inputs reached the overflow status
    assert controllers["random3"].net.nhidden > 0 and controllers["trained"].net.nhidden > 0


def test_sanitizers(tmp_path, controllers):
    cases = {k: controllers[k] for k in ("random3", "standing")}
    exe = build_equiv(tmp_path, cases, ["-O1", "-g", "-fsanitize=address,undefined,float-divide-by-zero",
                                        "-fno-sanitize-recover=all"])
    out = sh([exe, 40, 120], env=dict(os.environ, ASAN_OPTIONS="detect_leaks=1", UBSAN_OPTIONS="halt_on_error=1"))
    assert "failures 0" in out, out


# --- the C itself -----------------------------------------------------------------------

@pytest.mark.parametrize("real", ["double", "float"])
def test_compiles_warning_free_as_c99_and_cxx17(tmp_path, controllers, real):
    d = generate(controllers["random3"], tmp_path, "ctl", real)
    extra = ["-Wdouble-promotion", "-Wfloat-conversion"] if real == "float" else []
    sh_all([[CC, *STRICT_C, *extra, "-O2", "-c", d / "ctl.c", "-o", d / "c.o"],
            [CXX, *CXX17, *extra, "-x", "c++", "-O2", "-c", d / "ctl.c", "-o", d / "cxx.o"],
            [CXX, *CXX17, "-pedantic", "-O1", *MUJOCO_CFLAGS, "-c", d / "example_mujoco_many.cpp", "-o", d / "ex.o"],
            [CC, *STRICT_C, "-O1", *MUJOCO_CFLAGS, "-c", d / "example_mujoco.c", "-o", d / "ex1.o"],
            [CXX, *CXX17, "-pedantic", "-O1", *MUJOCO_CFLAGS, "-x", "c++", "-c", d / "example_mujoco.c", "-o", d / "ex2.o"]])
    header = (d / "ctl.h").read_text()
    assert header.startswith("/* ctl.h: ") and "Usage" in header.split("*/")[0] and '#include "ctl.h"' in header.split("*/")[0]
    assert 'extern "C"' in header and f"typedef {real} ctl_real;" in header


@pytest.mark.parametrize("real", ["double", "float"])
def test_symbols_libm_only_and_no_writable_data(tmp_path, controllers, real):
    d = generate(controllers["random3"], tmp_path, "ctl", real)
    variants = (["-O2"], ["-O0"], ["-O2", "-fPIC"])
    objs = [d / f"ctl{k}.o" for k in range(len(variants))]
    sh_all([[CC, *C99, *FP, *flags, "-c", d / "ctl.c", "-o", obj] for flags, obj in zip(variants, objs)])
    for flags, obj in zip(variants, objs):
        undefined = set(sh(["nm", "-u", obj]).split()) - {"U"}
        assert undefined <= LIBM, (flags, undefined - LIBM)
        assert ("expf" if real == "float" else "exp") in undefined
        for line in sh(["nm", obj]).splitlines():
            kind, name = line.split()[-2:]
            assert kind not in "DdBbGgSsCV", (flags, line)  # no data, bss, small data or common symbols
            if kind.isupper() and kind != "U":
                assert name.startswith("ctl_"), line
        sections = {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\.\S+)\s+(\d+)", sh(["size", "-A", obj]), re.M)}
        assert not any(sections.get(s) for s in (".data", ".bss", ".tbss", ".tdata")), (flags, sections)


def test_two_prefixes_link_into_one_program_and_a_unity_build(tmp_path, controllers):
    a = generate(controllers["random3"], tmp_path, "alpha")
    generate(controllers["trained"], tmp_path, "beta", "float")
    main = tmp_path / "two.c"
    main.write_text("""
#include <stdio.h>
#include "alpha.h"
#include "beta.h"
int main(void) {
  alpha_state a; beta_state b;
  alpha_real ia[ALPHA_NINPUT] = {0}; beta_real ib[BETA_NINPUT] = {0};
  alpha_real ta[ALPHA_NJOINT]; beta_real tb[BETA_NJOINT];
  alpha_init(&a); beta_init(&b);
  ia[ALPHA_IN_BIAS] = 1; ib[BETA_IN_BIAS] = 1;
  if (alpha_control_step(&a, ia) || beta_control_step(&b, ib)) return 1;
  if (alpha_physics_step(&a, a.target, a.target, ta) || beta_physics_step(&b, b.target, b.target, tb)) return 1;
  printf("%s %s %d %d\\n", alpha_controller_hash, beta_controller_hash, ALPHA_NMODULE, BETA_NMODULE);
  return 0;
}
""")
    unity = tmp_path / "unity.c"
    unity.write_text('#include "alpha.c"\n#include "beta.c"\n' + main.read_text().replace('#include "alpha.h"', "")
                     .replace('#include "beta.h"', ""))
    compile_and_link([main, a / "alpha.c", a / "beta.c"], tmp_path / "two", [*C99, *FP, "-O1"], includes=(a,))
    sh([CC, *C99, *FP, "-O1", f"-I{a}", unity, "-lm", "-o", tmp_path / "unity"])
    words = sh([tmp_path / "two"]).split()
    assert words == [controllers["random3"].compute_hash(), controllers["trained"].hash, "3", "2"]
    assert sh([tmp_path / "unity"]).split() == words


def test_state_api_faults_and_no_allocation_in_a_million_steps(tmp_path, controllers):
    d = generate(controllers["random3"], tmp_path, "ctl")
    so = tmp_path / "gen_malloc_count.so"
    exe = tmp_path / "gen_state"
    sh_all([[CC, "-O2", "-shared", "-fPIC", TESTS_C / "gen_malloc_count.c", "-o", so],
            [CC, "-std=c99", "-O2", *FP, "-Wall", "-Wextra", "-Werror", f"-I{d}", TESTS_C / "gen_state.c", d / "ctl.c",
             "-lm", "-o", exe]])
    out = sh([exe, 1_000_000], env=dict(os.environ, LD_PRELOAD=str(so)))
    assert "failures 0" in out, out
    m = re.search(r"alloc sanity (\d+) during (\d+) steps (\d+)", out)
    assert m, out
    sanity, during, steps = map(int, m.groups())
    assert sanity >= 1, "the interposer is not counting"
    assert during == 0 and steps == 1_000_000


def test_examples_build_with_cmake_and_make_and_run(tmp_path, controllers):
    from ontogeny.core import mujoco_build

    d = generate(controllers["standing"], tmp_path / "ctl", "standing")
    mujoco_dir = mujoco_build.include_dir().parent
    from ontogeny.core.paths import DEFAULT_MODEL as xml
    if shutil.which("cmake"):
        build = tmp_path / "build"
        sh(["cmake", "-S", d, "-B", build, "-DCMAKE_BUILD_TYPE=Release", f"-DMUJOCO_DIR={mujoco_dir}"])
        sh(["cmake", "--build", build])
        out = sh([build / "example_mujoco_many", xml, 4, 0.2])
        assert out.strip().endswith("ok") and "4 characters" in out and "faults" in out, out
        assert json.loads(sh([build / "example_mujoco", xml, 0.1]))["steps"] == 50
        assert (build / "libstanding.a").is_file()
        bare = tmp_path / "bare"  # without MuJoCo: the library alone
        out = sh(["cmake", "-S", d, "-B", bare, "-DMUJOCO_DIR=/nonexistent"], env=dict(os.environ, MUJOCO_DIR=""))
        assert "MuJoCo not found" in out, out
        sh(["cmake", "--build", bare])
        assert (bare / "libstanding.a").is_file()
    sh(["make", "-s", "-C", d, "examples", f"MUJOCO_DIR={mujoco_dir}", "CFLAGS=-O1 -Wall -Wextra -Werror",
        "CXXFLAGS=-O1 -Wall -Wextra -Werror"])
    out = sh([d / "example_mujoco_many", xml, 2, 0.1])
    assert out.strip().endswith("ok"), out
    sh(["make", "-s", "-C", d, "clean"])
    sh(["make", "-s", "-C", d])  # the library needs no MuJoCo
    assert (d / "libstanding.a").is_file()


# --- the command and its files ----------------------------------------------------------

def test_cli_writes_the_files_deterministically(tmp_path, sample_controller_path, capsys):
    out = tmp_path / "gen"
    assert cli.main(["codegen", str(sample_controller_path), "--out", str(out), "--prefix", "hero"]) == 0
    assert "wrote 8 files" in capsys.readouterr().out
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(["hero.h", "hero.c", "CMakeLists.txt", "Makefile", "hero_mujoco.h", "example_mujoco.c",
                            "example_mujoco_many.cpp", "humanoid27.xml"])
    first = {p.name: p.read_bytes() for p in out.iterdir()}
    (out / "notes.txt").write_text("mine")
    assert cli.main(["codegen", str(sample_controller_path), "--out", str(out), "--prefix", "hero"]) == 0
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.name != "notes.txt"} == first
    assert (out / "notes.txt").read_text() == "mine"  # other files in DIR are left alone
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no staging left behind
    c = controller.load(sample_controller_path)
    header = (out / "hero.h").read_text()
    source = (out / "hero.c").read_text()
    assert c.hash in header and f'hero_controller_hash[65] = "{c.hash}"' in source
    assert '"0.1.0"' in source and f'"{casadi.__version__}"' in source
    for o in c.outputs:
        assert f'"{o["name"]}"' in source and f"HERO_JOINT_{o['name'].upper()} =" in header
    for m in c.modules:
        assert f"#define HERO_MODULE_{m['name'].upper()} 0x{1 << m['index']:X}u" in header
    assert "#define HERO_PHYSICS_HZ 500.0" in header and "#define HERO_CONTROL_EVERY 5" in header


def test_float_build_is_float_throughout(tmp_path, controllers):
    d = generate(controllers["random3"], tmp_path, "ctl", "float")
    body = (d / "ctl.c").read_text().split("/* ---- CasADi")[1]
    literals = re.findall(r"(?<![\w.])\d+\.\d*(?:e[+-]?\d+)?f?(?![\w.])", body)
    assert literals and all(x.endswith("f") for x in literals)
    assert "expf(" in body and not re.search(r"\b(exp|fabs|fmin|fmax)\(", body)


def test_casadi_pitfalls_are_avoided(controllers):
    c = controllers["random3"]
    assert casadi.GlobalOptions.getSimplificationOnTheFly()
    graphs = casadi_graph.build(c)
    assert casadi.GlobalOptions.getSimplificationOnTheFly()  # restored after building
    bodies = casadi_graph.function_bodies(casadi_graph.casadi_source(graphs), "ctl")
    # one division per sigmoid of a node with links (one without is the constant 0.5):
    # CasADi did not fold v * (1/d) into a division per link
    first = c.net.first_link
    assert bodies["network"].count("/") == sum(1 for i in range(len(first) - 1) if first[i + 1] > first[i])
    assert not re.findall(r"\bcasadi_\w+", bodies["network"] + bodies["pd"])  # no CasADi names or macros left
    assert bodies["pd"].count("fmax(") == c.net.noutput  # PD clamp: fmin/fmax behind the finite test


def test_templates_escape_names():
    assert templates.c_string('a"b\\c?\u00e9') == '"a\\"b\\\\c\\077\\303\\251"'
    assert templates.c_comment("x */ y") == "x * / y"
    assert "??" not in templates.c_comment("1.0??/") and "??" not in templates.c_comment("???=")
    assert templates.c_comment("\u00e9\u00e9/") == "? ?/"  # two replaced characters make no trigraph
    assert codegen.identifier("hip-r flexion") == "HIP_R_FLEXION"
    assert codegen.unique_identifiers(["a b", "a-b", "9x"]) == ["A_B", "A_B_1", "N9X"]
    # made unique, then checked again: the suffixed name may be another name's identifier
    assert codegen.unique_identifiers(["q_2", "q", "q"]) == ["Q_2", "Q", "Q_2_2"]
    assert codegen.unique_identifiers(["x", "x", "x_1", "x"]) == ["X", "X_1_2", "X_1", "X_3"]


@pytest.mark.parametrize("value,real", [(float("nan"), "double"), (float("inf"), "double"), (-float("inf"), "float"),
                                        (1e39, "float"), (-3.5e38, "float")])
def test_c_real_never_writes_a_non_finite_constant(value, real):
    with pytest.raises(ValueError, match="not a finite"):
        templates.c_real(value, real)


def test_c_real_round_trips():
    assert templates.c_real(1e38, "float") == "1e+38f" and templates.c_real(5e-324, "double") == "5e-324"
    assert templates.c_real(2.0, "double") == "2.0" and templates.c_real(-0.0, "float") == "-0.0f"


# --- refusals ---------------------------------------------------------------------------

def _edit(path: Path, fn) -> Path:
    doc = json.loads(path.read_text())
    fn(doc)
    path.write_text(json.dumps(doc))
    return path


def _cycle(doc):
    net = doc["network"]
    i = next(i for i in range(len(net["first_link"]) - 1) if net["first_link"][i + 1] > net["first_link"][i])
    net["link_src"][net["first_link"][i]] = net["ninput"] + i  # a node feeding itself


@pytest.mark.parametrize("edit,fragment", [
    (lambda d: d.update(format="something-else"), "not an Ontogeny controller"),
    (lambda d: d.update(format_version=2), "format_version. should be 1, got 2: unsupported"),
    (lambda d: d["network"].pop("link_w"), "missing key 'network.link_w'"),
    (lambda d: d.pop("tau_max"), "missing key 'tau_max'"),
    (_cycle, "cycle"),
    (lambda d: d["network"]["link_w"].__setitem__(0, d["network"]["link_w"][0] * 0.5), "hash"),
    (lambda d: d["outputs"][0].update(kv=-1.0), "outputs\\[0\\]"),
])
def test_bad_controller_is_refused_and_nothing_is_written(tmp_path, sample_controller_path, capsys, edit, fragment):
    path = _edit(sample_controller_path, edit)
    out = tmp_path / "gen"
    before = sorted(p.name for p in tmp_path.iterdir())
    assert cli.main(["codegen", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert re.search(fragment, err) and str(path) in err, err
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == before
    out.mkdir()
    (out / "keep.txt").write_text("x")
    assert cli.main(["codegen", str(path), "--out", str(out)]) == 2
    assert [p.name for p in out.iterdir()] == ["keep.txt"]


@pytest.mark.parametrize("prefix", ["1abc", "my-ctl", "int", "stdio", "a__b", "x" * 41, "", "casadi_x", "CasADi2",
                                    "all", "help", "clean", "install", "test", "ALL_BUILD", "zero_check"])
def test_bad_prefix_is_refused(tmp_path, sample_controller_path, capsys, prefix):
    assert cli.main(["codegen", str(sample_controller_path), "--out", str(tmp_path / "g"), "--prefix", prefix]) == 2
    assert "--prefix" in capsys.readouterr().err and not (tmp_path / "g").exists()


def test_failure_while_generating_writes_nothing(tmp_path, sample_controller_path, monkeypatch):
    def broken(spec):
        raise RuntimeError("template failed")

    from ontogeny.generator import templates_mujoco_examples

    monkeypatch.setattr(templates_mujoco_examples, "example_many", broken)  # the last file made
    with pytest.raises(RuntimeError, match="template failed"):
        codegen.generate(sample_controller_path, tmp_path / "gen")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["controller.json"]


def test_out_that_is_a_file_is_refused(tmp_path, sample_controller_path, capsys):
    (tmp_path / "f").write_text("x")
    assert cli.main(["codegen", str(sample_controller_path), "--out", str(tmp_path / "f")]) == 2
    assert "not a folder" in capsys.readouterr().err and (tmp_path / "f").read_text() == "x"


# --- issue 11: hostile but valid controllers compile strictly; output folders all or nothing ---

def strict_build(d: Path, prefix: str):
    """The strict compiles of one generated folder: C99 -pedantic -Wtrigraphs and C++17 for
    the controller and the examples (which include the MuJoCo adapter)."""
    sh_all([[CC, *STRICT_C, "-Wtrigraphs", *FP, "-O1", "-c", d / f"{prefix}.c", "-o", d / "c.o"],
            [CXX, *CXX17, "-x", "c++", "-O1", "-c", d / f"{prefix}.c", "-o", d / "cxx.o"],
            [CXX, *CXX17, "-pedantic", *MUJOCO_CFLAGS, "-fsyntax-only", d / "example_mujoco_many.cpp"],
            [CC, *STRICT_C, "-Wtrigraphs", *MUJOCO_CFLAGS, "-fsyntax-only", d / "example_mujoco.c"]])


def _hostile(c):
    """Names that collide only after the C transformation, names full of comment and trigraph
    characters, a name of the full 255 bytes, versions ending in '??/'; the model forgotten so
    that joint names are free."""
    names = ["q_2", "q", "Q", "\u00e9" * 127 + "q", 'a??/ */ /* "\\\\ ?', "MASK_ALL", "9lives", "-"]
    for o, name in zip(c.outputs, names):
        o["name"] = name
    for m, name in zip(sorted(c.modules, key=lambda m: m["index"]), ["x_2", "x", "X"]):
        m["name"] = name
    for m in c.modules:
        m["depends_on"] = []
    c.versions = {"ontogeny": "0.1.0??/", "mujoco": "*/ ??= x", "neat_python": "??/"}
    c.model = {"file": "humanoid27.xml", "sha256": "0" * 64}  # a model file not there is refused (the next test)
    return c


def test_codegen_notes_a_model_changed_since_training(tmp_path, capsys):
    import json as _json

    from ontogeny.core.paths import TRAINED_DIR

    doc = _json.loads((TRAINED_DIR / "standing" / "controller.json").read_text())
    doc["model"]["sha256"] = "0" * 64
    doc["hash"] = controller.from_json(_json.loads(_json.dumps(doc)), tmp_path / "c.json", verify_hash=False).hash
    path = tmp_path / "controller.json"
    path.write_text(_json.dumps(doc))
    assert cli.main(["codegen", str(path), "--out", str(tmp_path / "g")]) == 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "ontogeny codegen: note:" in err and "model.sha256 is not humanoid27.xml's" in err


def test_a_model_file_that_is_not_there_is_refused_naming_the_key(tmp_path, sample_controller_path, capsys):
    c = controller.load(sample_controller_path)
    c.model = {"file": "elsewhere.xml", "sha256": "0" * 64}
    path = tmp_path / "elsewhere.json"
    controller.save(c, path)
    assert cli.main(["codegen", str(path), "--out", str(tmp_path / "g")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "key 'model.file' should name a model of" in err and "'elsewhere.xml'" in err, err
    assert not (tmp_path / "g").exists()


@pytest.mark.parametrize("real", ["double", "float"])
def test_hostile_names_compile_strictly_and_agree(tmp_path, sample_controller_path, real):
    path = tmp_path / "hostile.json"
    controller.save(_hostile(controller.load(sample_controller_path)), path)
    c = controller.load(path)
    assert cli.main(["codegen", str(path), "--out", str(tmp_path / "g"), "--prefix", "ctl", "--real", real]) == 0
    header = (tmp_path / "g" / "ctl.h").read_text()
    for macro in ("CTL_JOINT_Q_2 = 0", "CTL_JOINT_Q = 1", "CTL_JOINT_Q_2_2 = 2", "CTL_MODULE_X_2 0x1u",
                  "CTL_MODULE_X 0x2u", "CTL_MODULE_X_2_2 0x4u", "CTL_NAME_MAX = 256"):
        assert macro in header, macro
    strict_build(tmp_path / "g", "ctl")
    if real == "double":
        exe = build_equiv(tmp_path, {"hostile": c}, ["-O1", *STRICT_C, "-Wtrigraphs"])
        assert "failures 0" in sh([exe, 50, 50])


def test_a_network_without_links_compiles_strictly_and_agrees(tmp_path, sample_controller_path):
    c = controller.load(sample_controller_path)
    n = c.net
    c.net = network.FlatNet(ninput=n.ninput, noutput=n.noutput, first_link=np.zeros(n.noutput + 1, dtype=np.int32),
                            link_src=np.zeros(0, dtype=np.int32), link_w=np.zeros(0), link_module=np.zeros(0, dtype=np.int32),
                            output_node=np.arange(n.ninput, n.ninput + n.noutput, dtype=np.int32),
                            node_module=np.full(n.ninput + n.noutput, -1, dtype=np.int32),
                            node_key=list(range(n.ninput + n.noutput)))
    path = tmp_path / "nolinks.json"
    controller.save(c, path)
    c = controller.load(path)
    assert cli.main(["codegen", str(path), "--out", str(tmp_path / "g"), "--prefix", "ctl"]) == 0
    assert "(void)arg;" in (tmp_path / "g" / "ctl.c").read_text()
    strict_build(tmp_path / "g", "ctl")
    exe = build_equiv(tmp_path, {"nolinks": c}, ["-O1", *STRICT_C])
    assert "failures 0" in sh([exe, 20, 20])


def test_out_below_a_file_or_unwritable_is_refused_before_anything(tmp_path, sample_controller_path, capsys, monkeypatch):
    (tmp_path / "f").write_text("x")
    assert cli.main(["codegen", str(sample_controller_path), "--out", str(tmp_path / "f" / "a" / "b")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is a file, not a folder" in err and str(tmp_path / "f") in err, err
    locked = tmp_path / "locked"
    locked.mkdir()
    real_access = os.access
    monkeypatch.setattr(codegen.os, "access", lambda p, mode: False if Path(p) == locked else real_access(p, mode))
    assert cli.main(["codegen", str(sample_controller_path), "--out", str(locked / "new" / "gen")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot write in" in err and str(locked) in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["controller.json", "f", "locked"]
    assert not list(locked.iterdir())


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes anywhere")
def test_out_under_a_read_only_folder_is_refused(tmp_path, sample_controller_path, capsys):
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o555)
    try:
        assert cli.main(["codegen", str(sample_controller_path), "--out", str(locked / "gen")]) == 2
        assert "cannot write in" in capsys.readouterr().err
    finally:
        locked.chmod(0o755)


def test_a_folder_in_the_way_leaves_every_old_file(tmp_path, sample_controller_path, capsys):
    out = tmp_path / "gen"
    out.mkdir()
    old = {"ctl.h": "old h", "ctl.c": "old c", "CMakeLists.txt": "old cmake"}
    for name, text in old.items():
        (out / name).write_text(text)
    (out / "Makefile").mkdir()
    assert cli.main(["codegen", str(sample_controller_path), "--out", str(out), "--prefix", "ctl"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Makefile" in err and "folder" in err, err
    assert {p.name: p.read_text() for p in out.iterdir() if p.is_file()} == old
    assert sorted(p.name for p in out.iterdir()) == sorted([*old, "Makefile"])  # no staging left


def test_a_failed_move_puts_the_old_files_back(tmp_path, sample_controller_path, capsys, monkeypatch):
    out = tmp_path / "gen"
    out.mkdir()
    (out / "ctl.h").write_text("old h")
    (out / "Makefile").write_text("old make")
    real_replace, calls = os.replace, []

    def flaky(src, dst):
        calls.append(dst)
        if Path(dst) == out / "Makefile" and Path(src).parent.name != ".old" and Path(src).parent != out:
            raise OSError(28, "No space left on device")
        return real_replace(src, dst)

    monkeypatch.setattr(codegen.os, "replace", flaky)
    assert cli.main(["codegen", str(sample_controller_path), "--out", str(out), "--prefix", "ctl"]) == 2
    assert "nothing was changed" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["Makefile", "ctl.h"]
    assert (out / "ctl.h").read_text() == "old h" and (out / "Makefile").read_text() == "old make"


@pytest.mark.parametrize("umask", [0o022, 0o077, 0o002])
def test_new_folders_and_files_follow_the_umask(tmp_path, sample_controller_path, umask):
    old = os.umask(umask)
    try:
        out = tmp_path / "a" / "b" / "gen"
        assert cli.main(["codegen", str(sample_controller_path), "--out", str(out), "--prefix", "ctl"]) == 0
    finally:
        os.umask(old)
    for folder in (tmp_path / "a", tmp_path / "a" / "b", out):
        assert folder.stat().st_mode & 0o777 == 0o777 & ~umask, folder
    for f in out.iterdir():
        assert f.stat().st_mode & 0o777 == 0o666 & ~umask, f
