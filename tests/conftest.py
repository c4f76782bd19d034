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


def pytest_collection_modifyitems(config, items):
    """The tests marked slow first, each file's others in their order: the two workers take the long ones early
    and end together on short ones, where a long one drawn last kept one worker busy while the other idled."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
