import numpy as np

from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.learn.information import RecenterController, RidgeModel, decision_point_dataset, r_squared
from tactile_tutorial.grasp.rollout import rollout


def test_ridge_recovers_a_quadratic_relation():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(400, 3))
    Y = np.c_[2 * X[:, 0] - X[:, 1] ** 2, X[:, 2]]
    model = RidgeModel.fit(X[:300], Y[:300], ridge=1e-6)
    assert (r_squared(Y[300:], model.predict(X[300:])) > 0.999).all()


def test_decision_point_is_the_first_recenter_step_and_targets_are_the_true_correction():
    env = TactileGraspEnv(object="column")
    X, Y, names = decision_point_dataset(env, 4, seed=0)
    assert X.shape == (4, env.observation_space.shape[0]) and names == ["column"] * 4
    from tactile_tutorial.grasp.schedule import PHASES

    phase = X[:, env.observation_slices["phase"]]
    assert (phase[:, PHASES.index("recenter")] == 1).all() and (phase[:, -1] == 0).all()
    # the column is round; the gentle probe leaves it in place across the pads (x) and nudges it along the
    # closing axis (y, where the fingers centre it): the correction is minus the estimate error, plus the nudge
    errors = np.array([env.reset(seed=s)[1]["pose_error"][:2] for s in range(4)])
    assert np.allclose(Y[:, 0], -errors[:, 0], atol=0.001)
    assert np.allclose(Y[:, 1], -errors[:, 1], atol=0.006)


def test_options_force_the_object_and_the_error_of_each_episode():
    env = TactileGraspEnv(object=["column", "sphere"])
    errors = [0.02, -0.01, 0.0]
    options = [{"object": "column", "pose_error": [x, 0.0, 0.0, 0.0]} for x in errors]
    X, Y, names = decision_point_dataset(env, 3, seed=5, options=options)
    assert names == ["column"] * 3
    # the column stays put across the pads (x): the correction is minus the forced error
    assert np.allclose(Y[:, 0], -np.array(errors), atol=0.001)
    # None is the env's own draw: the same episodes as no options at all
    assert np.array_equal(decision_point_dataset(env, 2, seed=5, options=[None, None])[0],
                          decision_point_dataset(env, 2, seed=5)[0])


def test_a_perfect_prediction_recenters_like_the_oracle():
    env = TactileGraspEnv(object="column")

    class Truth:
        def predict(self, obs):
            return env.grasp_correction_to_truth()[None, :2]

    from tactile_tutorial.grasp.rollout import rollout

    controller = RecenterController(Truth())
    assert rollout(env, controller, 0, {"pose_error": [0.025, 0.0, 0.0, 0.0]})["info"]["is_success"]


def test_a_base_policy_keeps_every_action_but_the_recenter_hand_x_y():
    env = TactileGraspEnv(object="sphere")

    def base(obs, env):
        return np.full(env.action_space.shape, 0.3, dtype=np.float32)

    class Truth:
        said = []

        def predict(self, obs):
            self.said.append(env.grasp_correction_to_truth()[:2])
            return self.said[-1][None]

    out = rollout(env, RecenterController(Truth(), base=base), 0, {"pose_error": [0.03, 0.0, 0.0, 0.0]},
                  record=["actions"])
    actions, recenter = out["actions"], slice(env.schedule.start("recenter"), env.schedule.end("recenter"))
    outside = np.ones(len(actions), bool)
    outside[recenter] = False
    assert (actions[outside] == np.float32(0.3)).all() and (actions[recenter, 2:] == np.float32(0.3)).all()
    # asked once, at the first recenter step; the hand then moves by what it said (x < 0 at +30 mm)
    assert len(Truth.said) == 1 and Truth.said[0][0] < -0.03
    assert np.isclose(actions[recenter, 0].sum() * env.action_scale[0], Truth.said[0][0], atol=1e-6)
