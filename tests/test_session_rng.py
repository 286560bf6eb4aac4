"""The session's random generator is part of its state: a failed statement puts it back.

(Its state is saved only when a statement first uses it: these tests check that this
saving-on-use is exact, with the noise of the simulated person and with ``set seed``.)"""
from __future__ import annotations

import numpy as np
import pytest

from pointing.lang.errors import PtrError
from pointing.lang.parser import parse
from pointing.runtime.session import Session


def _session(arm):
    arm.person_moves_to(arm.home_q)
    s = Session(arm=arm, out=lambda text: None)
    for stmt in parse("set noise 0.05; set seed 3").statements:
        s.run(stmt)
    return s


def _state(s):
    return s.rng.bit_generator.state


def test_a_failed_statement_that_drew_noise_puts_the_generator_back(arm_workcell):
    s = _session(arm_workcell)
    before = _state(s)
    stmt = parse("macro bad = hand touch bracket; free; kill world\nbad").statements
    s.run(stmt[0])
    with pytest.raises(PtrError):
        s.run(stmt[1])
    assert _state(s) == before
    # and the next draw is the one the failed statement made, not a later one
    assert s.run_text("hand touch bracket; free") == 0
    q1 = np.array(s.arm.q)
    s2 = _session(arm_workcell)
    assert s2.run_text("hand touch bracket; free") == 0
    assert np.allclose(q1, s2.arm.q)


def test_a_failed_set_seed_puts_the_old_generator_back(arm_workcell):
    s = _session(arm_workcell)
    before = _state(s)
    stmt = parse("macro reseed = set seed 9; kill world\nreseed").statements
    s.run(stmt[0])
    with pytest.raises(PtrError):
        s.run(stmt[1])
    assert _state(s) == before
    s.run(parse("set seed 9").statements[0])
    assert _state(s) == np.random.default_rng(9).bit_generator.state


def test_statements_that_succeed_keep_their_draws(arm_workcell):
    s = _session(arm_workcell)
    before = _state(s)
    assert s.run_text("hand touch bracket; free") == 0
    assert _state(s) != before
