"""The interactive interpreter: ``ptr`` / ``ptr repl``.

On a terminal it is a full screen in the three regions of the memo's Figure 1:
the affixment editor region (the tree from T:), the arithmetic region (the top
three values of A: and B:) and the terminal region (the last commands, their
output, and the ``*`` prompt).  With standard input from a pipe it reads
statements line by line and prints only their output, so that another program
can drive it.

The pieces, from the bottom up:

* :class:`Feeder` collects input lines until they parse (a ``macro … end``
  block or a ``{`` comment may span lines) or clearly fail;
* :class:`ReplCore` runs statements in a :class:`~pointing.runtime.session.Session`,
  one at a time and all-or-nothing, and writes each one that ran to the
  :mod:`journal <pointing.runtime.journal>`: an interactive motion as the
  ``hand joints …`` that reproduces it, ``edit s:`` as the pops that reproduce
  it, and the arm's motion during a statement that failed as ``hand joints …;
  free``.  It also owns ``edit`` (preloading the line) and the REPL's own
  commands ``help``, ``quit`` and ``exit``;
* :class:`Screen` is the prompt_toolkit application.  Statements run on one
  worker thread, so that jog mode (``free``/``joy`` with nothing queued) can
  take the keyboard while the statement waits for the "stop arm" button;
  the regions are drawn from a :class:`View` taken at safe points (after each
  statement, after each jog step), never while the worker changes the tree;
* :func:`run_pipe` is the plain line-by-line mode; :func:`main` chooses.
"""
from __future__ import annotations

import asyncio
import math
import re
import sys
import threading
from collections import deque
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from pointing.lang import ast as A
from pointing.lang.errors import PtrError, PtrRuntimeError
from pointing.lang.parser import RESERVED, parse
from pointing.lang.values import Trans, fmt_number, rot_x, rot_y, rot_z
from pointing.runtime import journal as J

PROMPT = "* "
CONTINUATION = ". "
REPL_COMMANDS = ("help", "quit", "exit")
LOG_LIMIT = 3000          # lines kept in the terminal region

# Jog steps: (length in the session's units, angle in degrees); + and - walk the ladder.
JOG_STEPS = ((0.001, 0.01), (0.01, 0.1), (0.1, 1.0), (0.5, 2.0), (1.0, 5.0), (2.0, 10.0),
             (5.0, 15.0), (10.0, 30.0))
JOG_DEFAULT = 3


# -- parsing helpers -------------------------------------------------------------
def needs_more(err: PtrError) -> bool:
    """True if a syntax error only says the text stops too soon: read another line."""
    return bool(getattr(err, "incomplete", False))


def _line_starts(text: str) -> list[int]:
    starts = [0]
    for i, ch in enumerate(text):
        if ch == "\n":
            starts.append(i + 1)
    return starts


def statement_texts(program: A.Program, text: str) -> list[tuple[object, str]]:
    """Each top-level statement with its own source text (for the journal).

    A statement's text runs from where it starts to where the next one starts,
    less the separators; it is checked to parse back to the same statement."""
    stmts = program.statements
    starts = _line_starts(text)

    def offset(stmt) -> int | None:
        p = stmt.pos
        if p.line < 1 or p.line > len(starts):
            return None
        return starts[p.line - 1] + max(p.col - 1, 0)

    offs = [offset(s) for s in stmts]
    out = []
    for i, stmt in enumerate(stmts):
        a = offs[i]
        b = next((o for o in offs[i + 1:] if o is not None), len(text))
        piece = text[a:b] if a is not None else ""
        piece = piece.rstrip().rstrip(";").rstrip()
        try:
            ok = parse(piece + "\n", "<journal>").statements == (stmt,)
        except PtrError:
            ok = False
        if not ok:  # pragma: no cover - positions are exact for every statement kind
            piece = _fallback_text(stmt, piece)
        out.append((stmt, piece))
    return out


def _fallback_text(stmt, piece: str) -> str:
    """The canonical text of a statement, if its source slice did not read back."""
    try:
        from pointing.lang.formatter import format_statement
        return format_statement(stmt)
    except Exception:  # pragma: no cover - the formatter prints every statement
        return piece


class Feeder:
    """Lines in, complete programs out (for pipe mode and for replaying a journal).

    Errors carry the line numbers of the whole input: each chunk is parsed with
    as many blank lines before it as lines came before."""

    def __init__(self, name: str):
        self.name = name
        self.lines: list[str] = []
        self.line_no = 0
        self.start = 1

    @property
    def empty(self) -> bool:
        return not self.lines

    def feed(self, line: str):
        """('more', None) | ('ok', (program, text)) | ('error', PtrError)."""
        self.line_no += 1
        if not self.lines:
            self.start = self.line_no
        self.lines.append(line if line.endswith("\n") else line + "\n")
        text = "\n" * (self.start - 1) + "".join(self.lines)
        try:
            program = parse(text, self.name)
        except PtrError as e:
            if needs_more(e):
                return "more", None
            self.lines = []
            return "error", e
        self.lines = []
        return "ok", (program, text)

    def finish(self) -> PtrError | None:
        """At the end of the input: the error of an unfinished chunk, if any."""
        if not self.lines:
            return None
        text = "\n" * (self.start - 1) + "".join(self.lines)
        self.lines = []
        try:
            parse(text, self.name)
        except PtrError as e:
            return e
        return None  # pragma: no cover - a chunk that parses was never left over


def repl_command(text: str) -> tuple[str, str] | None:
    """``help``, ``help WORD``, ``quit``, ``exit`` (the REPL's own, before parsing)."""
    words = text.strip().split()
    if not words or "\n" in text.strip():
        return None
    head = words[0].lower()
    if head in ("quit", "exit") and len(words) == 1:
        return head, ""
    if head == "help" and len(words) <= 2:
        return "help", words[1] if len(words) == 2 else ""
    return None


# -- help ----------------------------------------------------------------------
# topic → (one line for the list, more for 'help TOPIC'); aliases map onto topics.
HELP: dict[str, tuple[str, str]] = {
    "new": ("new NAME — a new node under WORLD, independent, at the identity; N: points at it",
            "new NAME creates a node called NAME and affixes it as an independent subnode of "
            "WORLD at T 0 0 0 0 0 0.  N: is pushed and points at the new node.  Then affix it "
            "to D: with rigid, nonrigid or independent."),
    "rigid": ("rigid / nonrigid / independent — affix N: to D: that way",
              "Affixes the node at N: to the node at D:, keeping its absolute location (the "
              "memo's algorithm, with its cycle check).  The tree marks rigid *, nonrigid +, "
              "independent -.  Teach a location while the node is independent, then affix: "
              "storing |bore← after rigid moves BORE's rigid parent."),
    "kill": ("kill [SPEC] — delete the subtree at SPEC (default N:); K: remembers it",
             "kill deletes the subtree and pushes it on K: (4 deep).  k:↑ brings the last one "
             "back, linked where it was.  WORLD, ARM, POINTER and FIDUCIAL cannot be killed."),
    "copy": ("copy [SPEC] — copy the subtree at SPEC (default N:); N: points at the copy",
             "The copy is independent under WORLD, at the same absolute location."),
    "merge": ("merge — move every subpart of N: to D:, affixed the same way",
              "merge unlinks all subparts of N: and affixes them to D: as they were affixed."),
    "cursor": ("c:←SPEC  c:↑  c:∧ c:∨ c:< c:> — set, pop, move a cursor",
               "Cursors N: D: P: R: M: T: K: are stacks of nodes (4 deep).  c:←spec pushes, c:↑ "
               "pops, c:∧ (father) c:∨ (son) c:< (younger brother) c:> (elder brother) replace "
               "without saving and chain: n:∧∧>.  A command with no cursor uses the last one "
               "named.  N: the node worked on, D: the dad for affixing, P: the root for names, "
               "R: the motion reference, M: the frame that moves, T: the top of the display, "
               "K: killed structures."),
    "stack": ("s:←VALUE  s:↑  s:↔ — push, pop, exchange on A: or B:",
              "A: and B: hold 100 values, O: the last 10 popped.  Values: 3.5, v x y z, "
              "t w θ φ x y z, @node (its XF), |node or node (its absolute location), a:, o:↑.  "
              "The last stack named is the default: a:←2.54; ←10; * leaves 25.4."),
    "store": ("@NODE←VALUE  |NODE←VALUE — store a node's relative (XF) or absolute location",
              "@node←t … sets XF; |node←t … (or node←t …) sets the absolute location with the "
              "memo's algorithm, which moves rigid parents.  WORLD and ARM cannot be stored into."),
    "operators": ("+ - * / cross -- inverse magn dpart rpart vtrans construct xpart ypart zpart",
                  "Operators pop their operands from the default stack (onto O:) and push the "
                  "result: + - * / (scalars, vectors, trans·trans, trans·vector), cross, -- "
                  "(minus), inverse, magn, dpart (displacement), rpart (rotation), vtrans "
                  "(vector → trans), construct (three points → a frame), xpart ypart zpart."),
    "amove": ("s:amove / s:dmove — move M: to R:·S:[0], or by S:[0] in R:'s axes",
              "amove: S:[0] a trans; the arm moves so that abs(M:) = abs(R:)·S:[0].  dmove: "
              "S:[0] a vector (translate M: in R:'s axes) or a trans.  Neither pops.  M: must be "
              "carried by the arm."),
    "free": ("free / joy — hand the arm to the person (jog mode here); Enter is 'stop arm'",
             "With a hand action queued, free/joy carries it out.  With none, the interactive "
             "interpreter opens jog mode: x/X y/Y z/Z move M: along R:'s axes, a/A b/B c/C turn "
             "it about them (about M:'s origin), + and - change the step, Enter stops the arm, "
             "Ctrl-C cancels (the arm goes back).  The journal gets the hand joints that "
             "reproduce where you left the arm."),
    "hand": ("hand touch FRAME [v x y z] | hand joints j1…j6 | hand bend v x y z — the person",
             "The simulated operator: touch a scene frame (scene lists them) with the physical "
             "pointer tip, or move the joints (degrees, d3 in length units); carried out at the "
             "next free/joy.  hand bend bends the pointer at once."),
    "scene": ("scene — list the scene frames (for hand touch)", "Lists each frame and where it is."),
    "set": ("set units inches|cm|mm|m / set noise SIGMA / set seed N",
            "Units convert every location and vector; noise is the pointing noise (one standard "
            "deviation, length units); seed seeds it."),
    "save": ("save FILE / load FILE — the structure at N: to/from a file",
             "save writes the subtree at N: (WORLD for everything); load affixes it independent "
             "under WORLD and pushes N:."),
    "al": ("al [FILE] — AL declarations for the structure at N:", "Without FILE, prints them."),
    "use": ("use FILE — load a library of macro definitions", "Only macro definitions may be in it."),
    "macro": ("macro NAME $p … = stmt; stmt   or   macro NAME $p … (lines) end",
              "Defines a macro; NAME arg … calls it.  $p stands for a number, name or value."),
    "edit": ("edit LHS — put LHS←value into the input line to correct it (interactive)",
             "edit @handle loads the line with @handle←t … (full precision); change it and press "
             "Enter.  edit a: pops A: into the line as a:←… without touching O:.  edit n: loads "
             "n:←NAME.  Not inside macros."),
    "print": ("print VALUE — type a value out in full precision", ""),
    "show": ("show [c: | SPEC] — the display, a cursor (path and saved values), or a node", ""),
    "setfid": ("setfid — calibrate the pointer on the fiducial (free, then ARM⁻¹·FID)",
               "free; a:←arm; inverse; a:←fiducial; *; dpart; vtrans; @pointer←a:↑"),
    "record": ("record — free, then push the pointer's position (a vector) on A:",
               "free; a:←|pointer; dpart.  Three records and construct make a frame."),
    "dx": ("dx D / dy D / dz D — move M: by D along R:'s axis", "dz -.01 = b:←v 0 0 -.01; dmove; ↑"),
    "x": ("x C / y C / z C — move M: along R:'s axis until that coordinate in R: is C", ""),
    "help": ("help [WORD] — this list, or more about WORD (REPL extension)", ""),
    "quit": ("quit / exit (or Ctrl-D) — leave; asks first if there are unsaved changes",
             "REPL extensions.  The journal keeps everything either way."),
    "keys": ("keys — the keys of the interactive interpreter",
             "Enter runs the line (or adds a line to an unfinished macro/comment); Alt-Enter adds "
             "a line; Tab completes commands, macros, nodes, scene frames and files; Up/Down "
             "history; Ctrl-C cancels the line or a running motion; Ctrl-D on an empty line "
             "leaves; PageUp/PageDown scroll the tree.  In jog mode: x/X y/Y z/Z, a/A b/B c/C, "
             "+/-, Enter, Ctrl-C."),
}
HELP_ALIASES = {
    "nonrigid": "rigid", "independent": "rigid", "←": "stack", "<-": "stack", "↑": "stack",
    "^": "stack", "pop": "stack", "↔": "stack", "<->": "stack", "exch": "stack", "a:": "stack",
    "b:": "stack", "o:": "stack", "n:": "cursor", "d:": "cursor", "p:": "cursor", "r:": "cursor",
    "m:": "cursor", "t:": "cursor", "k:": "cursor", "∧": "cursor", "∨": "cursor",
    "getdad": "cursor", "getson": "cursor", "getybro": "cursor", "getebro": "cursor",
    "@": "store", "|": "store", "dmove": "amove", "joy": "free", "load": "save",
    "dy": "dx", "dz": "dx", "y": "x", "z": "x", "exit": "quit", "cursors": "cursor",
    "stacks": "stack", "jog": "free",
}
for _op in ("+", "-", "*", "/", "cross", "--", "neg", "inverse", "magn", "dpart", "rpart", "vtrans",
            "construct", "xpart", "ypart", "zpart"):
    HELP_ALIASES[_op] = "operators"


def help_text(word: str = "", table=None) -> str:
    if not word:
        lines = ["Commands (help WORD tells more; help keys lists the keys):"]
        lines += [f"  {HELP[t][0]}" for t in HELP]
        return "\n".join(lines)
    key = word.lower()
    topic = key if key in HELP else HELP_ALIASES.get(key)
    if topic is not None:
        one, more = HELP[topic]
        return one + ("\n  " + more if more else "")
    mdef = table.get(word) if table is not None else None
    if mdef is not None:
        params = " ".join("$" + p.lower() for p in mdef.params)
        kind = "built-in macro" if table.is_builtin(mdef.name) else "macro"
        head = f"{mdef.name} is a {kind}: {mdef.name.lower()}{(' ' + params) if params else ''}"
        where = f"\n  defined at {mdef.pos}" if mdef.pos.source is not None else ""
        return head + where
    return f"there is no help for {word!r}; help lists the commands"


# -- the value typeout for edit ------------------------------------------------
def typein(value) -> str:
    """A value as the line editor gets it: the typeout, lower case, full precision."""
    return value.typeout().lower()


def _spec_text(spec) -> str:
    if isinstance(spec, A.Name):
        return spec.text.lower()
    if isinstance(spec, A.Register):
        return f"{spec.reg.lower()}:"
    raise PtrRuntimeError(f"edit takes a node, not ${getattr(spec, 'name', '?').lower()}")


def _joint_text(q, metres: float) -> str:
    vals = [math.degrees(float(v)) for v in q]
    vals[2] = float(q[2]) / metres
    return " ".join(fmt_number(v) for v in vals)


# -- what the screen shows -------------------------------------------------------
@dataclass(frozen=True)
class View:
    """The regions' content, taken at a safe point (the worker is not changing the tree)."""
    tree: tuple = ()          # (labels, indent, mark, name, rest, is_n)
    n_line: int = 0
    arith: tuple = ()
    units: str = "inches"
    dirty: bool = False
    queued: int = 0
    names: tuple = ()         # node names for completion (lower case), with dad.son forms
    macros: tuple = ()
    joints: str = ""


_TREE_TEXT = re.compile(r"^( *)([*+\-]?)(\S+)(.*)$")


# -- the core ------------------------------------------------------------------
@dataclass
class _Edit:
    text: str


class ReplCore:
    """Runs statements for either mode and keeps the journal.

    ``jogger(session, stmt)`` (set by the screen) runs jog mode: it returns when the
    person presses Enter, or raises PtrError if they cancel."""

    def __init__(self, session, journal: J.Journal | None = None, base_dir: Path | None = None):
        self.session = session
        self.journal = journal
        self.base_dir = base_dir or Path.cwd()
        self.jogger: Callable | None = None
        self.on_motion: Callable[[], None] | None = None
        self.replaying = False
        self._jogs: list[np.ndarray] = []
        self._edit: _Edit | None = None
        self._pending_edit: _Edit | None = None
        self._queued0 = 0
        self.frames: tuple[str, ...] = ()
        session.jog_hook = self._jog_hook
        session.edit_hook = self._edit_hook
        session.after_motion = self._after_motion
        if session.has_arm:
            try:
                self.frames = tuple(sorted(session.arm.scene_frames()))
            except Exception:  # pragma: no cover - a scene always has frames
                self.frames = ()

    # -- hooks (called while a statement runs) ---------------------------------
    def _after_motion(self) -> None:
        if self.on_motion is not None:
            self.on_motion()

    def _jog_hook(self, session, stmt) -> None:
        word = type(stmt).__name__.lower()
        if not session.has_arm:
            raise PtrRuntimeError(f"{word}: this session has no arm (it was started with --no-arm)",
                                  hint="queue what the person does with hand …, or run without --no-arm")
        if self.jogger is None or self.replaying:
            raise PtrRuntimeError(f"{word}: the operator has nothing to do (no hand action is queued)")
        self.jogger(session, stmt)
        self._jogs.append(np.array(session.arm.q, dtype=float))

    def _edit_hook(self, session, stmt: A.Edit) -> None:
        if stmt.via:
            raise PtrRuntimeError("edit works on the line you type, not inside a macro",
                                  hint="type edit LHS at the prompt")
        if self._edit is not None:
            raise PtrRuntimeError("only one edit per statement: the line holds one")
        lhs = stmt.lhs
        if isinstance(lhs, A.Register):
            reg = lhs.reg
            if reg in "AB":
                stack = session.stacks[reg]
                if not stack:
                    raise PtrRuntimeError(f"{reg}: is empty: there is nothing to edit")
                value = stack.pop()              # popped into the line; O: is not touched
                session.defaults = session.defaults.named(reg)
                self._edit = _Edit(f"{reg.lower()}:←{typein(value)}")
                return
            if reg == "O":
                raise PtrRuntimeError("O: cannot be stored into, so there is no line to edit",
                                      hint="fetch its top with a:←o:↑, then edit a:")
            if reg == "K":
                raise PtrRuntimeError("K: holds killed structures; k:↑ restores the last one")
            node = session.cursor(reg)
            self._edit = _Edit(f"{reg.lower()}:←{self._node_name(node)}")
            return
        if isinstance(lhs, A.RelLoc):
            node = session.node(lhs.spec)
            value, text = node.xf, "@" + _spec_text(lhs.spec)
        elif isinstance(lhs, A.AbsLoc):
            node = session.node(lhs.spec)
            value, text = session.world.abs_loc(node), "|" + _spec_text(lhs.spec)
        elif isinstance(lhs, A.Name):
            node = session.node(lhs)
            value, text = session.world.abs_loc(node), _spec_text(lhs)
        else:
            raise PtrRuntimeError(f"edit takes @node, |node, node or a register, not ${lhs.name.lower()}")
        self._edit = _Edit(f"{text}←{typein(value)}")

    def _node_name(self, node) -> str:
        """The shortest spec that names ``node`` unambiguously from P:."""
        s = self.session
        w = s.world
        if node is w.root:
            return "world"
        chain = []
        n = node
        while n is not None and n is not w.root:
            chain.append(n.pname)
            n = n.dad
        tries = [[node.pname]]
        for anc in chain[1:]:
            tries.append([anc, node.pname])
        tries.append(["WORLD"] + list(reversed(chain)))
        for parts in tries:
            try:
                if w.find(parts, s.cursor("P")) is node:
                    return ".".join(parts).lower()
            except PtrError:
                continue
        raise PtrRuntimeError(f"{w.path(node)} has no name that picks it out alone",
                              hint="move the cursor there with ∧ ∨ < > instead")

    def take_edit(self) -> str | None:
        """The line that the last successful ``edit`` asked for (once)."""
        e, self._pending_edit = self._pending_edit, None
        return e.text if e else None

    # -- running ---------------------------------------------------------------
    def run_statement(self, stmt, text: str) -> None:
        """Run one top-level statement; journal it if it ran.  Raises PtrError.

        What the statement prints is held back until the journal has it, so that a
        program driving the interpreter never sees output of a statement that a
        crash could lose."""
        s = self.session
        q0 = np.array(s.arm.q, dtype=float) if s.has_arm else None
        units0 = s.units
        self._queued0 = len(s.queue)
        self._jogs = []
        self._edit = None
        out, held = s.out, []
        s.out = held.append     # output is released once the statement is in the journal
        try:
            try:
                s.run(stmt, base_dir=self.base_dir)
            finally:
                s.out = out
        except BaseException:
            self._edit = None
            try:
                self._journal_failed(q0, units0)
            finally:
                self._release(out, held)
            raise
        if self._edit is not None:
            self._pending_edit = self._edit
        try:
            self._journal_ran(stmt, text, units0)
        finally:
            self._release(out, held)

    @staticmethod
    def _release(out, held: list) -> None:
        for text in held:
            out(text)

    def _metres(self, units: str) -> float:
        from pointing.lang.model_io import UNIT_METRES
        return UNIT_METRES[units]

    def _journal_ran(self, stmt, text: str, units0: str) -> None:
        if self.journal is None or self.replaying:
            return
        lines = []
        m = self._metres(units0)
        word = "statement"
        if isinstance(stmt, (A.Free, A.Joy)):
            word = type(stmt).__name__.lower()
        if self._jogs and self._queues_hand(stmt):
            flat = self._expanded_with_jogs(stmt, text, m)
            if flat is not None:
                self._write(flat)
                return
            self.session.warn(PtrError(
                f"{stmt.name} queues hand actions itself; the journal's replay of its jog may "
                "differ (see docs/repl.md)", stmt.pos, severity="warning"))
            lines.append("# warning: this macro queues hand actions itself; replay may differ")
        for q in self._jogs:
            lines.append(f"hand joints {_joint_text(q, m)}  # where the person left the arm "
                         f"(jog), for the {word} below")
        if isinstance(stmt, A.Edit):
            lines += self._edit_journal(stmt, text)
        else:
            lines.append(text)
        self._write(lines)

    def _write(self, lines: list[str]) -> None:
        try:
            self.journal.write(lines)
        except (OSError, ValueError) as e:  # disk full, file gone: say so, keep working
            self.session.warn(PtrError(
                f"cannot write the journal {self.journal.path}: {getattr(e, 'strerror', None) or e}; "
                "what just ran is not in it", severity="warning",
                hint="save your work (save FILE) before anything else"))

    def _edit_journal(self, stmt: A.Edit, text: str) -> list[str]:
        lhs = stmt.lhs
        if not (isinstance(lhs, A.Register) and lhs.reg in "AB"):
            return [f"# {text}  (loaded the line; changed nothing)"]
        r = lhs.reg.lower()
        s = self.session
        out = [f"# {text}  (popped {r}: into the line, O: untouched):", f"{r}:↑", "o:↑"]
        # Make the register the last one named again, as the edit left it.
        if len(s.stacks[lhs.reg]) >= 2:
            out += [f"{r}:↔", f"{r}:↔"]
        elif s.stacks["O"]:
            out += [f"{r}:←o:↑", f"{r}:↑"]
        return out

    def _expanded_with_jogs(self, stmt, text: str, metres: float) -> list[str] | None:
        """A macro call that queues hand actions itself and also jogged: its expansion,
        with each jog's ``hand joints`` just before the free it answered (a hand joints
        queued before the call would be taken by the macro's first free instead)."""
        try:
            from pointing.lang.formatter import format_statement
            prims = self.session.expander.expand(stmt, self.base_dir)
        except Exception:  # pragma: no cover - it expanded a moment ago
            return None
        out = [f"# {text}  (written out: the macro queues hand actions itself, and jogged)"]
        queued = self._queued0
        jogs = iter(self._jogs)
        for p in prims:
            if isinstance(p, (A.HandTouch, A.HandJoints)):
                queued += 1
            elif isinstance(p, (A.Free, A.Joy)):
                if queued:
                    queued -= 1
                else:
                    q = next(jogs, None)
                    if q is None:  # pragma: no cover - the same expansion ran
                        return None
                    out.append(f"hand joints {_joint_text(q, metres)}  # where the person "
                               f"left the arm (jog)")
            try:
                out.append(format_statement(p))
            except Exception:  # pragma: no cover
                return None
        if next(jogs, None) is not None:  # pragma: no cover
            return None
        return out

    def _queues_hand(self, stmt, seen=None) -> bool:
        if not isinstance(stmt, A.MacroCall):
            return False
        seen = seen or set()
        if stmt.name in seen:
            return False
        seen.add(stmt.name)
        mdef = self.session.table.get(stmt.name)
        if mdef is None:
            return False
        for b in mdef.body:
            if isinstance(b, (A.HandTouch, A.HandJoints)) or self._queues_hand(b, seen):
                return True
        return False

    def _journal_failed(self, q0, units0: str) -> None:
        """A failed statement changed nothing, except where the arm is: journal that."""
        s = self.session
        if self.journal is None or self.replaying or q0 is None:
            return
        q1 = np.array(s.arm.q, dtype=float)
        if np.array_equal(q0, q1):
            return
        m = self._metres(units0)
        lines = ["# the arm moved during a statement that failed; these put it where it was left"]
        queued = list(s.queue)  # as the failed statement left it (restored)
        lines += ["free  # carry out a queued hand action, as the failed statement did"] * len(queued)
        lines += [f"hand joints {_joint_text(q1, m)}", "free"]
        for act in queued:
            lines.append(self._action_text(act, m))
        self._write(lines)

    @staticmethod
    def _action_text(act, metres: float) -> str:
        if act.kind == "touch":
            off = np.asarray(act.offset_m if act.offset_m is not None else np.zeros(3)) / metres
            tail = "" if not np.any(off) else " v " + " ".join(fmt_number(v) for v in off)
            return f"hand touch {act.frame}{tail}"
        return f"hand joints {_joint_text(act.q, metres)}"

    # -- feeding lines ---------------------------------------------------------
    def feed_line(self, feeder: "Feeder", line: str, on_error: Callable[[PtrError], None], *,
                  rest_after_error: bool) -> tuple[int, int]:
        """Feed one line; run each statement it completes.  (statements run, errors).
        After an error the rest of the line runs only if ``rest_after_error``."""
        kind, got = feeder.feed(line)
        if kind == "error":
            on_error(got)
            return 0, 1
        ran = errors = 0
        if kind == "ok":
            for stmt, piece in statement_texts(*got):
                try:
                    self.run_statement(stmt, piece)
                    ran += 1
                except PtrError as e:
                    errors += 1
                    on_error(e)
                    if not rest_after_error:
                        break
        return ran, errors

    # -- replay ----------------------------------------------------------------
    def replay(self, text: str, name: str, on_error: Callable[[PtrError], None]) -> tuple[int, int]:
        """Run a journal (nothing is journaled again); (statements run, errors)."""
        s = self.session
        out, warn, interactive = s.out, s.warn, s.interactive
        s.out = lambda t: None
        s.warn = lambda e: None
        s.interactive = False
        self.replaying = True
        ran = errors = 0
        feeder = Feeder(name)
        try:
            for line in text.splitlines(keepends=True):
                r, e = self.feed_line(feeder, line, on_error, rest_after_error=True)
                ran, errors = ran + r, errors + e
            err = feeder.finish()
            if err is not None:
                errors += 1
                on_error(err)
        finally:
            s.out, s.warn, s.interactive = out, warn, interactive
            self.replaying = False
            self._pending_edit = None
        return ran, errors

    # -- the regions -----------------------------------------------------------
    def view(self) -> View:
        from pointing.runtime.display import arithmetic_region, tree_lines
        s = self.session
        rows = []
        n_line = 0
        try:
            lines = tree_lines(s)
        except PtrError:  # pragma: no cover - T: always points somewhere
            lines = []
        for i, (lab, text) in enumerate(lines):
            m = _TREE_TEXT.match(text)
            indent, mark, name, rest = m.groups() if m else ("", "", text, "")
            is_n = "N:" in lab
            if is_n:
                n_line = i
            rows.append((lab, indent, mark, name, rest, is_n))
        names = set()
        w = s.world
        for node, _ in w.walk(w.root):
            names.add(node.pname.lower())
            if node.dad is not None and node.dad is not w.root:
                names.add(f"{node.dad.pname.lower()}.{node.pname.lower()}")
        joints = ""
        if s.has_arm:
            q = s.arm.q
            u = s.joints_user(q)
            joints = (f"θ1 {u[0]:.2f}  θ2 {u[1]:.2f}  d3 {u[2]:.3f}  θ4 {u[3]:.2f}  "
                      f"θ5 {u[4]:.2f}  θ6 {u[5]:.2f}")
        return View(tuple(rows), n_line, tuple(arithmetic_region(s)), s.units, s.dirty,
                    len(s.queue), tuple(sorted(names)),
                    tuple(n.lower() for n in s.table.names()), joints)


# -- highlighting and completion -------------------------------------------------
_TOKEN = re.compile(r"""
  (?P<comment>\{[^}]*\}?|\#[^\n]*)
| (?P<string>"[^"\n]*"?)
| (?P<frame>[a-z_][a-z0-9_]*(?:::[a-z_][a-z0-9_]*)+)
| (?P<register>[a-z]:(?!:))
| (?P<exch>↔|<->)
| (?P<arrow>←|<-)
| (?P<pop>↑|\^)
| (?P<number>[+-]?(?:\d+\.?\d*|\.\d+)(?:e[+-]?\d+)?)
| (?P<nav>∧|∨|/\\|\\/|<|>)
| (?P<op>--|[-+*/])
| (?P<loc>[@|])
| (?P<param>\$[a-z][a-z0-9_]*)
| (?P<word>[a-z][a-z0-9_]*(?:\.[a-z][a-z0-9_]*)*)
| (?P<sep>;)
| (?P<newline>\n)
| (?P<space>[ \t\r\f]+)
| (?P<other>.)
""", re.I | re.X)

KEYWORDS = frozenset(RESERVED - {"v", "t"}) | {"end"}
STATEMENT_WORDS = ("new", "rigid", "nonrigid", "independent", "kill", "copy", "merge", "free",
                   "joy", "save", "load", "al", "use", "edit", "print", "show", "set", "hand",
                   "scene", "macro")
PATH_WORDS = ("save", "load", "al", "use")
_PATH_TOKEN = re.compile(r"[^\s;{}#\"]+")


def tokens(text: str) -> list[tuple[str, str]]:
    """(class, text) tokens of PTR text, for highlighting and completion only.

    Words are classed as keyword, literal (v, t) or name; the word after save,
    load, al and use is a path.  This is not the grammar: it never fails."""
    out = []
    i = 0
    expect_path = False
    while i < len(text):
        if expect_path:
            m = re.compile(r"[ \t]+").match(text, i)
            if m:
                out.append(("space", m.group()))
                i = m.end()
                continue
            m = _PATH_TOKEN.match(text, i)
            expect_path = False
            if m and text[i] != '"':
                out.append(("path", m.group()))
                i = m.end()
                continue
        m = _TOKEN.match(text, i)
        kind = m.lastgroup
        tok = m.group()
        if kind == "word":
            low = tok.lower()
            if low in KEYWORDS:
                kind = "keyword"
                expect_path = low in PATH_WORDS
            elif low in ("v", "t"):
                kind = "literal"
            else:
                kind = "name"
        out.append((kind, tok))
        i = m.end()
    return out


STYLE_OF = {
    "comment": "class:pt.comment", "string": "class:pt.string", "path": "class:pt.string",
    "frame": "class:pt.frame", "register": "class:pt.register", "arrow": "class:pt.arrow",
    "exch": "class:pt.arrow", "pop": "class:pt.arrow", "number": "class:pt.number",
    "nav": "class:pt.op", "op": "class:pt.op", "loc": "class:pt.loc", "param": "class:pt.param",
    "keyword": "class:pt.keyword", "literal": "class:pt.literal", "name": "class:pt.name",
    "macro": "class:pt.macro", "sep": "", "space": "", "newline": "", "other": "class:pt.other",
}


def highlight(text: str, macros: Iterable[str] = ()) -> list[list[tuple[str, str]]]:
    """Style fragments per line (a ``{`` comment may span lines)."""
    macros = set(macros)
    lines: list[list[tuple[str, str]]] = [[]]
    first = True
    for kind, tok in tokens(text):
        if kind == "name" and tok.lower() in macros:
            kind = "macro"
        if kind == "name" and first and tok.lower() in REPL_COMMANDS:
            kind = "keyword"
        if kind not in ("space", "comment", "newline"):
            first = kind == "sep"
        if kind == "newline":
            first = True
        style = STYLE_OF.get(kind, "")
        parts = tok.split("\n")
        for j, part in enumerate(parts):
            if j:
                lines.append([])
            if part:
                lines[-1].append((style, part))
    return lines


def make_lexer(get_macros: Callable[[], Iterable[str]]):
    from prompt_toolkit.lexers import Lexer

    class PtrLexer(Lexer):
        """Highlights PTR by simple token classes (see :func:`tokens`)."""

        def lex_document(self, document):
            lines = highlight(document.text, get_macros())

            def get_line(n: int):
                return lines[n] if n < len(lines) else []
            return get_line

    return PtrLexer()


def make_completer(get_view: Callable[[], View], get_frames: Callable[[], tuple]):
    from prompt_toolkit.completion import Completer, Completion, PathCompleter
    from prompt_toolkit.document import Document

    paths = PathCompleter(expanduser=True)

    class PtrCompleter(Completer):
        """Commands and macros at the start of a statement; nodes after @ | ← kill copy
        show edit; scene frames after hand touch; files after save load al use."""

        def get_completions(self, document, complete_event):
            before = document.text_before_cursor
            stmt = re.split(r"[;\n]", before)[-1]
            m = re.search(r"[A-Za-z0-9_.:$~/\-]*$", stmt)
            word = m.group(0)
            head = stmt[: m.start()]
            toks = [(k, t) for k, t in tokens(head) if k not in ("space", "comment", "newline")]
            view = get_view()
            first = toks[0][1].lower() if toks else ""

            def offer(cands, meta):
                low = word.lower()
                for c in cands:
                    if c.lower().startswith(low) and c.lower() != low:
                        yield Completion(c, start_position=-len(word), display_meta=meta)

            if first in PATH_WORDS and len(toks) == 1:
                yield from paths.get_completions(Document(word, len(word)), complete_event)
                return
            if not toks:
                if ":" in word:
                    return
                yield from offer(STATEMENT_WORDS, "command")
                yield from offer(view.macros, "macro")
                yield from offer(REPL_COMMANDS, "REPL")
                return
            last_kind, last = toks[-1]
            if first == "hand":
                if len(toks) == 1:
                    yield from offer(("touch", "joints", "bend"), "hand action")
                elif len(toks) == 2 and toks[1][1].lower() == "touch":
                    yield from offer(get_frames(), "scene frame")
                return
            if first == "set":
                if len(toks) == 1:
                    yield from offer(("units", "noise", "seed"), "setting")
                elif len(toks) == 2 and toks[1][1].lower() == "units":
                    yield from offer(("inches", "cm", "mm", "m"), "unit")
                return
            if first == "help" and len(toks) == 1:
                yield from offer(sorted(HELP), "help")
                return
            if last_kind in ("loc", "arrow") or (len(toks) == 1 and first in ("kill", "copy", "show", "edit")):
                yield from offer(view.names, "node")

    return PtrCompleter()


# -- the full screen ------------------------------------------------------------
@dataclass
class _Jog:
    word: str
    q_start: np.ndarray
    done: threading.Event = field(default_factory=threading.Event)
    cancelled: bool = False
    message: str = ""
    moves: int = 0


class _CancellableArm:
    """The arm, with Ctrl-C stopping a statement at its next motion."""

    def __init__(self, arm, cancel: threading.Event):
        self._arm = arm
        self._cancel = cancel

    def __getattr__(self, name):
        return getattr(self._arm, name)

    def _check(self):
        if self._cancel.is_set():
            raise PtrRuntimeError("interrupted (Ctrl-C): the arm did not make this motion")

    def move_to_pose(self, pose):
        self._check()
        return self._arm.move_to_pose(pose)

    def move_to_q(self, q):
        self._check()
        return self._arm.move_to_q(q)


STYLE = {
    "title": "reverse bold",
    "status": "reverse",
    "tree.label": "bold ansicyan",
    "tree.n": "bold",
    "tree.mark": "ansiyellow bold",
    "tree.name": "bold",
    "tree.at": "",
    "arith": "",
    "log.echo": "",
    "log.error": "ansired",
    "log.warning": "ansimagenta",
    "log.note": "ansibrightblack",
    "jog": "bg:ansiyellow ansiblack",
    "jog.error": "bg:ansiyellow ansired bold",
    "confirm": "bg:ansired ansiwhite bold",
    "prompt": "bold",
    "pt.comment": "ansibrightblack italic",
    "pt.string": "ansigreen",
    "pt.frame": "ansigreen",
    "pt.register": "ansicyan bold",
    "pt.arrow": "ansiyellow bold",
    "pt.number": "ansiblue",
    "pt.op": "ansiyellow",
    "pt.loc": "ansiyellow",
    "pt.param": "ansimagenta",
    "pt.keyword": "bold",
    "pt.literal": "ansiblue bold",
    "pt.name": "",
    "pt.macro": "ansimagenta bold",
    "pt.other": "ansired",
}


class Screen:
    """The prompt_toolkit application: Figure 1's three regions, the input line,
    jog mode, and the worker thread that runs statements."""

    def __init__(self, core: ReplCore, *, input=None, output=None, history=None,
                 full_screen: bool = True):
        from prompt_toolkit.application import Application
        from prompt_toolkit.buffer import Buffer
        from prompt_toolkit.data_structures import Point
        from prompt_toolkit.filters import Condition
        from prompt_toolkit.history import InMemoryHistory
        from prompt_toolkit.layout import (ConditionalContainer, Float, FloatContainer, HSplit,
                                           Layout, ScrollOffsets, Window)
        from prompt_toolkit.layout.controls import BufferControl, FormattedTextControl
        from prompt_toolkit.layout.dimension import Dimension as D
        from prompt_toolkit.layout.menus import CompletionsMenu
        from prompt_toolkit.styles import Style

        self.core = core
        s = core.session
        self.cancel = threading.Event()
        if s.has_arm and not isinstance(s.arm, _CancellableArm):
            s.arm = _CancellableArm(s.arm, self.cancel)
        s.out = self._out
        s.warn = self._warn
        s.interactive = True
        core.jogger = self._jog_wait
        core.on_motion = self._refresh_from_worker
        self.log: list[tuple[str, str]] = []
        self.pending: deque = deque()
        self.busy = False
        self.jog: _Jog | None = None
        self.jog_level = JOG_DEFAULT
        self.confirm: str | None = None
        self.accepted = 0
        self.tree_scroll: int | None = None
        self.exit_status = 0
        self.view = core.view()
        self._tree_drawn = self.view         # what the regions last drew
        self._log_drawn = 0
        self.loop: asyncio.AbstractEventLoop | None = None
        self.executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="ptr-worker")

        self.buffer = Buffer(multiline=True, history=history or InMemoryHistory(),
                             completer=make_completer(lambda: self.view, lambda: core.frames),
                             complete_while_typing=False, name="input")
        jogging = Condition(lambda: self.jog is not None)
        confirming = Condition(lambda: self.confirm is not None)

        def region_title(text_fn):
            return Window(FormattedTextControl(text_fn), height=1, style="class:title")

        self.tree_window = Window(
            FormattedTextControl(self._tree_fragments, show_cursor=False,
                                 get_cursor_position=lambda: Point(0, self._tree_focus(drawn=True))),
            height=D(min=3, weight=3), wrap_lines=False,
            scroll_offsets=ScrollOffsets(top=1, bottom=1))
        arith_window = Window(FormattedTextControl(self._arith_fragments, show_cursor=False),
                              height=lambda: D.exact(max(len(self.view.arith), 1)),
                              style="class:arith")
        self.log_window = Window(
            FormattedTextControl(self._log_fragments, show_cursor=False,
                                 get_cursor_position=lambda: Point(0, max(self._log_drawn - 1, 0))),
            height=D(min=3, weight=2), wrap_lines=True)
        jog_window = ConditionalContainer(
            Window(FormattedTextControl(self._jog_fragments), height=D.exact(3), style="class:jog"),
            filter=jogging)
        confirm_window = ConditionalContainer(
            Window(FormattedTextControl(self._confirm_fragments), height=1, style="class:confirm"),
            filter=confirming)
        self.input_window = Window(
            BufferControl(self.buffer, lexer=make_lexer(lambda: self.view.macros)),
            height=D(min=1, max=8), dont_extend_height=True,
            get_line_prefix=lambda n, wrap: [("class:prompt", PROMPT if n == 0 else CONTINUATION)])
        body = HSplit([
            region_title(self._affix_title), self.tree_window,
            region_title(lambda: " ARITHMETIC SECTION"), arith_window,
            region_title(lambda: " TERMINAL"), self.log_window,
            jog_window, confirm_window, self.input_window,
            Window(FormattedTextControl(self._status_fragments), height=1, style="class:status"),
        ])
        root = FloatContainer(body, floats=[Float(xcursor=True, ycursor=True,
                                                  content=CompletionsMenu(max_height=8))])
        self.app = Application(layout=Layout(root, focused_element=self.input_window),
                               key_bindings=self._bindings(jogging, confirming),
                               style=Style.from_dict(STYLE), full_screen=full_screen,
                               input=input, output=output, mouse_support=False)

    # -- regions ---------------------------------------------------------------
    def _affix_title(self):
        return f" AFFIXMENT EDITOR  (lengths in {self.view.units}, angles in degrees)"

    def _tree_focus(self, drawn: bool = False) -> int:
        """The tree line to keep in sight: N:'s, unless the person scrolled.  With
        ``drawn``, of the view last drawn (the worker may have replaced it since)."""
        v = self._tree_drawn if drawn else self.view
        if self.tree_scroll is not None:
            return min(max(self.tree_scroll, 0), max(len(v.tree) - 1, 0))
        return min(v.n_line, max(len(v.tree) - 1, 0))

    def _tree_fragments(self):
        from pointing.runtime.display import MARGIN
        out = []
        self._tree_drawn = v = self.view
        for lab, indent, mark, name, rest, is_n in v.tree:
            line_style = "class:tree.n" if is_n else ""
            out.append(("class:tree.label", f"{lab:<{MARGIN}}"))
            out.append((line_style, indent))
            if mark:
                out.append(("class:tree.mark", mark))
            out.append(("class:tree.name " + line_style, name))
            out.append(("class:tree.at " + line_style, rest))
            out.append(("", "\n"))
        return out[:-1] if out else []

    def tree_text(self) -> list[str]:
        """The affixment region as plain lines (for tests and for reading)."""
        from pointing.runtime.display import MARGIN
        return [f"{lab:<{MARGIN}}{indent}{mark}{name}{rest}"
                for lab, indent, mark, name, rest, _ in self.view.tree]

    def _arith_fragments(self):
        return [("", "\n".join(self.view.arith))]

    def arith_text(self) -> list[str]:
        return list(self.view.arith)

    def _log_fragments(self):
        out = []
        lines = list(self.log)
        self._log_drawn = len(lines)
        for style, line in lines:
            out.append((style, line))
            out.append(("", "\n"))
        return out[:-1] if out else []

    def log_text(self) -> list[str]:
        return [line for _, line in list(self.log)]

    def _jog_fragments(self):
        j = self.jog
        if j is None:
            return []
        s = self.core.session
        length, angle = JOG_STEPS[self.jog_level]
        try:
            m, r = s.cursor("M").pname, s.cursor("R").pname
        except PtrError:  # pragma: no cover
            m, r = "ARM", "WORLD"
        steps = f"{j.moves} step{'s' if j.moves != 1 else ''}"
        lines = [
            ("", f" JOG ({j.word}): M: {m} along/about R: {r}'s axes   step {fmt_number(length)} "
                 f"{self.view.units} / {fmt_number(angle)}°   {steps}\n"),
            ("", " x/X y/Y z/Z move −/+   a/A b/B c/C turn −/+   +/- step   Enter: stop arm   "
                 "Ctrl-C: cancel\n"),
            ("class:jog.error", f" {j.message}") if j.message else ("", f" joints {self.view.joints}"),
        ]
        return lines

    def _confirm_fragments(self):
        path = self.core.journal.path if self.core.journal else None
        where = " (the journal has them)" if path else ""
        return [("", f" Unsaved changes since the last save{where}. Leave anyway? y/n ")]

    def _status_fragments(self):
        v = self.view
        bits = []
        if self.core.journal is not None:
            bits.append(f"journal {self.core.journal.path}")
        else:
            bits.append("no journal")
        bits.append(f"units {v.units}")
        if v.queued:
            bits.append(f"{v.queued} hand action{'s' if v.queued != 1 else ''} queued")
        if v.dirty:
            bits.append("unsaved changes")
        if self.busy and self.jog is None:
            bits.append("running…")
        bits.append("help · Tab completes · Ctrl-D leaves")
        return [("", " " + " | ".join(bits))]

    # -- output (any thread) ---------------------------------------------------
    def _add_log(self, style: str, text: str) -> None:
        for line in text.split("\n"):
            self.log.append((style, line))
        if len(self.log) > LOG_LIMIT:
            del self.log[: len(self.log) - LOG_LIMIT]
        self.app.invalidate()

    def _out(self, text: str) -> None:
        self._add_log("", text)

    def _warn(self, e: PtrError) -> None:
        self._add_log("class:log.warning", e.render())

    def _error(self, e: PtrError) -> None:
        self._add_log("class:log.error", e.render())

    def note(self, text: str) -> None:
        self._add_log("class:log.note", text)

    def _refresh_from_worker(self) -> None:
        self.view = self.core.view()
        self.app.invalidate()

    # -- keys ------------------------------------------------------------------
    def _bindings(self, jogging, confirming):
        from prompt_toolkit.filters import has_completions
        from prompt_toolkit.key_binding import ConditionalKeyBindings, KeyBindings, merge_key_bindings
        from prompt_toolkit.key_binding.defaults import load_key_bindings
        from prompt_toolkit.keys import Keys

        editing = ~jogging & ~confirming
        kb = KeyBindings()

        @kb.add("enter", filter=editing)
        def _(event):
            self._accept()

        @kb.add("escape", "enter", filter=editing)
        def _(event):
            self.buffer.insert_text("\n")

        @kb.add("tab", filter=editing)
        def _(event):
            b = self.buffer
            if b.complete_state:
                b.complete_next()
            else:
                b.start_completion(insert_common_part=True)

        @kb.add("s-tab", filter=editing & has_completions)
        def _(event):
            self.buffer.complete_previous()

        @kb.add("c-c")
        def _(event):
            self._interrupt()

        @kb.add("c-d", filter=editing)
        def _(event):
            if self.buffer.text:
                self.buffer.delete()
            elif self.busy:
                self.pending.append(("cmd", ("quit", "")))
            else:
                self._request_quit()

        @kb.add("pageup", filter=~confirming)
        def _(event):
            self.tree_scroll = self._tree_focus() - max(self._tree_height() - 2, 1)

        @kb.add("pagedown", filter=~confirming)
        def _(event):
            self.tree_scroll = self._tree_focus() + max(self._tree_height() - 2, 1)

        # Jog mode: the keys move the arm; everything else is ignored.
        for key, kind, axis, sign in (("x", "move", 0, -1), ("X", "move", 0, 1),
                                      ("y", "move", 1, -1), ("Y", "move", 1, 1),
                                      ("z", "move", 2, -1), ("Z", "move", 2, 1),
                                      ("a", "turn", 0, -1), ("A", "turn", 0, 1),
                                      ("b", "turn", 1, -1), ("B", "turn", 1, 1),
                                      ("c", "turn", 2, -1), ("C", "turn", 2, 1)):
            def handler(event, kind=kind, axis=axis, sign=sign):
                self.jog_step(kind, axis, sign)
            kb.add(key, filter=jogging)(handler)

        @kb.add("+", filter=jogging)
        @kb.add("=", filter=jogging)
        def _(event):
            self.jog_level = min(self.jog_level + 1, len(JOG_STEPS) - 1)

        @kb.add("-", filter=jogging)
        @kb.add("_", filter=jogging)
        def _(event):
            self.jog_level = max(self.jog_level - 1, 0)

        @kb.add("enter", filter=jogging)
        def _(event):
            self.jog_stop()

        @kb.add(Keys.Any, filter=jogging)
        def _(event):
            pass

        @kb.add("y", filter=confirming)
        @kb.add("Y", filter=confirming)
        def _(event):
            self.confirm = None
            self._leave()

        @kb.add("n", filter=confirming)
        @kb.add("N", filter=confirming)
        @kb.add("escape", filter=confirming)
        @kb.add("enter", filter=confirming)
        def _(event):
            self.confirm = None
            self.note("(staying)")

        @kb.add(Keys.Any, filter=confirming)
        def _(event):
            pass

        return merge_key_bindings([ConditionalKeyBindings(load_key_bindings(), editing), kb])

    def _tree_height(self) -> int:
        info = self.tree_window.render_info
        return info.window_height if info is not None else 10

    # -- the input line --------------------------------------------------------
    def _echo(self, text: str) -> None:
        lines = text.rstrip("\n").split("\n")
        self._add_log("class:log.echo", "\n".join(
            (PROMPT if i == 0 else CONTINUATION) + line for i, line in enumerate(lines)))

    def _accept(self) -> None:
        text = self.buffer.text
        if not text.strip():
            self.buffer.reset()
            return
        cmd = repl_command(text)
        if cmd is None and not self.busy:
            try:
                parse(text, "<input>")
            except PtrError as e:
                if needs_more(e):
                    self.buffer.insert_text("\n")
                    return
        self._echo(text)
        self.buffer.append_to_history()
        self.buffer.reset()
        self.accepted += 1
        self.tree_scroll = None
        self.pending.append(("cmd", cmd) if cmd else ("run", text))
        if not self.busy:
            self.busy = True
            self.app.create_background_task(self._drain())

    async def _drain(self) -> None:
        loop = asyncio.get_running_loop()
        try:
            while self.pending:
                kind, item = self.pending.popleft()
                if kind == "cmd":
                    if self._repl_command(*item):
                        self.pending.clear()
                        return
                    continue
                self.cancel.clear()
                result = await loop.run_in_executor(self.executor, self._work, item)
                if isinstance(result, tuple):          # ('more', text): give it back
                    if not self.buffer.text:
                        self.buffer.text = result[1].rstrip("\n") + "\n"
                        self.buffer.cursor_position = len(self.buffer.text)
                elif result:
                    if self.buffer.text:
                        self.buffer.append_to_history()
                    self.buffer.text = result
                    self.buffer.cursor_position = len(result)
                self.app.invalidate()
        except Exception as e:  # a bug: show it, keep the screen
            self.pending.clear()
            self._error(PtrError(f"internal error: {type(e).__name__}: {e}",
                                 hint="please report this; the journal has what ran"))
        finally:
            self.busy = False
            self.app.invalidate()

    def _work(self, text: str):
        """Run one accepted entry (on the worker thread)."""
        core = self.core
        try:
            program = parse(text, "<input>")
        except PtrError as e:
            if needs_more(e):
                return ("more", text)
            self._error(e)
            return None
        pieces = statement_texts(program, text)
        for i, (stmt, piece) in enumerate(pieces):
            if self.cancel.is_set():
                self.note("interrupted: the rest of the line was not run")
                break
            try:
                core.run_statement(stmt, piece)
            except PtrError as e:
                self._error(e)
                if i + 1 < len(pieces):
                    self.note("(the rest of the line was not run)")
                break
            except Exception as e:  # a bug, not bad input: say so, keep the session
                self._error(PtrError(f"internal error: {type(e).__name__}: {e}",
                                     hint="the statement changed nothing; please report this"))
                break
            finally:
                self.view = core.view()
                self.app.invalidate()
        return core.take_edit()

    def _repl_command(self, name: str, arg: str) -> bool:
        """Run help/quit/exit; True if the interpreter is leaving."""
        if name == "help":
            self._out(help_text(arg, self.core.session.table))
            return False
        return self._request_quit()

    def _request_quit(self) -> bool:
        if self.core.session.dirty:
            self.confirm = "quit"
            self.app.invalidate()
            return False
        self._leave()
        return True

    def _leave(self) -> None:
        if self.jog is not None:  # pragma: no cover - quit is not reachable while jogging
            self.jog.cancelled = True
            self.jog.done.set()
        if not self.app.is_done:
            self.app.exit(result=self.exit_status)

    def _interrupt(self) -> None:
        if self.jog is not None:
            self.jog_cancel()
            self.cancel.set()
            self.pending.clear()
            return
        if self.confirm is not None:
            self.confirm = None
            return
        if self.busy:
            self.cancel.set()
            self.pending.clear()
            self.note("^C (stopping at the next motion)")
            return
        if self.buffer.text:
            self._add_log("class:log.note", PROMPT + self.buffer.text.split("\n")[0] + " ^C")
        self.buffer.reset()

    # -- jog mode --------------------------------------------------------------
    def _jog_wait(self, session, stmt) -> None:
        """Called on the worker thread by free/joy: wait for the person."""
        js = _Jog(type(stmt).__name__.lower(), np.array(session.arm.q, dtype=float))
        if self.cancel.is_set():
            raise PtrRuntimeError(f"interrupted (Ctrl-C): {js.word} did not open jog mode")
        loop = self.loop
        if loop is None or self.app.is_done:
            raise PtrRuntimeError("free: the screen is closing")
        loop.call_soon_threadsafe(self._jog_start, js)
        js.done.wait()
        if js.cancelled:
            raise PtrRuntimeError(f"{js.word} was cancelled (Ctrl-C); the arm is back where it was")

    def _jog_start(self, js: _Jog) -> None:
        self.jog = js
        self.view = self.core.view()
        self.app.invalidate()

    def jog_step(self, kind: str, axis: int, sign: int) -> None:
        """One key of jog mode: move M: along, or turn it about, R:'s axis (UI thread,
        while the worker waits, so the session is still)."""
        j = self.jog
        if j is None:
            return
        s = self.core.session
        length, angle = JOG_STEPS[self.jog_level]
        j.message = ""
        s.sync_arm()
        m = s.cursor("M")
        try:
            rel = s.carried(m)
        except PtrError:
            m, rel = s.node_arm, Trans.identity()
            j.message = "M: is not carried by the arm: jogging ARM"
        abs_r = s.world.abs_loc(s.cursor("R"))
        abs_m = s.world.abs_loc(m)
        if kind == "move":
            e = np.zeros(3)
            e[axis] = sign * length
            target_m = Trans(abs_m.R, abs_m.p + abs_r.R @ e)
        else:
            rot = (rot_x, rot_y, rot_z)[axis](sign * angle)
            target_m = Trans(abs_r.R @ rot @ abs_r.R.T @ abs_m.R, abs_m.p)
        target_arm = target_m * rel.inverse()
        try:
            s.arm.move_to_pose(s._to_matrix(target_arm))
            j.moves += 1
        except PtrError as e:
            j.message = e.message
        except Exception as e:
            if type(e).__name__ != "ArmError":
                raise
            j.message = f"{e} — the arm stays"
        s.sync_arm()
        self.view = self.core.view()
        self.app.invalidate()

    def jog_stop(self) -> None:
        j = self.jog
        if j is None:
            return
        self.jog = None
        self.note(f"(stop arm: {j.moves} jog step{'s' if j.moves != 1 else ''})")
        j.done.set()

    def jog_cancel(self) -> None:
        j = self.jog
        if j is None:
            return
        s = self.core.session
        try:
            s.arm.move_to_q(j.q_start)
        except Exception as e:  # pragma: no cover - the start was a valid place
            self.note(f"the arm could not go back: {e}")
        s.sync_arm()
        self.jog = None
        j.cancelled = True
        j.done.set()

    # -- running ---------------------------------------------------------------
    def idle(self) -> bool:
        return not self.busy and not self.pending and self.jog is None

    async def run_async(self) -> int:
        self.loop = asyncio.get_running_loop()
        try:
            result = await self.app.run_async()
        finally:
            if self.jog is not None:
                self.jog.cancelled = True
                self.jog.done.set()
            self.executor.shutdown(wait=True)
        return result if isinstance(result, int) else 0

    def run(self) -> int:
        return asyncio.run(self.run_async())


# -- pipe mode -----------------------------------------------------------------
def run_pipe(core: ReplCore, stdin, stdout, stderr, errors: int = 0) -> int:
    """Statements from ``stdin`` line by line; output to ``stdout``, errors (with a caret)
    to ``stderr``.  Returns 1 if any error occurred, else 0."""
    s = core.session
    s.interactive = False
    s.out = lambda text: print(text, file=stdout, flush=True)
    s.warn = lambda e: print(e.render(), file=stderr, flush=True)

    def report(e: PtrError) -> None:
        print(e.render(), file=stderr, flush=True)

    feeder = Feeder("<stdin>")
    while True:
        line = stdin.readline()
        if not line:
            break
        if feeder.empty:
            cmd = repl_command(line)
            if cmd is not None:
                feeder.line_no += 1
                if cmd[0] == "help":
                    print(help_text(cmd[1], s.table), file=stdout, flush=True)
                    continue
                break
        errors += core.feed_line(feeder, line, report, rest_after_error=False)[1]
    err = feeder.finish()
    if err is not None:
        errors += 1
        report(err)
    if s.queue:
        print(f"warning: {len(s.queue)} hand action(s) queued but never carried out "
              "(no free or joy after them)", file=stderr, flush=True)
    return 1 if errors else 0


# -- the command ---------------------------------------------------------------
def _utf8(stream):
    enc = (getattr(stream, "encoding", None) or "").lower().replace("-", "")
    errors = getattr(stream, "errors", None)
    if (enc != "utf8" or errors != "surrogateescape") and hasattr(stream, "reconfigure"):
        try:  # bytes that are not UTF-8 pass through as they came (and are journalled so)
            stream.reconfigure(encoding="utf-8", errors="surrogateescape")
        except (ValueError, OSError):  # pragma: no cover
            pass


def _history():
    from prompt_toolkit.history import FileHistory, InMemoryHistory
    path = J.history_path()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.touch(exist_ok=True)
        return FileHistory(str(path))
    except OSError:
        return InMemoryHistory()


def make_session(*, no_arm: bool, scene: str | None, lib: list[str], base_dir: Path,
                 view: bool = False):
    from pointing.runtime.session import Session
    session = Session(arm=None if no_arm else "default", scene=scene,
                      search_path=[Path(d) for d in lib], base_dir=base_dir,
                      view=view and not no_arm)
    if session.view_url:
        print(f"the 3-D view is at {session.view_url}", file=sys.stderr, flush=True)
    return session


def main(args) -> int:
    """``ptr repl``: the full screen on a terminal, plain lines from a pipe."""
    pipe = not (sys.stdin.isatty() and sys.stdout.isatty())
    if pipe:
        _utf8(sys.stdin)
        _utf8(sys.stdout)
    err = sys.stderr
    resume_text = None
    header = J.Header()
    torn = ""
    if args.resume:
        try:
            resume_text = J.read_journal(args.resume)
        except J.fileio.FileProblem as e:
            print(f"ptr repl: cannot read the journal {args.resume}: {e.reason}", file=err)
            return 2
        header = J.read_header(resume_text)
        if J.is_journal(resume_text):  # a torn tail never ran: neither replay nor absorb it
            resume_text, torn = J.split_torn(resume_text)
    no_arm = bool(args.no_arm or header.no_arm)
    scene = args.scene or header.scene
    lib = list(args.lib or header.lib)
    base_dir = Path.cwd()
    if header.folder and Path(header.folder) != base_dir:
        print(f"ptr repl: note: the journal was written in {header.folder}; files it names are "
              f"now looked for in {base_dir}", file=err)
    if not pipe and not no_arm:
        print("starting the arm (Drake)…", flush=True)
    try:
        session = make_session(no_arm=no_arm, scene=scene, lib=lib, base_dir=base_dir,
                               view=bool(getattr(args, "view", False)))
    except PtrError as e:
        print(e.render(), file=err)
        return 2
    except Exception as e:
        if type(e).__name__ == "ArmError":
            print(f"ptr repl: cannot load the scene: {e}", file=err)
            return 2
        raise
    core = ReplCore(session, base_dir=base_dir)

    replay_errors = 0
    replay_msgs: list[str] = []
    if resume_text is not None:
        ran, replay_errors = core.replay(resume_text, str(args.resume),
                                         lambda e: replay_msgs.append(e.render()))
        replay_msgs.append(f"resumed {args.resume}: {ran} statement{'s' if ran != 1 else ''} "
                           f"replayed" + (f", {replay_errors} failed" if replay_errors else ""))
        if torn:
            n = torn.count("\n") + (not torn.endswith("\n"))
            replay_msgs.append(f"the journal's last {n} line{'s' if n != 1 else ''} were cut off "
                               "(torn) and did not run; they are kept in it as comments")

    # The journal.
    own = J.Header(folder=str(base_dir), scene=str(Path(scene).resolve()) if scene else None,
                   no_arm=no_arm, lib=[str(Path(d).resolve()) for d in lib])
    same = bool(args.journal and args.resume
                and Path(args.journal).resolve() == Path(args.resume).resolve())
    try:
        if args.resume and (same or not args.journal) and J.is_journal(resume_text):
            journal = J.Journal.append_to(Path(args.resume), torn=torn)
        else:
            # A new journal; a resumed script that is not a journal is copied, not appended to.
            journal = J.Journal.create(Path(args.journal) if args.journal else J.new_journal_path(),
                                       own)
            if resume_text is not None:
                journal.comment(f"replayed from {args.resume}:")
                journal.write([resume_text + J.quarantine(torn)])
    except FileExistsError:
        print(f"ptr repl: the journal {args.journal} already exists; carry it on with "
              f"--resume {args.journal}, or name another file", file=err)
        return 2
    except OSError as e:
        print(f"ptr repl: cannot write a journal ({e.strerror or e}); carrying on without one",
              file=err)
        journal = None
    core.journal = journal
    where = f"journal: {journal.path}" if journal else "journal: none"

    try:
        if pipe:
            print(where, file=err, flush=True)
            for m in replay_msgs:
                print(m, file=err, flush=True)
            return run_pipe(core, sys.stdin, sys.stdout, err, errors=replay_errors)
        screen = Screen(core, history=_history())
        screen.note(where)
        for m in replay_msgs:
            screen.note(m)
        screen.note("the memo's pointing system; type help for the commands")
        print(where, flush=True)
        status = screen.run()
        print(where, flush=True)
        return status
    finally:
        if journal is not None:
            journal.close()
