"""The hand's friction-cone options (issue 11): ``HandConfig(cone=..., impratio=...)`` set MuJoCo's ``opt.cone``
and ``opt.impratio`` for the whole scene, their defaults build today's model byte for byte (the shipped policies
were trained on it), and a bad value is refused by name. Notebook 05 measures what the options change."""
import os

os.environ.setdefault("TACTILE_TUTORIAL_FAST", "1")

import tactile_tutorial  # noqa: E402, F401  (first: it sets MUJOCO_GL before mujoco is imported)
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from tactile_tutorial.grasp.baselines import oracle_policy  # noqa: E402
from tactile_tutorial.grasp.env import TactileGraspEnv  # noqa: E402
from tactile_tutorial.grasp.hand import CONES, HandConfig, hand_scene  # noqa: E402
from tactile_tutorial.grasp.objects import OBJECT_NAMES, add_object  # noqa: E402
from tactile_tutorial.grasp.rollout import rollout  # noqa: E402

MUJOCO_DEFAULT = mujoco.MjModel.from_xml_string("<mujoco/>").opt


def model_bytes(model: mujoco.MjModel) -> bytes:
    buffer = np.zeros(mujoco.mj_sizeModel(model), np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    return buffer.tobytes()


def test_the_defaults_are_mujocos_and_the_shipped_model():
    cfg = HandConfig()
    assert (cfg.cone, cfg.impratio) == ("pyramidal", 1.0)
    spec = hand_scene(cfg)
    add_object(spec, "sphere", conaffinity=3)
    built = spec.compile()
    assert built.opt.cone == MUJOCO_DEFAULT.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    assert built.opt.impratio == MUJOCO_DEFAULT.impratio == 1.0
    # the same scene with the two options left at a fresh MjSpec's values: byte for byte the same model
    untouched = hand_scene(cfg)
    fresh = mujoco.MjSpec()
    untouched.option.cone, untouched.option.impratio = fresh.option.cone, fresh.option.impratio
    add_object(untouched, "sphere", conaffinity=3)
    assert model_bytes(built) == model_bytes(untouched.compile())


@pytest.mark.parametrize("cone, impratio", [("elliptic", 10.0), ("elliptic", 1.0), ("pyramidal", 10), ("pyramidal", 0.5)])
def test_the_options_reach_every_scene_of_the_env(cone, impratio):
    env = TactileGraspEnv(object="all", hand={"cone": cone, "impratio": impratio})
    assert env.hand_config == HandConfig(cone=cone, impratio=impratio)
    for name in OBJECT_NAMES:
        env.reset(seed=0, options={"object": name})
        assert env.model.opt.cone == CONES[cone], name
        assert env.model.opt.impratio == impratio, name


def test_the_elliptic_cone_changes_the_physics():
    """Not only the option's value: the solver builds elliptic contact rows instead of pyramidal ones, and the
    same oracle episode ends elsewhere."""
    pyramidal, elliptic = mujoco.mjtConstraint.mjCNSTR_CONTACT_PYRAMIDAL, mujoco.mjtConstraint.mjCNSTR_CONTACT_ELLIPTIC
    finals, kinds = {}, {}
    for cone in CONES:
        env = TactileGraspEnv(object="sphere", hand={"cone": cone, "impratio": 10.0 if cone == "elliptic" else 1.0})
        out = rollout(env, oracle_policy, seed=7_000_000, stop_at=env.schedule.end("grasp"))
        assert not out["info"]["physics_error"] and env.data.ncon > 0
        finals[cone] = env.data.qpos.copy()
        kinds[cone] = set(env.data.efc_type[:env.data.nefc].tolist())
    assert pyramidal in kinds["pyramidal"] and elliptic not in kinds["pyramidal"]
    assert elliptic in kinds["elliptic"] and pyramidal not in kinds["elliptic"]
    assert not np.array_equal(finals["pyramidal"], finals["elliptic"])


def test_from_dict_and_the_cli_spelling():
    assert HandConfig.from_dict({"cone": "elliptic", "impratio": 10}) == HandConfig(cone="elliptic", impratio=10)
    default = TactileGraspEnv(object="column", hand={})
    assert default.hand_config == HandConfig()
    assert model_bytes(default.model) == model_bytes(TactileGraspEnv(object="column").model)


@pytest.mark.parametrize("kwargs, message", [
    ({"cone": "conic"}, "HandConfig.cone='conic' is invalid: allowed: one of ['pyramidal', 'elliptic']"),
    ({"cone": "Elliptic"}, "HandConfig.cone='Elliptic' is invalid: allowed: one of ['pyramidal', 'elliptic']"),
    ({"cone": 1}, "HandConfig.cone=1 is invalid: allowed: one of ['pyramidal', 'elliptic']"),
    ({"cone": ("elliptic",)}, "HandConfig.cone=('elliptic',) is invalid: allowed: one of ['pyramidal', 'elliptic']"),
    ({"cone": None}, "HandConfig.cone=None is invalid: allowed: one of ['pyramidal', 'elliptic']"),
    ({"impratio": 0}, "HandConfig.impratio=0 is invalid: allowed: a finite number > 0"),
    ({"impratio": -10}, "HandConfig.impratio=-10 is invalid: allowed: a finite number > 0"),
    ({"impratio": float("nan")}, "HandConfig.impratio=nan is invalid: allowed: a finite number > 0"),
    ({"impratio": float("inf")}, "HandConfig.impratio=inf is invalid: allowed: a finite number > 0"),
    ({"impratio": "10"}, "HandConfig.impratio='10' is invalid: allowed: a finite number > 0"),
    ({"impratio": True}, "HandConfig.impratio=True is invalid: allowed: a finite number > 0"),
])
def test_bad_values_are_refused_by_name(kwargs, message):
    with pytest.raises(ValueError) as direct:
        HandConfig(**kwargs)
    assert str(direct.value) == message
    with pytest.raises(ValueError) as through_the_env:   # the env's hand dict, as the CLI's --env-kwargs passes it
        TactileGraspEnv(object="column", hand=kwargs)
    assert str(through_the_env.value) == message
