"""Shared set-up: offscreen rendering, and a simulated robot that is closed whatever the test does."""

import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")


@pytest.fixture
def sim_robot():
    """A nominal SimRobot on the 60 x 60 mm sheet, closed after the test."""
    from cpgdraw.robots import SimRobot

    with SimRobot((60.0, 60.0)) as robot:
        yield robot
