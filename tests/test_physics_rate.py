"""The physics step (issue 12): ``HandConfig(timestep=...)`` sets every scene's step and the env keeps its 40 ms
control step by taking ``CONTROL_PERIOD / timestep`` substeps; the two speed-ups that change nothing (sensors
computed in the last substep only, the schedule's lookups precomputed) leave episodes bit for bit the same."""
import os

os.environ.setdefault("TACTILE_TUTORIAL_FAST", "1")

import tactile_tutorial  # noqa: E402, F401  (first: it sets MUJOCO_GL before mujoco is imported)
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from tactile_tutorial.grasp.baselines import oracle_policy  # noqa: E402
from tactile_tutorial.grasp.env import CONTROL_PERIOD, TactileGraspEnv, control_substeps  # noqa: E402
from tactile_tutorial.grasp.objects import OBJECT_NAMES  # noqa: E402
from tactile_tutorial.grasp.rollout import rollout  # noqa: E402
from tactile_tutorial.grasp.schedule import PHASES, PhaseSchedule  # noqa: E402
from tactile_tutorial import seeds  # noqa: E402


@pytest.mark.parametrize("timestep, substeps", [(0.002, 20), (0.004, 10), (0.005, 8)])
def test_the_control_step_stays_40_ms(timestep, substeps):
    env = TactileGraspEnv(object="all", hand={"timestep": timestep})
    assert env.frame_skip == substeps == control_substeps(timestep)
    for name in OBJECT_NAMES:
        env.reset(seed=0, options={"object": name})
        assert env.model.opt.timestep == timestep
        assert np.isclose(env.frame_skip * env.model.opt.timestep, CONTROL_PERIOD)
    # an explicit frame_skip still wins (a user's own control rate)
    assert TactileGraspEnv(hand={"timestep": timestep}, frame_skip=3).frame_skip == 3


def test_at_5_ms_the_oracle_still_grasps_every_object():
    env = TactileGraspEnv(object="all", hand={"timestep": 0.005})
    for name in OBJECT_NAMES:
        for seed in range(seeds.EXPERIMENTS, seeds.EXPERIMENTS + 2):
            assert rollout(env, oracle_policy, seed, {"object": name})["info"]["is_success"], (name, seed)


def test_sensors_only_in_the_last_substep_read_what_every_substep_would():
    env = TactileGraspEnv(object="sphere")
    env.reset(seed=seeds.EXPERIMENTS)
    physics, pressed = env.physics, 0.0
    for _ in range(env.schedule.start("lift")):     # through the probe and the grasp: pads pressed and not
        env.step(oracle_policy(None, env))
        twin = mujoco.MjData(physics.model)
        mujoco.mj_copyData(twin, physics.model, physics.data)
        physics.step(env.frame_skip)
        mujoco.mj_step(physics.model, twin, nstep=env.frame_skip)   # sensors in every substep
        assert np.array_equal(twin.sensordata, physics.data.sensordata)
        assert np.array_equal(twin.qpos, physics.data.qpos) and np.array_equal(twin.qvel, physics.data.qvel)
        pressed = max(pressed, twin.sensordata.sum())
    assert pressed > 0.5, "the pads were pressed: the comparison saw readings"
    assert not physics.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_SENSOR   # the flag is restored


def test_the_precomputed_schedule_answers_as_the_definition():
    schedule = PhaseSchedule(probe=3, release=0, recenter=2, grasp=1, lift=4)
    lengths = {"probe": 3, "release": 0, "recenter": 2, "grasp": 1, "lift": 4}
    assert schedule.lengths == lengths and schedule.total == 10
    start = 0
    for phase in PHASES:
        assert schedule.start(phase) == start and schedule.end(phase) == start + lengths[phase]
        for step in range(start, start + lengths[phase]):
            assert schedule.phase_at(step) == phase
            assert schedule.progress(step) == (step - start) / lengths[phase]
        start += lengths[phase]
    assert schedule.phase_at(99) == "lift"
    schedule.lengths["probe"] = 100          # a copy: the schedule cannot be changed through it
    assert schedule.lengths["probe"] == 3
