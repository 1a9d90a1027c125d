"""Extending the package from outside it, one addition each (docs/extending.md): a new object shape, a new
sensor design, a fourth finger. Each runs a whole episode."""
import numpy as np
import pytest

from tactile_tutorial.grasp.baselines import oracle_policy
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.grasp.hand import ROBOTIQ_FINGERS, FingerConfig, HandConfig
from tactile_tutorial.grasp.objects import SHAPES, ObjectShape, geom_volume
from tactile_tutorial.grasp.rollout import rollout
from tactile_tutorial.touch.sensors import SENSORS, TaxelPad, register_sensor


def test_a_new_object_is_one_shapes_entry(monkeypatch):
    monkeypatch.setitem(SHAPES, "egg", ObjectShape("egg", "ellipsoid", (0.03, 0.021, 0.021), 0.021))
    env = TactileGraspEnv(object="egg")
    result = rollout(env, oracle_policy, 0)
    assert result["info"]["object"] == "egg" and result["steps"] == env.max_episode_steps
    assert result["info"]["is_success"], "the oracle lifts an egg lying on its side"
    assert "egg" in TactileGraspEnv(object="all").objects


def test_an_unknown_geom_type_is_refused_not_treated_as_a_box():
    with pytest.raises(ValueError, match="geom='cone'.*box"):
        ObjectShape("cone", "cone", (0.02,), 0.02)
    with pytest.raises(ValueError, match="geom_volume: geom='mesh'"):
        geom_volume(type("Shape", (), {"geom": "mesh", "size": ()})())


def test_a_new_sensor_design_is_one_registered_class(monkeypatch):
    monkeypatch.setattr("tactile_tutorial.touch.sensors.SENSORS", dict(SENSORS))

    @register_sensor("total_force")
    class TotalForcePad(TaxelPad):
        """A taxel pad that reports only its total force, as a 1x1 image."""
        shape = (1, 1)

        def image(self, forces):
            return forces.sum(keepdims=True).reshape(1, 1)

    env = TactileGraspEnv(object="column", hand=HandConfig(sensor=TotalForcePad()))
    assert env.observation_slices["tactile"].stop - env.observation_slices["tactile"].start == 3
    episode = rollout(env, oracle_policy, 0, record=("forces",))
    assert episode["forces"].shape == (env.max_episode_steps + 1, 3, 1, 1)
    assert episode["forces"][env.schedule.end("probe")].min() > 0, "every pad felt the probe"
    # and by name, from JSON, as --env-kwargs gives it: the same design, from its own defaults
    by_name = TactileGraspEnv(object="column", hand={"sensor": {"design": "total_force"}})
    assert by_name.hand_config.sensor == TotalForcePad()
    again = rollout(by_name, oracle_policy, 0, record=("forces",))
    assert np.array_equal(again["forces"], episode["forces"]) and again["return"] == episode["return"]


def test_the_number_of_fingers_comes_from_the_hand_config():
    two_thumbs = (FingerConfig("thumb_a", +0.0125, +1), FingerConfig("thumb_b", -0.0125, +1))
    hand = HandConfig(fingers=two_thumbs + ROBOTIQ_FINGERS[1:])
    env = TactileGraspEnv(object="sphere", hand=hand)
    assert env.action_space.shape == (4 + 2 * 4,)
    assert env.observation_slices["finger_joints"].stop == 8 and env.pad_forces().shape[0] == 4
    result = rollout(env, oracle_policy, 0, record=("forces",))
    assert result["steps"] == env.max_episode_steps
    assert (result["forces"][env.schedule.end("probe")].sum(axis=(1, 2)) > 0).all(), "all four pads touched"
    with pytest.raises(ValueError, match="distinct names"):
        HandConfig(fingers=ROBOTIQ_FINGERS + ROBOTIQ_FINGERS[:1])


def test_a_new_reward_term_is_one_registered_term(monkeypatch):
    from tactile_tutorial.grasp import reward

    monkeypatch.setattr(reward, "DEFINITIONS", dict(reward.DEFINITIONS))
    reward.add_term(reward.Term("palm_height", "m, the wrist's height above its plan", -1.0,
                                lambda s: float(s.physics.wrist_pose()[2] - s.plan[2])))
    env = TactileGraspEnv(object="sphere")
    episode = rollout(env, oracle_policy, 0, record=("reward_terms", "rewards"))
    assert env.reward_config.terms[-1] == "palm_height" and episode["reward_terms"].shape[1] == 8
    assert np.allclose(episode["reward_terms"].sum(axis=1), episode["rewards"])
    assert TactileGraspEnv(object="sphere", reward={"palm_height": 0.0}).reward_config.scales["palm_height"] == 0.0
    with pytest.raises(ValueError, match="not one of"):
        reward.add_term(reward.Term("contact", "", 1.0, lambda s: 0.0))


def test_a_new_observation_slice_is_one_added_slice(monkeypatch):
    from tactile_tutorial.grasp import observation

    monkeypatch.setattr(observation, "SLICES", observation.SLICES)
    observation.add_slice(observation.Slice(
        "object_height", "the object's height above its rest (m), now", "1", lambda env: 1,
        lambda env, forces: [env.object_height()], touch=True))
    env, no_touch = TactileGraspEnv(object="sphere"), TactileGraspEnv(object="sphere", touch=False)
    assert list(env.observation_slices)[-1] == "object_height" and "object_height" in observation.touch_only()
    assert "object_height" not in no_touch.observation_slices
    assert env.observation_spec.size_without_touch() == no_touch.observation_space.shape[0]
    episode = rollout(env, oracle_policy, 0, record=("observations", "object_height"))
    assert np.allclose(episode["observations"][:, env.observation_slices["object_height"]][:, 0],
                       episode["object_height"], atol=1e-6)
    with pytest.raises(ValueError, match="not one of"):
        observation.add_slice(observation.SLICES[0])
