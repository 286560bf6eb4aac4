"""The parser: every example of the memo (AIM-274) and of LANGUAGE.md, in the
Unicode and the ASCII spelling, with the AST it must give; errors with line,
column and words."""
from __future__ import annotations

import pytest

from pointing.lang import ast as A
from pointing.lang.errors import PtrSyntaxError
from pointing.lang.parser import parse


# -- shorthand for expected trees ------------------------------------------------
def num(x):
    return A.Number(float(x))


def name(*parts):
    return A.Name(tuple(p.upper() for p in parts))


def reg(r, pop=False):
    return A.Register(r, pop)


def vec(x, y, z):
    return A.VectorLit(*(num(c) if not isinstance(c, A.Param) else c for c in (x, y, z)))


def trans(*c):
    return A.TransLit(*(num(x) if not isinstance(x, A.Param) else x for x in c))


def assign(target, source):
    return A.Assign(target, source)


def op(o, target=None):
    return A.Op(target, o)


def par(n):
    return A.Param(n.upper())


def stmts(text):
    return parse(text, "test.ptr").statements


def both(unicode_text, ascii_text, expected):
    """Both spellings parse, to the same expected statements."""
    expected = tuple(expected)
    assert stmts(unicode_text) == expected
    assert stmts(ascii_text) == expected


# -- the memo's protocols ----------------------------------------------------------
BUILD_HIERARCHY = """\
new bracket
{ This means that a new object called bracket is to be added to the subpart hierarchy. }
nonrigid
{ This specifies that bracket is nonrigidly affixed to world. }
d:{arrow}bracket
{ This sets a context in which all future new objects are subparts of bracket until the
  context is changed. Here "d:" stands for dad. }
new bore
rigid
new handle
rigid
d:{arrow}world
new beam
nonrigid
d:{arrow}beam
new bore
rigid
d:{arrow}world
new bolt
nonrigid
d:{arrow}bolt
new grasp
rigid
"""


def test_protocol_build_subpart_hierarchy():
    expected = [
        A.New("BRACKET"), A.Affix("nonrigid"), assign("D", name("bracket")),
        A.New("BORE"), A.Affix("rigid"), A.New("HANDLE"), A.Affix("rigid"),
        assign("D", name("world")), A.New("BEAM"), A.Affix("nonrigid"),
        assign("D", name("beam")), A.New("BORE"), A.Affix("rigid"),
        assign("D", name("world")), A.New("BOLT"), A.Affix("nonrigid"),
        assign("D", name("bolt")), A.New("GRASP"), A.Affix("rigid"),
    ]
    both(BUILD_HIERARCHY.replace("{arrow}", "←"), BUILD_HIERARCHY.replace("{arrow}", "<-"),
         expected)
    p = parse(BUILD_HIERARCHY.replace("{arrow}", "←"))
    assert len(p.comments) == 3
    assert p.comments[2].text.startswith("{ This sets a context")
    assert (p.comments[2].pos.line, p.comments[2].pos.col) == (6, 1)


def test_protocol_point_to_frame():
    both("setfid\nrecord\nrecord\nrecord\nconstruct\n|bracket←a:\n",
         "setfid\nrecord\nrecord\nrecord\nconstruct\n|bracket<-a:\n",
         [A.MacroCall("SETFID", ()), A.MacroCall("RECORD", ()), A.MacroCall("RECORD", ()),
          A.MacroCall("RECORD", ()), op("construct"),
          A.Store(A.AbsLoc(name("bracket")), reg("A"))])


def test_memo_setfid_and_record_expansions():
    # the memo's printed expansions (setfid as printed; the built-in corrects it)
    both("free; a:←arm; ←fiducial; inverse; *; @pointer←a:↑",
         "free; a:<-arm; <-fiducial; inverse; *; @pointer<-a:^",
         [A.Free(), assign("A", name("arm")), assign(None, name("fiducial")), op("inverse"),
          op("*"), A.Store(A.RelLoc(name("pointer")), reg("A", True))])
    both("free; a:←|pointer", "free; a:<-|pointer",
         [A.Free(), assign("A", A.AbsLoc(name("pointer")))])


def test_protocol_move_in_a_frame():
    both("free\nr:←bracket\nm:←pointer\ndz -.01\nx 0\n",
         "free\nr:<-bracket\nm:<-pointer\ndz -.01\nx 0\n",
         [A.Free(), assign("R", name("bracket")), assign("M", name("pointer")),
          A.MacroCall("DZ", (num(-0.01),)), A.MacroCall("X", (num(0),))])
    # dz's expansion as the memo prints it
    both("b:←v 0 0 -.01; dmove; ↑", "b:<-v 0 0 -.01; dmove; ^",
         [assign("B", vec(0, 0, -0.01)), op("dmove"), A.Pop(None)])


# -- cursors ---------------------------------------------------------------------
@pytest.mark.parametrize("uni, asc, expected", [
    ("n:←beam\nd:←n:", "n:<-beam\nd:<-n:", [assign("N", name("beam")), assign("D", reg("N"))]),
    ("n:∧∧>", "n:/\\/\\>", [A.Navigate("N", ("dad", "dad", "ebro"))]),
    ("n:←bracket\nn:←beam\nd:←n:↑\n∧", "n:<-bracket\nn:<-beam\nd:<-n:^\n/\\",
     [assign("N", name("bracket")), assign("N", name("beam")), assign("D", reg("N", True)),
      A.Navigate(None, ("dad",))]),
    ("n:←bore", "n:<-bore", [assign("N", name("bore"))]),
    ("n:←bracket.bore\n<", "n:<-bracket.bore\n<",
     [assign("N", name("bracket", "bore")), A.Navigate(None, ("ybro",))]),
    ("p:←bracket\nn:←bore\n<", "p:<-bracket\nn:<-bore\n<",
     [assign("P", name("bracket")), assign("N", name("bore")), A.Navigate(None, ("ybro",))]),
    ("c:∨", "c:\\/", None),  # there is no cursor C: (see the error tests)
    ("n:∨; n:<; n:>", "n:\\/; n:<; n:>",
     [A.Navigate("N", ("son",)), A.Navigate("N", ("ybro",)), A.Navigate("N", ("ebro",))]),
    ("n:↑; d:↑; k:↑", "n:^; d:^; k:^", [A.Pop("N"), A.Pop("D"), A.Pop("K")]),
    ("t:←world; r:←bracket; m:←pointer", "t:<-world; r:<-bracket; m:<-pointer",
     [assign("T", name("world")), assign("R", name("bracket")), assign("M", name("pointer"))]),
    ("n:∨∧<>", "n:\\//\\<>", [A.Navigate("N", ("son", "dad", "ybro", "ebro"))]),
])
def test_cursor_examples(uni, asc, expected):
    if expected is None:
        with pytest.raises(PtrSyntaxError):
            stmts(uni)
        return
    both(uni, asc, expected)


# -- arithmetic ------------------------------------------------------------------
@pytest.mark.parametrize("uni, asc, expected", [
    ("a:←3.14159", "a:<-3.14159", [assign("A", num(3.14159))]),
    ("a:←v 1 0 1.5", "a:<-v 1 0 1.5", [assign("A", vec(1, 0, 1.5))]),
    ("a:←t 90 10 18.5 0 1.9 2.3", "a:<-t 90 10 18.5 0 1.9 2.3",
     [assign("A", trans(90, 10, 18.5, 0, 1.9, 2.3))]),
    ("a:←2.54\n←10.0\n*", "a:<-2.54\n<-10.0\n*",
     [assign("A", num(2.54)), assign(None, num(10)), op("*")]),
    ("a:←b:", "a:<-b:", [assign("A", reg("B"))]),
    ("a:←o:↑", "a:<-o:^", [assign("A", reg("O", True))]),
    ("a:←@bore", "a:<-@bore", [assign("A", A.RelLoc(name("bore")))]),
    ("a:←|bore", "a:<-|bore", [assign("A", A.AbsLoc(name("bore")))]),
    ("a:←bracket.bore", "a:<-bracket.bore", [assign("A", name("bracket", "bore"))]),
    ("a:↑", "a:^", [A.Pop("A")]),
    ("a:↔", "a:<->", [A.Exchange("A")]),
    ("@handle←a:", "@handle<-a:", [A.Store(A.RelLoc(name("handle")), reg("A"))]),
    ("|handle←a:", "|handle<-a:", [A.Store(A.AbsLoc(name("handle")), reg("A"))]),
    ("handle←a:", "handle<-a:", [A.Store(name("handle"), reg("A"))]),
    ("a:←-3; a:←+.5; a:←1e-3; a:←2.5E2", "a:<--3; a:<-+.5; a:<-1e-3; a:<-2.5E2",
     [assign("A", num(-3)), assign("A", num(0.5)), assign("A", num(0.001)), assign("A", num(250))]),
    ("a:←t 0 180 30 1 3 5; dpart", "a:<-t 0 180 30 1 3 5; dpart",
     [assign("A", trans(0, 180, 30, 1, 3, 5)), op("dpart")]),
    ("a:←n:; a:←n:↑", "a:<-n:; a:<-n:^", [assign("A", reg("N")), assign("A", reg("N", True))]),
])
def test_arithmetic_examples(uni, asc, expected):
    both(uni, asc, expected)


OPERATORS = [("+", "+"), ("-", "-"), ("*", "*"), ("/", "/"), ("cross", "cross"), ("--", "neg"),
             ("inverse", "inverse"), ("magn", "magn"), ("dpart", "dpart"), ("rpart", "rpart"),
             ("vtrans", "vtrans"), ("construct", "construct"), ("xpart", "xpart"),
             ("ypart", "ypart"), ("zpart", "zpart"), ("amove", "amove"), ("dmove", "dmove")]


@pytest.mark.parametrize("text, opname", OPERATORS)
def test_operator_table(text, opname):
    # s:op with a stack named, and alone (the default stack)
    both(f"a:{text}", f"a:{text}", [op(opname, "A")])
    both(f"b:{text}", f"b:{text}", [op(opname, "B")])
    both(text, text, [op(opname)])


def test_motion_and_operator_commands():
    both("free\njoy\nb:amove\na:dmove", "free\njoy\nb:amove\na:dmove",
         [A.Free(), A.Joy(), op("amove", "B"), op("dmove", "A")])


# -- the affixment editor: the BOX/HOLE1/HOLE2/COVER/GASKET edit ---------------------
EDIT_SEQUENCE = """\
new tmp         {{Use TMP as a "bin" for holding the set of holes.}}
d:{a}n:           {{Affixing to TMP}}
p:{a}box          {{Don't keep having to type "BOX"}}
copy hole1
rigid           {{Affix a copy of HOLE1 rigidly to TMP}}
n:{p}             {{Gets HOLE1 off of N: stack, which reverts to TMP.}}
copy hole2      {{Repeat sequence for HOLE2}}
rigid
n:{p}
copy            {{N: points at a copy now}}
d:{a}cover        {{Will merge into COVER}}
merge           {{Perform merge operation}}
kill            {{Kill off copy of TMP, which at this point has no subnodes left}}
n:{p}             {{Get pointer back at TMP}}
d:{a}gasket       {{Will merge TMP onto GASKET}}
merge
kill            {{Kill off TMP, which is now childless.}}
"""


def test_kill_copy_merge_sequence():
    expected = [
        A.New("TMP"), assign("D", reg("N")), assign("P", name("box")),
        A.Copy(name("hole1")), A.Affix("rigid"), A.Pop("N"),
        A.Copy(name("hole2")), A.Affix("rigid"), A.Pop("N"),
        A.Copy(None), assign("D", name("cover")), A.Merge(), A.Kill(None), A.Pop("N"),
        assign("D", name("gasket")), A.Merge(), A.Kill(None),
    ]
    both(EDIT_SEQUENCE.format(a="←", p="↑"), EDIT_SEQUENCE.format(a="<-", p="^"), expected)
    assert len(parse(EDIT_SEQUENCE.format(a="←", p="↑")).comments) == 13


def test_editor_commands_with_specs():
    both("kill bracket.bore; kill n:; copy n:; independent", "kill bracket.bore; kill n:; copy n:; independent",
         [A.Kill(name("bracket", "bore")), A.Kill(reg("N")), A.Copy(reg("N")),
          A.Affix("independent")])


# -- edit --------------------------------------------------------------------------
def test_edit_sequences():
    both("edit @handle\n@handle←t 0 180 0 0 0 0\n", "edit @handle\n@handle<-t 0 180 0 0 0 0\n",
         [A.Edit(A.RelLoc(name("handle"))),
          A.Store(A.RelLoc(name("handle")), trans(0, 180, 0, 0, 0, 0))])
    both("a:←@handle\nedit a:\na:←t 0 180 0 0 0 0\n@handle←a:↑\n",
         "a:<-@handle\nedit a:\na:<-t 0 180 0 0 0 0\n@handle<-a:^\n",
         [assign("A", A.RelLoc(name("handle"))), A.Edit(reg("A")),
          assign("A", trans(0, 180, 0, 0, 0, 0)),
          A.Store(A.RelLoc(name("handle")), reg("A", True))])
    # the value the memo says edit loads into the line editor
    both("@handle←t 0 179.3 1.8 0 0 0.01", "@handle<-t 0 179.3 1.8 0 0 0.01",
         [A.Store(A.RelLoc(name("handle")), trans(0, 179.3, 1.8, 0, 0, 0.01))])
    both("edit |bracket; edit bracket; edit n:", "edit |bracket; edit bracket; edit n:",
         [A.Edit(A.AbsLoc(name("bracket"))), A.Edit(name("bracket")), A.Edit(reg("N"))])


# -- input/output ---------------------------------------------------------------------
def test_io_commands():
    both("n:←world\nal decls.al\n", "n:<-world\nal decls.al\n",
         [assign("N", name("world")), A.Al("decls.al")])
    both("save bracket.json; load bracket.json; al", "save bracket.json; load bracket.json; al",
         [A.Save("bracket.json"), A.Load("bracket.json"), A.Al(None)])
    # quoted names keep spaces and case; bare ones keep case too
    assert stmts('save "My Parts/bracket 1.json"') == (A.Save("My Parts/bracket 1.json"),)
    assert stmts("save Parts/Bracket.JSON") == (A.Save("Parts/Bracket.JSON"),)


# -- mnemonics -------------------------------------------------------------------------
@pytest.mark.parametrize("mnemonic, symbol, ascii_symbol, expected", [
    ("n:getdad", "n:∧", "n:/\\", A.Navigate("N", ("dad",))),
    ("n:getson", "n:∨", "n:\\/", A.Navigate("N", ("son",))),
    ("n:getybro", "n:<", "n:<", A.Navigate("N", ("ybro",))),
    ("n:getebro", "n:>", "n:>", A.Navigate("N", ("ebro",))),
    ("a:pop", "a:↑", "a:^", A.Pop("A")),
    ("a:exch", "a:↔", "a:<->", A.Exchange("A")),
    ("a:neg", "a:--", "a:--", op("neg", "A")),
    ("getdad", "∧", "/\\", A.Navigate(None, ("dad",))),
    ("pop", "↑", "^", A.Pop(None)),
    ("exch", "↔", "<->", A.Exchange(None)),
    ("neg", "--", "--", op("neg")),
])
def test_mnemonics(mnemonic, symbol, ascii_symbol, expected):
    assert stmts(mnemonic) == stmts(symbol) == stmts(ascii_symbol) == (expected,)


def test_mnemonics_chain():
    assert stmts("n:getdad getdad getebro") == stmts("n:∧∧>") == (A.Navigate("N", ("dad", "dad", "ebro")),)


# -- comments, separators, case ----------------------------------------------------------
def test_comments_span_lines_and_hash():
    text = "new bracket {a comment\nover two lines} \nrigid # to the end of the line\n#whole line\nd:←n:"
    p = parse(text)
    assert p.statements == (A.New("BRACKET"), A.Affix("rigid"), assign("D", reg("N")))
    assert [c.text for c in p.comments] == ["{a comment\nover two lines}",
                                            "# to the end of the line", "#whole line"]
    assert [(c.pos.line, c.pos.col) for c in p.comments] == [(1, 13), (3, 7), (4, 1)]


def test_comment_between_statements_on_a_line_and_empty_lines():
    assert stmts("\n\n; ;new a {x} ; rigid;;\n\n") == (A.New("A"), A.Affix("rigid"))
    assert stmts("") == () and stmts("# only a comment") == () and stmts("{ }") == ()


def test_case_does_not_matter():
    assert stmts("NEW Bracket\nN:←BEAM\nA:INVERSE\nD:←N:↑\nRIGID\nMACRO Foo $X = NEW $x") == \
        stmts("new bracket\nn:←beam\na:inverse\nd:←n:↑\nrigid\nmacro foo $x = new $x")
    assert stmts("Set Units CM; HAND Touch Bracket::Bore; Save Parts.JSON") == (
        A.Set("units", "cm"), A.HandTouch("bracket::bore", None), A.Save("Parts.JSON"))


def test_positions_of_statements():
    p = parse("a:←1; b:←2\n  rigid\n")
    assert [(s.pos.line, s.pos.col) for s in p.statements] == [(1, 1), (1, 7), (2, 3)]
    assert p.statements[0].source.pos.col == 4


# -- LANGUAGE.md additions ---------------------------------------------------------------
def test_print_and_show():
    both("print a:\nprint a:↑\nprint v 1 2 3\nprint @bore\nprint 3",
         "print a:\nprint a:^\nprint v 1 2 3\nprint @bore\nprint 3",
         [A.Print(reg("A")), A.Print(reg("A", True)), A.Print(vec(1, 2, 3)),
          A.Print(A.RelLoc(name("bore"))), A.Print(num(3))])
    both("show\nshow n:\nshow bracket.bore", "show\nshow n:\nshow bracket.bore",
         [A.Show(None), A.Show(reg("N")), A.Show(name("bracket", "bore"))])


def test_set():
    assert stmts("set units inches; set units cm; set units mm; set units m") == tuple(
        A.Set("units", u) for u in ("inches", "cm", "mm", "m"))
    assert stmts("set noise 0.01; set seed 7") == (A.Set("noise", num(0.01)), A.Set("seed", num(7)))
    assert stmts("SET SPEED 0.25") == (A.Set("speed", num(0.25)),)


def test_hand_and_scene():
    both("hand touch bracket::bore\nhand touch bracket::bore v 0 0 -1\nhand touch fiducial\n"
         "hand joints 10 -20 30 0 45 90\nhand bend v 1 2 6\nscene",
         "hand touch bracket::bore\nhand touch bracket::bore v 0 0 -1\nhand touch fiducial\n"
         "hand joints 10 -20 30 0 45 90\nhand bend v 1 2 6\nscene",
         [A.HandTouch("bracket::bore", None), A.HandTouch("bracket::bore", vec(0, 0, -1)),
          A.HandTouch("fiducial", None),
          A.HandJoints(tuple(num(x) for x in (10, -20, 30, 0, 45, 90))),
          A.HandBend(vec(1, 2, 6)), A.Scene()])


def test_macro_one_line():
    both("macro dz $d = b:←v 0 0 $d; dmove; ↑", "macro dz $d = b:<-v 0 0 $d; dmove; ^",
         [A.MacroDef("DZ", ("D",), (assign("B", vec(0, 0, par("d"))), op("dmove"), A.Pop(None)))])


def test_macro_block():
    text = "macro touch3 $f $g\n  hand touch $f\n  free\n  a:←|pointer  # a point\n  new $g\nend\n"
    both(text, text.replace("←", "<-"),
         [A.MacroDef("TOUCH3", ("F", "G"), (A.HandTouch(par("f"), None), A.Free(),
                                            assign("A", A.AbsLoc(name("pointer"))),
                                            A.New(par("g"))), block=True)])
    assert stmts("macro nothing\nend") == (A.MacroDef("NOTHING", (), (), block=True),)


def test_macro_calls_and_arguments():
    assert stmts('foo 1 -2.5 bracket.bore "a file.txt" $p') == (
        A.MacroCall("FOO", (num(1), num(-2.5), name("bracket", "bore"), A.Word("a file.txt"),
                            par("p"))),)
    assert stmts("setfid") == (A.MacroCall("SETFID", ()),)


def test_params_everywhere_a_value_may_stand():
    body = stmts("macro m $a $b $c = a:←$a; @$b←t $a 0 0 $c 0 0; kill $b; set noise $c; "
                 "hand joints $a $a $a $a $a $a; save $b")[0].body
    assert body == (assign("A", par("a")),
                    A.Store(A.RelLoc(par("b")), trans(par("a"), 0, 0, par("c"), 0, 0)),
                    A.Kill(par("b")), A.Set("noise", par("c")),
                    A.HandJoints((par("a"),) * 6), A.Save("$b"))


def test_use():
    both("use lib.ptr\nuse \"my lib.ptr\"", "use lib.ptr\nuse \"my lib.ptr\"",
         [A.Use("lib.ptr"), A.Use("my lib.ptr")])


# -- errors: line, column and words ------------------------------------------------------
@pytest.mark.parametrize("text, line, col, words", [
    ("n:←", 1, 4, ["unexpected end of input", "name"]),
    ("a:←v 1 2", 1, 9, ["unexpected end of input", "number"]),
    ("s:amove", 1, 1, ["no register S:"]),
    ("c:∨", 1, 1, ["no register C:"]),
    ("new rigid", 1, 5, ["RIGID", "command word"]),
    ("a:←1\n{ unclosed\nb", 2, 1, ["comment", "never closed"]),
    ("hand joints 1 2 3", 1, 6, ["one number per joint", "six", "or seven", "got 3"]),
    ("set units furlongs", 1, 11, ["inches, cm, mm or m"]),
    ("set colour 3", 1, 5, ["no setting", "colour"]),
    ("n:+", 1, 1, ["stacks A: and B:", "N:"]),
    ("o:↔", 1, 1, ["stacks A: and B:", "O:"]),
    ("a:∧", 1, 1, ["cursor", "A:"]),
    ("macro new = ↑", 1, 7, ["NEW", "command word"]),
    ("macro m $a $a = ↑", 1, 7, ["$A", "twice"]),
    ("a:←1\nb:←2\nn:←bore bore", 3, 9, ["unexpected 'bore'"]),
    ("new a.b", 1, 5, ["cannot contain '.'"]),
    ("hand touch bracket.bore", 1, 12, ["'::'"]),
    ("hand wave", 1, 6, ["no hand action", "wave"]),
    ("bracket.bore", 1, 1, ["not a command or macro"]),
    ("a:←@3", 1, 5, ["unexpected '3'"]),
    ("n:^^>", 1, 4, ["unexpected '^'"]),   # ^ is pop; get father is ∧ or /\
    ("a:<-v 1 2 3 4", 1, 13, ["unexpected '4'"]),
    ("  print", 1, 8, ["unexpected end of input"]),
    ("a:←1 ; €", 1, 8, ["unexpected '€'"]),
    ("a:←1 ; n:←€", 1, 11, ["unexpected '€'"]),
])
def test_syntax_errors(text, line, col, words):
    with pytest.raises(PtrSyntaxError) as info:
        parse(text, "bad.ptr")
    e = info.value
    assert (e.pos.line, e.pos.col) == (line, col), e.render()
    for w in words:
        assert w in e.message, e.message
    rendered = e.render()
    assert rendered.startswith(f"bad.ptr:{line}:{col}: error: ")
