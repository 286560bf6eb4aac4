"""The parser's fast path (lang/fastparse.py) against the grammar of record (Lark).

Whenever the fast path returns a program, it must be the one the Lark parser builds, with
every position; whenever Lark rejects a text, the fast path must give up on it (so that the
error message is Lark's).  Checked on the shipped programs, the benchmark's generated
scripts, and random texts made of the language's tokens and near misses."""
from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pointing.lang import ast as A
from pointing.lang.errors import Pos, PtrError, Source
from pointing.lang import fastparse
from pointing.lang.record import fields, is_record
from pointing.lang.ast import RESERVED
from pointing.lang.parser import parse, parse_lark

from test_parse_fuzz import MEMO_LINES, TOKENS

ROOT = Path(__file__).resolve().parent.parent


def dump(x):
    """Everything of an AST, positions included (AST equality ignores them)."""
    if is_record(x):
        out = [type(x).__name__]
        for name in fields(x):
            v = getattr(x, name)
            if name == "pos":
                out.append(("pos", v.line, v.col, v.source.name if v.source else None))
            elif name == "source" and isinstance(x, A.Program):
                out.append(v.name if v else None)
            else:
                out.append(dump(v))
        return tuple(out)
    if isinstance(x, (tuple, list)):
        return tuple(dump(y) for y in x)
    return x


def compare(text: str) -> str:
    """'fast' (both agree), 'lark' (the fast path gave up on a good text) or 'error'."""
    source = Source("t.ptr", text)
    try:
        ref = dump(parse_lark(text, source))
    except PtrError:
        ref = None
    fast = fastparse.parse_fast(text, source, RESERVED)
    assert_lane_agrees(text, fast)
    if fast is None:
        return "lark" if ref is not None else "error"
    assert ref is not None, f"the fast path accepted a text Lark rejects: {text!r}"
    assert dump(fast) == ref, f"the fast path built another program for {text!r}"
    for st_ in fast.statements:
        assert st_.pos.source is source
    return "fast"


@pytest.fixture(autouse=True)
def _lane_on_every_text(monkeypatch):
    """The lane reads only long texts (lang/fastlane.py: MIN_TEXT); here every text."""
    from pointing.lang import fastlane
    monkeypatch.setattr(fastlane, "MIN_TEXT", 0)


def assert_lane_agrees(text: str, fast=None) -> None:
    """The fast path with its lane for whole simple statements (lang/fastlane.py) builds what
    it builds without it, position for position (or gives up on the same texts)."""
    source = Source("t.ptr", text)
    if fast is None:
        fast = fastparse.parse_fast(text, source, RESERVED)
    fastparse.LANE = False
    try:
        slow = fastparse.parse_fast(text, source, RESERVED)
    finally:
        fastparse.LANE = True
    assert (fast is None) == (slow is None), f"the lane changed whether {text!r} is read"
    if fast is not None:
        assert dump(fast) == dump(slow), f"the lane built another program for {text!r}"


def test_the_fast_path_knows_this_grammar():
    """If this fails, grammar/ptr.lark's terminals changed: the fast path is off (Lark parses
    everything, correctly but about 4× slower).  Teach lang/fastparse.py the new terminals
    (its master expression and TERMINALS), and this test's token lists the new words."""
    assert fastparse.enabled()


def test_the_fast_constructors_set_every_field():
    """The fast path builds AST nodes by setting their slots (lang/fastparse.py's makers): if
    lang/ast.py gives one of those classes another field, the fast path turns itself off
    until its maker sets the new field too."""
    assert fastparse.check_makers()
    p = fastparse._Pos(None, 3, 4)
    assert p == Pos(None, 3, 4) and type(p) is Pos
    n = fastparse._Number(2.5, p)
    assert n == A.Number(2.5, p) and n.pos is p
    st_ = fastparse._Assign("A", n, p)
    assert dump(st_) == dump(A.Assign("A", n, pos=p)) and st_.via == ()
    op = fastparse._Op(None, "construct", p, "xy")
    assert dump(op) == dump(A.Op(None, "construct", pos=p, axes="xy"))


GRAMMAR_WORDS = sorted(fastparse._read_grammar()[1] | RESERVED)


def _texts():
    for p in sorted(ROOT.glob("programs/**/*.ptr")) + sorted(ROOT.glob("tests/data/*.ptr")) + \
            sorted(ROOT.glob("lang/library/*.ptr")):
        yield p.name, p.read_text(encoding="utf-8")


@pytest.mark.parametrize("name,text", list(_texts()))
def test_shipped_programs_take_the_fast_path(name, text):
    from test_statements import LARK_ONLY
    ref = parse_lark(text, Source("t.ptr", text))
    if {type(st_) for st_ in ref.statements} & LARK_ONLY:
        # a statement the fast path leaves to Lark (programs/vision.ptr): its lines go to
        # Lark alone, the rest the fast way, and the program is the same
        from pointing.lang.parser import parse
        assert dump(parse(text, "t.ptr")) == dump(ref)
        return
    assert compare(text) == "fast"


def test_generated_scripts_take_the_fast_path():
    import sys
    sys.path.insert(0, str(ROOT))
    from bench.scripts import editing, generate
    for seed in (1, 2, 274):
        assert compare(generate(600, seed=seed)) == "fast"
        assert compare(generate(600, seed=seed, arm=False)) == "fast"
    assert compare(editing(1500)) == "fast"


def test_the_lane_reads_the_simple_statements():
    """The lane reads the statements it is for (else it would only cost): every one of these
    lines, and with it the parse, is the lane's."""
    from pointing.lang import fastlane
    text = ("rigid\nnonrigid\ncross\nmagn\n*\na:↑\nd:←rack\nnew f1x0\n←v 0 0 1\n"
            "@f1x0←t -37 115.5 176 -1.54 19.74 9.93\nb:←@part1\nn:←a:\nx←3\n|y←b:↑\n"
            "kill\nkill x\nshow n:\ncopy\nmerge\nprint a:↑\nprint |x\nfree")
    assert fastlane.ready()
    f = fastparse._Fast(text, Source("t.ptr", text), RESERVED, frozenset())
    n = 0
    while f.i < len(text):
        assert fastlane.statement(f) is not None, text[f.i:].split("\n")[0]
        n += 1
    assert n == text.count("\n") + 1


EDGE = [
    "", "\n", ";;\n;", "a:←1", "a:<-1", "a: ← 1", "a:↑", "a:^", "a:pop", "↑", "a:↔", "a:<->",
    "n:∧∨<>", "n:getdad getson", "n:/\\\\/", "--", "-", "a:--", "cross", "CROSS", "neg",
    "a:←-3", "a:←+3", "a:←.5", "a:←5.", "a:←1e3", "a:←1E-3", "a:←1e999", "-3", "+", "x.5",
    "a:←v 1 2 3", "a:←V 1 2 3", "a:←t 1 2 3 4 5 6", "a:←T $a 2 3 4 5 6", "a:←v1 2 3",
    "a:←n:", "a:←n:↑", "a:←@x", "a:←|x", "a:←x.y", "a:←new", "a:←v", "x←a:↑", "@x←a:↑",
    "|x.y←t 0 0 0 1 2 3", "$p←a:↑", "new x", "new $x", "new x.y", "new new", "rigid",
    "n:rigid", "Independent", "rigid.x", "rigidx", "kill", "kill x", "kill n:", "kill $p",
    "kill n:↑", "copy x", "merge", "purge", "purge x", "n:←purge", "free", "joy", "scene", "save f.json", 'save "a b.json"',
    "save", "save {c} f", "load x.json", "use lib.ptr", "al", "al x.al", "al;", "al {c}",
    "al {c} x.al", "al # c", "edit @x", "edit |x", "edit x", "edit n:", "edit $p", "print a:",
    "print 3", "show", "show n:", "show x", "set units mm", "set units M", "set units km",
    "set noise .1", "set noise $s", "set seed 3", "set speed 3", "set noise v", "hand touch x",
    "hand touch x::y v 0 0 1", "hand touch t", "hand touch new", "hand touch x.y",
    "hand touch 5", "hand touch x v 1 2 3 v 1 2 3", "hand joints 1 2 3 4 5 6",
    "hand joints 1 2 3 4 5 6 7", "hand joints 1 2 3 4 5 6 7 8",
    "hand joints 1 2 3 4 5", "hand joints $a 2 3 4 5 6", "hand bend v 1 2 3", "hand bend 1",
    "hand wave", "hand rigid x", "foo", "foo 1 x \"s\" a::b $p", "foo new", "foo x:",
    "foo.bar", "end", "macro", "macro m = a:←1", "macro m $a $b = a:←$a; b:←$b",
    "macro m = a:←1;\nfoo", "macro m = a:←1;; b", "macro m\nend", "macro m $x\n  new $x\nend",
    "macro m; a:←1; end", "macro m\n a:←1 end", "macro m\n macro n\nend", "macro m\n a:←1",
    "macro m.x = a", "macro new = a", "macro m $a $a = a", "macro m = end", "macro m =",
    "{ a\n b } a:←1 # c\nb:←2", "{ open", "a:←1 {x}\n\n  {y\n}  b:←2", "x 0\r\ny 1\r\n",
    "a:←1\f", "a:←1\x0b", "a:←1 €", "rigid\u212a", "new p\u0131", "a:←\u0663", "a:←1\u0663",
    "hand touch bracket::bore v 0 0 1; record", "n:←a:", "z:←1", "s:↑", "b:∧", "n:*",
    "o:↔", "n:↔", "a:←1 2", "free x", "print", "a:←1 ←2",
    "export sdf", "export SDF out.sdf", 'export urdf "a b.urdf"', "export $f", "export $f $p",
    "export foo", "export", "export sdf {c} x", "export a.b", "export new", "export tf;",
    "hand", "hand;", "hand {c}", "hand clear", "hand CLEAR", "hand clear x", "hand clear;new x",
    "set speed .5", "set speed $s", "set speed v",
    # third wave: shapes, steps, vision
    "shape", "shape;", "shape none", "shape none 1", "shape box 1 2 3", "shape box 1 2 3 inner",
    "shape box 1 2", "shape box 1 0 3", "shape box 1 -2 3", "shape cylinder .75 3 inner",
    "shape sphere 1 inner", "shape sphere $r", "shape cone 1", "shape screw m6 1.5",
    "shape screw M10 2", "shape screw m3.5 1", "shape screw m3 .5", "shape screw m7 1",
    "shape screw #10-24 1", "shape screw 1/4-20 2", "shape screw 1-8 3", "shape screw 1 2",
    "shape screw #10-24x 1", "shape screw $s 1", "shape screw m6 1 inner", "shape box 10-24 1",
    "a:fit sphere 4", "fit sphere 3", "fit cylinder 5 inner", "fit cylinder $n", "fit box 3 1 1 2 2",
    "fit box 3 1 1 2 2 3", "fit box 3 1 1", "fit sphere 4 inner", "fit circle 3 inner",
    "n:fit sphere 4", "set tip .04", "set tip $r", "set obstacles taught", "set obstacles BOTH",
    "set obstacles none", "set obstacles 1", "set noise 2 px", "set noise 2 PX", "set noise $s px",
    "set noise 2 mm", "set seed 2 px", "set units mm px", "hand tip .04", "hand tip -1",
    "hand tip", "hand tip x", "step start", "step $s", "step", "step a.b", "step a b", "steps",
    "steps x", "diff", "diff a", "diff a b", "diff a b c", "diff $a", "replay", "replay a b",
    "replay 1", "al procedure", "al procedure x.al", "al PROCEDURE;", 'al "procedure"',
    "al procedure.al", "al procedure {c}", "camera cam1", "camera cam1 640 480 60",
    "camera $c 1 2 $f", "camera cam1 640 480", "camera cam1 0 480 60", "camera c.d",
    "camera", "snap cam1 a.png", 'snap $c "a b.png"', "snap cam1", "snap n: a.png",
    "snap c.d x.png", "see", "see cam1 1 2 cam2 3 4", "see $c $u $v cam2 3 4", "see cam1 1 2",
    "see cam1 1", "see 1 2 3 4 5 6", "see a b c d e f", "hand mount cam1 t 0 0 0 1 2 3",
    "hand mount $c t 0 0 0 1 2 3", "hand mount cam1 $t", "hand mount cam1", "hand mount cam1 v 1 2 3",
    "hand mount a::b t 0 0 0 1 2 3", "hand mount c.d t 0 0 0 1 2 3", "hand touch x t 0 0 0 1 2 3",
    "hand wand x::y", "hand wand x v 0 0 1", "hand wand $f v 0 0 1", "hand wand x v 0 0 1 v 1 2 3",
    "hand wand", "hand wand 1", "calibrate camera cam1 5", "calibrate camera $c $n",
    "calibrate camera n: 3", "calibrate camera cam1 2", "calibrate camera cam1 3.5",
    "calibrate camera 5", "calibrate 4", "calibrate 3", "refit", "refit x", "refit n:", "refit $p",
    # the lane's edges (lang/fastlane.py): where a whole simple statement ends, or is another
    "newx", "new cross", "new v", "new x;new y", "new\tx \n", "new x {c}", "NEW X", "new x\r\n",
    "cross←1", "rigid←1", "v←1", "t←n:", "kill←1", "macro←1", "new←1", "x.y←1", "x ←  1",
    "a:←t 1 2 3", "a:←t 1 2 3 4 5 6 7", "@x ← t 1 2 3 4 5 6", "@x←T1 2 3 4 5 6",
    "@x←t.5 1 2 3 4 5", "a:←v.5 1 2", "a:←v.x", "a:←v 1-2 3", "a:←v 1.2.3", "a:←v 1 2 3e",
    "a:<-v 1 2 3", "a:<->", "<-1", "<->", "|x.y←@z", "@x←|y.z", "@cross←1", "@x←cross",
    "a:←x::y", "a:←x:", "a:←x:↑", "a:←n: pop", "a:←1e999", "a:←v 1 1e999 2", "x←-1",
    "rigid;cross", "rigid ;cross;", "-\n+\n*\n/\n--", "-1", "/\\", "a:↑;b:↑", "a:↑ ↑",
    "a:^\n", "q:←1", "q:↑", "a::b←1", "\ta:←1\t\n\t\tb:↑", "a:←1;", "a:←1;;\n\n",
    "a:←$p", "a:←\"s\"", "a:← x {c}", "a:←x#c", "a:←x #10-24", "x←1 2", "rigid x",
    "construct", "construct xy", "amove", "n:←new", "n:←end", "end←1",
    "kill;kill", "killx", "kill x.y", "kill n:", "kill q:", "kill n:↑", "kill$p", "kill n: x",
    "copy x;show", "show n:;", "SHOW N:", "kill.x", "kill:", "merge;purge", "purge x", "mergex",
    "free;joy;scene;steps", "steps x", "print a:↑", "print-3", "print", "printx", "print.5",
    "print v 1 2 3", "print x;print t 0 0 0 1 2 3", "print @x", "print new", "PRINT A:^",
] + MEMO_LINES


@pytest.mark.parametrize("text", EDGE)
def test_edge_cases_agree(text):
    compare(text)


def test_edge_cases_cover_every_statement():
    """Each statement of the language is among the edge cases that the fast path reads."""
    read = set()
    for text in EDGE:
        if compare(text) == "fast":
            read |= {type(st_) for st_ in parse_lark(text, Source("t.ptr", text)).statements}
    from test_statements import LARK_ONLY
    missing = {c.__name__ for c in A.STATEMENT_TYPES if c not in LARK_ONLY} - \
        {c.__name__ for c in read}
    assert not missing, f"add edge cases the fast path reads for: {sorted(missing)}"


def test_errors_are_lark_s():
    with pytest.raises(PtrError) as e:
        parse("a:←1\nfree x\n", "e.ptr")
    assert (e.value.pos.line, e.value.pos.col) == (2, 6)


@settings(max_examples=1500, deadline=None)
@given(st.lists(st.sampled_from(TOKENS + MEMO_LINES + GRAMMAR_WORDS + [" ", "\n", "; "]),
                max_size=14))
def test_token_soup_agrees(toks):
    compare(" ".join(toks))


@settings(max_examples=800, deadline=None)
@given(st.lists(st.sampled_from(TOKENS + MEMO_LINES), max_size=14))
def test_token_soup_without_spaces_agrees(toks):
    compare("".join(toks))


_HEADS = ["a:←", "a:<-", "B: ← ", "q:←", "←", "<-", "x←", "x.y ←", "@x←", "|x.y←", "@ x ←",
          "new ", "cross", "rigid", "a:↑", "b:^", "-", "--", "*", "/", "kill", "v←", "n:",
          "kill ", "show", "copy ", "print ", "print", "merge", "steps", "free "]
_SOURCES = ["", "x", "x.y", "v 1 2 3", "V -1 +2 .5", "t 1 2 3 4 5 6", "T 0 0 0 1e3 2E-3 3.",
            "@x", "| x.y", "n:", "n: ↑", "a:^", "3", "-.5", "1e999", "v", "t", "new", "cross",
            "x::y", "v1 2 3", "t 1 2 3", "$p"]
_TAILS = ["", "\n", ";", " ;", "\r\n", " {c}", " # c", " x", "1", ".", ":", "↑", "\t\n\n"]


@settings(max_examples=1500, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(_HEADS), st.sampled_from(_SOURCES),
                          st.sampled_from(_TAILS)), max_size=6))
def test_lane_shaped_lines_agree(lines):
    """Lines shaped as the lane's statements and their near misses: Lark, the fast path and
    the fast path without its lane agree."""
    compare("".join(h + s + t for h, s, t in lines))
