"""A Pygments lexer for PTR (``pygmentize -l ptr FILE``; registered as the ``pygments.lexers``
entry point ``ptr`` in pyproject.toml).

It is :func:`pointing.lang.lexer.tokenize` (the grammar's own terminals), each
kind given a Pygments token type, so the docs, the REPL and any tool that uses
Pygments colour PTR as the parser reads it.
"""
from __future__ import annotations

from pygments.lexer import Lexer
from pygments.token import (Comment, Error, Keyword, Name, Number, Operator, Punctuation, String,
                            Text, Whitespace)

from .lexer import tokenize

__all__ = ["PtrLexer", "TOKEN_TYPES"]

TOKEN_TYPES = {
    "comment": Comment.Multiline, "string": String.Double, "path": String.Other,
    "frame": Name.Constant, "register": Name.Variable, "arrow": Operator, "pop": Operator,
    "exch": Operator, "nav": Operator, "op": Operator, "loc": Operator, "param": Name.Variable.Magic,
    "number": Number.Float, "keyword": Keyword, "literal": Keyword.Type, "name": Name,
    "macro": Name.Function, "sep": Punctuation, "eq": Punctuation, "newline": Whitespace,
    "space": Whitespace, "other": Error,
}


class PtrLexer(Lexer):
    """The PTR command language of the pointing system (Grossman & Taylor, AIM-274)."""

    name = "PTR"
    aliases = ["ptr", "pointing"]
    filenames = ["*.ptr"]
    mimetypes = ["text/x-ptr"]

    def get_tokens_unprocessed(self, text):
        for tok in tokenize(text):
            kind = tok.kind
            ttype = TOKEN_TYPES.get(kind, Text)
            if kind == "op" and tok.text[:1].isalpha():
                ttype = Operator.Word
            yield tok.start, ttype, tok.text
