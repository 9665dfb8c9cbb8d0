"""Shared rigs of the closed-loop tests: built once per module (a scene, its hover capture)."""

from __future__ import annotations

import pytest

from twin.core.grasp_shifts import Condition


@pytest.fixture(scope="module")
def pawn_rig():
    """A pawn on a1 shifted to the square's edge, upwards, with its hover capture."""
    from twin.closedloop.trial import GraspRig

    rig = GraspRig(Condition("pawn", "a1", "edge", "up"))
    yield rig
    rig.close()
