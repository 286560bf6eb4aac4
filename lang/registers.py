"""Which register a statement works on when it names none.

The memo: "the name of the last arithmetic stack referred to is remembered,
and will be used as a default"; cursor commands likewise "remember the last
cursor operated on".  The rules, shared by the checker and the interpreter:

* a statement that names a register as its target makes it the default of its
  kind (cursor, or stack for A: and B:) and the *last register named*;
* with no register: a cursor move (∧ ∨ < >) uses the default cursor; an
  operator and ↔ use the default stack; ↑ uses the last register named;
  ``←x`` uses the last register named when ``x`` is a node (a name or a
  cursor), and the default stack when ``x`` can only be a value (a number, a
  literal, ``@node``, ``|node`` or a stack register).

At the start the defaults are N:, A:, and N: as the last register named.
"""
from __future__ import annotations

from dataclasses import dataclass

from . import ast as A


@dataclass(frozen=True, slots=True)
class Defaults:
    cursor: str = "N"
    stack: str = "A"
    last: str = "N"

    def named(self, reg: str) -> "Defaults":
        if reg in A.CURSORS:
            return Defaults(reg, self.stack, reg)
        if reg in "AB":
            return Defaults(self.cursor, reg, reg)
        return Defaults(self.cursor, self.stack, reg)


START = Defaults()


def _is_node_source(src) -> bool:
    return isinstance(src, A.Name) or (isinstance(src, A.Register) and src.reg in A.CURSORS)


def resolve(stmt, d: Defaults) -> tuple[str | None, Defaults]:
    """(register the statement works on, defaults after it); None if it uses no register."""
    target = getattr(stmt, "target", None)
    if not isinstance(stmt, (A.Assign, A.Pop, A.Exchange, A.Navigate, A.Op, A.Fit)):
        return None, d
    if target is not None:
        return target, d.named(target)
    if isinstance(stmt, A.Navigate):
        return d.cursor, d
    if isinstance(stmt, (A.Op, A.Exchange, A.Fit)):  # fit works like an operator
        return d.stack, d
    if isinstance(stmt, A.Pop):
        return d.last, d
    # Assign
    if _is_node_source(stmt.source):
        return d.last, d
    return d.stack, d
