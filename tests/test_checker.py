"""The static checker: types on the stacks, defaults, cursors, the operator's queue."""
from __future__ import annotations

import pytest

from pointing.lang.checker import check_program, check_text
from pointing.lang.errors import PtrSyntaxError
from pointing.lang.macros import builtin_table
from pointing.lang.parser import parse


def problems(text, **kw):
    return check_text(text, "s.ptr", **kw)


def errors(text, **kw):
    return [p for p in problems(text, **kw) if p.severity == "error"]


def where(ps):
    return [(p.pos.line, p.pos.col) for p in ps]


def messages(ps):
    return [p.message for p in ps]


def assert_clean(text, **kw):
    ps = problems(text, **kw)
    assert ps == [], "\n".join(p.render() for p in ps)


def assert_one(text, words, line=None, col=None, **kw):
    es = errors(text, **kw)
    assert len(es) == 1, "\n".join(p.render() for p in es) or "no error"
    for w in words if isinstance(words, list) else [words]:
        assert w in es[0].message, es[0].message
    if line is not None:
        assert (es[0].pos.line, es[0].pos.col) == (line, col), es[0].render()
    return es[0]


# -- clean scripts ------------------------------------------------------------------
PROTOCOL = """\
{ build the hierarchy, teaching each frame by pointing: store while independent, then affix }
set units inches
set noise 0.01
hand touch fiducial
setfid
new bracket
hand touch bracket::origin
record
hand touch bracket::origin v 1 0 0
record
hand touch bracket::origin v 0 0 1
record
b:←a:↑; a:↔; a:←b:↑; ↔    # reorder: origin, z point, xz point
construct
|bracket←a:↑
nonrigid
d:←bracket
new bore
@bore←t 0 180 0 5.1 2 0
rigid
r:←bracket; m:←pointer
hand joints 10 20 30 40 50 60
free
dz -.01
x 0
y 1
z 2.5
dx 1; dy 2
n:←world; al decls.al; save model.json
n:←bracket.bore; <; n:∧∧>; n:↑
a:←bracket; print a:; print a:↑; show; show n:; scene
"""


def test_a_whole_protocol_is_clean():
    assert_clean(PROTOCOL)


def test_the_memos_arithmetic_examples_are_clean():
    assert_clean("a:←2.54; ←10.0; *\na:←3.14159\na:←v 1 2 3\na:←t 0 180 30 1 3 5\n"
                 "a:←@bracket; a:←|bracket; a:←bracket; a:←o:↑")


# -- stacks and types ------------------------------------------------------------------
def test_underflow_messages():
    assert_one("a:←1\n+", "+ needs two values, A: has 1", 2, 1)
    assert_one("b:←1; cross", "cross needs two values, B: has 1", 1, 7)
    assert_one("inverse", "inverse needs a value, A: is empty", 1, 1)
    assert_one("--", "-- needs a value, A: is empty")
    assert_one("a:←v 1 2 3; a:←v 4 5 6; construct", "construct needs three values, A: has 2")
    assert_one("a:↔", "↔ needs two values, A: is empty")
    assert_one("a:↑", "A: is empty")
    assert_one("dmove", "dmove needs a value, A: is empty")


@pytest.mark.parametrize("setup, op, message", [
    ("a:←v 1 2 3; a:←t 0 0 0 1 2 3", "*", "* is undefined for vector and trans"),
    ("a:←v 1 2 3; a:←v 1 2 3", "/", "/ is undefined for vector and vector"),
    ("a:←t 0 0 0 1 2 3; a:←t 0 0 0 1 2 3", "+", "+ is undefined for trans and trans"),
    ("a:←v 1 2 3; a:←t 0 0 0 1 2 3", "/", "/ is undefined for vector and trans"),
    ("a:←1; a:←t 0 0 0 0 0 0", "*", "* is undefined for scalar and trans"),
    ("a:←1; a:←2", "cross", "cross is undefined for scalar and scalar"),
    ("a:←v 1 2 3", "inverse", "inverse is undefined for vector"),
    ("a:←t 0 0 0 0 0 0", "magn", "magn is undefined for trans"),
    ("a:←v 1 2 3", "dpart", "dpart is undefined for vector"),
    ("a:←1", "rpart", "rpart is undefined for scalar"),
    ("a:←t 0 0 0 0 0 0", "vtrans", "vtrans is undefined for trans"),
    ("a:←t 0 0 0 0 0 0", "xpart", "xpart is undefined for trans"),
    ("a:←t 0 0 0 0 0 0", "--", "-- (unary minus) is undefined for trans"),
    ("a:←1; a:←v 1 2 3; a:←v 1 2 3", "construct", "construct needs three vectors, got scalar, vector, vector"),
    ("a:←1", "amove", "amove needs a trans on top of A:, not a scalar"),
    ("a:←v 1 0 0", "amove", "amove needs a trans on top of A:, not a vector"),
    ("a:←1", "dmove", "dmove needs a vector or a trans on top of A:, not a scalar"),
])
def test_operand_types(setup, op, message):
    assert_one(f"{setup}\n{op}", message, 2, 1)


@pytest.mark.parametrize("setup, result", [
    ("a:←2; a:←3; +", "scalar"), ("a:←v 1 2 3; a:←2; *", "vector"),
    ("a:←2; a:←v 1 2 3; *", "vector"), ("a:←v 1 2 3; a:←2; /", "vector"),
    ("a:←v 1 2 3; a:←v 1 2 3; -", "vector"), ("a:←v 1 2 3; a:←v 1 2 3; *", "scalar"),
    ("a:←v 1 2 3; a:←v 3 2 1; cross", "vector"),
    ("a:←t 0 0 0 1 2 3; a:←t 0 0 0 1 2 3; *", "trans"),
    ("a:←t 0 0 0 1 2 3; a:←v 1 2 3; *", "vector"),
    ("a:←3; magn", "scalar"), ("a:←v 1 2 3; magn", "scalar"), ("a:←v 1 2 3; xpart", "scalar"),
    ("a:←v 1 2 3; zpart", "scalar"), ("a:←t 0 0 0 1 2 3; dpart", "vector"),
    ("a:←t 0 0 0 1 2 3; rpart", "trans"), ("a:←v 1 2 3; vtrans", "trans"),
    ("a:←t 0 0 0 1 2 3; inverse", "trans"), ("a:←-2; --", "scalar"),
    ("a:←v 0 0 0; a:←v 0 0 1; a:←v 1 0 0; construct", "trans"),
    ("a:←bracket", "trans"), ("a:←@bracket", "trans"), ("a:←|bracket", "trans"),
    ("a:←n:", "trans"), ("record", "vector"),
])
def test_result_types_follow_the_memos_table(setup, result):
    # probe the top of A: with operators that accept exactly one kind
    probes = {"scalar": "a:←v 1 2 3; ↔; /",   # vector / S:[0]: defined only for a scalar
              "vector": "xpart", "trans": "dpart"}
    first = "hand touch fiducial\n" if setup == "record" else ""
    for kind, probe in probes.items():
        es = errors(f"{first}{setup}\n{probe}")
        if kind == result:
            assert es == [], es[0].render()
        else:
            assert len(es) == 1 and es[0].pos.line == setup.count("\n") + 2 + bool(first)


def test_every_popped_value_goes_to_oops_top_operand_first():
    # + pops S:[0] (the vector) then S:[1] (the scalar): O: = [vector, scalar]
    text = "a:←1; a:←v 1 2 3; +\nb:←o:↑\nb:dpart\n"
    assert_one(text, "dpart is undefined for scalar", 3, 1)
    assert_clean("a:←1; a:←v 1 2 3; +\nb:←o:↑; b:←o:↑; b:xpart")
    assert_clean("a:←t 0 0 0 1 2 3; a:↑; a:←o:↑; dpart")
    # o:↑ alone drops the value; the next o:↑ finds nothing
    assert_one("a:←1; a:↑; o:↑; a:←o:↑", "O: is empty", 1, 20)


def test_oops_is_ten_deep_and_stacks_a_hundred():
    push = "; ".join(["a:←1"] * 11) + "; " + "; ".join(["a:↑"] * 11)
    assert_clean(push + "\n" + "; ".join(["a:←o:↑"] * 10))
    assert_one(push + "\n" + "; ".join(["a:←o:↑"] * 11), "O: is empty")
    assert_clean("\n".join(["a:←1"] * 101) + "\n" + "\n".join(["a:↑"] * 100))
    e = assert_one("\n".join(["a:←1"] * 101) + "\n" + "\n".join(["a:↑"] * 101), "A: is empty")
    assert e.pos.line == 202
    # the oldest falls out: push a vector, then 100 scalars: the vector is gone
    assert_one("a:←v 1 2 3\n" + "\n".join(["a:←1"] * 100) + "\n" + "\n".join(["a:↑"] * 100) +
               "\nxpart", "xpart needs a value, A: is empty")


def test_exchange_does_not_touch_oops():
    assert_clean("a:←1; a:←v 1 2 3; ↔; ↔; xpart")
    assert_one("a:←1; a:←v 1 2 3; ↔; xpart", "xpart is undefined for scalar")
    assert_one("a:←1; a:←2; ↔; a:←o:↑", "O: is empty")


def test_register_defaults():
    assert_clean("a:←2.54; ←10.0; *")
    assert_one("a:←1; b:←1; +", "+ needs two values, B: has 1")
    assert_clean("b:←1; b:←2; a:←3; b:+; ↑; a:↑")  # b: named last → ↑ pops B
    assert_one("b:←1; b:←2; a:←3; b:+; ↑; ↑", "B: is empty", 1, 27)
    # ←name goes to the last register named: a cursor here
    assert_clean("n:←bracket; ←beam; n:↑; n:↑")
    assert_one("n:←bracket; ←beam; n:↑; n:↑; n:↑", "N: has no earlier value")


def test_print_and_store_of_an_empty_stack():
    assert_one("print b:", "B: is empty", 1, 7)
    assert_one("print a:↑", "A: is empty")
    assert_one("@handle←a:↑", "A: is empty", 1, 9)
    assert_one("|handle←b:", "B: is empty")
    assert_clean("a:←t 0 0 0 0 0 0; print a:↑; a:←o:↑; @handle←a:↑")


def test_stores_need_a_trans():
    assert_one("a:←v 1 2 3\n@handle←a:↑", "a location is a trans; this value is a vector", 2, 9)
    assert_one("bracket←3", "this value is a scalar", 1, 9)
    assert_clean("bracket←t 0 0 0 1 2 3; |bracket←beam; @bracket←@beam; bracket←n:")
    # a failing store pops nothing
    assert_one("a:←v 1 2 3; @handle←a:↑; xpart", "this value is a vector")


def test_stores_into_the_system_nodes():
    assert_one("|world←t 0 0 0 0 0 0", "WORLD's location cannot be stored into", 1, 2)
    assert_one("@arm←t 0 0 0 0 0 0", "ARM's location cannot be stored into")
    assert_clean("@pointer←t 0 0 0 0 0 6; @fiducial←t 0 0 0 1 2 3; |pointer←t 0 0 0 0 0 0")


# -- cursors --------------------------------------------------------------------------
def test_cursor_targets_need_nodes():
    e = assert_one("n:←3", "N: is a cursor: it needs a node, not a number", 1, 4)
    assert "n:←bracket" in e.hint
    assert_one("d:←a:", "not the stack A:")
    assert_one("r:←v 1 2 3", "not a vector")
    assert_one("m:←@bore", "not a location")
    assert_one("n:←k:", "K: holds killed structures")
    assert_one("o:←1", "O: only receives")
    assert_one("k:←bracket", "K: is set by kill")
    assert_one("kill a:", "A: is a stack")
    assert_one("show b:", "B: is a stack")
    assert_one("a:←@a:", "A: is a stack")
    assert_clean("n:←beam; d:←n:; t:←d:; show d:; show; show beam")


def test_cursor_depths():
    assert_one("n:↑", "N: has no earlier value to go back to", 1, 1)
    assert_one("d:←n:↑", "N: has no earlier value", 1, 4)
    assert_clean("new x; n:↑")
    assert_clean("n:←bracket\nn:←beam\nd:←n:↑\n∧")  # the memo's example
    # four values kept: after five pushes, three pops are fine, a fourth is not
    five = "new a; new b; new c; new d; new e\n"
    assert_clean(five + "n:↑; n:↑; n:↑")
    assert_one(five + "n:↑; n:↑; n:↑; n:↑", "N: has no earlier value", 2, 16)
    assert_clean("copy bore; n:↑; load model.json; n:↑")
    assert_one("p:←box; p:↑; p:↑", "P: has no earlier value")


def test_kill_stack():
    assert_one("k:↑", "K: is empty: nothing has been killed", 1, 1)
    assert_clean("kill bore; k:↑")
    assert_one("kill bore; k:↑; k:↑", "K: is empty")
    assert_clean("kill a1; kill a2; kill a3; kill a4; kill a5; k:↑; k:↑; k:↑; k:↑")
    assert_one("kill a1; kill a2; kill a3; kill a4; kill a5; k:↑; k:↑; k:↑; k:↑; k:↑", "K: is empty")
    assert_one("k:∧", "K: holds killed structures and cannot be moved")
    assert_one("kill world", "WORLD cannot be killed")
    assert_one("kill pointer", "POINTER cannot be killed")
    assert_one("copy arm", "ARM cannot be copied")
    assert_one("new fiducial", "FIDUCIAL is the name of one of the system's own nodes")


def test_the_memos_edit_sequence_is_clean_as_editing():
    text = ("new tmp\nd:←n:\np:←box\ncopy hole1\nrigid\nn:↑\ncopy hole2\nrigid\nn:↑\ncopy\n"
            "d:←cover\nmerge\nkill\nn:↑\nd:←gasket\nmerge\nkill\n")
    assert_clean(text)


# -- the operator ------------------------------------------------------------------------
def test_free_needs_a_queued_action_in_a_script():
    e = assert_one("free", "free: the operator has nothing to do", 1, 1)
    assert "hand touch" in e.hint
    assert_one("joy", "joy: the operator has nothing to do")
    assert_clean("free; joy", interactive=True)
    assert_clean("hand touch fiducial; free; hand joints 0 0 30 0 0 0; joy")


def test_each_free_carries_out_the_oldest_action():
    ps = problems("hand touch a::b\nhand joints 1 2 3 4 5 6\nfree\nhand touch c::d\n"
                  "free\nfree\nfree\n")
    assert messages(ps) == ["free: the operator has nothing to do (no hand action is queued)"]
    assert where(ps) == [(7, 1)]


def test_actions_still_queued_at_the_end_are_warnings():
    ps = problems("hand touch fiducial\nhand joints 1 2 3 4 5 6\nhand touch a::b\nfree\n")
    assert [p.severity for p in ps] == ["warning", "warning"]
    assert where(ps) == [(2, 1), (3, 1)]
    assert "hand joints is never carried out" in ps[0].message
    assert problems("hand touch fiducial", interactive=True)[0].severity == "warning"


def test_hand_bend_is_immediate():
    assert_clean("hand bend v 1 2 6")


def test_hand_joints_with_non_numbers():
    e = assert_one("macro j $a = hand joints $a 0 30 0 0 0\nj bracket", "$a stands for a number")
    assert (e.pos.line, e.pos.col) == (2, 3)


# -- settings, edit, parameters ----------------------------------------------------------
def test_settings():
    assert_one("set noise -0.5", "set noise takes a standard deviation ≥ 0", 1, 11)
    assert_one("set seed 1.5", "set seed takes a whole number ≥ 0")
    assert_one("set seed -1", "set seed takes a whole number ≥ 0")
    assert_one("macro noisy $s = set noise $s\nnoisy -1", "set noise takes")
    assert_clean("set noise 0; set seed 42; set units mm")


def test_set_speed_is_a_fraction():
    for bad in ("0", "-0.5", "1.01", "10"):
        assert_one(f"set speed {bad}", "set speed takes a fraction of the arm's maximum speed, "
                   "more than 0 and at most 1", 1, 11)
    assert_clean("set speed 0.05; set speed 1; set speed .3")


def test_edit_is_for_the_interactive_interpreter():
    e = assert_one("a:←@handle\nedit a:", "edit works only in the interactive interpreter", 2, 1)
    assert "@handle←" in e.hint
    assert_clean("a:←@handle\nedit a:\nedit @handle", interactive=True)
    assert_one("edit a:", "A: is empty", interactive=True)


def test_parameters_outside_a_macro():
    assert_one("a:←$x", "$x is a macro parameter, outside a macro", 1, 4)
    assert_one("new $n", "$n is a macro parameter")
    assert_one("a:←v 1 $y 3", "$y is a macro parameter", 1, 8)
    assert_one("@$n←a:", "$n is a macro parameter")


def test_a_number_too_large():
    assert_one("a:←1e999", "too large", 1, 4)


# -- macros in the check ------------------------------------------------------------------
def test_unknown_macros_and_arity_are_reported():
    ps = errors("recrod\ndz\ndz 1 2\n")
    assert where(ps) == [(1, 1), (2, 1), (3, 1)]
    assert "RECROD" in ps[0].message and "record" in ps[0].hint
    assert "takes 1 argument" in ps[1].message and "got 2" in ps[2].message


def test_a_macro_that_fails_changes_nothing():
    # the third primitive fails: the first two are undone, so O: is empty afterwards
    ps = errors("macro m = a:←1; a:↑; a:↑\nm\na:←o:↑\n")
    assert messages(ps) == ["A: is empty", "O: is empty"]
    assert where(ps) == [(1, 22), (3, 4)]
    assert [(v.line, v.col) for v in ps[0].via] == [(2, 1)]


def test_definitions_and_libraries(tmp_path):
    (tmp_path / "lib.ptr").write_text("macro lift $d = b:←v 0 0 $d; dmove; ↑\n", encoding="utf-8")
    assert_clean("use lib.ptr\nb:←t 0 0 0 0 0 0\nlift 1", base_dir=tmp_path)
    assert_one("use nope.ptr", "cannot find the library nope.ptr", base_dir=tmp_path)
    ps = problems("macro setfid = free\n")
    assert [p.severity for p in ps] == ["warning"]


def test_the_table_passed_in_is_not_changed():
    t = builtin_table()
    check_program(parse("macro mine = ↑\nmacro dz $d = a:←$d"), table=t)
    assert "MINE" not in t.names() and t.is_builtin("DZ")


def test_several_problems_in_one_file_in_order():
    text = ("a:←1\n"            # 1
            "+\n"               # 2  + needs two values
            "n:←3\n"            # 3  cursor needs a node
            "dz\n"              # 4  arity
            "hand touch fiducial\n"  # 5  never carried out (warning)
            "macro m = a:inverse\n"  # 6
            "m\n"               # 7  inverse of a scalar, inside m
            "edit @x\n"         # 8  edit in a script
            "k:↑\n")            # 9  K: empty
    ps = problems(text)
    assert [(p.severity, p.pos.line, p.pos.col) for p in ps] == [
        ("error", 2, 1), ("error", 3, 4), ("error", 4, 1), ("warning", 5, 1),
        ("error", 6, 11), ("error", 8, 1), ("error", 9, 1)]
    assert "inverse is undefined for scalar" in ps[4].message
    assert [(v.line, v.col) for v in ps[4].via] == [(7, 1)]


def test_syntax_error_is_the_one_problem():
    ps = check_text("a:←1\nn:←\n", "bad.ptr")
    assert len(ps) == 1 and isinstance(ps[0], PtrSyntaxError) and ps[0].pos.line == 2


def test_every_problem_has_a_position():
    text = PROTOCOL + "\nfree\n+\nrecrod\nhand touch x::y\n"
    for p in problems(text):
        assert p.pos.line > 0 and p.pos.source is not None


# -- robustness: any program checks without an exception, every problem placed ------------
from hypothesis import HealthCheck, given, settings  # noqa: E402

from pointing.lang.formatter import format_program  # noqa: E402
from test_formatter import program as random_program  # noqa: E402


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(prog=random_program)
def test_random_programs_check_cleanly(prog, tmp_path_factory):
    base = tmp_path_factory.getbasetemp()
    text = format_program(prog)
    for interactive in (False, True):
        for p in check_text(text, "r.ptr", base_dir=base, interactive=interactive):
            assert p.pos.line > 0 and p.pos.source is not None, p.render()
            assert p.severity in ("error", "warning")
            p.render()


# -- ptr check -------------------------------------------------------------------------
import io  # noqa: E402

from pointing.lang.tools import cmd_check  # noqa: E402


def run_check(paths, stdin_text=None):
    out, err = io.StringIO(), io.StringIO()
    stdin = io.StringIO(stdin_text) if stdin_text is not None else None
    code = cmd_check(paths, stdout=out, stderr=err, stdin=stdin)
    return code, out.getvalue(), err.getvalue()


def test_cmd_check_reports_and_summarises(tmp_path):
    good = tmp_path / "good.ptr"
    good.write_text("new bracket\nnonrigid\n", encoding="utf-8")
    bad = tmp_path / "bad.ptr"
    bad.write_text("a:←1\n+\nhand touch fiducial\nn:←3\n", encoding="utf-8")
    code, out, err = run_check([str(good)])
    assert (code, out, err) == (0, "", "0 errors, 0 warnings in 1 file\n")
    code, out, err = run_check([str(good), str(bad)])
    assert code == 1
    assert f"{bad}:2:1: error: + needs two values, A: has 1\n    +\n    ^\n" in out
    assert f"{bad}:4:4: error: N: is a cursor" in out
    assert f"{bad}:3:1: warning: hand touch is never carried out" in out
    assert err == "2 errors, 1 warning in 2 files\n"


def test_cmd_check_warnings_only_is_success(tmp_path):
    f = tmp_path / "w.ptr"
    f.write_text("hand touch fiducial\n", encoding="utf-8")
    code, out, err = run_check([str(f)])
    assert code == 0 and err == "0 errors, 1 warning in 1 file\n"


def test_cmd_check_macro_call_sites_are_shown(tmp_path):
    f = tmp_path / "m.ptr"
    f.write_text("macro up = b:amove\n\nup\n", encoding="utf-8")
    code, out, _ = run_check([str(f)])
    assert code == 1
    assert out == (f"{f}:1:12: error: amove needs a value, B: is empty\n"
                   "    macro up = b:amove\n"
                   "               ^\n"
                   f"  in a macro called at {f}:3:1\n"
                   "    up\n"
                   "    ^\n")


def test_cmd_check_syntax_error(tmp_path):
    f = tmp_path / "s.ptr"
    f.write_text("new bracket\nn:←\n", encoding="utf-8")
    code, out, err = run_check([str(f)])
    assert code == 1 and out.startswith(f"{f}:2:4: error: unexpected end of line")
    assert err == "1 error, 0 warnings in 1 file\n"


def test_cmd_check_unreadable_files(tmp_path):
    (tmp_path / "bin.ptr").write_bytes(b"new a\n\xff\xfe\n")
    good = tmp_path / "good.ptr"
    good.write_text("free\n", encoding="utf-8")
    code, out, err = run_check([str(tmp_path / "missing.ptr"), str(tmp_path),
                                str(tmp_path / "bin.ptr"), str(good)])
    assert code == 2
    assert "cannot read" in err and "missing.ptr" in err
    assert "it is a folder" in err
    assert "not UTF-8 text (byte 6, line 2)" in err
    assert f"{good}:1:1: error: free" in out  # the readable file is still checked
    assert err.rstrip().endswith("1 error, 0 warnings in 1 file (3 files could not be read)")
    assert "Traceback" not in out + err


def test_cmd_check_stdin_and_use_relative_to_the_file(tmp_path):
    code, out, err = run_check(["-"], "a:←1; a:←v 1 2 3; *\nprint a:\n")
    assert code == 0 and out == ""
    code, out, err = run_check(["-"], "xpart\n")
    assert code == 1 and out.startswith("<stdin>:1:1: error: xpart needs a value")
    (tmp_path / "lib.ptr").write_text("macro two = a:←2\n", encoding="utf-8")
    script = tmp_path / "s.ptr"
    script.write_text("use lib.ptr\ntwo\nprint a:\n", encoding="utf-8")
    assert run_check([str(script)])[0] == 0
    # a byte-order mark is fine
    (tmp_path / "bom.ptr").write_bytes("\ufeffnew a\n".encode("utf-8"))
    assert run_check([str(tmp_path / "bom.ptr")])[0] == 0


def test_the_written_out_type_table_is_what_values_computes():
    from pointing.lang import typetable
    from pointing.lang.typetable_gen import tables
    assert (typetable.BINARY, typetable.UNARY, typetable.CONSTRUCT) == tables()
