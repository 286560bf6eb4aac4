"""The words and symbols of PTR, read from the grammar (``grammar/ptr.lark``).

One source of truth for everything that colours, completes or describes PTR
text (the Pygments lexer, the REPL's highlighting, the language server): the
grammar's own terminal definitions, loaded with Lark's grammar reader (no
parser tables are built).  Nothing here is a hand-written copy of a keyword
list, so a word added to the grammar is coloured and completed at once.

:func:`lexicon` returns a :class:`Lexicon`:

* ``patterns``: terminal name → compiled regular expression, exactly the
  grammar's (flags included);
* ``keywords``: the command words (the grammar's word-like string terminals,
  ``new`` … ``end``, without the literal letters ``v`` and ``t``);
* ``literals``: ``v`` and ``t`` (the vector and trans literals);
* ``statement_words``: the words that begin a statement (the first terminal of
  each statement rule, and ``macro``);
* ``spellings``: terminal name → its fixed spellings (``POP`` → ``↑ ^ pop``,
  ``OPNAME`` → ``-- + - * / cross …``), read from the terminal's pattern;
* ``path_words``: the command words whose next word is a file name.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

__all__ = ["Lexicon", "lexicon", "alternatives"]

# Terminals whose pattern is a list of fixed spellings (symbols or mnemonics).
SPELLED = ("ARROW", "POP", "EXCH", "NAV", "OPNAME", "AFFIXHOW")


@dataclass(frozen=True)
class Lexicon:
    patterns: dict          # terminal name → re.Pattern
    keywords: frozenset     # command words, lower case
    literals: frozenset     # 'v', 't'
    statement_words: tuple  # in the grammar's order
    spellings: dict         # terminal name → tuple of spellings
    path_words: tuple = ()  # the command words followed by a file name (save load al use)

    def words_of(self, terminal: str) -> tuple:
        """The word spellings (letters only) of a terminal: OPNAME → cross, neg, …"""
        return tuple(s for s in self.spellings.get(terminal, ()) if s[:1].isalpha())

    def symbols_of(self, terminal: str) -> tuple:
        return tuple(s for s in self.spellings.get(terminal, ()) if not s[:1].isalpha())


def _split_top(pattern: str) -> list[str]:
    """Split a regular expression at its top-level ``|``."""
    parts, depth, cur, i = [], 0, [], 0
    while i < len(pattern):
        c = pattern[i]
        if c == "\\" and i + 1 < len(pattern):
            cur.append(pattern[i:i + 2])
            i += 2
            continue
        if c == "(":
            depth += 1
        elif c == ")":
            depth -= 1
        elif c == "|" and depth == 0:
            parts.append("".join(cur))
            cur = []
            i += 1
            continue
        cur.append(c)
        i += 1
    parts.append("".join(cur))
    return parts


_LOOKAHEAD = re.compile(r"\(\?[!=][^()]*(\([^()]*\)[^()]*)*\)$")
_GROUP = re.compile(r"^\((?:\?:)?(.*)\)$")


def alternatives(pattern: str, strict: bool = True) -> tuple[str, ...]:
    """The fixed spellings a pattern made of alternatives matches.

    ``↑|\\^|pop(?![a-z0-9_.])`` → ``('↑', '^', 'pop')``; a group of words
    ``(cross|neg)(?!…)`` gives each word.  An alternative that is not a fixed
    spelling raises ValueError (``strict``) or is left out."""
    out: list[str] = []
    body = pattern
    m = _GROUP.match(body)
    if m and len(_split_top(body)) == 1 and _balanced(m.group(1)):
        body = m.group(1)
    for alt in _split_top(body):
        alt = _LOOKAHEAD.sub("", alt)
        g = _GROUP.match(alt)
        if g and _balanced(g.group(1)):
            out.extend(alternatives(g.group(1), strict))
            continue
        text = re.sub(r"\\(.)", r"\1", alt)
        if not alt or re.search(r"[][()*+?{}^$.|]", re.sub(r"\\.", "", alt)):
            if strict:
                raise ValueError(f"not a fixed spelling: {alt!r} in {pattern!r}")
            continue
        out.append(text)
    return tuple(dict.fromkeys(out))


def _balanced(s: str) -> bool:
    depth = 0
    i = 0
    while i < len(s):
        if s[i] == "\\":
            i += 2
            continue
        depth += s[i] == "("
        depth -= s[i] == ")"
        if depth < 0:
            return False
        i += 1
    return depth == 0


def _flags(flags) -> int:
    out = 0
    for f in flags:
        out |= {"i": re.I, "m": re.M, "s": re.S, "x": re.X, "u": re.U}.get(f, 0)
    return out


@lru_cache(maxsize=1)
def lexicon() -> Lexicon:
    """The lexicon of the grammar shipped with the package (read once)."""
    from lark import Lark

    text = (resources.files("pointing.grammar") / "ptr.lark").read_text(encoding="utf-8")
    grammar = Lark(text, parser=None, lexer="basic")
    patterns, keywords, literals, spellings = {}, set(), set(), {}
    for t in grammar.terminals:
        p = t.pattern
        if p.type == "str":
            patterns[t.name] = re.compile(re.escape(p.value), _flags(p.flags))
            if p.value.isalpha():
                (literals if len(p.value) == 1 else keywords).add(p.value.lower())
        else:
            patterns[t.name] = re.compile(p.value, _flags(p.flags))
        if t.name in SPELLED:
            spellings[t.name] = alternatives(p.value, strict=False)
    # Which terminals begin a statement: the first symbol of each alternative of the
    # statement rules (_simple) and of the macro rules.
    by_origin: dict = {}
    for r in grammar.rules:
        by_origin.setdefault(r.origin.name, []).append(r.expansion)
    firsts: list[str] = []
    for rule in ("_item", "_simple"):
        for exp in by_origin.get(rule, ()):
            if not exp:
                continue
            sym = exp[0]
            names = [sym.name] if sym.is_term else [e[0].name for e in by_origin.get(sym.name, ())
                                                    if e and e[0].is_term]
            firsts.extend(n for n in names if n not in firsts)
    statement_words: list[str] = []
    for name in firsts:
        p = grammar.get_terminal(name).pattern
        if p.type == "str" and p.value.isalpha() and len(p.value) > 1:
            statement_words.append(p.value.lower())
        elif name == "AFFIXHOW":
            statement_words.extend(spellings[name])
    path_words = []
    for exps in by_origin.values():
        for exp in exps:
            if len(exp) >= 2 and exp[0].is_term and not exp[1].is_term and exp[1].name == "path":
                p = grammar.get_terminal(exp[0].name).pattern
                if p.type == "str" and p.value.isalpha():
                    path_words.append(p.value.lower())
    return Lexicon(patterns, frozenset(keywords), frozenset(literals),
                   tuple(dict.fromkeys(statement_words)), spellings,
                   tuple(dict.fromkeys(path_words)))
