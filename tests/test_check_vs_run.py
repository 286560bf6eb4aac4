"""The checker and the interpreter agree: a statement the checker passes runs, and one it
reports fails, for everything the checker can know (stacks, types, cursors, defaults)."""
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pointing.lang.checker import check_program
from pointing.lang.parser import parse

from conftest import Run

STATEMENTS = [
    "a:←3", "a:←-2.5", "b:←7", "a:←v 1 2 3", "b:←v 0 1 0", "a:←t 10 20 30 1 2 3",
    "b:←t 0 90 0 4 5 6", "←4", "←v 3 0 1", "a:↑", "b:↑", "↑", "o:↑", "a:←o:↑", "b:←o:↑",
    "a:←b:", "b:←a:↑", "a:↔", "b:↔", "↔", "+", "-", "*", "a:+", "b:-", "a:*", "b:*", "cross",
    "a:--", "b:neg", "inverse", "a:inverse", "magn", "b:magn", "dpart", "a:dpart", "rpart",
    "vtrans", "b:vtrans", "xpart", "a:zpart", "print a:", "print b:↑", "n:←world",
    "d:←n:", "n:↑", "d:↑", "new part", "d:←n:↑", "p:↑", "a:←|world", "a:←@fiducial",
    "b:←n:", "new q; @n:←a:↑", "k:↑", "n:←3", "a:←n:↑",
]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(STATEMENTS), min_size=1, max_size=25))
def test_checker_and_interpreter_fail_on_the_same_statements(stmts):
    text = "\n".join(stmts) + "\n"
    program = parse(text, "t.ptr")
    checked = {p.pos.line for p in check_program(program) if p.severity == "error"}
    r = Run()
    ran = set()
    r.s.run_text(text, "t.ptr", keep_going=True, on_error=lambda e: ran.add(e.pos.line))
    assert checked == ran, (text, checked, ran)


# (beam::bore's +z runs into the solid beam: v 0 0 -1 is a point 1 inch out from its end face;
# the pointer's shaft cannot follow the tip into a part since issue 15)
ARM_STATEMENTS = ["hand touch bracket", "hand touch beam::bore v 0 0 -1", "free", "record",
                  "setfid", "hand touch fiducial", "a:←arm", "dpart", "construct", "a:↑",
                  "hand joints 0 70 21.6 -90 -110 0", "joy", "edit a:"]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(ARM_STATEMENTS), min_size=1, max_size=10))
def test_they_agree_on_the_operator_queue_too(arm_workcell, stmts):
    text = "\n".join(stmts) + "\n"
    program = parse(text, "t.ptr")
    checked = {p.pos.line for p in check_program(program) if p.severity == "error"}
    arm_workcell.person_moves_to(arm_workcell.home_q)
    r = Run(arm=arm_workcell)
    ran = set()
    r.s.run_text(text, "t.ptr", keep_going=True, on_error=lambda e: ran.add(e.pos.line))
    # construct of three recorded points can only fail at run time (collinear points)
    ran -= {i + 1 for i, s in enumerate(stmts) if s == "construct"} - checked
    assert checked == ran, (text, checked, ran)
