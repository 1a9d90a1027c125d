"""Gymnasium registration: ``gymnasium.make("tactile_tutorial/TactileGrasp-v0", touch=False)`` after
``import tactile_tutorial``."""
import gymnasium

ENV_ID = "tactile_tutorial/TactileGrasp-v0"

if ENV_ID not in gymnasium.registry:
    # the env ends itself (terminated) at the end of its phase schedule, so no TimeLimit wrapper is added
    gymnasium.register(id=ENV_ID, entry_point="tactile_tutorial.grasp_env:TactileGraspEnv")
