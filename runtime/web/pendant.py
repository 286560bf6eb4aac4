"""The session side of the browser pendant: the REPL's session, driven from web pages.

:class:`Pendant` is to the web pages what the full screen (:mod:`..repl.screen`) is to a
terminal: it owns no interpreter of its own.  Statements go to the REPL's
:class:`~pointing.runtime.repl.core.ReplCore` (all-or-nothing, journalled), run on the one
worker thread the session was made on; jog mode is the REPL's
:class:`~pointing.runtime.repl.jog.Jogger`; completion and the hints are the language's own.
What the pages are sent is plain JSON (:meth:`Pendant.state`), and every change is pushed to
every page (:meth:`Pendant.publish`), so a page that reloads gets the whole session back.

One page controls (the operator); the others watch.  Everything that changes the session
(statements, jog, answers, Ctrl-C) is refused from a page that does not control.

Threads: the event loop of the web server owns the log, the pages and the questions; the
worker thread runs statements and calls back through ``loop.call_soon_threadsafe``.
"""
from __future__ import annotations

import asyncio
import hmac
import itertools
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from pointing.lang.errors import PtrError
from pointing.lang.parser import parse
from pointing.runtime.repl.core import ReplCore, needs_more, repl_command
from pointing.runtime.repl.help import help_text
from pointing.runtime.repl.front import Front
from pointing.runtime.repl.jog import JOG_FRAMES, JOG_STEPS, interrupt

PROMPT = "* "
KEY = re.compile(r"[0-9A-Za-z_-]{1,64}")     # a tab's key, as a page sends it back
CONTINUATION = ". "


@dataclass
class Page:
    """One connected page: its name for people, and what it is sent (in order)."""
    id: int
    name: str
    key: str                    # the page's own key (kept by the tab across reloads)
    outbox: asyncio.Queue = field(default_factory=asyncio.Queue)
    kick: Callable[[], None] | None = None     # closes its websocket (the server's)


class Pendant(Front):
    """The REPL's session behind web pages (see the module's docstring)."""

    def __init__(self, core: ReplCore, executor, loop: asyncio.AbstractEventLoop, *,
                 on_quit: Callable[[], None] = lambda: None):
        super().__init__(core, executor, loop)
        self.on_quit = on_quit
        self.pages: dict[int, Page] = {}
        self._ids = itertools.count(1)
        self.operator: int | None = None        # the page that controls
        # The operator's page went away (reloaded, closed, the tablet asleep): control is kept
        # for it, (key, name), until it comes back, releases it, or another page takes it.
        self.away: tuple[str, str] | None = None
        self.closed = False
        self.question: dict | None = None       # a motion (or quit) waiting for an answer
        self._table = core.session.table.copy()  # the macros, as of the last statement
        self._stacks = self._stack_kinds()
        self.cameras = self._camera_names()      # the cameras' names, as of the last statement

    def closing(self) -> bool:
        return self.closed

    # -- output (any thread; kept and sent on the loop) -----------------------------
    def _add_log(self, style: str, text: str) -> None:
        lines = [(style, line) for line in text.split("\n")]
        self.loop.call_soon_threadsafe(self._append, lines)

    def _append(self, lines: list) -> None:
        start = len(self.log)
        self.log.extend(lines)
        self.publish({"type": "log", "start": start, "lines": [list(x) for x in lines]})

    def _refresh_from_worker(self) -> None:
        """Take the regions (the session is still: after a statement, a motion, a jog step)."""
        view = self.core.view()
        table, stacks = self.core.session.table.copy(), self._stack_kinds()
        cameras = self._camera_names()

        def done():
            self.view, self._table, self._stacks, self.cameras = view, table, stacks, cameras
            self.publish(self.regions())
        self.loop.call_soon_threadsafe(done)

    def _camera_names(self) -> list[str]:
        names = getattr(self.core.session, "camera_names", None)
        return list(names()) if names is not None else []

    def _stack_kinds(self) -> dict:
        s = self.core.session
        return {"stacks": {r: [type(v).__name__.lower() for v in s.stacks[r]] for r in "AB"},
                "stack": s.defaults.stack, "queued": len(s.queue),
                "depth": {c: len(s.cursors[c]) for c in "NDPRMT"}}

    # -- what the pages are sent --------------------------------------------------------
    def publish(self, msg: dict) -> None:
        """Send ``msg`` to every page (on the loop thread)."""
        for page in self.pages.values():
            page.outbox.put_nowait(msg)

    def regions(self) -> dict:
        """The three regions' content (the terminal's goes by ``log``) and the status."""
        from pointing.runtime.display import MARGIN
        v = self.view
        tree = [{"text": f"{lab:<{MARGIN}}{indent}{mark}{name}{rest}", "n": is_n}
                for lab, indent, mark, name, rest, is_n in v.tree]
        return {"type": "regions", "tree": tree, "arith": list(v.arith), "units": v.units,
                "status": self.status(), "jog": self.jog_state(), "cameras": self.cameras}

    def status(self) -> dict:
        v = self.view
        s = self.core.session
        j = self.core.journal
        return {"busy": self.busy, "queued": v.queued, "dirty": v.dirty, "units": v.units,
                "journal": str(j.path) if j is not None else None, "joints": v.joints,
                "arm": getattr(s.arm, "name", None) if s.has_arm else None,
                "live": bool(s.has_arm and not s.arm.simulated_operator)}

    def jog_state(self) -> dict | None:
        jg = self.jogger
        j = jg.active
        if j is None:
            return None
        s = self.core.session
        from pointing.runtime.repl.core import joint_labels
        length, angle = JOG_STEPS[jg.level]
        panel = [text.strip("\n") for _, text in jg.panel(self.view.units, self.view.joints)]
        return {"word": j.word, "frame": jg.frame, "frames": list(JOG_FRAMES),
                "joint_mode": jg.joint_mode, "joint": jg.joint,
                "joints": joint_labels(s.arm), "step": [length, angle], "moves": j.moves,
                "message": j.message, "panel": panel}

    def roles(self) -> dict:
        """Who controls: the operator's page (its name and id), or the page that is away."""
        op = self.pages.get(self.operator) if self.operator is not None else None
        name = op.name if op else self.away[1] if self.away else None
        return {"type": "roles", "operator": name, "operator_id": op.id if op else None,
                "away": op is None and self.away is not None}

    def hello(self, page: Page) -> dict:
        """Everything a page needs to draw the session as it is now."""
        s = self.core.session
        return {"type": "hello", "you": page.name, "id": page.id, "key": page.key,
                "control": self.operator == page.id, "log": [list(x) for x in self.log],
                "regions": self.regions(), "roles": self.roles(),
                "question": self.question, "view": bool(s.view_url),
                "cameras": self.cameras, "formats": self.formats()}

    @staticmethod
    def formats() -> list[str]:
        from pointing.lang.ast import EXPORT_FORMATS
        return list(EXPORT_FORMATS)

    # -- pages come and go -----------------------------------------------------------
    def connect(self, remote: str, key: str | None) -> Page:
        """A page connected.  It controls if it is the operator's page come back (its tab's
        key: a reload, the tablet awake again), or if nobody controls and no operator's page
        is away; else it watches."""
        import secrets
        pid = next(self._ids)
        if not key or not KEY.fullmatch(key):
            key = secrets.token_hex(8)       # a new tab (or a key that is not one of ours)
        old = next((p for p in self.pages.values() if p.key == key), None)
        if old is not None:   # the same tab again, its old socket not closed yet (the tablet
            self.pages.pop(old.id)         # that slept): the old one goes, its role to the new
            if self.operator == old.id:
                self.operator, self.away = None, (old.key, old.name)
            if old.kick is not None:
                old.kick()
        back = self.operator is None and self.away is not None and \
            hmac.compare_digest(key.encode(), self.away[0].encode())
        page = Page(pid, self.away[1] if back else f"page {pid} ({remote})", key)
        took = back or (self.operator is None and self.away is None)
        if took:
            self.operator, self.away = page.id, None
        self.pages[pid] = page
        page.outbox.put_nowait(self.hello(page))     # first, before anything published
        if took:
            self.publish(self.roles())
        return page

    def disconnect(self, page: Page) -> None:
        """A page went away: the session goes on.  If it controlled, control is kept for it
        (the same tab reloaded gets it back)."""
        self.pages.pop(page.id, None)
        if self.operator == page.id:
            self.operator, self.away = None, (page.key, page.name)
            self.publish(self.roles())

    def take(self, page: Page) -> str | None:
        """A watcher asks for control: given when nobody controls, or when the operator's page
        has gone away (None); else why not."""
        if self.operator == page.id:
            return None
        if self.operator is not None:
            return f"{self.pages[self.operator].name} controls the session; it must release it first"
        if self.away is not None:
            self.note(f"({page.name} takes control: {self.away[1]} had gone away)")
        self.operator, self.away = page.id, None
        self.publish(self.roles())
        return None

    def release(self, page: Page) -> None:
        if self.operator == page.id:
            self.operator, self.away = None, None
            self.publish(self.roles())

    # -- the operator's requests ---------------------------------------------------
    def handle(self, page: Page, msg: dict) -> dict | None:
        """One request from a page; the reply to that page alone (or None)."""
        kind = msg.get("type")
        if kind == "take":
            why = self.take(page)
            return {"type": "refused", "why": why} if why else None
        if kind == "complete":
            return self.complete(msg)
        if kind == "check":
            return self.check(msg)
        if self.operator != page.id:
            who = self.roles()["operator"]
            return {"type": "refused", "why": "this page watches: " + (
                f"{who} controls the session" if who else "nobody controls it; take control first")}
        if kind == "release":
            self.release(page)
        elif kind == "run":
            return self.accept(str(msg.get("text", "")))
        elif kind == "interrupt":
            self.interrupt()
        elif kind == "answer":
            self.answer(bool(msg.get("go")))
        elif kind == "jog":
            self.jog(msg)
        return None

    def accept(self, text: str) -> dict | None:
        """The command line's Enter (the REPL's _accept)."""
        if self.jogger.active is not None:       # Enter in jog mode: the memo's "stop arm"
            if not text.strip():
                self.jogger.stop()
                return None
            return {"type": "refused", "why": "jog mode: stop arm (Enter) first"}
        if not text.strip():
            return None
        cmd = repl_command(text)
        if cmd is None and not self.busy:
            try:
                parse(text, "<input>")
            except PtrError as e:
                if needs_more(e):
                    return {"type": "more", "text": text}
        lines = text.rstrip("\n").split("\n")
        self._add_log("echo", "\n".join((PROMPT if i == 0 else CONTINUATION) + line
                                        for i, line in enumerate(lines)))
        self.pending.append(("cmd", cmd) if cmd else ("run", text))
        if not self.busy:
            self.busy = True
            self.publish(self.regions())
            asyncio.ensure_future(self._drain())
        return {"type": "accepted"}

    def _give_back(self, result) -> None:
        if isinstance(result, tuple):            # unfinished: back to the line
            result = result[1].rstrip("\n") + "\n"
        if isinstance(result, str) and self.operator is not None:
            self.pages[self.operator].outbox.put_nowait({"type": "line", "text": result})

    async def _drained(self) -> None:
        await asyncio.sleep(0)              # the last statement's output goes first
        self.publish(self.regions())

    def _command(self, name: str, arg: str) -> bool:
        s = self.core.session
        if name == "help":
            self._out(help_text(arg, s.table, view_url=s.view_url, on_page=True))
            return False
        if s.dirty:
            self._ask({"kind": "quit", "text": "Unsaved changes since the last save (the journal "
                       "has them). Leave anyway?"})
            return False
        self.quit()
        return True

    def quit(self) -> None:
        self.note("(leaving: the session ends)")
        self.loop.call_soon(self.on_quit)

    # -- questions (a live motion, quitting) ------------------------------------------
    def _ask(self, question: dict) -> None:
        self.question = question
        self.publish({"type": "question", "question": question})

    def _ask_motion(self, plan) -> None:
        """A live motion's plan, asked on the pages (where, how far, how fast)."""
        self._ask({"kind": "motion", "text": plan.text, "speed": float(plan.speed),
                   "duration": float(plan.duration), "lift": plan.lift_text,
                   "joints": round(math.degrees(max(abs(float(b) - float(a)) for a, b in
                                                    zip(plan.q_from, plan.q_to))), 3)})

    def answer(self, go: bool) -> None:
        q = self.question
        if q is None:
            return
        self.question = None
        self.publish({"type": "question", "question": None})
        if q["kind"] == "quit":
            if go:
                self.quit()
            else:
                self.note("(staying)")
            return
        self._answer_motion(go)

    def interrupt(self) -> None:
        """Ctrl-C, the page's stop button: the REPL's (a question asked is answered no)."""
        if self.question is not None:
            self.answer(False)
            return
        interrupt(self.jogger, self.cancel, self.pending, self.busy, self.note)

    # -- jog mode ------------------------------------------------------------------
    def jog(self, msg: dict) -> None:
        """The jog buttons: the REPL's jog keys."""
        jg = self.jogger
        if jg.active is None:
            return
        what = msg.get("action")
        if what == "stop":
            jg.stop()
        elif what == "cancel":
            self.interrupt()
        elif what == "bigger":
            jg.bigger()
        elif what == "smaller":
            jg.smaller()
        elif what == "frame":
            frame = msg.get("frame")
            if frame in JOG_FRAMES:
                jg.frame = frame
                jg.joint_mode = False
            else:
                jg.next_frame()
        elif what == "joints":
            jg.toggle_joints()
        elif what == "key" and msg.get("key") in ("x", "X", "y", "Y", "z", "Z",
                                                   "a", "A", "b", "B", "c", "C"):
            jg.joint_mode = False
            jg.key(msg["key"])
        elif what == "joint":
            try:
                i, sign = int(msg.get("joint")), int(msg.get("sign"))
            except (TypeError, ValueError):
                return
            jg.pick_joint(i)
            if jg.joint_mode and jg.joint == i:
                jg.key("X" if sign > 0 else "x")
        self.publish(self.regions())

    # -- the command line's helpers (completion, the live check) -------------------
    def complete(self, msg: dict) -> dict:
        """Tab: the REPL's completer's words for the text before the cursor."""
        from pointing.lang.complete import place
        from pointing.runtime.repl.completion import words_at
        before = str(msg.get("text", ""))
        pl = place(before)
        word = pl.partial.text if pl.partial is not None else ""
        if pl.path:
            items = [(name, "file") for name in self._files(word)]
        else:
            items = [(c.label, c.kind) for c in words_at(pl, self.view, self.core.frames)]
        return {"type": "complete", "id": msg.get("id"), "word": word,
                "items": [{"label": a, "kind": b} for a, b in items]}

    def _files(self, word: str) -> list[str]:
        base = self.core.base_dir
        head, _, tail = word.rpartition("/")
        folder = (base / os.path.expanduser(head)) if head else base
        try:
            names = sorted(os.listdir(folder))
        except OSError:
            return []
        pre = head + "/" if head else ""
        return [pre + n + ("/" if (Path(folder) / n).is_dir() else "")
                for n in names if n.startswith(tail) and not n.startswith(".")][:200]

    def check(self, msg: dict) -> dict:
        """``ptr check`` of the command line, as the session stands (its stacks, its macros):
        each problem with its line and column in the line typed."""
        from pointing.lang.checker import check_text
        text = str(msg.get("text", ""))
        pre = self._prelude()
        n = pre.count("\n")
        out = []
        try:
            problems = check_text(pre + text, "<input>", base_dir=self.core.base_dir,
                                  table=self._table, interactive=True)
        except Exception:  # pragma: no cover - the check must never take the page down
            problems = []
        for p in problems:
            line = p.pos.line - n
            if p.pos.file != "<input>" or line < 1:
                continue
            if getattr(p, "incomplete", False):
                continue
            out.append({"line": line, "col": p.pos.col, "message": p.message,
                        "hint": p.hint, "severity": p.severity})
        return {"type": "check", "id": msg.get("id"), "text": text, "problems": out}

    def _prelude(self) -> str:
        """Statements that put the checker where the session is: the kinds on A: and B:,
        the cursors' depths, the queued hand actions, the last stack named."""
        k = self._stacks
        lit = {"scalar": "0", "vector": "v 0 0 0", "trans": "t 0 0 0 0 0 0"}
        lines = []
        order = "BA" if k["stack"] == "A" else "AB"
        for r in order:
            for kind in k["stacks"][r]:
                lines.append(f"{r.lower()}:←{lit.get(kind, '0')}")
            if not k["stacks"][r]:
                lines.append(f"{r.lower()}:←0; {r.lower()}:↑")
        for c, d in k["depth"].items():
            lines += [f"{c.lower()}:←world"] * (d - 1)
        lines += ["hand joints 0 0 0 0 0 0"] * k["queued"]
        return "".join(line + "\n" for line in lines)
