"""Shared by the accuracy tests (test_accuracy.py, test_evidence_carry.py): a simulated arm of
the default model for a test module, and a session on it that starts as a fresh one would."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import Run

NOMINAL_BEND = np.array([0.0, 0.0, 6 * 0.0254])   # the pointer as the model has it, in metres


@pytest.fixture(scope="module")
def arm():
    """One simulated arm of the default model for the test module (import this fixture)."""
    return Run(arm="default").s.arm


def session(arm, **kw) -> Run:
    """A session on ``arm``, the arm back at its home pose with the nominal pointer (an
    earlier test may have left it touching a part or bent its pointer)."""
    for name in ("move_to_q", "person_moves_to"):
        if hasattr(arm, name):
            getattr(arm, name)(arm.home_q)
            break
    arm.bend(NOMINAL_BEND)
    return Run(arm=arm, **kw)
