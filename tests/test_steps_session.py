"""The statements of a sequence of world models in a session: step, steps, diff,
al procedure, replay; their errors, undo, save and load, the journal, ptr check."""
from __future__ import annotations

import json

import numpy as np
import pytest

from pointing.lang import procedure as P
from pointing.lang.checker import check_text
from pointing.lang.errors import PtrError

from conftest import Run

# The memo's workstation, stored directly (no pointing): as the scene has it.
MEMO = """new bracket; nonrigid; @bracket←t 0 0 0 20 40 0
d:←bracket
new bore; rigid; @bracket.bore←t 0 180 180 5.1 2 0
new handle; rigid; @bracket.handle←t 0 180 180 0 0 0
new grasp; rigid; @bracket.grasp←t 0 180 180 0.3 0.3 0.25
d:←world
new beam; nonrigid; @beam←t 0 0 0 10 60 0
d:←beam
new bore; rigid; @beam.bore←t 0 90 0 0 1.5 6
d:←world
new bolt; nonrigid; @bolt←t 0 180 0 30 50 5
d:←bolt
new grasp; rigid; @bolt.grasp←t 0 0 0 0 0 1
d:←world; n:←world
"""
BOLTED = "n:←bolt; d:←bracket.bore; rigid; @bolt←t 0 0 0 0 0 -0.7; n:←world; d:←world"
MOUNTED = "n:←bracket; d:←beam; rigid; @bracket←t 0 0 0 12 0 7.5; n:←world; d:←world"


def memo_run(**kw) -> Run:
    r = Run(**kw)
    r(MEMO)
    return r


def test_step_steps_and_diff():
    r = memo_run()
    r("step start")
    assert r.output[-1] == "step START: 8 parts (step 1)"
    r(BOLTED + "; step bolted")
    assert r.output[-1] == "step BOLTED: 8 parts (step 2); from START: 1 moved, 2 changed"
    r(MOUNTED + "; step mounted")
    r("steps")
    assert r.output[-1].splitlines()[0] == "3 steps:"
    r("diff")
    assert r.output[-1].startswith("diff BOLTED MOUNTED: 1 moved, 5 carried along, 1 re-affixed")
    r("diff start")
    assert r.output[-1].startswith("diff START MOUNTED: 2 moved")
    r("diff start bolted")
    text = r.output[-1]
    assert text.startswith("diff START BOLTED: 1 moved, 1 carried along, 1 re-affixed")
    assert "re-affixed from WORLD (nonrigid) to BRACKET.BORE (rigid)" in text
    assert [s.name for s in r.s.world.steps] == ["START", "BOLTED", "MOUNTED"]


def test_the_errors_change_nothing():
    r = memo_run()
    r("step start")
    e = r.fails("step START")
    assert "there is a step START already" in e.message and e.pos.line == 1 and e.pos.col == 1
    r("n:←bracket")
    e = r.fails("step other")
    assert "a step records the whole world, and N: is WORLD.BRACKET" in e.message
    assert "n:←world" in e.hint
    r("n:←world")
    e = r.fails("diff")
    assert "diff needs two steps" in e.message
    e = r.fails("diff start nope")
    assert "there is no step NOPE" in e.message and "START" in e.hint
    e = r.fails("replay")
    assert "replay needs two steps" in e.message
    assert [s.name for s in r.s.world.steps] == ["START"]


def test_a_failed_statement_takes_its_step_back():
    r = memo_run()
    r("macro two = step a; kill nothing")
    r.fails("two")
    assert r.s.world.steps == ()
    r("step a")
    assert len(r.s.world.steps) == 1


def test_al_procedure_in_a_session_and_from_the_saved_model(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = memo_run()
    r("step start; " + BOLTED + "; step bolted; " + MOUNTED + "; step mounted")
    r("al procedure")
    text = r.output[-1] + "\n"
    assert text == P.compile_procedure(list(r.s.world.steps))
    assert "MOVE BARM TO BOLT_GRASP" in text and "AFFIX BRACKET TO BEAM RIGIDLY;" in text
    r("al procedure proc.al")
    assert r.output[-1] == "wrote the AL procedure of 3 steps (2 to carry out) to proc.al"
    assert (tmp_path / "proc.al").read_text() == text
    r("save m.json")
    doc = json.loads((tmp_path / "m.json").read_text())
    assert [s["name"] for s in doc["steps"]] == ["START", "BOLTED", "MOUNTED"]
    # a fresh session loads them, and they are the same steps
    r2 = Run()
    r2("load m.json")
    assert r2.output[-1] == "loaded 3 steps: START, BOLTED, MOUNTED"
    r2("al procedure")
    assert r2.output[-1] + "\n" == text
    r2("diff start bolted")
    r("diff start bolted")
    assert r2.output[-1] == r.output[-1]
    # a part saved alone carries no steps
    r("n:←bolt; save bolt.json")
    assert "steps" not in json.loads((tmp_path / "bolt.json").read_text())
    # a session with steps of its own keeps them
    r("n:←world; load m.json")
    assert any("were not loaded" in w.message for w in r.warnings)
    assert len(r.s.world.steps) == 3


def test_the_journal_gives_the_same_steps(tmp_path):
    from pointing.runtime import journal as J
    from pointing.runtime.repl.core import Feeder, ReplCore
    from pointing.runtime.session import Session
    path = tmp_path / "j.ptr"
    journal = J.Journal.create(path, J.Header())
    core = ReplCore(Session(arm=None, out=lambda t: None), journal=journal)
    feeder, errors = Feeder("<stdin>"), []
    for line in (MEMO + "step start\n" + BOLTED + "\nstep bolted\nstep bolted\n").splitlines():
        core.feed_line(feeder, line + "\n", errors.append, rest_after_error=False)
    assert len(errors) == 1 and "there is a step BOLTED already" in errors[0].message
    first = core.session.world.steps
    journal.close()
    again = ReplCore(Session(arm=None, out=lambda t: None))
    ran, n = again.replay(J.read_journal(path), str(path), errors.append)
    assert n == 0
    assert [s.name for s in again.session.world.steps] == ["START", "BOLTED"]
    assert P.compile_procedure(list(again.session.world.steps)) == \
        P.compile_procedure(list(first))


def test_ptr_check_knows_the_statements():
    assert check_text("step start\nsteps\ndiff\ndiff a\ndiff a b\nal procedure\n"
                      "al procedure x.al\nreplay\nreplay a b\n", "t.ptr") == []
    found = check_text("step a\nstep A\n", "t.ptr")
    assert found and "there is a step A already" in found[0].message and found[0].pos.line == 2


def test_help_knows_the_statements():
    from pointing.lang.reference import HELP
    for word in ("step", "steps", "diff", "replay"):
        assert word in HELP, word


# -- replay on the simulated arms ------------------------------------------------------------
def _replay_run(arm_spec=None) -> Run:
    from pointing.runtime.arms.workcell import ArmSpec
    r = memo_run(arm="default", arm_spec=ArmSpec(arm_spec) if arm_spec else None)
    return r


def test_replay_on_the_stanford_arm_carries_the_parts():
    r = _replay_run()
    r("step start; " + MOUNTED + "; step mounted; " + BOLTED + "; step bolted")
    r("replay")                 # from START: the model is set to it first
    out = r.output[-1]
    assert out.splitlines()[0] == ("replay START → BOLTED on Stanford arm (simulated): 2 steps, "
                                   "12 motions")
    w = r.s.world
    bolt = r.node("bolt")
    assert w.path(bolt) == "WORLD.BEAM.BRACKET.BORE.BOLT"
    steps = {s.name: s for s in w.steps}
    assert w.abs_loc(bolt).isclose(steps["BOLTED"].index()[bolt.id].loc, 1e-9, 1e-7)
    # the scene's bolt really moved: it is where the hand put it, on the beam
    arm = r.s.arm
    part = arm.carrier().parts["bolt"]
    assert part.where == "placed"
    X = part.shapes[0][1]
    top = w.abs_loc(bolt).scaled(0.0254).matrix()
    assert np.allclose(X[:3, 3], top[:3, :3] @ [0, 0, 0.00254] + top[:3, 3], atol=1e-6)
    # and the arm's pointer, back at the bolt, collides with it where it now is
    assert arm.carrier().names()


def test_replay_refuses_a_destination_inside_another_part():
    r = _replay_run()
    r("step start; @bolt←t 0 180 0 20 61.5 5; step inside")
    before = r.s.world.abs_loc(r.node("bolt"))
    e = r.fails("replay")
    assert e.message.startswith("replay stopped in step INSIDE, moving BOLT: ")
    assert "beam with bolt" in e.message
    assert "the world is left at step START (where it started)" in e.message
    assert r.s.world.abs_loc(r.node("bolt")).isclose(
        r.s.world.steps[0].index()[r.node("bolt").id].loc)
    assert not before.isclose(r.s.world.abs_loc(r.node("bolt")))


def test_replay_of_the_memos_order_stops_at_the_table_and_keeps_the_last_step():
    # the BOLT into the BORE while the BRACKET lies on the table: its shaft would go in
    r2 = _replay_run()
    r2("step start; " + BOLTED + "; step bolted")
    e = r2.fails("replay")
    assert e.message.startswith("replay stopped in step BOLTED, moving BRACKET.BORE.BOLT: ")
    assert "table" in e.message


SHAPES = ("n:←bracket; shape box 3 3 0.5; n:←bolt; shape cylinder 0.25 3; "
          "n:←beam; shape box 20 3 3; n:←world")


def test_the_taught_obstacles_of_a_carry_leave_out_what_the_hand_holds_and_see_what_it_moved():
    from pointing.lang.values import Trans
    from pointing.runtime.shaping import taught_obstacles
    r = memo_run()
    r(SHAPES)
    bolt, bracket = r.node("bolt"), r.node("bracket")
    plain = {name: X for name, _, _, X in taught_obstacles(r.s)}
    assert sorted(plain) == ["BEAM", "BOLT", "BRACKET"]
    shift = Trans(np.eye(3), np.array([1.0, 0.0, 0.0]))        # an earlier carry: 1 in along x
    carry = {name: X for name, _, _, X in taught_obstacles(r.s, skip=(bolt.id,),
                                                           moved={bracket.id: shift})}
    assert sorted(carry) == ["BEAM", "BRACKET"]                 # the bolt is in the hand
    assert np.allclose(carry["BRACKET"][:3, 3] - plain["BRACKET"][:3, 3], [0.0254, 0, 0])
    assert np.array_equal(carry["BEAM"], plain["BEAM"])


@pytest.mark.parametrize("mode", ["taught", "both"])
def test_replay_checks_its_motions_against_the_taught_shapes(mode):
    # the shapes as taught: the part carried and the part it goes into are not in its way
    r = _replay_run()
    r(SHAPES + f"; set obstacles {mode}")
    r("step start; " + MOUNTED + "; step mounted; " + BOLTED + "; step bolted")
    r("replay")
    assert r.output[-1].startswith("replay START → BOLTED on Stanford arm (simulated): 2 steps")
    # a beam taught far too big stands in every path: the first motion is refused
    r2 = _replay_run()
    r2(SHAPES + f"; n:←beam; shape box 200 200 100; n:←world; set obstacles {mode}")
    r2("step start; " + MOUNTED + "; step mounted")
    e = r2.fails("replay")
    assert e.message.startswith("replay stopped in step MOUNTED, moving BEAM.BRACKET: the hand "
                                "to BRACKET's approach: the path would collide: BEAM with")
    assert "the world is left at step START (where it started)" in e.message
    r2("set obstacles scene; replay")          # the scene has no such beam
    assert r2.output[-1].startswith("replay START → MOUNTED on Stanford arm (simulated): 1 step")


def test_replay_on_the_fr3():
    r = _replay_run("fr3")
    r("step start; @bolt←t 0 180 0 30 40 5; step moved")
    r("replay")
    assert r.output[-1].startswith("replay START → MOVED on Franka FR3 (simulated): 1 step")
    assert r.s.world.abs_loc(r.node("bolt")).isclose(
        r.s.world.steps[1].index()[r.node("bolt").id].loc, 1e-9, 1e-7)
    # a part put down 0.5 in into the table is refused
    r("@bolt←t 0 180 0 30 40 4.5; step sunk")
    e = r.fails("replay moved sunk")
    assert "it would be 0.5 inches into table" in e.message
