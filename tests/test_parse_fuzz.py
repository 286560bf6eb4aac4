"""Fuzzing the parser: any text gives a Program or a PtrSyntaxError placed inside
the text, never another exception."""
from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from pointing.lang import ast as A
from pointing.lang.errors import PtrSyntaxError
from pointing.lang.parser import parse

# The language's own tokens, in both spellings, and some near misses.
TOKENS = [
    "←", "<-", "↑", "^", "↔", "<->", "∧", "/\\", "∨", "\\/", "<", ">", "--", "-", "+", "*", "/",
    "@", "|", ";", "=", "$", "$p", "$q1", ":", "::", ".", "{", "}", "{ c }", "#", "# c\n", '"',
    '"s t"', "\n", "\n\n", " ", "\t", "\r\n", "\f",
    "a:", "b:", "o:", "n:", "d:", "p:", "r:", "m:", "t:", "k:", "s:", "x:",
    "new", "rigid", "nonrigid", "independent", "kill", "copy", "merge", "free", "joy", "save",
    "load", "al", "use", "edit", "print", "show", "set", "hand", "scene", "macro", "end",
    "v", "t", "pop", "exch", "getdad", "getson", "getybro", "getebro", "cross", "neg", "inverse",
    "magn", "dpart", "rpart", "vtrans", "construct", "xpart", "ypart", "zpart", "amove", "dmove",
    "units", "noise", "seed", "inches", "cm", "touch", "joints", "bend",
    "bracket", "bore", "bracket.bore", "bracket::bore", "setfid", "dz", "x", "world",
    "0", "1", "-.01", "2.54", "1e-3", "1e999", "180", "-", ".", "3.", "e5",
    "lib.ptr", "file name.al", "€", "\x00", "\u2028", "é", "\\",
]

MEMO_LINES = [
    "new bracket", "nonrigid", "d:←bracket", "n:∧∧>", "d:←n:↑", "a:←t 0 180 0 5.1 2 0",
    "a:←2.54; ←10.0; *", "macro dz $d = b:←v 0 0 $d; dmove; ↑", "macro m $a\n new $a\nend",
    "hand touch bracket::bore v 0 0 1", "hand joints 1 2 3 4 5 6", "set noise 0.1",
    "@handle←a:↑", "edit @handle", "al decls.al", "use lib.ptr", "{ a\ncomment }", "# c",
]


def lines_of(text: str) -> list[str]:
    """Lines as the lexer counts them (only \\n ends a line)."""
    return text.split("\n")


def assert_ok(text: str) -> None:
    try:
        program = parse(text, "fuzz.ptr")
    except PtrSyntaxError as e:
        lines = lines_of(text)
        assert 1 <= e.pos.line <= len(lines), (e.pos, e.render())
        assert 1 <= e.pos.col <= len(lines[e.pos.line - 1]) + 1, (e.pos, e.render())
        assert e.pos.file == "fuzz.ptr"
        assert e.message
        e.render()  # rendering never fails
        return
    assert isinstance(program, A.Program)
    for stmt in program.statements:
        assert isinstance(stmt, A.STATEMENT_TYPES)


@settings(max_examples=400, deadline=None)
@given(st.text(max_size=60))
def test_random_text(text):
    assert_ok(text)


@settings(max_examples=600, deadline=None)
@given(st.lists(st.sampled_from(TOKENS), max_size=25),
       st.lists(st.sampled_from(["", " ", "  ", "\n"]), min_size=25, max_size=25))
def test_token_soup(tokens, seps):
    assert_ok("".join(t + s for t, s in zip(tokens, seps)))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from(MEMO_LINES), max_size=6), st.data())
def test_mutated_memo_lines(lines, data):
    text = "\n".join(lines)
    if text:
        i = data.draw(st.integers(0, len(text)))
        j = data.draw(st.integers(i, min(len(text), i + 4)))
        text = text[:i] + data.draw(st.sampled_from(TOKENS + [""])) + text[j:]
    assert_ok(text)
