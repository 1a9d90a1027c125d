"""Recorders: ``gymnasium.Wrapper``\\ s that keep what happens in episodes, for plots, videos and analysis.

- ``EpisodeRecorder``: one episode's states (after the reset and after every step) and transitions;
  ``rollout(..., record=...)`` uses it.
- ``DecisionRecorder``: over many episodes (e.g. a whole ``evaluate``), the hand correction each grasp
  needed at the decision point and the one the policy made.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np

from tactile_tutorial.checks import check_instance, shown

STATES = ("observations", "forces", "hand_correction", "object_height", "frames")
"""recorded after the reset and after every step: ``steps + 1`` entries."""
TRANSITIONS = ("actions", "rewards", "reward_terms", "raw_terms", "phases")
"""recorded per step: ``steps`` entries (``phases``: the phase of each step, by name)."""
RECORDABLE = STATES + TRANSITIONS


class EpisodeRecorder(gym.Wrapper):
    """Keep the quantities named in ``record`` for the current episode (cleared at every reset).

    ``reward_terms`` and ``raw_terms`` are ``(steps, terms)`` arrays in the env's ``reward_config.terms`` order
    (``reward.TERMS`` for the shipped reward). ``frames``
    (an int n or a list of step indices) adds rendered frames: after every n-th step or the listed ones, and
    always after the reset and the last step, with their step numbers in ``frame_steps``.
    """

    def __init__(self, env, record=(), frames=None):
        check_instance("EpisodeRecorder: env", env, gym.Env, "a Gymnasium env (a TactileGraspEnv, maybe wrapped)")
        super().__init__(env)
        if isinstance(record, (str, bytes, dict)) or not (record is True or record is False or record is None
                                                          or hasattr(record, "__iter__")):
            raise ValueError(f"record={shown(record)} is invalid: allowed: True (all but frames), or a list of names "
                             f"from {list(RECORDABLE)}, e.g. ['actions']")
        record = tuple(q for q in RECORDABLE if q != "frames") if record is True else tuple(record or ())
        unknown = sorted(map(str, set(record) - set(RECORDABLE)))
        if unknown:
            raise ValueError(f"record={record!r} is invalid: unknown {unknown}; allowed: {list(RECORDABLE)}")
        every = isinstance(frames, (int, np.integer)) and not isinstance(frames, (bool, np.bool_)) and frames > 0
        listed = (not isinstance(frames, (str, bool, np.bool_, int, np.integer)) and np.ndim(frames) == 1
                  and all(isinstance(t, (int, np.integer)) and not isinstance(t, bool) and t >= 0 for t in frames))
        if frames is not None and not (every or listed):
            raise ValueError(f"frames={shown(frames)} is invalid: allowed: an int n > 0 (every n-th step) or a list "
                             "of steps (integers >= 0)")
        if "frames" in record and frames is None:
            raise ValueError(f"record={record!r} is invalid: 'frames' is recorded through frames=n (every n-th step) "
                             "or frames=[steps]; allowed: the other names with frames=...")
        if frames is not None and self.unwrapped.render_mode != "rgb_array":
            raise ValueError(f"frames={shown(frames)} is invalid for an env with render_mode="
                             f"{self.unwrapped.render_mode!r}: allowed: TactileGraspEnv(render_mode='rgb_array')")
        self.record, self.frames = set(record) | ({"frames"} if frames is not None else set()), frames
        self.data: dict[str, list] = {}

    def _keep_state(self, obs):
        task = self.unwrapped
        values = {"observations": obs, "forces": task.pad_forces(), "hand_correction": task.hand_correction,
                  "object_height": task.object_height()}
        for name, value in values.items():
            if name in self.record:
                self.data[name].append(value)

    def _frame_due(self, step: int, done: bool) -> bool:
        if "frames" not in self.record:
            return False
        if step == 0 or done:
            return True
        return step % self.frames == 0 if np.ndim(self.frames) == 0 else step in set(self.frames)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.data = {name: [] for name in self.record}
        self.data["frame_steps"] = []
        self._steps = 0
        self._keep_state(obs)
        if self._frame_due(0, False):
            self.data["frames"].append(self.env.render())
            self.data["frame_steps"].append(0)
        return obs, info

    def step(self, action):
        phase = self.unwrapped.phase
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._steps += 1
        terms = self.unwrapped.reward_config.terms
        values = {"actions": np.asarray(action, dtype=float), "rewards": reward, "phases": phase,
                  "reward_terms": [info["reward_terms"][k] for k in terms],
                  "raw_terms": [info["raw_terms"][k] for k in terms]}
        for name, value in values.items():
            if name in self.record:
                self.data[name].append(value)
        self._keep_state(obs)
        if self._frame_due(self._steps, terminated or truncated):
            self.data["frames"].append(self.env.render())
            self.data["frame_steps"].append(self._steps)
        return obs, reward, terminated, truncated, info

    def arrays(self) -> dict:
        """The recorded quantities as arrays (``frames`` stays a list of images)."""
        out = {}
        for name, values in self.data.items():
            if name == "frames":
                out[name] = list(values)
            elif name == "phases":
                out[name] = list(values)
            elif name != "frame_steps" or "frames" in self.record:
                out[name] = np.asarray(values, dtype=float) if name != "frame_steps" else np.asarray(values, int)
        return out


class DecisionRecorder(gym.Wrapper):
    """Per episode, what the grasp needed and what the policy did at the decision point.

    - ``needed``: ``grasp_correction_to_truth()`` at the first recenter step, the hand correction that would
      put the planned grasp on the object (the probe may have nudged it);
    - ``made``: ``hand_correction`` after the last recenter step, the correction the policy made;
    - ``success``: ``info["is_success"]`` at the end.

    ``records`` is a list of dicts with ``object``, ``seed``, ``needed``, ``made``, ``success``.
    """

    def __init__(self, env):
        check_instance("DecisionRecorder: env", env, gym.Env, "a Gymnasium env (a TactileGraspEnv, maybe wrapped)")
        super().__init__(env)
        self.records: list[dict] = []

    def reset(self, *, seed=None, options=None):
        obs, info = self.env.reset(seed=seed, options=options)
        self.records.append({"object": info["object"], "seed": seed, "needed": None, "made": None,
                             "success": None})
        self._check(self.records[-1])
        return obs, info

    def _check(self, record):
        task = self.unwrapped
        if task.elapsed_steps == task.schedule.start("recenter"):
            record["needed"] = task.grasp_correction_to_truth()
        if task.elapsed_steps == task.schedule.end("recenter"):
            record["made"] = task.hand_correction

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        record = self.records[-1]
        self._check(record)
        if terminated or truncated:
            record["success"] = bool(info["is_success"])
        return obs, reward, terminated, truncated, info

    def arrays(self, objects=None):
        """``(needed, made, success, names)`` as arrays over the complete records (of ``objects`` if given)."""
        if objects is not None and (isinstance(objects, str) or not isinstance(objects, (list, tuple, set))):
            raise ValueError(f"objects={shown(objects)} is invalid: allowed: None or a list of object names, e.g. "
                             f"[{objects!r}]" if isinstance(objects, str) else
                             f"objects={shown(objects)} is invalid: allowed: None or a list of object names")
        keep = [r for r in self.records if r["made"] is not None and (objects is None or r["object"] in objects)]
        return (np.array([r["needed"] for r in keep]), np.array([r["made"] for r in keep]),
                np.array([r["success"] for r in keep]), [r["object"] for r in keep])
