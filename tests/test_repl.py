"""The interactive interpreter: the screen (driven through prompt_toolkit's pipe input),
edit, jog mode, the journal and resume, and pipe mode."""
from __future__ import annotations

import asyncio
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from pointing.lang import ast as A
from pointing.lang.parser import parse
from pointing.runtime import journal as J
from pointing.runtime.repl import (Feeder, ReplCore, Screen, help_text, highlight, make_completer,
                                   repl_command, run_pipe, statement_texts, tokens)
from pointing.runtime.session import Session

# The memo's "Protocol To Build Subpart Hierarchy" (the pointing steps left out).
HIERARCHY = ["new bracket", "nonrigid", "d:←bracket", "new bore", "rigid", "new handle", "rigid",
             "d:←world", "new beam", "nonrigid", "d:←beam", "new bore", "rigid", "d:←world",
             "new bolt", "nonrigid", "d:←bolt", "new grasp", "rigid"]


@pytest.fixture(autouse=True)
def state_home(tmp_path, monkeypatch):
    """Journals and history go to a temporary state folder, never the user's."""
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    return tmp_path / "state"


# -- the real arm, shared (building the workcell takes most of a second) ----------
_WORKCELL = []


@pytest.fixture
def workcell():
    pytest.importorskip("pydrake")
    from pointing.runtime.arms.sim import NOMINAL_TIP_OFFSET, SimulatedArm
    if not _WORKCELL:
        _WORKCELL.append(SimulatedArm())
    wc = _WORKCELL[0]
    wc.set_q(wc.home_q)
    wc.bend(NOMINAL_TIP_OFFSET)
    return wc


# -- driving the screen ----------------------------------------------------------
class Driver:
    """Types into a running :class:`Screen` and waits for it to finish each line."""

    def __init__(self, screen: Screen, inp):
        self.s = screen
        self.inp = inp

    async def until(self, cond, timeout: float = 20.0):
        t0 = time.monotonic()
        while not cond():
            if time.monotonic() - t0 > timeout:
                raise AssertionError("the screen did not get there in time")
            await asyncio.sleep(0.005)

    async def line(self, text: str):
        """Type a line and Enter; wait until it has run."""
        n = self.s.accepted
        self.inp.send_text(text + "\r")
        await self.until(lambda: self.s.accepted > n and self.s.idle())

    async def lines(self, texts):
        for t in texts:
            await self.line(t)

    async def keys(self, text: str):
        self.inp.send_text(text)
        await asyncio.sleep(0.05)


def drive(core: ReplCore, script, **kw):
    """Run the screen on a pipe input with ``script(driver)``, then leave."""
    from prompt_toolkit.input import create_pipe_input
    from prompt_toolkit.output import DummyOutput

    async def main():
        with create_pipe_input() as inp:
            screen = Screen(core, input=inp, output=DummyOutput(), **kw)
            task = asyncio.ensure_future(screen.run_async())
            d = Driver(screen, inp)
            await d.until(lambda: screen.app.is_running)
            try:
                await script(d)
            finally:
                if not task.done() and not screen.app.is_done:
                    screen.app.exit(result=0)
                return await asyncio.wait_for(task, 20)

    return asyncio.run(main())


def no_arm_core(journal=None) -> ReplCore:
    return ReplCore(Session(arm=None), journal=journal)


# -- the screen: the memo's protocol, region by region ----------------------------
def test_build_subpart_hierarchy_regions():
    core = no_arm_core()
    seen = {}

    async def script(d):
        await d.lines(HIERARCHY[:7])
        seen["bracket"] = d.s.tree_text()
        await d.lines(HIERARCHY[7:])
        await d.lines(["a:←3.14159", "a:←v 1 0 1.5", "a:←t 90 10 18.5 0 1.9 2.3", "b:←v .1 0 0"])
        seen["tree"] = d.s.tree_text()
        seen["arith"] = d.s.arith_text()
        seen["log"] = d.s.log_text()

    drive(core, script)
    # After new handle; rigid (the tree as in figure 1, in the order things were affixed).
    assert [l.rstrip() for l in seen["bracket"]][4:] == [
        "D:             +BRACKET at T 0 0 0 0 0 0",
        "                 *BORE at T 0 0 0 0 0 0",
        "N:               *HANDLE at T 0 0 0 0 0 0",
    ]
    tree = seen["tree"]
    names = [l[13:].split(" at ")[0] for l in tree]
    assert names == ["WORLD", "  *FIDUCIAL", "  +ARM", "    *POINTER", "  +BRACKET", "    *BORE",
                     "    *HANDLE", "  +BEAM", "    *BORE", "  +BOLT", "    *GRASP"]
    labels = {l[13:].split(" at ")[0].strip(): l[:13].strip() for l in tree}
    assert labels["+BOLT"] == "D:"
    assert labels["*GRASP"] == "N:"
    assert labels["WORLD"] == "P:R:T:"
    assert labels["+ARM"] == "M:"
    assert all(" at T " in l for l in tree)
    arith = seen["arith"]
    assert arith[0].startswith("A: STACK") and arith[0].endswith("1: T 90 10 18.5 0 1.9 2.3")
    assert arith[1].endswith("2: V 1 0 1.5")
    assert arith[2].endswith("3: 3.1416")
    assert arith[3].startswith("B: STACK") and arith[3].endswith("1: V 0.1 0 0")
    assert arith[4].endswith("2: <empty>")
    # The terminal region shows the commands typed, after the * prompt.
    assert "* new grasp" in seen["log"] and "* rigid" in seen["log"]


def test_errors_show_with_a_caret_and_change_nothing():
    core = no_arm_core()
    out = {}

    async def script(d):
        await d.lines(["new bracket", "a:←1"])
        before = (d.s.tree_text(), d.s.arith_text())
        await d.line("a:←← 2")                       # a syntax error
        await d.line("a:←2; nosuch←a:; a:←3")          # a runtime error part-way through a line
        out["same"] = (d.s.tree_text(), d.s.arith_text())
        out["before"] = before
        out["log"] = d.s.log_text()

    drive(core, script)
    log = out["log"]
    i = log.index("* a:←← 2")
    assert log[i + 1].startswith("<input>:1:4: error: unexpected '←'")
    assert log[i + 2] == "    a:←← 2" and log[i + 3] == "       ^"
    j = log.index("* a:←2; nosuch←a:; a:←3")
    assert "no node named NOSUCH" in log[j + 1]
    assert log[j + 3] == "          ^"
    assert "(the rest of the line was not run)" in log
    # a:←2 ran (each statement is its own all-or-nothing step); a:←3 did not.
    assert core.session.stacks["A"][-1].typeout() == "2"
    assert out["before"][0] == out["same"][0]


def test_multiline_macro_and_comment_in_the_input_line():
    core = no_arm_core()
    out = {}

    async def script(d):
        d.inp.send_text("macro twice $x\r")
        await d.until(lambda: d.s.buffer.text == "macro twice $x\n")
        d.inp.send_text("a:←$x; a:←$x\rend\r")
        await d.until(lambda: d.s.accepted == 1 and d.s.idle())
        await d.line("{ a comment\rthat spans lines } twice 7")
        out["A"] = [v.typeout() for v in core.session.stacks["A"]]
        out["log"] = d.s.log_text()

    drive(core, script)
    assert out["A"] == ["7", "7"]
    assert ". a:←$x; a:←$x" in out["log"]


def test_long_tree_scrolls_to_keep_n_visible():
    core = no_arm_core()
    out = {}

    async def script(d):
        await d.line("; ".join(f"new part{i}" for i in range(60)))
        await d.line("n:←part3")
        await asyncio.sleep(0.1)                  # let it render
        info = d.s.tree_window.render_info
        out["first"] = (info.displayed_lines, d.s.view.n_line)
        await d.line("n:←part59")
        await asyncio.sleep(0.1)
        info = d.s.tree_window.render_info
        out["last"] = (info.displayed_lines, d.s.view.n_line)

    drive(core, script)
    for shown, n in out.values():
        assert n in shown
    assert out["first"][1] == 7 and out["last"][1] == 63


# -- edit ---------------------------------------------------------------------------
def test_edit_node_location_as_in_the_memo():
    core = no_arm_core()
    out = {}

    async def script(d):
        await d.lines(["new bracket", "d:←bracket", "new handle", "rigid",
                       "@handle←t 0 179.3 1.8 0 0 0.01"])
        await d.line("edit @handle")
        out["line"] = d.s.buffer.text
        # The person patches the line up: rub out "179.3 1.8 0 0 0.01", type "180 0 0 0 0".
        await d.keys("\x7f" * len("179.3 1.8 0 0 0.01") + "180 0 0 0 0")
        out["edited"] = d.s.buffer.text
        await d.line("")
        out["xf"] = core.session.world.find(["HANDLE"], core.session.world.root).xf.typeout()

    drive(core, script)
    assert out["line"] == "@handle←t 0 179.3 1.8 0 0 0.01"
    assert out["edited"] == "@handle←t 0 180 0 0 0 0"
    assert out["xf"] == "T 0 180 0 0 0 0"


def test_edit_stack_register_pops_without_touching_o():
    core = no_arm_core()
    out = {}

    async def script(d):
        await d.lines(["new handle", "@handle←t 0 179.3 1.8 0 0 0.01", "a:←5", "a:↑",
                       "a:←@handle"])
        o_before = list(core.session.stacks["O"])
        await d.line("edit a:")
        out["line"] = d.s.buffer.text
        out["A"] = list(core.session.stacks["A"])
        out["O same"] = core.session.stacks["O"] == o_before
        d.s.buffer.text = "a:←t 0 180 0 0 0 0"       # the memo's edited line
        await d.line("")
        await d.line("@handle←a:↑")
        out["xf"] = core.session.world.find(["HANDLE"], core.session.world.root).xf.typeout()

    drive(core, script)
    assert out["line"] == "a:←t 0 179.3 1.8 0 0 0.01"
    assert out["A"] == [] and out["O same"]
    assert out["xf"] == "T 0 180 0 0 0 0"


def test_edit_full_precision_and_other_forms():
    core = no_arm_core()
    out = {}

    async def script(d):
        await d.lines(["new bracket", "d:←bracket", "new bore", "rigid", "n:←bracket",
                       "|bracket←t 10 20 30 1 2 3.000000000000001", "a:←2.54; ←3; /"])
        for lhs in ("|bracket", "bracket", "a:", "n:", "@bore"):
            await d.line("edit " + lhs)
            out[lhs] = d.s.buffer.text
            d.s.buffer.reset()
        await d.line("edit o:")
        out["log"] = d.s.log_text()

    drive(core, script)
    assert out["|bracket"] == "|bracket←t 10 20 30 1 2 3.000000000000001"
    assert out["bracket"] == "bracket←t 10 20 30 1 2 3.000000000000001"
    assert out["a:"] == "a:←0.8466666666666667"
    assert out["n:"] == "n:←bracket"
    assert out["@bore"] == "@bore←t 0 0 0 0 0 0"
    assert any("O: cannot be stored into" in l for l in out["log"])


def test_edit_is_an_error_outside_the_screen_and_inside_macros():
    core = no_arm_core()
    out = {}

    async def script(d):
        await d.lines(["a:←1", "macro e = edit a:", "e"])
        out["log"] = d.s.log_text()
        out["A"] = len(core.session.stacks["A"])

    drive(core, script)
    assert any("not inside a macro" in l for l in out["log"])
    assert out["A"] == 1


# -- jog mode -----------------------------------------------------------------------
def _arm_xf(session) -> str:
    return session.node_arm.xf.typeout()


def test_jog_moves_the_arm_and_journals_hand_joints(workcell, tmp_path):
    path = tmp_path / "j.ptr"
    jr = J.Journal.create(path, J.Header())
    core = ReplCore(Session(arm=workcell), journal=jr)
    out = {}

    async def script(d):
        await d.line("m:←pointer")
        start = core.session.world.abs_loc(core.session.node_pointer)
        d.inp.send_text("free\r")
        await d.until(lambda: d.s.jog is not None)
        out["panel"] = "".join(t for _, t in d.s._jog_fragments())
        before = d.s.tree_text()
        d.inp.send_text("ZZ+x")
        await d.until(lambda: d.s.jog.moves == 3)
        out["tree while jogging"] = (before, d.s.tree_text())
        d.inp.send_text("\r")
        await d.until(d.s.idle)
        end = core.session.world.abs_loc(core.session.node_pointer)
        out["moved"] = end.p - start.p
        out["turned"] = float(np.max(np.abs(end.R - start.R)))
        out["arm"] = _arm_xf(core.session)

    drive(core, script)
    # Z twice (0.5 in each), then + (step 1 in), then x (−1 in): in WORLD's axes.
    assert np.allclose(out["moved"], [-1.0, 0.0, 1.0], atol=1e-6)
    assert out["turned"] < 1e-6
    assert "step 0.5 inches" in out["panel"] and "Enter: stop arm" in out["panel"]
    before, during = out["tree while jogging"]
    assert any(l.startswith("M:") and "*POINTER" in l for l in during)
    arm_line = next(i for i, l in enumerate(before) if "+ARM" in l)
    assert before[arm_line] != during[arm_line]          # the region follows the arm
    text = path.read_text()
    body = [l for l in text.splitlines() if not l.startswith(("#", "{", " "))]
    assert body[0] == "m:←pointer"
    assert body[1].startswith("hand joints ") and body[2] == "free"
    # Replaying the journal puts the arm where the person left it.
    workcell.set_q(workcell.home_q)
    again = ReplCore(Session(arm=workcell))
    ran, errors = again.replay(text, str(path), lambda e: pytest.fail(e.render()))
    assert (ran, errors) == (3, 0)
    assert again.session.world.abs_loc(again.session.node_arm).isclose(
        core.session.world.abs_loc(core.session.node_arm), pos_tol=1e-9, ang_tol_deg=1e-8)


def test_jog_rotates_about_r_axes_through_m(workcell):
    core = ReplCore(Session(arm=workcell))
    out = {}

    async def script(d):
        await d.lines(["m:←pointer"])
        s = core.session
        start = s.world.abs_loc(s.node_pointer)
        d.inp.send_text("free\r")
        await d.until(lambda: d.s.jog is not None)
        d.inp.send_text("C")                          # + about z, at the default step (2°)
        await d.until(lambda: d.s.jog.moves == 1)
        d.inp.send_text("\r")
        await d.until(d.s.idle)
        end = s.world.abs_loc(s.node_pointer)
        out["dp"] = end.p - start.p
        out["rel"] = start.R.T @ end.R
        out["world"] = end.R @ start.R.T

    drive(core, script)
    assert np.allclose(out["dp"], 0, atol=1e-6)         # the tip stays where it is
    ang = np.degrees(np.arctan2(out["world"][1, 0], out["world"][0, 0]))
    assert abs(ang - 2.0) < 1e-6 and abs(out["world"][2, 2] - 1) < 1e-9


def test_jog_in_a_macro_that_queues_hand_actions_is_journaled_written_out(workcell, tmp_path):
    path = tmp_path / "j.ptr"
    jr = J.Journal.create(path, J.Header())
    core = ReplCore(Session(arm=workcell), journal=jr)

    async def script(d):
        await d.line("macro tj = hand touch bracket::bore; free; a:←|pointer; free; a:←|pointer")
        d.inp.send_text("tj\r")
        await d.until(lambda: d.s.jog is not None)
        d.inp.send_text("ZZ")
        await d.until(lambda: d.s.jog.moves == 2)
        d.inp.send_text("\r")
        await d.until(d.s.idle)

    drive(core, script)
    text = path.read_text()
    assert "# tj  (written out" in text and "\ntj\n" not in text
    body = text.split("(written out")[1].splitlines()[1:]
    assert body[0] == "hand touch bracket::bore" and body[1] == "free"
    assert body[3].startswith("hand joints ") and body[4] == "free"
    workcell.set_q(workcell.home_q)
    again = ReplCore(Session(arm=workcell))
    _, n = again.replay(text, str(path), lambda e: pytest.fail(e.render()))
    assert n == 0
    a, b = again.session.stacks["A"], core.session.stacks["A"]
    assert len(a) == len(b) == 2
    assert all(x.isclose(y, pos_tol=1e-9, ang_tol_deg=1e-8) for x, y in zip(a, b))


def test_jog_errors_show_and_the_arm_stays(workcell):
    core = ReplCore(Session(arm=workcell))
    out = {}

    async def script(d):
        d.inp.send_text("free\r")
        await d.until(lambda: d.s.jog is not None)
        d.inp.send_text("+" * 7)                     # the biggest step: 10 inches
        await d.until(lambda: d.s.jog_level == 7)
        d.inp.send_text("Z" * 8)                     # soon out of reach
        await d.until(lambda: bool(d.s.jog.message))
        await asyncio.sleep(0.1)
        q1, moves = workcell.q, d.s.jog.moves
        d.inp.send_text("Z")
        await asyncio.sleep(0.2)
        out["message"] = d.s.jog.message
        out["stayed"] = np.array_equal(workcell.q, q1) and d.s.jog.moves == moves
        d.inp.send_text("\r")
        await d.until(d.s.idle)

    drive(core, script)
    assert "the arm stays" in out["message"]
    assert out["stayed"]


def test_jog_cancel_puts_the_arm_back_and_journals_nothing(workcell, tmp_path):
    path = tmp_path / "j.ptr"
    jr = J.Journal.create(path, J.Header())
    core = ReplCore(Session(arm=workcell), journal=jr)
    q0 = workcell.q
    out = {}

    async def script(d):
        d.inp.send_text("record\r")
        await d.until(lambda: d.s.jog is not None)
        d.inp.send_text("xyz")
        await d.until(lambda: d.s.jog.moves == 3)
        d.inp.send_text("\x03")                      # Ctrl-C
        await d.until(d.s.idle)
        out["log"] = d.s.log_text()
        out["A"] = len(core.session.stacks["A"])

    drive(core, script)
    assert np.allclose(workcell.q, q0)
    assert any("cancelled (Ctrl-C)" in l for l in out["log"])
    assert out["A"] == 0
    assert [l for l in path.read_text().splitlines() if not l.startswith(("#", "{", " "))] == []


def test_free_without_arm_in_the_screen_is_an_error():
    core = no_arm_core()
    out = {}

    async def script(d):
        await d.line("free")
        out["log"] = d.s.log_text()

    drive(core, script)
    assert any("this session has no arm" in l for l in out["log"])


# -- the journal --------------------------------------------------------------------
def _state(session) -> tuple:
    from pointing.runtime.display import render_display
    return (render_display(session), [v.typeout() for v in session.stacks["O"]],
            session.defaults, session.dirty)


def test_journal_is_a_replayable_script(tmp_path):
    path = tmp_path / "j.ptr"
    jr = J.Journal.create(path, J.Header(no_arm=True))
    core = no_arm_core(jr)

    async def script(d):
        await d.lines(HIERARCHY)
        await d.lines(["a:←1; a:←2; b:←3", "a:←nosuch", "a:←v 1 2 3 { comment } ; ←4",
                       "macro sq = a:←a:; *", "sq", "edit a:"])
        d.s.buffer.reset()                             # the person drops the edited line
        await d.lines(["a:←17", "b:←5", "edit b:", "", "↑"])

    drive(core, script)
    text = path.read_text()
    assert "nosuch" not in text                        # failed: not journaled
    assert "edit a:" in text and "\na:↑\no:↑\n" in text
    assert J.read_header(text).no_arm
    assert parse(text, str(path))                      # the journal is a .ptr script
    again = no_arm_core()
    ran, errors = again.replay(text, str(path), lambda e: pytest.fail(e.render()))
    assert errors == 0
    assert _state(again.session) == _state(core.session)


def test_journal_statement_texts():
    text = "a:←1; b:←2 # two\nnew x {c} ; rigid\nmacro m\n  a:←1\nend\n@x←t 1 2 3 4 5 6"
    pieces = [t for _, t in statement_texts(parse(text), text)]
    assert pieces == ["a:←1", "b:←2 # two", "new x {c}", "rigid", "macro m\n  a:←1\nend",
                      "@x←t 1 2 3 4 5 6"]


def test_failed_statement_that_moved_the_arm_is_journaled_as_where_the_arm_is(workcell, tmp_path):
    path = tmp_path / "j.ptr"
    jr = J.Journal.create(path, J.Header())
    core = ReplCore(Session(arm=workcell), journal=jr)
    s = core.session
    errors = []
    run_pipe(core, _Lines(["m:←pointer", "macro bad = dz 1; a:←nosuch", "bad", "print |arm"]),
             _Sink(), _Sink(errors))
    assert any("NOSUCH" in e for e in errors)
    text = path.read_text()
    assert "\nbad\n" not in text
    assert "# the arm moved during a statement that failed" in text
    workcell.set_q(workcell.home_q)
    again = ReplCore(Session(arm=workcell))
    ran, n = again.replay(text, str(path), lambda e: pytest.fail(e.render()))
    assert n == 0
    assert again.session.node_arm.xf.isclose(s.node_arm.xf, pos_tol=1e-9, ang_tol_deg=1e-8)


def test_failed_statement_with_queued_actions_replays_them(workcell, tmp_path):
    path = tmp_path / "j.ptr"
    jr = J.Journal.create(path, J.Header())
    core = ReplCore(Session(arm=workcell), journal=jr)
    run_pipe(core, _Lines(["hand touch bracket::bore", "macro bad = free; a:←nosuch", "bad"]),
             _Sink(), _Sink())
    assert len(core.session.queue) == 1                 # the failed statement put it back
    text = path.read_text()
    workcell.set_q(workcell.home_q)
    again = ReplCore(Session(arm=workcell))
    _, n = again.replay(text, str(path), lambda e: pytest.fail(e.render()))
    assert n == 0
    assert len(again.session.queue) == 1 and again.session.queue[0].frame == "bracket::bore"
    assert again.session.node_arm.xf.isclose(core.session.node_arm.xf, pos_tol=1e-9,
                                             ang_tol_deg=1e-8)


def test_journal_paths_and_header(state_home):
    p = J.new_journal_path()
    assert p.parent == state_home / "pointing" / "journals" and p.suffix == ".ptr"
    assert J.history_path() == state_home / "pointing" / "history"
    jr = J.Journal.create(p, J.Header(folder="/x y", scene="/s/scene.sdf", lib=["lib dir"]))
    jr.write(["new a"])
    jr.close()
    h = J.read_header(p.read_text())
    assert (h.folder, h.scene, h.no_arm, h.lib) == ("/x y", "/s/scene.sdf", False, ["lib dir"])
    with open(p, "a") as f:
        f.write("new b")                                # a journal cut off mid-line
    jr = J.Journal.append_to(p)
    jr.write(["new c"])
    jr.close()
    lines = p.read_text().splitlines()
    assert lines[-4:-2] == ["new a", "new b"] and lines[-2].startswith("# resumed: ")
    assert lines[-1] == "new c"
    assert J.is_journal(p.read_text()) and not J.is_journal("new a\n")


def test_replay_of_a_journal_cut_off_mid_line():
    errors = []
    core = no_arm_core()
    ran, n = core.replay("new a\nmacro m\n  a:←1\nend\nm\na:←t 1 2", "j.ptr", errors.append)
    assert (ran, n) == (3, 1)
    assert str(errors[0].pos).startswith("j.ptr:6:")
    assert core.session.stacks["A"][-1].typeout() == "1"


# -- resume after a crash -----------------------------------------------------------
def _ptr(*args, **kw):
    env = dict(os.environ)
    return subprocess.Popen([sys.executable, "-m", "pointing.runtime.cli", "repl", *args],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, encoding="utf-8", env=env, **kw)


def test_resume_after_kill_9(tmp_path):
    jpath = tmp_path / "crash.ptr"
    p = _ptr("--no-arm", "--journal", str(jpath), cwd=tmp_path)
    for line in HIERARCHY + ["a:←t 0 180 0 5.1 2 0", "@bracket.bore←a:↑", "a:←2.54; ←10; *",
                             "macro tw $x = a:←$x; a:←$x", "print 42"]:
        p.stdin.write(line + "\n")
    p.stdin.flush()
    assert p.stdout.readline().strip() == "42"          # everything before it has run
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    q = _ptr("--resume", str(jpath), cwd=tmp_path)
    out, err = q.communicate("show\ntw 7\nprint @bracket.bore\n", timeout=60)
    assert q.returncode == 0, err
    assert "resumed" in err and "statements replayed" in err and "failed" not in err
    assert "+BRACKET at T 0 0 0 0 0 0" in out
    assert "N:               *GRASP at T 0 0 0 0 0 0" in out
    assert "D:             +BOLT" in out
    assert "A: STACK     1: 25.4" in out
    assert out.strip().splitlines()[-1] == "T 0 180 0 5.1 2 0"
    text = jpath.read_text()
    assert "# resumed:" in text and text.rstrip().endswith("print @bracket.bore")
    assert J.read_header(text).no_arm


# -- pipe mode -------------------------------------------------------------------------
class _Lines:
    def __init__(self, lines):
        self._lines = [l + "\n" for l in lines]

    def readline(self):
        return self._lines.pop(0) if self._lines else ""


class _Sink:
    def __init__(self, into=None):
        self.parts = into if into is not None else []

    def write(self, text):
        if text.strip():
            self.parts.append(text)

    def flush(self):
        pass


def test_pipe_mode_subprocess(tmp_path):
    p = _ptr("--no-arm", cwd=tmp_path)
    out, err = p.communicate("new bracket\nmacro two\n  a:←1\n  a:←2\nend\ntwo; +\nprint a:\n"
                             "{ comment\n over lines } print 4\nhelp new\n", timeout=60)
    assert p.returncode == 0, err
    assert out.splitlines()[:2] == ["3", "4"]
    assert "new NAME" in out
    assert "journal:" in err and "*" not in out.split("\n")[0]
    p = _ptr("--no-arm", cwd=tmp_path)
    out, err = p.communicate("a:←1\nbogus ← ←\nprint a:\nmacro open\n  a:←1\n", timeout=60)
    assert p.returncode == 1
    assert out.strip() == "1"
    assert "<stdin>:2:9: error: unexpected '←'" in err and "            ^" in err
    assert "<stdin>:5:7: error: unexpected end of input" in err


def test_pipe_mode_quit_and_free_is_an_error():
    core = no_arm_core()
    out, err = [], []
    status = run_pipe(core, _Lines(["a:←1", "free", "quit", "print 99"]), _Sink(out), _Sink(err))
    assert status == 1
    assert any("no hand action is queued" in e or "no arm" in e for e in err)
    assert not any("99" in o for o in out)


# -- leaving ---------------------------------------------------------------------------
def test_quit_with_unsaved_changes_asks(tmp_path):
    core = no_arm_core()
    out = {}

    async def script(d):
        await d.line("new bracket")
        await d.line("quit")
        out["asked"] = d.s.confirm
        d.inp.send_text("n")
        await d.until(lambda: d.s.confirm is None)
        out["still"] = d.s.app.is_running
        await d.line("save " + str(tmp_path / "m.json"))
        d.inp.send_text("\x04")                       # Ctrl-D on an empty line
        await d.until(lambda: d.s.app.is_done)

    assert drive(core, script) == 0
    assert out["asked"] == "quit" and out["still"]


def test_ctrl_c_clears_the_line_and_help_lists_commands():
    core = no_arm_core()
    out = {}

    async def script(d):
        await d.keys("new half typed")
        await d.keys("\x03")
        out["buffer"] = d.s.buffer.text
        await d.line("help")
        await d.line("help edit")
        out["log"] = d.s.log_text()
        d.inp.send_text("exit\r")
        await d.until(lambda: d.s.app.is_done)

    drive(core, script)
    assert out["buffer"] == ""
    log = "\n".join(out["log"])
    assert "* new half typed ^C" in log
    assert "Commands (help WORD" in log and "edit LHS" in log
    assert "edit a: pops A: into the line" in log


# -- completion, highlighting, small parts ------------------------------------------------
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


def test_feeder_and_repl_commands():
    f = Feeder("<stdin>")
    assert f.feed("a:←1\n")[0] == "ok"
    assert f.feed("macro m\n") == ("more", None)
    assert f.feed("  a:←2\n") == ("more", None)
    kind, (program, text) = f.feed("end\n")
    assert kind == "ok" and isinstance(program.statements[0], A.MacroDef)
    kind, err = f.feed("a:←← 1\n")
    assert kind == "error" and str(err.pos) == "<stdin>:5:4"
    assert f.feed("{ open\n") == ("more", None) and f.finish() is not None
    assert repl_command(" quit ") == ("quit", "")
    assert repl_command("help dz") == ("help", "dz")
    assert repl_command("help me please") is None and repl_command("quitter") is None
    assert "calibrate" in help_text("setfid")
    s = Session(arm=None)
    s.run(parse("macro probe $d = a:←$d").statements[0])
    assert help_text("probe", s.table).startswith("PROBE is a macro: probe $d")
    assert "there is no help" in help_text("nonsense", s.table)


def test_history_goes_to_the_state_folder(state_home):
    from pointing.runtime.repl import _history
    h = _history()
    h.append_string("new bracket")
    assert "new bracket" in (state_home / "pointing" / "history").read_text()


def test_ctrl_c_stops_a_statement_at_its_next_motion(workcell):
    import threading
    from pointing.lang.errors import PtrError
    from pointing.runtime.repl import _CancellableArm
    cancel = threading.Event()
    arm = _CancellableArm(workcell, cancel)
    s = Session(arm=arm)
    s.run(parse("m:←pointer").statements[0])
    cancel.set()
    with pytest.raises(PtrError, match="interrupted"):
        s.run(parse("dz 1").statements[0])
    assert np.allclose(workcell.q, workcell.home_q)
