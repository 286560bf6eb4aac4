"""Highlighting and Tab completion of the input line."""
from __future__ import annotations

from pointing.lang.parser import parse
from pointing.runtime.repl import highlight, make_completer, tokens

from repl_support import (  # noqa: F401  (fixtures: state_home, workcell)
    state_home, HIERARCHY, no_arm_core)


def _complete(view, text, frames=("bracket", "bracket::bore", "bracket::handle")):
    from prompt_toolkit.completion import CompleteEvent
    from prompt_toolkit.document import Document
    c = make_completer(lambda: view, lambda: frames)
    return [x.text for x in c.get_completions(Document(text, len(text)), CompleteEvent())]


def test_completion():
    core = no_arm_core()
    for line in HIERARCHY:
        core.session.run(parse(line).statements[0])
    core.session.run(parse("macro probe = a:←1").statements[0])
    view = core.view()
    assert "new" in _complete(view, "ne") and "nonrigid" in _complete(view, "n")
    assert "probe" in _complete(view, "pr") and "print" in _complete(view, "pr")
    assert _complete(view, "hand touch bracket::") == ["bracket::bore", "bracket::handle"]
    assert _complete(view, "hand t") == ["touch"]
    assert set(_complete(view, "n:←br")) == {"bracket", "bracket.bore", "bracket.handle"}
    assert "grasp" in _complete(view, "a:←@gr") and "bolt.grasp" in _complete(view, "kill bolt.g")
    assert _complete(view, "set units c") == ["cm"]
    assert _complete(view, "export ") == ["sdf", "urdf", "directives", "tf"]
    assert _complete(view, "export d") == ["directives"] and "export" in _complete(view, "exp")
    assert "quit" in _complete(view, "q")


def test_highlighting_token_classes():
    kinds = [k for k, _ in tokens("a:←@handle; dz -.01 { c } hand touch bracket::bore")
             if k not in ("space",)]
    assert kinds == ["register", "arrow", "loc", "name", "sep", "name", "number", "comment",
                     "keyword", "name", "frame"]
    lines = highlight("{ one\ntwo } new x\nsave out/m.json", macros=["x"])
    assert lines[0] == [("class:pt.comment", "{ one")]
    assert lines[1][0] == ("class:pt.comment", "two }")
    assert ("class:pt.keyword", "new") in lines[1] and ("class:pt.macro", "x") in lines[1]
    assert ("class:pt.string", "out/m.json") in lines[2]
