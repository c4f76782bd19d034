"""Robot variants: the nominal spec is today's robot to the bit; sampled ones are plausible, seeded, recorded."""

import mujoco
import numpy as np
import pytest

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs import RobotSpec
from cpgdraw.envs.simulator import StrokeSimulator


def _stroke(robot):
    sim = StrokeSimulator(robot=robot, nthread=1)
    q = sim.sheet.joints_for(np.array([[25.0, 30.0]]))
    return sim.evaluate(q, np.array([[-0.03, 0.035]]))


def test_nominal_spec_is_the_default_robot_bit_for_bit():
    a, b = _stroke(None), _stroke(RobotSpec.nominal())
    np.testing.assert_array_equal(a.measure.traces[0], b.measure.traces[0])
    assert RobotSpec.nominal().is_nominal and not RobotSpec.sample(0).is_nominal


def test_sampled_variants_are_seeded_plausible_and_round_trip():
    assert RobotSpec.sample(4) == RobotSpec.sample(4) != RobotSpec.sample(5)
    spec = RobotSpec.sample(4)
    assert RobotSpec.from_dict(spec.to_dict()) == spec
    assert all(abs(s - 1) <= 0.03 for s in spec.link_scale)
    assert all(abs(o) <= np.radians(2) for o in spec.joint_offset_rad)
    assert 0 <= spec.latency_s <= 0.02
    nominal, variant = _stroke(None), _stroke(spec)
    shift = np.linalg.norm(variant.measure.start_mm[0] - nominal.measure.start_mm[0])
    assert 0.5 < shift < 15.0  # the same joints put the pen millimetres elsewhere


def test_every_variant_scene_steps_without_warnings():
    for seed in range(3):
        sim = StrokeSimulator(robot=RobotSpec.sample(seed), nthread=1)
        d = mujoco.MjData(sim.model)
        rng = np.random.default_rng(seed)
        for _ in range(500):
            d.ctrl[:] = rng.uniform(sim.physics.ctrl_low, sim.physics.ctrl_high)
            mujoco.mj_step(sim.model, d)
        assert not any(w.number for w in d.warning), seed


def test_bad_specs_are_refused():
    with pytest.raises(CpgdrawError, match="latency"):
        RobotSpec(latency_s=1.0)
    with pytest.raises(CpgdrawError, match="finite"):
        RobotSpec(link_scale=(np.nan, 1.0))
    with pytest.raises(CpgdrawError, match="unknown RobotSpec"):
        RobotSpec.from_dict({"wings": 2})
