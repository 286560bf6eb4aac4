"""Macros: the table, expansion (parameters, nesting, call sites), libraries (use)."""
from __future__ import annotations

from pathlib import Path

import pytest

from pointing.lang import ast as A
from pointing.lang.checker import check_text
from pointing.lang.errors import PtrError, PtrNameError, PtrSyntaxError
from pointing.lang.macros import Expander, builtin_table
from pointing.lang.parser import parse

PRIMITIVE = tuple(t for t in A.STATEMENT_TYPES if t not in (A.MacroCall, A.MacroDef, A.Use))


def run(text, table=None, base_dir=None, search_path=(), name="main.ptr"):
    """Expand every statement of ``text``; (primitives, warnings, expander)."""
    warnings: list[PtrError] = []
    ex = Expander(table if table is not None else builtin_table(), search_path, warn=warnings.append)
    out = []
    for st in parse(text, name).statements:
        out.extend(ex.expand(st, base_dir))
    return out, warnings, ex


def expand_error(text, **kw) -> PtrError:
    with pytest.raises(PtrError) as info:
        run(text, **kw)
    return info.value


# -- the table ---------------------------------------------------------------------
def test_builtin_table_has_the_memos_macros():
    t = builtin_table()
    assert t.names() == ["DX", "DY", "DZ", "GOTO", "RECORD", "SETFID", "X", "Y", "Z"]
    assert all(t.is_builtin(n) for n in t.names())
    assert t.get("dz").params == ("D",) and t.get("Setfid").params == ()
    assert t.get("nosuch") is None


def test_builtin_table_is_a_fresh_copy():
    t1, t2 = builtin_table(), builtin_table()
    t1.define(parse("macro dz $d = ↑").statements[0])
    assert t2.get("DZ").body != t1.get("DZ").body
    assert builtin_table().get("DZ") == t2.get("DZ")


def test_copy_is_independent():
    t = builtin_table()
    c = t.copy()
    c.define(parse("macro mine = ↑").statements[0])
    assert "MINE" in c.names() and "MINE" not in t.names()


def test_redefining_a_builtin_warns():
    t = builtin_table()
    warnings = t.define(parse("macro record = free; a:←|pointer", "lib.ptr").statements[0])
    assert len(warnings) == 1
    w = warnings[0]
    assert w.severity == "warning" and "redefines the built-in macro RECORD" in w.message
    assert (w.pos.line, w.pos.col) == (1, 1) and w.pos.file == "lib.ptr"
    assert "builtin.ptr" in w.hint
    assert not t.is_builtin("RECORD")
    # a user macro redefined is not a warning
    assert t.define(parse("macro record = free").statements[0]) == []


def test_redefining_a_builtin_through_the_expander_warns():
    _, warnings, _ = run("macro setfid = free")
    assert [w.severity for w in warnings] == ["warning"]
    assert "SETFID" in warnings[0].message


def test_using_the_builtin_library_again_changes_nothing():
    out, warnings, ex = run("use builtin.ptr")
    assert out == [] and warnings == []
    assert ex.table.is_builtin("SETFID")


def test_unused_parameter_warns():
    _, warnings, _ = run("macro m $a $b = a:←$a")
    assert len(warnings) == 1 and "$b" in warnings[0].message and "never used" in warnings[0].message


def test_unknown_parameter_in_body_is_an_error():
    e = expand_error("macro m $a = a:←$b")
    assert isinstance(e, PtrNameError)
    assert "$b is not a parameter of macro M" in e.message
    assert (e.pos.line, e.pos.col) == (1, 17)


def test_use_inside_a_macro_body_is_an_error():
    e = expand_error("macro m\n  use lib.ptr\nend\n")
    assert "use cannot be inside a macro body" in e.message
    assert (e.pos.line, e.pos.col) == (2, 3)


def test_a_failing_definition_leaves_the_table_alone():
    t = builtin_table()
    with pytest.raises(PtrError):
        run("macro dz $d = a:←$nope", table=t)
    assert t.is_builtin("DZ")


# -- expansion ------------------------------------------------------------------------
@pytest.mark.parametrize("call", ["setfid", "record", "dx 1", "dy -2", "dz -.01", "x 0", "y 1.5",
                                  "z -3"])
def test_every_builtin_expands_to_primitives(call):
    out, warnings, _ = run(call)
    assert out and warnings == []
    for st in out:
        assert isinstance(st, PRIMITIVE)
        assert [(v.file, v.line, v.col) for v in st.via] == [("main.ptr", 1, 1)]
        assert st.pos.file.endswith("builtin.ptr") and st.pos.line > 0


def test_builtin_expansions_match_the_memo():
    out, _, _ = run("dz -.01")
    assert out == list(parse("b:←v 0 0 -.01; dmove; ↑").statements)
    out, _, _ = run("setfid")
    assert out == list(parse("free; a:←arm; inverse; a:←fiducial; *; dpart; vtrans; "
                             "@pointer←a:↑").statements)
    out, _, _ = run("record")
    assert out == list(parse("free; a:←|pointer; dpart").statements)


def test_non_macro_statements_pass_through():
    st = parse("a:←1").statements[0]
    assert Expander(builtin_table()).expand(st, None) == [st]


def test_numbers_and_names_are_substituted():
    out, _, _ = run("macro place $n $x $f\n  new $n\n  a:←v $x 0 0\n  vtrans\n  |$n←a:↑\n"
                    "  hand touch $f\n  save $n\nend\nplace bore 2.5 \"bracket::bore\"\n")
    assert out == list(parse('new bore; a:←v 2.5 0 0; vtrans; |bore←a:↑; '
                             'hand touch bracket::bore; save bore').statements)


def test_a_value_parameter_takes_a_number_or_a_name():
    out, _, _ = run("macro push $v = a:←$v\npush 3\npush bracket.bore")
    assert out == [A.Assign("A", A.Number(3.0)), A.Assign("A", A.Name(("BRACKET", "BORE")))]


def test_substituted_statements_keep_body_positions():
    out, _, _ = run("macro m $a = b:←$a; ↑\n\nm 4\n")
    assert [(s.pos.line, s.pos.col) for s in out] == [(1, 14), (1, 21)]
    assert out[0].source.pos.col == 17  # the $a it replaced
    assert [(v.line, v.col) for v in out[0].via] == [(3, 1)]


def test_nested_calls_record_every_call_site_innermost_first():
    text = "macro inner $d = b:←v 0 0 $d\nmacro outer $e\n  inner $e\n  ↑\nend\nouter 5\n"
    out, _, _ = run(text)
    assert out == list(parse("b:←v 0 0 5; ↑").statements)
    assert [(v.line, v.col) for v in out[0].via] == [(3, 3), (6, 1)]
    assert [(v.line, v.col) for v in out[1].via] == [(6, 1)]


def test_a_number_where_a_name_is_needed_is_an_error_at_the_call():
    e = expand_error("macro mk $n = new $n\n\nmk 3\n")
    assert (e.pos.line, e.pos.col) == (3, 4)
    assert "parameter $n" in e.message and "new node's name" in e.message and "number 3" in e.message
    e = expand_error("macro k $n = kill $n\nk 3\n")
    assert (e.pos.line, e.pos.col) == (2, 3) and "$n stands for a node" in e.message


def test_a_name_where_a_number_is_needed_is_an_error_at_the_call():
    e = expand_error("macro up $d = b:←v 0 0 $d\nup bracket\n")
    assert (e.pos.line, e.pos.col) == (2, 4)
    assert "$d stands for a number" in e.message and "name BRACKET" in e.message
    e = expand_error("macro j $a = hand joints $a 0 0 0 0 0\nj bracket\n")
    assert "$a stands for a number" in e.message


def test_arity():
    e = expand_error("dz")
    assert "DZ takes 1 argument ($d), got 0" in e.message
    assert "builtin.ptr" in e.hint
    e = expand_error("macro two $a $b = a:←$a; a:←$b\n\ntwo 1 2 3")
    assert "TWO takes 2 arguments ($a $b), got 3" in e.message
    assert (e.pos.line, e.pos.col) == (3, 1)
    assert "main.ptr:1:1" in e.hint


def test_unknown_macro_lists_close_matches():
    e = expand_error("setfd")
    assert isinstance(e, PtrNameError)
    assert "no command or macro named SETFID" not in e.message
    assert "SETFD" in e.message and "setfid" in e.hint
    e = expand_error("zzzz")
    assert "known macros" in e.hint


def test_recursion_is_an_error_naming_the_cycle():
    e = expand_error("macro f = a:←1; f\nf")
    assert "F → F" in e.message and "recursion" in e.message
    e = expand_error("macro f = g\nmacro g = h\nmacro h = f\n\nf")
    assert "F → G → H → F" in e.message
    assert (e.pos.line, e.pos.col) == (3, 11)
    assert [(v.line, v.col) for v in e.via] == [(2, 11), (1, 11), (5, 1)]


def test_error_inside_a_macro_names_the_body_line_and_the_call_site():
    problems = check_text("macro lift $d\n  b:←v 0 0 $d\n  b:amove\nend\nlift 2\n", "s.ptr")
    assert len(problems) == 1
    assert problems[0].render() == (
        "s.ptr:3:3: error: amove needs a trans on top of B:, not a vector\n"
        "      b:amove\n"
        "      ^\n"
        "  in a macro called at s.ptr:5:1\n"
        "    lift 2\n"
        "    ^")


def test_error_inside_a_nested_builtin_names_every_call_site():
    # Issue 13: an error inside a built-in macro leads with the user's line (here the call
    # of record in TWICE's body), the built-in's line after it, then the outer call sites.
    problems = check_text("macro twice = record; record\n\ntwice\n", "s.ptr")
    e = problems[0]
    text = e.render()
    lines = text.splitlines()
    assert lines[0].startswith("s.ptr:1:15: error: free: the operator has nothing to do")
    assert lines[1] == "    macro twice = record; record"
    assert lines[3].startswith("  in macro record, ") and lines[3].endswith("builtin.ptr:23:3")
    assert lines[4] == "      free"
    assert "in a macro called at s.ptr:3:1" in text and "in a macro called at s.ptr:1:15" not in text
    assert e.pos.source.library and (e.pos.line, e.pos.col) == (23, 3)  # the position itself stays


def test_error_inside_a_builtin_leads_with_the_users_line():
    e = check_text("new a\nsetfid\n", "u.ptr")[0]
    lines = e.render().splitlines()
    lib = str(Path(builtin_table().get("setfid").pos.file))
    assert lines[:5] == ["u.ptr:2:1: error: free: the operator has nothing to do (no hand "
                         "action is queued)", "    setfid", "    ^",
                         f"  in macro setfid, {lib}:10:3", "      free"]
    assert lines[-1].startswith("  hint: ")


def test_error_inside_a_builtin_at_run_time_leads_with_the_users_line(run):
    e = run.fails("new a\na:←1; goto nosuch 3\n", "g.ptr")
    lines = e.render().splitlines()
    assert lines[0] == "g.ptr:2:7: error: no node named NOSUCH under WORLD"
    assert lines[1] == "    a:←1; goto nosuch 3" and lines[2] == "          ^"
    assert lines[3].startswith("  in macro goto, ") and "builtin.ptr:" in lines[3]
    assert lines[4].strip() == "r:←$node"


def test_error_inside_a_users_library_still_leads_with_its_line(tmp_path):
    (tmp_path / "lib.ptr").write_text("macro up = b:amove\n", encoding="utf-8")
    e = check_text("use lib.ptr\nup\n", "m.ptr", base_dir=tmp_path)[0]
    lines = e.render().splitlines()
    assert "lib.ptr:1:12: error: amove needs a value" in lines[0]
    assert "  in a macro called at m.ptr:2:1" in lines


def test_a_top_level_parameter_argument_is_an_error():
    e = expand_error("dz $q")
    assert "$q is a macro parameter, outside a macro" in e.message


# -- libraries -------------------------------------------------------------------------
def write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


def test_use_searches_base_dir_then_search_path_then_builtin(tmp_path):
    write(tmp_path / "here" / "lib.ptr", "macro m = a:←1")
    write(tmp_path / "path1" / "lib.ptr", "macro m = a:←2")
    write(tmp_path / "path1" / "other.ptr", "macro o = a:←3")
    out, _, ex = run("use lib.ptr\nm\nuse other.ptr\no", base_dir=tmp_path / "here",
                     search_path=[tmp_path / "path1"])
    assert out == list(parse("a:←1; a:←3").statements)
    out, _, _ = run("use lib.ptr\nm", base_dir=tmp_path / "nowhere", search_path=[tmp_path / "path1"])
    assert out == list(parse("a:←2").statements)
    out, warnings, _ = run("use builtin.ptr\ndz 1", base_dir=tmp_path)
    assert warnings == [] and len(out) == 3


def test_use_relative_to_the_library_that_uses(tmp_path):
    write(tmp_path / "libs" / "a.ptr", "use sub/b.ptr\nmacro a = b")
    write(tmp_path / "libs" / "sub" / "b.ptr", "macro b = a:←7")
    out, _, _ = run("use libs/a.ptr\na", base_dir=tmp_path)
    assert out == list(parse("a:←7").statements)
    assert out[0].pos.file == str(tmp_path / "libs" / "sub" / "b.ptr")


def test_missing_library_lists_where_it_looked(tmp_path):
    e = expand_error("\n  use nothere.ptr", base_dir=tmp_path, search_path=[tmp_path / "x"])
    assert "cannot find the library nothere.ptr" in e.message
    assert (e.pos.line, e.pos.col) == (2, 3)
    assert str(tmp_path) in e.hint and str(tmp_path / "x") in e.hint and "built-in library" in e.hint


def test_use_cycle_is_an_error_naming_the_chain(tmp_path):
    write(tmp_path / "a.ptr", "use b.ptr\nmacro a = ↑")
    write(tmp_path / "b.ptr", "macro b = ↑\nuse a.ptr")
    e = expand_error("use a.ptr", base_dir=tmp_path)
    assert "cycle" in e.message
    assert f"{tmp_path / 'a.ptr'} → {tmp_path / 'b.ptr'} → {tmp_path / 'a.ptr'}" in e.message
    assert e.pos.file == str(tmp_path / "b.ptr") and (e.pos.line, e.pos.col) == (2, 1)
    write(tmp_path / "self.ptr", "use self.ptr")
    assert "cycle" in expand_error("use self.ptr", base_dir=tmp_path).message


def test_a_library_is_loaded_once(tmp_path):
    lib = write(tmp_path / "lib.ptr", "macro m = a:←1")
    table = builtin_table()
    warnings: list = []
    ex = Expander(table, warn=warnings.append)
    ex.expand(A.Use("lib.ptr"), tmp_path)
    write(lib, "macro m = a:←2")  # changed on disk: not read again
    ex.expand(A.Use("lib.ptr"), tmp_path)
    assert ex.expand(A.MacroCall("M", ()), None) == list(parse("a:←1").statements)
    # a diamond: c is loaded once, through a and through b
    write(tmp_path / "c.ptr", "macro c = ↑")
    write(tmp_path / "a.ptr", "use c.ptr\nmacro a = c")
    write(tmp_path / "b.ptr", "use c.ptr\nmacro b = c")
    out, warnings, _ = run("use a.ptr\nuse b.ptr\na\nb", base_dir=tmp_path)
    assert len(out) == 2 and warnings == []


def test_a_library_holds_only_definitions(tmp_path):
    write(tmp_path / "bad.ptr", "macro good = ↑\n\n  a:←1\n")
    table = builtin_table()
    with pytest.raises(PtrError) as info:
        run("use bad.ptr", table=table, base_dir=tmp_path)
    e = info.value
    assert "only macro definitions" in e.message and "assign" in e.message
    assert e.pos.file == str(tmp_path / "bad.ptr") and (e.pos.line, e.pos.col) == (3, 3)
    assert "main.ptr:1:1" in e.hint
    assert table.get("GOOD") is None  # all-or-nothing


def test_a_failing_use_leaves_the_table_and_loaded_set_alone(tmp_path):
    write(tmp_path / "ok.ptr", "macro dz $d = b:←$d")
    write(tmp_path / "lib.ptr", "use ok.ptr\nuse missing.ptr")
    table = builtin_table()
    warnings: list = []
    ex = Expander(table, warn=warnings.append)
    with pytest.raises(PtrError):
        ex.expand(A.Use("lib.ptr"), tmp_path)
    assert table.is_builtin("DZ") and warnings == []
    ex.expand(A.Use("ok.ptr"), tmp_path)  # not counted as loaded by the failed use
    assert not table.is_builtin("DZ") and len(warnings) == 1


def test_syntax_error_in_a_library_is_at_its_place(tmp_path):
    write(tmp_path / "lib.ptr", "macro m = a:←\n")
    with pytest.raises(PtrSyntaxError) as info:
        run("use lib.ptr", base_dir=tmp_path)
    e = info.value
    assert e.pos.file == str(tmp_path / "lib.ptr") and e.pos.line == 1
    assert "use at main.ptr:1:1" in e.hint


def test_unreadable_libraries(tmp_path):
    (tmp_path / "bin.ptr").write_bytes(b"macro m = \xff\xfe")
    e = expand_error("use bin.ptr", base_dir=tmp_path)
    assert "not UTF-8" in e.message
    (tmp_path / "adir.ptr").mkdir()
    e = expand_error("use adir.ptr", base_dir=tmp_path)
    assert "cannot find" in e.message


def test_use_with_an_absolute_path(tmp_path):
    lib = write(tmp_path / "abs.ptr", "macro q = a:←9")
    out, _, _ = run(f'use "{lib}"\nq')
    assert out == list(parse("a:←9").statements)


def test_paths_and_frames_from_arguments():
    out, _, _ = run('macro keep $f = save $f\nkeep "Parts/Bracket.json"\nkeep Bracket.Json')
    assert out == [A.Save("Parts/Bracket.json"), A.Save("bracket.json")]
    e = expand_error("macro keep $f = save $f\nkeep 3")
    assert "$f stands for a file name" in e.message
    out, _, _ = run("macro tch $f = hand touch $f\ntch fiducial")
    assert out == [A.HandTouch("fiducial", None)]
    e = expand_error("macro tch $f = hand touch $f\ntch bracket.bore")
    assert "'::'" in e.message


def test_huge_expansions_are_refused(monkeypatch):
    import pointing.lang.macros as M
    monkeypatch.setattr(M, "MAX_STATEMENTS", 5000)
    text = "\n".join([f"macro m{i} = " + "; ".join([f"m{i + 1}"] * 10) for i in range(7)] +
                     ["macro m7 = a:←1", "m0"])
    e = expand_error(text)
    assert "expands to more than 5,000 statements" in e.message
    assert (e.pos.line, e.pos.col) == (9, 1)
