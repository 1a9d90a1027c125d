"""Issue 12: why the touch arm's grasps fail past ~26 mm of error across the pads, and what does not fix it.

    .venv/bin/python benchmarks/tail_wall.py decode                      # what the observation holds there
    .venv/bin/python benchmarks/tail_wall.py actions RUN [RUN ...]       # what a policy does with it
    .venv/bin/python benchmarks/tail_wall.py hybrid RUN                  # the policy with the oracle's recenter
    .venv/bin/python benchmarks/tail_wall.py noise RUN                   # success under training's action noise
    .venv/bin/python benchmarks/tail_wall.py train VARIANT OUT           # one touch run, seed 0, 250k steps
    .venv/bin/python benchmarks/tail_wall.py evaluate RUN [RUN ...]      # seeds.SWEEP and forced errors

``decode`` fits two decoders of the hand correction (the one that centres the grasp on the sphere) on the touch
arm's observation at the decision point (the first recenter step, the default motion until then, as
``information.decision_point_dataset``): the library's k-NN on 800 errors drawn uniformly over +-35 mm, and an MLP of
the policy's own shape (128, 128, tanh) fitted by regression on 2,500 episodes of the training distribution
(``train_noise_scale`` 1.5). Both then read forced errors (``evaluation.pose_error_grid``). ``actions`` prints a
policy's mean x action over the recenter phase at forced errors (1.0 moves the hand ``max_hand_step`` a step).
``hybrid`` plays a run with the oracle's hand actions in the recenter phase only (its own everywhere else), and
prints both success and the return (the reward PPO maximises) on forced errors, then success on ``seeds.SWEEP`` (100
per object) with and without the swap. ``noise`` plays a run as training
does, with Gaussian action noise of its final ``train/std`` (``progress.csv``), also with the hand's recenter
actions noise-free or the oracle's.

``train`` trains one touch run (seed 0, the default ``TrainConfig`` otherwise) with one of ``VARIANTS``; each is a
change tried against the wall, kept out of the library: two are env arguments, the rest patch this process (a
reward term, an observation without the hand pose, a training distribution with more large errors). The variant's
name is written to ``OUT/variant.txt`` so that ``evaluate`` plays the run under the same patch. ``evaluate`` scores a
run's best checkpoint on 200 seeds per object of ``seeds.SWEEP`` (as ``sweep --evaluate`` does: never the test
seeds) and on forced errors on the sphere (6 per size and sign), and writes ``RUN.tail.json`` beside the run. The
runs stay outside the repository (``runs/exp/tail``); seeds from ``seeds.EXPERIMENTS`` + 1,100,000 .. (decoders,
actions, hybrid).
"""
import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

import tactile_tutorial  # noqa: F401  (MUJOCO_GL before mujoco)
from tactile_tutorial.grasp import noise, observation, reward
from tactile_tutorial.learn import runs
from tactile_tutorial import seeds
from tactile_tutorial.learn.evaluation import evaluate, evaluate_errors, load_policy, pose_error_grid, success_rates
from tactile_tutorial.grasp.baselines import with_oracle_recenter
from tactile_tutorial.grasp.env import TactileGraspEnv
from tactile_tutorial.learn.records import run_env
from tactile_tutorial.learn.information import NearestNeighbours, decision_point_dataset, informative_columns
from tactile_tutorial.grasp.objects import OBJECT_NAMES
from tactile_tutorial.lab.parallel import one_thread
from tactile_tutorial.grasp.rollout import rollout

LEVELS = (0.018, 0.022, 0.024, 0.026, 0.028, 0.030, 0.033)
"""forced |x| errors (m) on the sphere."""
DECODER_SEEDS = seeds.EXPERIMENTS + 1_100_000


def _hand_offset(s) -> float:
    """m, |hand xy - centred over the object's xy now|, in the recenter and grasp phases (capped at 5 cm): a
    shaping term that knows the truth, as simulators allow and robots do not."""
    if s.phase not in ("recenter", "grasp"):
        return 0.0
    p = s.physics
    centred = p.object_position()[:2] - p.hand_origin[:2]
    return min(float(np.linalg.norm(p.wrist_pose()[:2] - centred)), 0.05)


def _add_hand_offset():
    if "hand_offset" not in reward.DEFINITIONS:
        reward.add_term(reward.Term("hand_offset", "m, |hand xy - over the object| (recenter, grasp)", 0.0,
                                    _hand_offset))


def _drop_hand_pose():
    observation.SLICES = tuple(dataclasses.replace(s, include=lambda env: False) if s.name == "hand_pose" else s
                               for s in observation.SLICES)


def _more_large_errors():
    draw = noise.PoseNoise.sample

    def sample(self, rng, has_yaw):
        error = draw(self, rng, has_yaw)
        if self.scale > 1.0 and rng.random() < 0.25:  # the training envs only (train_noise_scale 1.5)
            error[0] = rng.choice([-1.0, 1.0]) * rng.uniform(0.020, 0.038)
        return error

    noise.PoseNoise.sample = sample


DECODED_FROM = ("object_estimate", "finger_joints_held", "tactile_held", "contact_held")
"""what the decoded-correction slice reads: the estimate and the touch arm's held slices, all fixed from the
probe's last step on."""


def fit_mlp(X: np.ndarray, Y: np.ndarray, steps: int = 3000):
    """An MLP of the policy's shape (128, 128, tanh) fitted to ``Y`` from ``X`` by least squares (Adam 3e-4, batches
    of 256), seeded: every process fits the same one."""
    import torch
    torch.set_num_threads(1)
    torch.manual_seed(0)
    Xt, Yt = torch.tensor(X, dtype=torch.float32), torch.tensor(Y, dtype=torch.float32)
    net = torch.nn.Sequential(torch.nn.Linear(Xt.shape[1], 128), torch.nn.Tanh(), torch.nn.Linear(128, 128),
                              torch.nn.Tanh(), torch.nn.Linear(128, Yt.shape[1]))
    opt = torch.optim.Adam(net.parameters(), 3e-4)
    for _ in range(steps):
        batch = torch.randint(0, len(Xt), (256,))
        loss = ((net(Xt[batch]) - Yt[batch]) ** 2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
    return net


def decision_points(env, first_seed: int, errors, objects=None):
    """``information.decision_point_dataset`` (X, Y) with one episode per entry of ``errors`` (a forced x error in
    m, y and z drawn at 3 mm, or None: the env's own draw), on ``objects[i % len(objects)]`` (default: the sphere)."""
    objects = objects or ["sphere"]
    rng = np.random.default_rng(first_seed)
    options = []
    for i, x in enumerate(errors):
        options.append({"object": objects[i % len(objects)]})
        if x is not None:
            options[-1]["pose_error"] = [x, rng.normal(0, 0.003), rng.normal(0, 0.003), 0.0]
    X, Y, _ = decision_point_dataset(env, len(options), seed=first_seed, options=options)
    return X, Y


def _decoded_correction():
    import torch
    env = TactileGraspEnv(object=list(OBJECT_NAMES), touch=True, noise_scale=1.5)   # the training distribution
    columns = np.concatenate([np.arange(env.observation_spec.positions[n].start, env.observation_spec.positions[n].stop)
                              for n in DECODED_FROM])
    X, Y = decision_points(env, DECODER_SEEDS + 50_000, [None] * 2500, list(OBJECT_NAMES))
    net = fit_mlp(X[:, columns], Y * 100)
    chosen = [s for s in observation.SLICES if s.name in DECODED_FROM]

    def fill(env, forces):
        x = np.concatenate([np.asarray(s.fill(env, forces), dtype=float) for s in chosen])
        with torch.no_grad():
            return net(torch.tensor(x, dtype=torch.float32)[None])[0].numpy().astype(float)  # cm, order one

    observation.add_slice(observation.Slice(
        "decoded_correction", "the hand correction (x, y, cm) a regression reads from the held slices", "2",
        lambda env: 2, fill, touch=True, held=True))


def _gsde():
    """SB3's generalised state-dependent exploration (``use_sde``): noise that is a fixed function of the state for a
    whole rollout, so an episode's recenter steps explore one consistent correction instead of a random walk."""
    import stable_baselines3 as sb3
    from stable_baselines3.common import policies
    ppo_init, policy_init = sb3.PPO.__init__, policies.ActorCriticPolicy.__init__

    def ppo(self, *args, **kwargs):
        kwargs.update(use_sde=True, sde_sample_freq=-1)
        ppo_init(self, *args, **kwargs)

    def policy(self, *args, **kwargs):   # evaluation rebuilds the policy by hand: it must hold the same parameters
        kwargs["use_sde"] = True
        policy_init(self, *args, **kwargs)

    sb3.PPO.__init__, policies.ActorCriticPolicy.__init__ = ppo, policy


def _std_anneal(end: float):
    """The action noise's std fixed (not learned) and lowered linearly from its initial 0.37 to ``end`` over the
    run: early noise to find the large corrections, late quiet so that the grasps they lead to pay off."""
    def patch():
        import stable_baselines3 as sb3
        ppo_init, collect = sb3.PPO.__init__, sb3.PPO.collect_rollouts
        _record_total()

        def init(self, *args, **kwargs):
            ppo_init(self, *args, **kwargs)
            self.policy.log_std.requires_grad_(False)

        def rollouts(self, *args, **kwargs):
            start, done = float(np.exp(self.policy_kwargs.get("log_std_init", 0.0))), self.num_timesteps / self.run_total
            self.policy.log_std.data.fill_(float(np.log((1 - done) * start + done * end)))
            return collect(self, *args, **kwargs)

        sb3.PPO.__init__, sb3.PPO.collect_rollouts = init, rollouts
    return patch


def _record_total(extra=None):
    """Patch ``PPO.learn`` to note the run's total steps on the model (``run_total``: the steps done when it is
    called plus those asked for) and, if given, to add ``extra()`` (a callback) to its callbacks."""
    import stable_baselines3 as sb3
    learn = sb3.PPO.learn

    def learn_noting_total(self, total_timesteps, callback=None, **kwargs):
        self.run_total = self.num_timesteps + total_timesteps
        added = [] if extra is None else [extra()]
        return learn(self, total_timesteps, callback=[*(callback or []), *added], **kwargs)

    sb3.PPO.learn = learn_noting_total


def _teacher(decay: bool, steps: int = 20, dims: int = 4, lr: float = 1e-3, batch: int = 512, keep: int = 30_000):
    """A method change: PPO plus a privileged teacher for one decision. Before each rollout, ``steps`` Adam steps
    pull the actor's mean hand actions (the first ``dims`` of x, y, z, yaw) toward the oracle's (``baselines.oracle_policy``) on the recenter
    states the learner itself visited (the last ``keep`` of them, as DAgger aggregates); with ``decay`` the
    teacher's steps fall linearly to none by the end of the run, so the last updates are PPO's alone."""
    def patch():
        import stable_baselines3 as sb3
        import torch
        from stable_baselines3.common.callbacks import BaseCallback
        from tactile_tutorial.grasp.baselines import oracle_policy

        class Teacher(BaseCallback):
            def _on_training_start(self):
                policy = self.model.policy
                self.params = [*policy.mlp_extractor.policy_net.parameters(), *policy.action_net.parameters()]
                self.adam = torch.optim.Adam(self.params, lr=lr)
                self.X, self.Y = [], []
                self.rng = np.random.default_rng(0)

            def _on_step(self):
                obs = self.locals["new_obs"]
                for i, env in enumerate(self.training_env.get_attr("unwrapped")):
                    if env.phase == "recenter":   # the state the next action is taken in
                        self.X.append(np.array(obs[i], dtype=np.float32))
                        self.Y.append(oracle_policy(None, env)[:dims])
                return True

            def _on_rollout_start(self):   # after PPO's update, so that its ratios are against the acting policy
                self.X, self.Y = self.X[-keep:], self.Y[-keep:]
                if not self.X:
                    return
                n = steps
                if decay:
                    n = int(round(steps * (1 - self.model.num_timesteps / self.model.run_total)))
                policy, loss = self.model.policy, None
                X, Y = torch.tensor(np.array(self.X)), torch.tensor(np.array(self.Y))
                for _ in range(n):
                    pick = torch.as_tensor(self.rng.integers(0, len(X), min(batch, len(X))))
                    mean = policy.action_net(policy.mlp_extractor.forward_actor(policy.extract_features(X[pick])))
                    loss = torch.mean((mean[:, :dims] - Y[pick]) ** 2)
                    self.adam.zero_grad()
                    loss.backward()
                    self.adam.step()
                self.logger.record("teacher/loss", float("nan") if loss is None else float(loss.detach()))
                self.logger.record("teacher/steps", n)

        _record_total(Teacher)
    return patch


VARIANTS = {
    "hand_offset-40": ({"reward": {"hand_offset": -40.0}}, _add_hand_offset),
    "hand_offset-100": ({"reward": {"hand_offset": -100.0}}, _add_hand_offset),
    "max_hand_step12": ({"max_hand_step": 0.012}, None),
    "recenter8": ({"recenter_steps": 8}, None),
    "no_hand_pose": ({}, _drop_hand_pose),
    "large_errors25": ({}, _more_large_errors),
    "decoded_correction": ({}, _decoded_correction),
    "log_std_init-1.5": ({}, None, {"log_std_init": -1.5}),
    "log_std_init-2.0": ({}, None, {"log_std_init": -2.0}),
    "log_std_init-0.7": ({}, None, {"log_std_init": -0.7}),
    "log_std_init-0.4": ({}, None, {"log_std_init": -0.4}),
    "gsde-3.0": ({}, _gsde, {"log_std_init": -3.0}),
    "gsde-2.5": ({}, _gsde, {"log_std_init": -2.5}),
    "std_anneal0.10": ({}, _std_anneal(0.10)),
    "std_anneal0.05": ({}, _std_anneal(0.05)),
    "teacher": ({}, _teacher(decay=False)),
    "teacher_decay": ({}, _teacher(decay=True)),
    "teacher_xy": ({}, _teacher(decay=False, dims=2)),
    "teacher_xy_decay": ({}, _teacher(decay=True, dims=2)),
    "action_mask": ({}, None, {"mask_ignored_actions": True}),
    "fold_idle": ({}, None, {"fold_idle_prefix": True}),
    "fold_idle_mask": ({}, None, {"fold_idle_prefix": True, "mask_ignored_actions": True}),
}
"""name: (env arguments, patch of this process[, TrainConfig fields]).

- ``hand_offset``: a privileged centring penalty per metre;
- ``max_hand_step12``: 12 mm a step instead of 8; ``recenter8``: 8 recenter steps instead of 5;
- ``no_hand_pose``: the observation without the hand's pose (is a learned "moved far enough" brake the wall?);
- ``large_errors25``: a quarter of the training episodes with |x| uniform in 20-38 mm;
- ``decoded_correction``: a method change, a touch slice holding the correction an MLP fitted by regression reads
  from the held slices (a decoder in front of PPO; fitted on ``seeds.EXPERIMENTS`` + 1,150,000 .., in every
  process that plays the run);
- ``log_std_init``: less exploration noise from the start (std 0.22 or 0.14 instead of 0.37), or more (0.50, 0.67);
- ``gsde``: state-dependent exploration (``_gsde``), its noise weights' log std -3.0 or -2.5 (the noise on an action
  is the policy's 128 features times them);
- ``std_anneal``: the noise's std fixed and lowered linearly from 0.37 to 0.10 or 0.05 over the run;
- ``teacher``: a method change, PPO plus a supervised pull of the recenter's hand actions toward the oracle's
  (``_teacher``): on all four hand actions or on x and y only (``_xy``), 20 Adam steps before each rollout, or
  falling linearly to none by the end (``_decay``);
- ``action_mask``, ``fold_idle``, ``fold_idle_mask``: ``TrainConfig.mask_ignored_actions`` (PPO's log-probabilities
  over only the action entries the env applies), ``fold_idle_prefix`` (the idle prefix played in the training envs'
  reset), or both, the library's defaults since; every other variant trains without them, as it did
  (``records.LEGACY_FIELDS``). ``--steps`` sets the run's length (PPO's steps: 23 an episode when folded)."""


def _apply(variant: str) -> tuple[dict, dict]:
    if variant not in VARIANTS:
        sys.exit(f"VARIANT={variant!r} is invalid: allowed: one of {sorted(VARIANTS)}")
    kwargs, patch, *config = VARIANTS[variant]
    if patch is not None:
        patch()
    return kwargs, (config[0] if config else {})


def _forced(env, policy, levels, per_level=6):
    return evaluate_errors(policy, env, "sphere", pose_error_grid(levels, per_level))


def cmd_decode(args):
    import torch
    env = TactileGraspEnv(object="all", touch=True)
    rng = np.random.default_rng(5)
    X, Y = decision_points(env, DECODER_SEEDS, rng.uniform(-0.035, 0.035, 800))
    knn = NearestNeighbours.fit(X, Y[:, :1], informative_columns(env), k=5)
    train_env = TactileGraspEnv(object="all", touch=True, noise_scale=1.5)     # the training distribution
    Xm, Ym = decision_points(train_env, DECODER_SEEDS + 10_000, [None] * 2500)
    net = fit_mlp(Xm, Ym[:, :1] * 100)                                           # in cm
    print("| x error (mm) | correction that centres (mm) | k-NN reads (mm) | MLP reads (mm) |\n|---|---|---|---|")
    for level in (0.0, 0.010, *LEVELS):
        for sign in (1, -1) if level else (1,):
            Xf, Yf = decision_points(env, DECODER_SEEDS + 20_000, [sign * level] * 6)
            mlp = net(torch.tensor(Xf, dtype=torch.float32)).detach().numpy()[:, 0] * 10
            print(f"| {sign * level * 1e3:+.0f} | {Yf[:, 0].mean() * 1e3:+.1f} | "
                  f"{knn.predict(Xf)[:, 0].mean() * 1e3:+.1f} | "
                  f"{mlp.mean():+.1f} |")


def _policy(run: Path, variant_patch=True):
    if variant_patch and (run / "variant.txt").exists():
        _apply((run / "variant.txt").read_text().strip())
    state = runs.read_state(run)
    config = state["config"]
    env = run_env(config)
    card = run / runs.MODEL_CARD
    if card.exists():
        card = json.loads(card.read_text())
        return env, load_policy(run / card["checkpoint"], env, expected_digest=card["sha256"])
    return env, load_policy(run / state["best"], env)


def cmd_actions(args):
    for run in map(Path, args.runs):
        env, policy = _policy(run)
        s = env.schedule
        row = []
        for x in (-0.034, -0.030, -0.026, -0.022, 0.022, 0.026, 0.030, 0.034):
            out = rollout(env, policy, DECODER_SEEDS + 30_000, {"object": "sphere", "pose_error": [x, 0, 0, 0]},
                          record=["actions"])
            a = out["actions"][s.start("recenter"):s.end("recenter"), 0].mean()
            row.append(f"{x * 1e3:+.0f} mm: {a:+.2f}{' (lifted)' if out['info']['is_success'] else ''}")
        print(f"{run}: mean x action over the recenter phase at forced errors on the sphere\n  " + ", ".join(row))


def cmd_hybrid(args):
    run = Path(args.runs[0])
    env, policy = _policy(run)
    hybrid = with_oracle_recenter(policy)
    levels = (0.022, 0.026, 0.028, 0.030, 0.033)
    print(f"{run}: success on forced sphere errors (4 per size and sign), and the return at each size")
    print("| | " + " | ".join(f"{x * 1e3:.0f} mm" for x in levels) + " |\n|---|" + "---|" * len(levels))
    for name, p in (("the policy", policy), ("the oracle's hand in recenter, the policy elsewhere", hybrid)):
        wins = _forced(env, p, levels, per_level=4)
        returns = [np.mean([rollout(env, p, DECODER_SEEDS + 40_000 + k, {"object": "sphere",
                                                                          "pose_error": [x, 0.0, 0.0, 0.0]})["return"]
                            for k in range(4)]) for x in levels]
        print(f"| {name} | " + " | ".join(f"{w.mean():.2f} (return {r:+.1f})" for w, r in zip(wins, returns)) + " |")
    print(f"\n{run}: success on seeds.SWEEP, 100 per object ({' / '.join(OBJECT_NAMES)})")
    for name, p in (("the policy", policy), ("the oracle's hand in recenter, the policy elsewhere", hybrid)):
        rates = success_rates(p, env, list(OBJECT_NAMES), n_trials=100, seed=seeds.SWEEP)
        print(f"| {name} | " + " / ".join(f"{100 * rates[o]:.0f}" for o in OBJECT_NAMES) + " |")


def cmd_noise(args):
    """Success as in training: the policy's actions plus Gaussian noise of the run's final ``train/std``."""
    import csv
    run = Path(args.runs[0])
    env, policy = _policy(run)
    rows = list(csv.DictReader(open(run / "progress.csv")))
    std = float(rows[-1]["train/std"])
    rng = np.random.default_rng(0)

    def noisy(recenter):
        def act(obs, task):
            mean = np.array(policy(obs, task), dtype=np.float32)
            action = mean + rng.normal(0.0, std, mean.shape).astype(np.float32)
            if task.phase == "recenter" and recenter == "mean":
                action[:4] = mean[:4]
            return np.clip(action, -1.0, 1.0)
        return with_oracle_recenter(act) if recenter == "oracle" else act

    levels = (0.0, 0.018, 0.026, 0.030)
    print(f"{run}: success with training's action noise (std {std:.2f}, its final train/std), forced sphere errors, "
          "6 per size and sign")
    print("| | " + " | ".join(f"{x * 1e3:.0f} mm" for x in levels) + " |\n|---|" + "---|" * len(levels))
    for name, recenter in (("noise everywhere (as in training)", None),
                           ("no noise on the hand in recenter (its mean there)", "mean"),
                           ("the oracle's hand in recenter, noise elsewhere", "oracle")):
        wins = _forced(env, noisy(recenter), levels)
        print(f"| {name} | " + " | ".join(f"{w.mean():.2f}" for w in wins) + " |")


def cmd_train(args):
    from tactile_tutorial.learn.training import TrainConfig, train
    from tactile_tutorial.learn.records import LEGACY_FIELDS
    kwargs, config = _apply(args.variant)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "variant.txt").write_text(args.variant + "\n")
    config = {**LEGACY_FIELDS, **config}     # the variants were trained before the fold and the mask existed
    if args.steps is not None:
        config = {**config, "total_steps": args.steps}
    train(TrainConfig(touch=True, seed=args.seed, env_kwargs=kwargs, **config), out, progress_bar=False)


def cmd_evaluate(args):
    one_thread()
    for run in map(Path, args.runs):
        env, policy = _policy(run)
        outcomes = evaluate(policy, env, list(OBJECT_NAMES), n_trials=200, seed=seeds.SWEEP)
        rates = {o: float(np.mean(v)) for o, v in outcomes.items()}
        wins = _forced(env, policy, LEVELS)
        grid = {f"{level * 1e3:.0f}": [float(w.mean()) for w in wins[i]] for i, level in enumerate(LEVELS)}
        pooled = float(np.mean([np.mean(v) for v in outcomes.values()]))
        Path(f"{run}.tail.json").write_text(json.dumps({"sweep": rates, "pooled": pooled, "forced": grid}, indent=1))
        print(f"{run}: seeds.SWEEP {' / '.join(f'{100 * rates[o]:.1f}' for o in OBJECT_NAMES)} (pooled "
              f"{100 * pooled:.1f} %); forced sphere errors, success at +x / -x: "
              + ", ".join(f"{k} mm {a:.2f} / {b:.2f}" for k, (a, b) in grid.items()))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("decode")
    p = sub.add_parser("actions")
    p.add_argument("runs", nargs="+")
    p = sub.add_parser("hybrid")
    p.add_argument("runs", nargs=1, metavar="run")
    p = sub.add_parser("noise")
    p.add_argument("runs", nargs=1, metavar="run")
    p = sub.add_parser("train")
    p.add_argument("variant", choices=sorted(VARIANTS))
    p.add_argument("out")
    p.add_argument("--steps", type=int, default=None, help="training steps (default: TrainConfig's)")
    p.add_argument("--seed", type=int, default=0, help="the run's seed (default: 0)")
    p = sub.add_parser("evaluate")
    p.add_argument("runs", nargs="+")
    args = parser.parse_args()
    if args.command in ("actions", "evaluate") and len(args.runs) > 1:
        import subprocess  # a variant patches its process: each run in a fresh one
        for run in args.runs:
            if subprocess.run([sys.executable, __file__, args.command, run]).returncode:
                sys.exit(1)
        return
    command = {"decode": cmd_decode, "actions": cmd_actions, "hybrid": cmd_hybrid, "noise": cmd_noise,
               "train": cmd_train, "evaluate": cmd_evaluate}[args.command]
    try:
        command(args)
    except (FileNotFoundError, ValueError) as exc:   # a folder that is not a run, a run of another arm, ...
        sys.exit(f"tail_wall.py {args.command}: {exc}")


if __name__ == "__main__":
    main()
