"""Part I of the book, the taxel in MuJoCo (notebooks 01-04, and 09's sensor designs).

- ``pads``: taxel pads built with ``mujoco.MjSpec`` (slide-joint taxels with touch sensors).
- ``tactile``: sensor readings as tactile images, downsampling, centroids, sensor noise.
- ``constraints``: the paper's soft-constraint equation, read from MuJoCo's ``efc_*`` arrays.
- ``contacts``: contact affinity, contact forces, friction.
- ``sensors``: fingertip sensor designs, registered by name, and the features a policy reads.
- ``fidelity``: the standard indenter rig every sensor design is scored on.

Nothing here knows the hand, the task or learning: it imports only the package's basics.
"""
from tactile_tutorial.touch import constraints, contacts, fidelity, pads, sensors, tactile  # noqa: F401
