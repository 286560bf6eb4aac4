"""The affixment editor and cursors, with the memo's own examples."""
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pointing.lang.errors import PtrError
from pointing.lang.values import Trans, distance

from conftest import Run


def test_initial_tree(run):
    assert run.shape() == ("-WORLD", [("*FIDUCIAL", []), ("+ARM", [("+POINTER", [])])])  # Figure 1
    for c in "NDPRT":
        assert run.cur(c) == "WORLD"
    assert run.cur("M") == "ARM"
    assert run.s.cursors["K"] == []


def test_value_fetch_before_assignment(run):
    # the memo: D: winds up at WORLD (the DAD of BEAM) and N: at BRACKET
    run("new bracket; new beam")
    run("n:←bracket\nn:←beam\nd:←n:↑\n∧")
    assert run.cur("D") == "WORLD"
    assert run.cur("N") == "BRACKET"


def test_build_subpart_hierarchy_protocol(run):
    run("""
new bracket
nonrigid
d:←bracket
new bore
rigid
new handle
rigid
d:←world
new beam
nonrigid
d:←beam
new bore
rigid
d:←world
new bolt
nonrigid
d:←bolt
new grasp
rigid
""")
    assert run.shape()[1][2:] == [
        ("+BRACKET", [("*BORE", []), ("*HANDLE", [])]),
        ("+BEAM", [("*BORE", [])]),
        ("+BOLT", [("*GRASP", [])]),
    ]
    # BORE is ambiguous under WORLD, and the error lists both
    e = run.fails("n:←bore")
    assert "ambiguous" in e.message and "WORLD.BRACKET.BORE" in e.message \
        and "WORLD.BEAM.BORE" in e.message
    run("n:←bracket.bore")
    assert run.s.world.path(run.s.cursor("N")) == "WORLD.BRACKET.BORE"
    run("p:←beam; n:←bore")
    assert run.s.world.path(run.s.cursor("N")) == "WORLD.BEAM.BORE"


def test_cursor_moves_chain_and_fail_atomically(run):
    run("new a; d:←a; new b; rigid; new c; rigid; d:←b; new e; rigid")
    run("n:←e")
    run("n:∧∧∨")  # E → B → A → youngest son C
    assert run.cur("N") == "C"
    run("n:>")
    assert run.cur("N") == "B"
    run("n:/\\")
    assert run.cur("N") == "A"
    before = run.cur("N")
    e = run.fails("n:∨∨∨∨")  # A → C → (C has no sons)
    assert "has no subparts" in e.message
    assert run.cur("N") == before
    # no cursor named: the last cursor named
    run("d:←a; ∨")
    assert run.cur("D") == "C"


def test_cursor_stack_depth_four(run):
    run("new a; new b; new c; new d; new e")
    assert [n.pname for n in run.s.cursors["N"]] == ["B", "C", "D", "E"]
    run("n:↑; n:↑; n:↑")
    assert run.cur("N") == "B"
    e = run.fails("n:↑")
    assert "no earlier value" in e.message


def test_kill_and_unkill_restore_exactly(run):
    run("new box; nonrigid; d:←box; new h1; rigid; new h2; rigid; new h3; rigid")
    before = run.shape()
    run("kill box.h2")
    assert [n.pname for n in run.node("box").children()] == ["H1", "H3"]
    assert run.s.cursor("K").pname == "H2"
    with pytest.raises(PtrError):
        run("n:←h2")
    run("k:↑")
    assert run.shape() == before
    assert run.s.cursors["K"] == []


def test_no_cursor_left_on_a_killed_node(run):
    run("new box; d:←box; new lid; rigid; r:←lid; m:←lid")
    run("kill box")
    for c in "NDPRMT":
        assert all(n.alive for n in run.s.cursors[c]), c
    assert run.cur("R") == "WORLD" and run.cur("D") == "WORLD"


def test_system_nodes_are_protected(run):
    assert "cannot be killed" in run.fails("kill world").message
    assert "cannot be killed" in run.fails("kill pointer").message
    assert "cannot be killed" in run.fails("kill arm").message
    assert "cannot be re-affixed" in run.fails("n:←arm; rigid").message
    assert "would move WORLD" in run.fails("|fiducial←t 0 0 0 1 2 3").message
    assert "cannot be stored into" in run.fails("@arm←t 0 0 0 1 2 3").message
    assert "system's own" in run.fails("new arm").message


def test_affix_cycle_check(run):
    run("new a; d:←a; new b; rigid; d:←b")
    e = run.fails("n:←a; rigid")
    assert "cycle" in e.message
    e = run.fails("d:←a; rigid")
    assert "itself" in e.message


def test_affix_keeps_absolute_location(run):
    run("new plate; |plate←t 30 40 50 1 2 3; new peg; |peg←t 0 90 0 4 5 6")
    peg_abs = run.s.world.abs_loc(run.node("peg"))
    run("d:←plate; n:←peg; rigid")
    assert run.node("peg").dad is run.node("plate")
    dp, da = distance(run.s.world.abs_loc(run.node("peg")), peg_abs)
    assert dp < 1e-12 and da < 1e-9


def test_store_absolute_moves_rigid_parent(run):
    # the trap: after new bore; rigid, storing |bore moves its rigid parent
    run("new bracket; nonrigid; d:←bracket; new bore; rigid; @bore←t 0 180 0 5.1 2 0")
    run("|bore←t 0 180 0 15.1 2 0")
    assert np.allclose(run.s.world.abs_loc(run.node("bracket")).p, [10, 0, 0])
    assert run.node("bore").xf == Trans.from_angles(0, 180, 0, 5.1, 2, 0)


def test_handle_edit_sequence_as_stores(run):
    run("new bracket; d:←bracket; new handle; rigid; @handle←t 0 179.3 1.8 0 0 .01")
    run("@handle←t 0 180 0 0 0 0")
    assert run.node("handle").xf == Trans.from_angles(0, 180, 0, 0, 0, 0)
    run("@handle←t 0 179.3 1.8 0 0 .01")
    run("a:←@handle\na:↑\na:←t 0 180 0 0 0 0\n@handle←a:↑")
    assert run.node("handle").xf.typeout() == "T 0 180 0 0 0 0"
    assert "interactive" in run.fails("edit @handle").message


def box_world(run):
    run("""
new box; nonrigid; d:←box
new hole1; rigid; @hole1←t 0 180 0 1 1 2
d:←hole1; new approach; nonrigid; @approach←t 0 0 0 0 0 1
d:←box
new hole2; rigid; @hole2←t 0 180 0 3 1 2
new grasp; nonrigid
new bottom; nonrigid
new cover; nonrigid; @cover←t 0 0 0 0 0 2
new gasket; nonrigid; @gasket←t 0 0 0 0 0 2.5
d:←world; n:←world; p:←world
""")


def test_copy_and_merge_sequence(run):
    box_world(run)
    run("""
new tmp
d:←n:
p:←box
copy hole1
rigid
n:↑
copy hole2
rigid
n:↑
""")
    assert run.cur("N") == "TMP" and run.cur("D") == "TMP"
    tmp = run.node("tmp")
    assert run.shape(tmp) == ("-TMP", [("*HOLE1", [("+APPROACH", [])]), ("*HOLE2", [])])
    run("""
copy
d:←cover
merge
kill
n:↑
d:←gasket
merge
kill
""")
    holes = [("*HOLE1", [("+APPROACH", [])]), ("*HOLE2", [])]
    assert run.shape()[1][2:] == [
        ("+BOX", [("*HOLE1", [("+APPROACH", [])]), ("*HOLE2", []), ("+GRASP", []),
                  ("+BOTTOM", []), ("+COVER", holes), ("+GASKET", holes)])]
    # merge is the affixment operation per son: the holes of COVER and GASKET lie exactly
    # where BOX's holes lie ("in the corresponding position")
    w = run.s.world
    box = w.find(["BOX"], w.root)
    originals = {n.pname: n for n in box.children()}
    for hole in ("HOLE1", "HOLE2"):
        box_hole = originals[hole]
        for part in ("COVER", "GASKET"):
            moved = w.find([part, hole], w.root)
            assert w.abs_loc(moved).isclose(w.abs_loc(box_hole)), (part, hole)
            assert moved.how == box_hole.how
    approach = originals["HOLE1"].son
    assert w.abs_loc(w.find(["COVER", "HOLE1", "APPROACH"], w.root)).isclose(w.abs_loc(approach))
    # now HOLE1 is in three places under BOX, and box.hole1 says so
    assert "ambiguous" in run.fails("n:←box.hole1").message
    run.s.world.check()


def test_all_or_nothing_inside_a_macro(run):
    run("new a; macro bad = new b; rigid; n:←nosuch")
    before = run.shape()
    cursors = {c: list(v) for c, v in run.s.cursors.items()}
    e = run.fails("bad")
    assert "NOSUCH" in e.message
    assert run.shape() == before
    assert run.s.cursors == cursors
    assert "in a macro called at t.ptr:1:1" in e.render()


EDITOR_COMMANDS = st.sampled_from([
    "new a", "new b", "new c", "rigid", "nonrigid", "independent", "kill", "k:↑", "copy",
    "merge", "n:∧", "n:∨", "n:<", "n:>", "n:↑", "d:←n:", "d:∧", "d:↑", "d:←world",
    "n:←a", "d:←b", "@n:←t 10 20 30 1 2 3", "|n:←t 0 90 0 4 5 6", "n:←d:", "kill d:",
])


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(EDITOR_COMMANDS, min_size=1, max_size=30))
def test_random_editor_sequences_keep_the_tree_consistent(cmds):
    r = Run()
    w = r.s.world
    for cmd in cmds:
        before = {n.id: (w.abs_loc(n), n.dad, n.how, n.xf) for n, _ in w.walk(w.root)}
        shape = r.shape()
        errors = []
        r.s.run_text(cmd, "t.ptr", on_error=errors.append)
        w.check()
        for c, stack in r.s.cursors.items():
            if c != "K":
                assert all(n.alive for n in stack)
        if errors:  # a failed statement changes nothing
            assert r.shape() == shape
            after = {n.id: (w.abs_loc(n), n.dad, n.how, n.xf) for n, _ in w.walk(w.root)}
            assert after == before
            continue
        if cmd in ("rigid", "nonrigid", "independent"):
            # affixment keeps every node's absolute location
            for n, _ in w.walk(w.root):
                if n.id in before:
                    dp, da = distance(w.abs_loc(n), before[n.id][0])
                    assert dp < 1e-9 and da < 1e-7, (cmd, n)
        if cmd.startswith("kill") or cmd == "k:↑":
            # nodes that stay keep their XF and links
            for n, _ in w.walk(w.root):
                if n.id in before and cmd != "k:↑":
                    assert n.xf == before[n.id][3]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.sampled_from(["new a", "new b", "rigid", "nonrigid", "d:←n:", "n:∧", "d:∧"]),
                max_size=15), st.sampled_from(["kill", "kill d:"]))
def test_kill_then_unkill_restores_the_tree(cmds, kill):
    r = Run()
    for c in cmds:
        r.s.run_text(c, "t.ptr", on_error=lambda e: None)
    before = r.shape()
    errors = []
    r.s.run_text(kill, "t.ptr", on_error=errors.append)
    if errors:
        return
    r("k:↑")
    assert r.shape() == before
    r.s.world.check()


def _routes(message: str) -> list[str]:
    """The ``n:←…`` ways to reach each candidate that an ambiguity error names."""
    import re
    return re.findall(r"(n:←[^(),]*?)\)", message)


def test_ambiguity_names_identical_candidates_distinctly(run):
    # Issue 13: after copy plate both are WORLD.PLATE; each is named by its place among
    # its brothers and a way to reach it that can be typed as it is.
    run("new plate; new hole; d:←plate; n:←hole; rigid; d:←world; copy plate")
    e = run.fails("n:←plate")
    assert "WORLD.PLATE (3rd of WORLD's 4 sons: n:←world; n:∨>)" in e.message
    assert "WORLD.PLATE (4th of WORLD's 4 sons: n:←world; n:∨)" in e.message
    reached = []
    for route in _routes(e.message):
        run(route)
        reached.append(run.s.cursor("N"))
    assert len(reached) == 2 and reached[0] is not reached[1]
    assert all(n.pname == "PLATE" for n in reached)
    # the holes differ only by their dads: named by the dad's place
    e = run.fails("n:←hole")
    assert "under PLATE, 3rd of WORLD's 4 sons: n:←world; n:∨>∨" in e.message
    holes = []
    for route in _routes(e.message):
        run(route)
        holes.append(run.s.cursor("N"))
    assert [h.dad for h in holes] == reached
    assert "∨ goes to the youngest son" in e.hint


def test_ambiguity_candidate_whose_path_does_not_reach_it(run):
    run("new a; new b; d:←a; n:←b; rigid; d:←world; new b")
    e = run.fails("n:←b")
    assert "WORLD.A.B, WORLD.B (n:←world; n:∨)" in e.message   # a.b reaches the first
    run("n:←world; n:∨")
    assert run.s.world.path(run.s.cursor("N")) == "WORLD.B" and run.s.cursor("N").dad is run.s.world.root
    # distinct paths that each reach their node are listed as they are
    run("new c; d:←c; new bore; rigid; d:←a; new bore; rigid")
    e = run.fails("n:←bore")
    assert "it could be WORLD.A.BORE, WORLD.C.BORE" in e.message or \
        "it could be WORLD.C.BORE, WORLD.A.BORE" in e.message


def test_ambiguity_routes_respect_p(run):
    run("new box; new plate; d:←box; rigid; d:←world; n:←box; copy; p:←n:")
    run("n:←plate")                     # under P: (the copy) there is one
    mine = run.s.cursor("N")
    e = run.fails("n:←world.plate")     # from the root there are two
    got = []
    for route in _routes(e.message):
        run(route)
        got.append(run.s.cursor("N"))
    assert len(got) == 2 and mine in got and got[0] is not got[1]
