"""``help`` and ``help WORD``: the REPL's own list of commands (a REPL extension)."""
from __future__ import annotations

from pointing.lang.reference import HELP, HELP_ALIASES  # the one table of descriptions
from pointing.lang.spelling import did_you_mean

__all__ = ["help_text"]


def help_text(word: str = "", table=None, view_url: str | None = None,
              on_page: bool = False) -> str:
    """``help`` (the list; with the 3-D view's address if there is one) or ``help WORD``.
    ``on_page``: asked on ``ptr serve``'s page, which shows the view itself (Meshcat's own
    address is of the computer the session runs on, not the tablet's)."""
    if not word:
        lines = ["Commands (help WORD tells more; help keys lists the keys):"]
        lines += [f"  {HELP[t][0]}" for t in HELP]
        if view_url and on_page:
            lines.append("The 3-D view is shown on this page (3-D VIEW); on its own it is at "
                         "/view/ of this server, with the same token.")
        elif view_url:
            lines.append(f"The 3-D view is at {view_url} (open it in a browser on this computer).")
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
    words = list(HELP) + [w for w in HELP_ALIASES if w[:1].isalpha()]
    if table is not None:
        words += [n.lower() for n in table.names()]
    near = did_you_mean(word, words)
    return f"there is no help for {word!r}; " + (f"{near} " if near else "") + "help lists the commands"

