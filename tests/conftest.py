import os
import sys
import tempfile

import pytest

from pointing.lang.errors import PtrError
from pointing.runtime.session import Session

# -- the test tiers ----------------------------------------------------------------------
# Two markers (pyproject.toml): ``drake``, the test builds a Drake workcell or plant (or runs
# a command with the arm), and ``franky``, it drives franky-sim.  The fast tier is
#     python -m pytest -m "not drake and not franky"
# A test is marked by its file (NEEDS), by a fixture it takes (DRAKE_FIXTURES,
# FRANKY_FIXTURES: franky-sim's ``sim``), or by its name (DRAKE_TESTS: the test, or one
# parametrized case of it, ``name[id]``); a doc's examples by whether they run with the arm.  When -m leaves a marker out, importing what it names fails, in the
# tests and in the processes they start, so that a test that needs it and is not marked fails
# instead of running slowly.
NEEDS = {
    "test_arm.py": ("drake",), "test_any_arm.py": ("drake",), "test_view.py": ("drake",),
    "test_kinematics_fast.py": ("drake",), "test_lift_off.py": ("drake",),
    "test_end_to_end.py": ("drake",), "test_programs.py": ("drake",),
    "test_accuracy.py": ("drake",), "test_evidence_carry.py": ("drake",),
    "test_accuracy_repl.py": ("drake",), "test_repl_jog.py": ("drake",),
    "test_franka.py": ("drake", "franky"), "test_fr3_model.py": ("drake", "franky"),
    "test_ik_fast.py": ("drake",), "test_vision_sim.py": ("drake",),
    "test_chainik.py": ("drake",), "test_touch_fast.py": ("drake",),
    "test_shapes_program.py": ("drake",), "test_web_browser.py": ("drake",),
    "test_shapes_franka.py": ("drake", "franky"), "test_replay_franka.py": ("drake", "franky"),
}
DRAKE_FIXTURES = frozenset({"arm_workcell", "workcell", "arm_session", "sim_arm", "quickstart",
                            "shapes"})
FRANKY_FIXTURES = frozenset({"sim"})
DRAKE_TESTS = frozenset({    # the other tests that need Drake: "file.py::test_name"
    "test_arith.py::test_trans_algebra_agrees_with_drake",
    "test_exports.py::test_the_golden_files_are_read_by_the_real_readers",
    "test_exports.py::test_a_thousand_random_nodes_read_back_by_drake",
    "test_exports.py::test_a_structure_below_world_is_placed_at_its_absolute_location",
    "test_exports.py::test_ptr_export_from_a_saved_model_and_an_al_file",
    "test_hostile.py::test_a_failed_bend_is_not_journalled_and_resume_agrees",
    "test_hostile.py::test_the_shaft_cannot_be_driven_into_the_table",
    "test_hostile.py::test_a_dmove_cannot_drive_the_shaft_through_the_beam",
    "test_hostile.py::test_a_touch_whose_shaft_would_enter_a_part_is_refused",
    "test_hostile.py::test_a_bend_that_would_put_the_shaft_through_a_part_is_refused_and_the_shaft_follows_a_bend",
    "test_hostile_arm.py::test_ptr_run_with_an_arm_whose_limits_are_crossed_exits_2",
    "test_first_contact.py::test_ptr_run_view_without_a_terminal_stays_open_until_ctrl_c",
    # ptr al --system builds the default workcell to name the system's nodes
    "test_first_contact.py::test_ptr_al_system_writes_the_system_nodes_a_session_has",
    "test_first_contact.py::test_ptr_al_system_of_an_al_file_and_of_a_part",
    "test_first_contact.py::test_the_al_docs_ptr_al_system_example_prints_what_it_shows",
    "test_shapes_session.py::test_a_journal_carries_shapes_when_it_is_replayed",
    "test_shapes.py::test_exports_give_drake_the_shapes",
    "test_shapes_session.py::test_a_wall_typed_in_is_an_obstacle_when_taught_not_with_the_scene",
    "test_shapes_session.py::test_with_taught_obstacles_the_scene_is_not_checked",
    "test_shapes_session.py::test_the_view_draws_a_shape_translucent_at_its_node",
    "test_shapes_session.py::test_the_shaft_and_the_hand_actions_are_checked_against_what_set_obstacles_says",
    "test_steps_session.py::test_replay_on_the_stanford_arm_carries_the_parts",
    "test_steps_session.py::test_replay_refuses_a_destination_inside_another_part",
    "test_steps_session.py::test_replay_of_the_memos_order_stops_at_the_table_and_keeps_the_last_step",
    "test_steps_session.py::test_replay_on_the_fr3",
    "test_steps_session.py::test_replay_checks_its_motions_against_the_taught_shapes",
})


def _doc_needs_the_arm(item) -> bool:
    """A doc's examples run with the arm unless every block that runs says no-arm."""
    path = getattr(getattr(item, "callspec", None), "params", {}).get("path")
    if path is None:
        return False
    from doc_examples import blocks
    return any(b.is_ptr and "syntax" not in b.words and "no-arm" not in b.words
               for b in blocks(path))
_BLOCKED = {"drake": ("pydrake",), "franky": ("franky", "franky_sim")}


def pytest_collection_modifyitems(config, items):
    for item in items:
        name = item.path.name
        marks = set(NEEDS.get(name, ()))
        fixtures = getattr(item, "fixturenames", ())
        if DRAKE_FIXTURES.intersection(fixtures) or f"{name}::{item.originalname}" in DRAKE_TESTS \
                or f"{name}::{item.name}" in DRAKE_TESTS \
                or (name == "test_docs.py" and item.originalname == "test_examples_run_as_shown"
                    and _doc_needs_the_arm(item)):
            marks.add("drake")
        if FRANKY_FIXTURES.intersection(fixtures):
            marks.add("franky")
        for m in sorted(marks):
            item.add_marker(getattr(pytest.mark, m))


def _left_out(config) -> list:
    expr = config.getoption("markexpr", "") or ""
    return [mark for mark in _BLOCKED if f"not {mark}" in expr]


def pytest_ignore_collect(collection_path, config):
    """A file every test of which is left out is not even imported (it may import Drake)."""
    if set(NEEDS.get(collection_path.name, ())) & set(_left_out(config)):
        return True
    return None


def pytest_configure(config):
    blocked = [mod for mark in _left_out(config) for mod in _BLOCKED[mark]]
    if blocked:   # a folder of packages that refuse to be imported, first on the path
        folder = tempfile.mkdtemp(prefix="pointing-tier-")
        for mod in blocked:
            os.makedirs(os.path.join(folder, mod))
            with open(os.path.join(folder, mod, "__init__.py"), "w") as f:
                f.write(f"raise ImportError('{mod} is not in this tier of the tests "
                        "(tests/conftest.py: NEEDS, DRAKE_FIXTURES, DRAKE_TESTS)')\n")
        sys.path.insert(0, folder)
        os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [folder, os.environ.get("PYTHONPATH")]))


class Run:
    """A session without the arm, with its output collected."""

    def __init__(self, **kw):
        self.output: list[str] = []
        self.warnings: list[PtrError] = []
        self.s = Session(arm=kw.pop("arm", None), out=self.output.append,
                         note=self.output.append, warn=self.warnings.append, **kw)

    def __call__(self, text: str, name: str = "t.ptr") -> "Run":
        errors: list[PtrError] = []
        n = self.s.run_text(text, name, on_error=errors.append)
        if n:
            raise errors[0]
        return self

    def fails(self, text: str, name: str = "t.ptr") -> PtrError:
        errors: list[PtrError] = []
        self.s.run_text(text, name, on_error=errors.append)
        assert errors, f"expected {text!r} to fail"
        return errors[0]

    def node(self, dotted: str):
        return self.s.world.find(dotted.upper().split("."), self.s.world.root)

    def cur(self, c: str) -> str:
        return self.s.cursor(c).pname

    def top(self, s: str = "A"):
        return self.s.stacks[s][-1]

    def shape(self, root=None) -> list:
        """The tree as nested (mark+name, [sons]) from ``root`` (WORLD)."""
        from pointing.lang.tree import HOW_MARK
        w = self.s.world
        root = root or w.root

        def rec(n):
            return (HOW_MARK[n.how] + n.pname, [rec(c) for c in n.children()])
        return rec(root)


@pytest.fixture
def run():
    return Run()


@pytest.fixture(scope="session")
def arm_workcell():
    from pointing.runtime.arms.sim import SimulatedArm
    return SimulatedArm()
