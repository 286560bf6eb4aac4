"""Completion of PTR text in the input line (the highlighting is :mod:`.highlight`).

:func:`make_completer` offers commands, macros, nodes, scene frames and files.
"""
from __future__ import annotations

import re
from typing import Callable

from pointing.lang.ast import EXPORT_FORMATS
from pointing.runtime.repl.core import REPL_COMMANDS, View
from pointing.runtime.repl.help import HELP
from pointing.runtime.repl.highlight import PATH_WORDS, STATEMENT_WORDS, tokens


def make_completer(get_view: Callable[[], View], get_frames: Callable[[], tuple]):
    from prompt_toolkit.completion import Completer, Completion, PathCompleter
    from prompt_toolkit.document import Document

    paths = PathCompleter(expanduser=True)

    class PtrCompleter(Completer):
        """Commands and macros at the start of a statement; nodes after @ | ← kill copy
        show edit; scene frames after hand touch; files after save load al use; formats, then
        files, after export."""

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
                    yield from offer(("units", "noise", "seed", "speed"), "setting")
                elif len(toks) == 2 and toks[1][1].lower() == "units":
                    yield from offer(("inches", "cm", "mm", "m"), "unit")
                return
            if first == "export":  # export FORMAT [FILE]
                if len(toks) == 1:
                    yield from offer(EXPORT_FORMATS, "export format")
                elif len(toks) == 2:
                    yield from paths.get_completions(Document(word, len(word)), complete_event)
                return
            if first == "help" and len(toks) == 1:
                yield from offer(sorted(HELP), "help")
                return
            if last_kind in ("loc", "arrow") or (len(toks) == 1 and first in ("kill", "copy", "show", "edit")):
                yield from offer(view.names, "node")

    return PtrCompleter()


