"""Hostile input (issue 15): infinite numbers, special and odd files, NUL names, malformed
models, long AL expressions, torn and non-UTF-8 journals, a bend in a failed statement.
Each test is a repro from the issue, kept so the class stays closed."""
from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import threading

import numpy as np
import pytest

from pointing.lang import fileio, model_io
from pointing.lang.al_reader import read_al
from pointing.lang.checker import check_text
from pointing.lang.errors import PtrError
from pointing.lang.numbers import fmt_number
from pointing.lang.values import Scalar, Trans, Vector
from pointing.runtime import journal as J

from conftest import Run


def state(r: Run):
    """Everything a statement may change, comparable."""
    s = r.s
    tree = [(n.pname, n.how, n.xf.R.tobytes(), n.xf.p.tobytes(), n.dad.id if n.dad else None)
            for n, _ in s.world.walk(s.world.root)]
    stacks = {k: [v.typeout() for v in vs] for k, vs in s.stacks.items()}
    cursors = {k: [n.id for n in vs] for k, vs in s.cursors.items()}
    return tree, stacks, cursors, s.units, s.defaults


# -- infinity and overflow -------------------------------------------------------
def test_fmt_number_never_raises():
    assert fmt_number(float("inf")) == "inf"
    assert fmt_number(float("-inf"), 3) == "-inf"
    assert fmt_number(float("nan")) == "nan"
    assert Vector(float("inf"), 0, 0).typeout() == "V inf 0 0"
    assert "inf" in Trans(None, (float("inf"), 0, 0)).typeout(digits=4)


def test_set_units_that_would_overflow_is_refused_and_changes_nothing():
    r = Run()
    r("a:←v 1e308 0 0")
    before = state(r)
    e = r.fails("set units mm")
    assert "overflow" in e.message and (e.pos.line, e.pos.col) == (1, 1)
    assert state(r) == before and r.s.units == "inches"
    r("print a:")
    assert r.output[-1] == "V 1e308 0 0"


def test_set_units_overflow_of_a_location_is_refused():
    r = Run()
    r("new far; |far←t 0 0 0 1e308 0 0")
    before = state(r)
    e = r.fails("set units mm")
    assert "FAR" in e.message and "overflow" in e.message
    assert state(r) == before


@pytest.mark.parametrize("text", [
    "a:←v 1e308 0 0; a:←10; *",
    "a:←1e308; a:←1e308; +",
    "a:←v 1e308 1e308 0; a:←v -1e308 0 0; a:←v 1e308 0 1; construct",
    "a:←t 0 0 0 1e308 0 0; a:←t 0 0 0 1e308 0 0; *",
])
def test_arithmetic_overflow_is_an_error_with_nothing_changed(text):
    r = Run()
    *setup, last = text.split("; ")
    r("; ".join(setup))
    before = state(r)
    e = r.fails(last)
    assert "overflow" in e.message
    assert state(r) == before


def test_magn_of_a_large_vector_does_not_overflow():
    r = Run()
    r("a:←v 3e200 4e200 0; magn")
    assert r.top().value == pytest.approx(5e200, rel=1e-15)


def test_rigid_affixment_of_huge_locations_is_refused():
    r = Run()
    r("new a; |a←t 0 0 0 1e308 0 0; new b; |b←t 0 0 0 -1e308 0 0; d:←a; n:←b")
    before = state(r)
    for how in ("rigid", "nonrigid"):
        e = r.fails(how)
        assert "overflow" in e.message and "B" in e.message
        assert state(r) == before


def test_absolute_location_that_overflows_is_an_error_not_inf():
    r = Run()
    r("new a; |a←t 0 0 0 1e308 0 0; d:←a; new b; rigid; @b←t 0 0 0 1e308 0 0")
    e = r.fails("print |b")
    assert "overflow" in e.message


def test_storing_a_relative_location_that_overflows_its_absolute_is_caught_on_use():
    r = Run()
    r("new a; |a←t 0 0 0 1e308 0 0; d:←a; new b; rigid")
    e = r.fails("|b←t 0 0 0 -1e308 0 0; |b←t 0 0 0 1e308 0 0; print |a")
    assert isinstance(e, PtrError)


def test_load_unit_conversion_overflow(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    doc = {"format": "pointing-model", "version": 1, "units": "m",
           "nodes": [{"name": "FAR", "dad": None, "how": "independent",
                      "R": [1, 0, 0, 0, 1, 0, 0, 0, 1], "p": [1e307, 0, 0]}]}
    (tmp_path / "far.json").write_text(json.dumps(doc))
    r = Run()
    r("set units mm")
    before = state(r)
    e = r.fails("load far.json")
    assert "overflow" in e.message and "far.json" in e.message
    assert state(r) == before
    from pointing.runtime.cli import main
    assert main(["al", "far.json", "--units", "mm"]) == 1


def test_al_unit_factor_overflow_is_an_error_with_position():
    for text in ["FRAME a; a ← FRAME(NILROT, VECTOR(1e308*M, 0, 0));",
                 "FRAME a; a ← FRAME(ROT(X, 1e308*RAD), NILVEC);",
                 "FRAME a; a ← FRAME(NILROT, VECTOR(1e308, 0, 0));"]:
        with pytest.raises(PtrError) as ei:
            read_al(text, "x.al", units="mm")
        assert "overflow" in ei.value.message and ei.value.pos.line == 1


def test_model_file_numbers_are_finite():
    base = {"format": "pointing-model", "version": 1, "units": "inches"}
    for p in (["1e400", 0, 0], [10 ** 400, 0, 0], ["1", 0, 0], [True, 0, 0]):
        text = json.dumps({**base, "nodes": [{"name": "A", "dad": None, "how": "independent",
                                              "R": [1, 0, 0, 0, 1, 0, 0, 0, 1], "p": p}]})
        text = text.replace('"1e400"', "1e400")  # a number JSON reads as inf
        with pytest.raises(model_io.ModelFileError, match=r"nodes\[0\]\.p"):
            model_io.loads(text)


# -- model file types, with the JSON path ------------------------------------------
NODE = {"name": "A", "dad": None, "how": "independent", "R": [1, 0, 0, 0, 1, 0, 0, 0, 1],
        "p": [0, 0, 0]}


@pytest.mark.parametrize("field,value,where", [
    ("units", ["inches"], "units"), ("units", {"a": 1}, "units"), ("version", [1], "version"),
    ("version", True, "version"), ("nodes", {"0": NODE}, "nodes"),
])
def test_model_top_level_types(field, value, where):
    doc = {"format": "pointing-model", "version": 1, "units": "inches", "nodes": [NODE]}
    doc[field] = value
    with pytest.raises(model_io.ModelFileError) as ei:
        model_io.loads(json.dumps(doc))
    assert where in str(ei.value)


@pytest.mark.parametrize("field,value", [
    ("how", ["rigid"]), ("how", {"x": 1}), ("how", 1), ("name", ["A"]), ("name", {"A": 1}),
    ("dad", [0]), ("dad", "0"), ("dad", 0.0), ("R", {"a": 1}), ("p", "0 0 0"), ("R", [[1, 0, 0]] * 3),
])
def test_model_node_types_name_the_json_path(field, value):
    n2 = dict(NODE, name="B", dad=0, how="rigid")
    n2[field] = value
    doc = {"format": "pointing-model", "version": 1, "units": "inches",
           "nodes": [dict(NODE), dict(NODE, name="C", dad=0, how="rigid"), n2]}
    with pytest.raises(model_io.ModelFileError) as ei:
        model_io.loads(json.dumps(doc))
    assert f"nodes[2].{field}" in str(ei.value)


def test_model_node_that_is_not_an_object():
    doc = {"format": "pointing-model", "version": 1, "units": "inches", "nodes": [NODE, [1, 2]]}
    with pytest.raises(model_io.ModelFileError, match=r"nodes\[1\] is not an object"):
        model_io.loads(json.dumps(doc))


# -- reads: special files and sizes ------------------------------------------------
@pytest.fixture
def odd_files(tmp_path):
    fifo = tmp_path / "fifo.json"
    os.mkfifo(fifo)
    for name in ("zero.json", "zero.al", "zero.ptr", "zero.jrnl"):
        os.symlink("/dev/zero", tmp_path / name)
    (tmp_path / "dir.json").mkdir()
    return tmp_path


def _no_block(fn, *args):
    """Run ``fn`` in a thread; it must finish within 10 s (a FIFO read would block)."""
    out = {}

    def go():
        try:
            out["value"] = fn(*args)
        except BaseException as e:  # noqa: BLE001 - reported below
            out["error"] = e
    t = threading.Thread(target=go, daemon=True)
    t.start()
    t.join(10)
    assert not t.is_alive(), f"{fn.__name__}{args} blocked"
    return out


@pytest.mark.parametrize("name,kind", [("fifo.json", "FIFO"), ("zero.json", "device"),
                                       ("dir.json", "folder"), ("nope.json", "no such file")])
def test_reads_refuse_special_files_before_reading(odd_files, name, kind):
    out = _no_block(fileio.read_bytes, odd_files / name, "model")
    assert isinstance(out.get("error"), fileio.FileProblem) and kind in out["error"].reason


def test_load_al_use_check_run_refuse_special_files(odd_files, monkeypatch, capsys):
    monkeypatch.chdir(odd_files)
    r = Run()
    before = state(r)
    for text, kind in [("load fifo.json", "FIFO"), ("load zero.json", "device"),
                       ("load zero.al", "device"), ("use zero.ptr", "device"),
                       ("load dir.json", "folder"), ("load nope.json", "no such file")]:
        out = _no_block(r.fails, text)
        e = out["value"]
        assert kind in e.message and "cannot read" in e.message, e.message
        assert state(r) == before
    from pointing.runtime.cli import main
    for argv in (["al", "zero.json"], ["al", "zero.al"], ["al", "fifo.json"], ["check", "zero.ptr"],
                 ["check", "fifo.json"], ["run", "--no-arm", "zero.ptr"]):
        out = _no_block(main, argv)
        assert out.get("value") == 2, (argv, out)
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("not a regular file") >= 6


def test_missing_files_are_worded_one_way(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    from pointing.runtime.cli import main
    r = Run()
    msgs = [r.fails("load nope.json").message, r.fails("load nope.al").message]
    for argv in (["al", "nope.json"], ["al", "nope.al"], ["check", "nope.ptr"],
                 ["run", "--no-arm", "nope.ptr"]):
        assert main(argv) == 2
    msgs += capsys.readouterr().err.splitlines()
    for m in msgs:
        if "nope" in m:
            assert "cannot read nope." in m and m.endswith("no such file"), m


def test_read_size_limit(tmp_path, monkeypatch):
    monkeypatch.setitem(fileio.LIMITS, "model", 100)
    big = tmp_path / "big.json"
    big.write_bytes(b" " * 101)
    with pytest.raises(model_io.ModelFileError, match="more than the 100 bytes"):
        model_io.load(big)
    (tmp_path / "ok.json").write_bytes(b" " * 100)
    with pytest.raises(model_io.ModelFileError, match="not valid JSON"):
        model_io.load(tmp_path / "ok.json")


def test_resume_of_a_special_file_is_refused(odd_files):
    for name in ("zero.jrnl", "fifo.json"):
        p = subprocess.run([sys.executable, "-m", "pointing.runtime.cli", "repl", "--no-arm",
                            "--resume", str(odd_files / name)], input="", capture_output=True,
                           text=True, timeout=60)
        assert p.returncode == 2 and "not a regular file" in p.stderr, p.stderr


# -- writes -------------------------------------------------------------------------
def _umask(m):
    old = os.umask(m)
    return old


def test_new_files_get_the_umask_not_0600(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    old = os.umask(0o022)
    try:
        Run()("new a; save a.json; al a.al")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "a.json").st_mode) == 0o644
    assert stat.S_IMODE(os.stat(tmp_path / "a.al").st_mode) == 0o644
    old = os.umask(0o077)
    try:
        Run()("new a; save b.json")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "b.json").st_mode) == 0o600


def test_existing_file_keeps_its_mode(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.json").write_text("old")
    os.chmod(tmp_path / "a.json", 0o640)
    Run()("new a; save a.json")
    assert stat.S_IMODE(os.stat(tmp_path / "a.json").st_mode) == 0o640
    assert "pointing-model" in (tmp_path / "a.json").read_text()


def test_a_symlink_is_followed_and_its_target_written(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "real").mkdir()
    target = tmp_path / "real" / "model.json"
    target.write_text("old")
    os.symlink("real/model.json", tmp_path / "link.json")
    Run()("new a; save link.json")
    assert os.path.islink(tmp_path / "link.json")
    assert "pointing-model" in target.read_text()
    os.symlink("real/new.al", tmp_path / "dangling.al")  # a dangling link: the target is made
    Run()("new a; al dangling.al")
    assert os.path.islink(tmp_path / "dangling.al") and (tmp_path / "real" / "new.al").is_file()


def test_special_files_are_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    os.mkfifo(tmp_path / "fifo.al")
    (tmp_path / "dir.json").mkdir()
    os.symlink("/dev/null", tmp_path / "null.al")
    r = Run()
    r("new a")
    for text, kind in [("al fifo.al", "FIFO"), ("save dir.json", "folder"), ("al null.al", "device"),
                       ("save fifo.al", "FIFO")]:
        e = _no_block(r.fails, text)["value"]
        assert kind in e.message and "cannot write" in e.message
    assert stat.S_ISFIFO(os.stat(tmp_path / "fifo.al").st_mode)
    assert os.path.islink(tmp_path / "null.al")
    assert not [p for p in os.listdir(tmp_path) if fileio.TMP_MARK in p]


def test_a_hard_link_is_replaced_atomically_with_a_warning(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.json").write_text("old")
    os.link(tmp_path / "a.json", tmp_path / "b.json")
    r = Run()
    r("new a; save a.json")
    assert "hard link" in r.warnings[-1].message
    assert (tmp_path / "b.json").read_text() == "old"
    assert "pointing-model" in (tmp_path / "a.json").read_text()


def test_stale_temp_files_of_a_killed_writer_are_removed(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    stale = tmp_path / f".a.json{fileio.TMP_MARK}{dead}-0badf00d"
    stale.write_text("half a model")
    alive = tmp_path / f".a.json{fileio.TMP_MARK}{os.getpid()}-00000000"
    alive.write_text("being written")
    other = tmp_path / f".b.json{fileio.TMP_MARK}{dead}-0badf00d"
    other.write_text("another target's")
    Run()("new a; save a.json")
    assert not stale.exists()
    assert alive.exists() and other.exists()  # a live writer's, and another target's, stay


def test_a_killed_save_leaves_a_recognisable_temp_file_that_the_next_save_removes(tmp_path):
    script = (
        "import os, pointing.lang.fileio as f\n"
        "real = os.replace\n"
        "def die(*a): os._exit(9)\n"
        "os.replace = die\n"
        "f.write_atomic('m.json', 'x' * 100000)\n")
    p = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, timeout=60)
    assert p.returncode == 9
    left = [n for n in os.listdir(tmp_path) if fileio.TMP_MARK in n]
    assert len(left) == 1 and left[0].startswith(".m.json")
    fileio.write_atomic(tmp_path / "m.json", "new")
    assert os.listdir(tmp_path) == ["m.json"]


# -- NUL in a file name ---------------------------------------------------------------
@pytest.mark.parametrize("text,col", [("save a\0b.json", 7), ("load a\0b.json", 7),
                                      ("al a\0b.al", 5), ('save "c\0d"', 8), ("use x\0.ptr", 6)])
def test_nul_in_a_file_name_is_rejected_by_check_and_run_alike(text, col):
    problems = check_text(text + "\n", "t.ptr")
    assert problems and "NUL" in problems[0].message and problems[0].pos.col == col
    e = Run().fails(text)
    assert "NUL" in e.message and e.pos.col == col
    assert "\0" not in e.render() and "␀" in e.render()


def test_nul_in_a_file_name_through_a_macro_parameter():
    text = 'macro s $f = save $f\ns "e\0f"\n'
    problems = check_text(text, "t.ptr")
    e = Run().fails(text)
    assert problems[0].message == e.message and "NUL" in e.message
    assert (problems[0].pos.line, problems[0].pos.col) == (e.pos.line, e.pos.col) == (2, 5)


# -- long input in errors ---------------------------------------------------------------
def test_a_million_digit_number_is_not_echoed_whole():
    text = "a:←" + "1" * 1_000_000 + "\n"
    for e in (Run().fails(text), check_text(text, "t.ptr")[0]):
        out = e.render()
        assert len(out) < 1000 and "1000000 characters" in out and "too large" in out


# -- long AL expressions --------------------------------------------------------------------
@pytest.mark.parametrize("expr,x", [
    ("+".join(["1"] * 500), 500.0), ("-" * 500 + "1", 1.0), ("-" * 501 + "1", -1.0),
    ("(" * 5000 + "2" + ")" * 5000, 2.0), ("+".join(["1"] * 20000), 20000.0),
])
def test_long_al_expressions_do_not_recurse(expr, x):
    w = read_al(f"FRAME a; a ← FRAME(NILROT, VECTOR({expr}, 0, 0));", units="inches")
    assert w.find(["A"], w.root).xf.p[0] == x


def test_20000_rotations():
    rot = "*".join(["ROT(Z, 1*DEG)"] * 20000)
    w = read_al(f"FRAME a; a ← FRAME({rot}, NILVEC);")
    t = w.find(["A"], w.root).xf
    from pointing.lang.values import rot_z
    assert np.allclose(t.R, rot_z(20000 % 360), atol=1e-9)


def test_long_al_file_through_ptr_al_and_load(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "long.al").write_text(
        "FRAME a; a ← FRAME(" + "*".join(["ROT(X, 1*DEG)"] * 20000) + ", VECTOR("
        + "+".join(["1"] * 500) + ", " + "-" * 500 + "1, 0));\n")
    from pointing.runtime.cli import main
    assert main(["al", "long.al"]) == 0
    assert "VECTOR(500,1,0)" in capsys.readouterr().out
    r = Run()
    r("load long.al; print |a")
    assert r.output[-1].endswith("500 1 0")


# -- the pointer bend in a failed statement (needs the arm) -----------------------------------
@pytest.fixture(scope="module")
def arm_session():
    from pointing.runtime.session import Session
    return Session(out=lambda t: None, warn=lambda e: None)


def test_a_bend_in_a_failed_statement_is_undone(arm_session):
    s = arm_session
    tip = s.arm.tip_offset.copy()
    with pytest.raises(PtrError):
        s.run_text("macro bb = hand bend v 0.5 0 6; kill world\nbb\n",
                   on_error=lambda e: (_ for _ in ()).throw(e))
    assert np.array_equal(s.arm.tip_offset, tip)
    s.run_text("hand bend v 0.5 0 6")  # a bend that ran stays
    assert np.allclose(s.arm.tip_offset, [0.5 * 0.0254, 0, 6 * 0.0254])
    s.run_text("hand bend v 0 0 6")


def test_a_failed_bend_is_not_journalled_and_resume_agrees(tmp_path):
    j = tmp_path / "j.ptr"
    p = subprocess.run([sys.executable, "-m", "pointing.runtime.cli", "repl", "--journal", str(j)],
                       input="macro bb = hand bend v 0.5 0 6; kill world\nbb\nhand touch bracket\n"
                             "free\nprint |pointer\nprint |arm\n",
                       capture_output=True, text=True, timeout=120,
                       env=dict(os.environ, XDG_STATE_HOME=str(tmp_path)))
    first = p.stdout.splitlines()[-2:]
    p2 = subprocess.run([sys.executable, "-m", "pointing.runtime.cli", "repl", "--resume", str(j)],
                        input="print |arm\n", capture_output=True, text=True, timeout=120,
                        env=dict(os.environ, XDG_STATE_HOME=str(tmp_path)))
    assert p2.stdout.splitlines()[-1] == first[-1]  # the arm touched with the unbent pointer
    assert "bend" not in j.read_text().split("# options")[1].split("\n", 1)[1].replace(
        "macro bb = hand bend v 0.5 0 6; kill world", "")


# -- journals: torn tails and bytes that are not UTF-8 ------------------------------------------
def _repl(args, text: bytes, tmp_path):
    return subprocess.run([sys.executable, "-m", "pointing.runtime.cli", "repl", "--no-arm", *args],
                          input=text, capture_output=True, timeout=60,
                          env=dict(os.environ, XDG_STATE_HOME=str(tmp_path)))


def test_a_journal_cut_inside_a_macro_block_absorbs_nothing_later(tmp_path):
    j = tmp_path / "j.ptr"
    _repl(["--journal", str(j)], b"new a\nmacro m\n  new x\nend\nnew b\n", tmp_path)
    text = j.read_bytes()
    j.write_bytes(text[:text.index(b"end\n")])
    p = _repl(["--resume", str(j)], b"new c\n", tmp_path)
    assert b"cut off (torn)" in p.stderr
    p = _repl(["--resume", str(j)], b"new d\nshow\n", tmp_path)
    out = p.stdout.decode()
    assert "-A at" in out and "-C at" in out and "-D at" in out and "-X" not in out
    assert "# | macro m" in j.read_text()


def test_split_torn():
    head = f"# {J.FORMAT}\nnew a\n"
    assert J.split_torn(head) == (head, "")
    assert J.split_torn(head + "new b") == (head, "new b")
    assert J.split_torn(head + "macro m\n new x\n") == (head, "macro m\n new x\n")
    assert J.split_torn(head + "{ open\nnew x\n") == (head, "{ open\nnew x\n")
    assert J.split_torn(head + "macro m\n new x\nend\nnew c\n") == (head + "macro m\n new x\nend\nnew c\n", "")


def test_invalid_utf8_is_journalled_byte_for_byte(tmp_path):
    j = tmp_path / "j.ptr"
    p = _repl(["--journal", str(j)], b"new a\nnew b {caf\xe9}\nnew c\n", tmp_path)
    assert b"cannot write the journal" not in p.stderr
    assert b"new b {caf\xe9}\n" in j.read_bytes()
    p = _repl(["--resume", str(j)], b"show\n", tmp_path)
    assert b"3 statements replayed" in p.stderr
    assert b"-B at" in p.stdout and b"-C at" in p.stdout


# -- the pointer's collision shape ------------------------------------------------------------
def _sim_run():
    arm = _SIM[0] if _SIM else None
    if arm is None:
        from pointing.runtime.arms.sim import SimulatedArm
        arm = SimulatedArm()
        _SIM.append(arm)
    arm.person_moves_to(arm.home_q)
    arm.bend(np.array([0.0, 0.0, 6 * 0.0254]))
    return Run(arm=arm)


_SIM: list = []


def test_the_shaft_cannot_be_driven_into_the_table():
    r = _sim_run()
    r("hand touch bracket; free")   # the tip itself touches
    before = state(r)
    q = r.s.arm.q
    e = r.fails("dz -3")
    assert "the pointer's shaft" in e.message and "table" in e.message
    assert np.array_equal(r.s.arm.q, q) and state(r) == before
    r("dz -0.2")  # the last centimetre of the wire is the tip: it may press on the part


def test_a_dmove_cannot_drive_the_shaft_through_the_beam():
    r = _sim_run()
    r("hand touch beam v 12 -1 4; free")
    e = r.fails("dy 5")
    assert "the pointer's shaft" in e.message and "beam" in e.message


def test_a_touch_whose_shaft_would_enter_a_part_is_refused():
    r = _sim_run()
    e = r.fails("hand touch bracket::bore v 0 0 2; free")  # 2 in down into the table
    assert "the pointer's shaft" in e.message and "table" in e.message


def test_a_bend_that_would_put_the_shaft_through_a_part_is_refused_and_the_shaft_follows_a_bend():
    r = _sim_run()
    r("hand touch bracket; free")
    tip = r.s.arm.tip_offset.copy()
    e = r.fails("hand bend v 0 0 7")
    assert "shaft would pass through" in e.message and "bracket" in e.message
    assert np.array_equal(r.s.arm.tip_offset, tip)
    r.s.arm.person_moves_to(r.s.arm.home_q)
    r("hand bend v 3 0 4")                      # bent sideways, it is still clear up here
    assert not r.s.arm.collision_pairs()
    r("hand bend v 0 0 6")
