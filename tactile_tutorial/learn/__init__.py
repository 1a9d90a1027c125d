"""Part III of the book, learning to grasp and the paper's experiment (notebooks 07-08, and 09's designs).

- ``records``: what a run's record means (its config, the physics step it trained at, the fields it predates)
  and ``run_env(record)``, the env it trained in.
- ``training``: PPO with and without touch (stable-baselines3, the ``train`` extra); ``resume``: what a
  checkpoint keeps so that a killed run continues exactly.
- ``checkpoints`` and ``runs``: a checkpoint (tensors, arrays, JSON: nothing that runs code) and a run folder.
- ``evaluation``: seeded evaluation and loading a trained policy; ``statistics``: intervals and tests
  (scipy.stats); ``learning_curves``: the paper's training phases and convergence criterion.
- ``information``: the decoder baseline (what the observation says about the pose error).
- ``sensor_comparison``: the sensor designs' fidelity, cost and worth to the grasp (notebook 09).

It imports the package's basics, ``touch`` and ``grasp``; never ``lab``.
"""
from tactile_tutorial.learn import (checkpoints, evaluation, information, learning_curves, records,  # noqa: F401
                                    runs, sensor_comparison, statistics, training)
