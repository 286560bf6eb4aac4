"""The checker's queue of operator actions (``hand touch`` / ``hand joints``) in a macro
expansion, which is all-or-nothing: a snapshot marks the queue instead of copying it (the
copy made ``check_program`` quadratic in the number of queued actions), with the results of
the copy, and a failing expansion leaves the queue as it was."""
from __future__ import annotations

from collections import deque

from hypothesis import HealthCheck, given, settings, strategies as st

from pointing.lang import checker as C
from pointing.lang.checker import check_program, check_text
from pointing.lang.parser import parse


class CopyingState(C._State):
    """The checker's state as it was: a snapshot copies the whole queue, a restore makes a new
    one from the copy.  The reference the marked queue must agree with."""

    __slots__ = ()

    def __init__(self):
        super().__init__()
        self.queue = deque()

    def snapshot(self):
        return ({s: list(v) for s, v in self.stacks.items()}, dict(self.depth), self.defaults,
                list(self.queue))

    def restore(self, snap) -> None:
        stacks, depth, defaults, queue = snap
        for s, v in stacks.items():
            d = self.stacks[s]
            d.clear()
            d.extend(v)
        self.depth, self.defaults = depth, defaults
        self.queue = deque(queue)


def rendered(text: str, monkeypatch=None, copying: bool = False) -> list[str]:
    program = parse(text, "q.ptr")
    if copying:
        with monkeypatch.context() as m:
            m.setattr(C, "_State", CopyingState)
            return [e.render() for e in check_program(program)]
    return [e.render() for e in check_program(program)]


MACROS = """\
macro eat = free; free; +
macro put = hand touch x::y; hand joints 1 2 3 4 5 6; +
macro wipe = hand clear; a:↑
macro two = hand touch p::q; free
macro cal = hand touch c::d; hand touch c::d; calibrate 4; a:↑
macro ok = a:←1; a:↑
"""


def test_a_failing_expansion_leaves_the_queue_as_it_was():
    text = MACROS + ("hand touch a::b\n"     # 7
                     "hand touch c::d\n"     # 8
                     "eat\n"                 # 9: + fails: the two frees are undone
                     "put\n"                 # 10: + fails: the two actions are undone
                     "wipe\n"                # 11: a:↑ fails: the clear is undone
                     "cal\n"                 # 12: a:↑ fails: the touch and calibrate undone
                     "free\n"                # 13: carries out line 7
                     "free\n"                # 14: carries out line 8
                     "free\n")               # 15: nothing left
    ps = check_text(text, "q.ptr")
    assert [(p.severity, p.pos.line) for p in ps] == [
        ("error", 1), ("error", 2), ("error", 3), ("error", 5), ("error", 15)]
    assert [v.line for p in ps[:4] for v in p.via] == [9, 10, 11, 12]
    assert "free: the operator has nothing to do" in ps[-1].message


def test_a_successful_expansion_keeps_what_it_did_to_the_queue():
    ps = check_text(MACROS + "hand touch a::b\ntwo\ntwo\nfree\nfree\n", "q.ptr")
    # two queues p::q and carries out the oldest: a::b, then the first p::q; the frees carry
    # out the second p::q, then find nothing
    assert [(p.severity, p.pos.line) for p in ps] == [("error", 11)]


def test_a_snapshot_does_not_copy_the_queue():
    def size(x) -> int:
        if isinstance(x, (list, tuple, deque)):
            return 1 + sum(size(y) for y in x)
        if isinstance(x, dict):
            return 1 + sum(size(y) for y in x.values())
        return 1

    small, big = C._State(), C._State()
    small.queue.append(("hand touch", None, (), 0))
    for i in range(10_000):
        big.queue.append(("hand touch", None, (), i))
    assert size(big.snapshot()) == size(small.snapshot())


def test_the_marked_queue_agrees_with_the_copy_on_many_actions_and_calls(monkeypatch):
    lines = [MACROS]
    for i in range(600):
        lines.append("hand touch a::b" if i % 3 else "hand joints 1 2 3 4 5 6")
        if i % 7 == 0:
            lines.append(["eat", "put", "wipe", "cal", "two", "ok"][i % 6])
        if i % 11 == 0:
            lines.append("free")
        if i % 13 == 0:
            lines.append("ok\nok")
    lines.append("hand clear\ntwo\n" + "free\n" * 5)
    for i in range(400):                 # calls with a long queue
        lines.append(["two", "eat", "ok", "put"][i % 4])
        lines.append("hand touch e::f")
    lines.append("free\n" * 200)
    text = "\n".join(lines) + "\n"
    got = rendered(text)
    want = rendered(text, monkeypatch, copying=True)
    assert got == want
    assert sum("never carried out" in r for r in got) > 100     # the queue was long
    assert sum("nothing to do" in r for r in got) > 0


STATEMENTS = ["hand touch a::b", "hand joints 1 2 3 4 5 6", "free", "joy", "hand clear",
              "calibrate 4", "a:←1", "a:↑", "eat", "put", "wipe", "cal", "two", "ok",
              "macro two = free; hand touch r::s"]


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.sampled_from(STATEMENTS), max_size=40), st.booleans())
def test_random_scripts_check_as_with_the_copy(monkeypatch, script, interactive):
    text = MACROS + "\n".join(script) + "\n"
    program = parse(text, "q.ptr")
    got = [e.render() for e in check_program(program, interactive=interactive)]
    with monkeypatch.context() as m:
        m.setattr(C, "_State", CopyingState)
        want = [e.render() for e in check_program(program, interactive=interactive)]
    assert got == want


def test_the_queue_drops_what_was_carried_out_and_a_mark_still_rewinds():
    q = C._Actions()
    for i in range(1000):
        q.append(i)
    for i in range(900):
        assert q.popleft() == i
    mark = q.mark()                 # drops the 900 carried out
    assert len(q.items) == 100 and list(q) == list(range(900, 1000))
    q.popleft()
    q.append("new")
    q.clear()
    assert not q and len(q) == 0
    q.rewind(mark)
    assert list(q) == list(range(900, 1000)) and len(q) == 100
