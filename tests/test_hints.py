"""Hints in errors (issue 13): the reference's lexical hints in syntax errors (a:-3, a
Unicode minus, non-ASCII names), and "did you mean" for every word of the language."""
from __future__ import annotations

import pytest

from pointing.lang.checker import check_text
from pointing.lang.errors import PtrSyntaxError
from pointing.lang.lexicon import lexicon
from pointing.lang.parser import parse
from pointing.lang.reference import LEXICAL_HINTS, PTR_SYMBOLS


def syntax_error(text: str) -> PtrSyntaxError:
    with pytest.raises(PtrSyntaxError) as info:
        parse(text, "h.ptr")
    return info.value


# -- the reference's lexical hints ------------------------------------------------
@pytest.mark.parametrize("text,col,reg,num", [
    ("a:-3", 4, "a", "3"), ("b:-3", 4, "b", "3"), ("a: -3", 5, "a", "3"), ("a:-.5", 4, "a", ".5"),
    ("new x; a:-2.5e1", 11, "a", "2.5e1")])
def test_leading_minus_gets_the_references_hint(text, col, reg, num):
    e = syntax_error(text)
    assert (e.pos.line, e.pos.col) == (1, col)
    assert e.hint == LEXICAL_HINTS["leading_minus"].format(reg=reg, REG=reg.upper(), num=num)
    assert f"write {reg}:←-{num}" in e.hint


@pytest.mark.parametrize("text,col,ch", [
    ("a:←−3", 4, "−"), ("a:←v 1 −2 3", 8, "−"), ("a:←–3", 4, "–"), ("a:←3−2", 5, "−"),
    ("a:←t 0 180 0 0 0 —1", 18, "—")])
def test_a_unicode_minus_gets_a_hint(text, col, ch):
    e = syntax_error(text)
    assert (e.pos.line, e.pos.col) == (1, col)
    assert e.hint.startswith(f"{ch} (U+{ord(ch):04X} ") and "ASCII hyphen-minus" in e.hint


@pytest.mark.parametrize("text,col,ch", [
    ("new plaßte", 8, "ß"), ("new ßx", 5, "ß"), ("n:←bracké", 9, "é"), ("new größe", 7, "ö"),
    ("new x\nnew café; rigid", 8, "é")])
def test_a_non_ascii_name_gets_a_hint(text, col, ch):
    e = syntax_error(text)
    assert e.pos.col == col
    assert e.hint == LEXICAL_HINTS["non_ascii_name"].format(
        ch=ch, what=f"U+{ord(ch):04X} " + __import__("unicodedata").name(ch))
    assert "names are ASCII" in e.render()


def test_a_stray_non_ascii_symbol_gets_a_hint_but_the_languages_own_do_not():
    e = syntax_error("a:←3 × 2")
    assert e.hint.startswith("× (U+00D7 MULTIPLICATION SIGN) is not a symbol of PTR")
    e = syntax_error("a:←3; ↑↑")   # ↑ is PTR's own: no lexical hint for it
    assert "is not a symbol of PTR" not in e.hint


def test_the_references_symbols_are_the_grammars():
    lx = lexicon()
    own = {c for t in ("ARROW", "POP", "EXCH", "NAV") for s in lx.spellings[t] for c in s
           if ord(c) > 127}
    assert own == set(PTR_SYMBOLS)


def test_lexical_hints_in_ptr_check():
    problems = check_text("new a\na:←−3\nnew ßx\n", "c.ptr")
    assert [(p.pos.line, p.pos.col) for p in problems] == [(2, 4), (3, 5)]
    assert "ASCII hyphen-minus" in problems[0].hint and "names are ASCII" in problems[1].hint
