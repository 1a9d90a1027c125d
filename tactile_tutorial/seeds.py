"""Every seed range the package uses, in one place, so that no two uses share an episode by accident.

A seed fixes an episode's object pose error (``TactileGraspEnv.reset(seed=...)``). What each range is for:

======================  ===============  ==============================================================
range                   first seed       used by
======================  ===============  ==============================================================
``EVALUATION``          0                the paper-style table: seeds ``0 .. trials - 1`` per object.
                                         Design variants were compared on it (``docs/lab_log.md``), so it
                                         is *not* an untouched test set.
``VALIDATION``          50,000           training's checkpoint selection: object i's seeds start at
                                         ``VALIDATION + i * VALIDATION_STAGGER``.
``TRAINING``            1,000,000        training env i of run seed s resets first with
                                         ``TRAINING + 1000 s + i``; later episodes continue its stream.
``DECODER_FIT``         2,000,000        the episodes ``information.decoder_baseline`` fits on.
``NEXT_STEP``           3,000,000        notebook 08's next-step cell (the shipped policies at 2x noise).
``SWEEP``               4,000,000        ``sweeps.score``: every sweep run at every evaluation level.
``EXPERIMENTS``         7,000,000        notebooks' and notes' own measurements (contact settings, ...).
``TEST``                10,000,000       the test table: fixed on 2026-12-15, before any run was scored on
                                         it. **Never tune on it**: no design choice, no training run and
                                         no validation may read these seeds; the table is run once per
                                         set of shipped runs, by ``results``.
======================  ===============  ==============================================================

``RANGES`` gives each its ``range``; they do not overlap (``tests/test_seeds.py`` checks it, and that the
default uses stay inside their ranges). ``inside`` and ``overlaps`` check a use before it draws.
"""
from __future__ import annotations

EVALUATION = 0
VALIDATION = 50_000
VALIDATION_STAGGER = 10_000
"""object i's validation seeds start at ``VALIDATION + i * VALIDATION_STAGGER``. A seed fixes the pose error
whatever the object, so with shared seeds the 4 x 25 episodes held only 25 errors (easy draws made every object
look easy at once); staggered, they hold 100."""
TRAINING = 1_000_000
DECODER_FIT = 2_000_000
NEXT_STEP = 3_000_000
SWEEP = 4_000_000
EXPERIMENTS = 7_000_000
TEST = 10_000_000
END = 2**31 - 1  # the largest seed a Gymnasium env takes is far larger; this keeps seeds int32-friendly

_STARTS = {"EVALUATION": EVALUATION, "VALIDATION": VALIDATION, "TRAINING": TRAINING, "DECODER_FIT": DECODER_FIT,
           "NEXT_STEP": NEXT_STEP, "SWEEP": SWEEP, "EXPERIMENTS": EXPERIMENTS, "TEST": TEST}
RANGES = {name: range(start, ([*_STARTS.values()] + [END])[i + 1])
          for i, (name, start) in enumerate(_STARTS.items())}
"""``{name: range}``: each range runs up to the next one's first seed."""


def inside(name: str, start: int, count: int) -> bool:
    """Whether seeds ``start .. start + count - 1`` all lie in range ``name``."""
    r = RANGES[name]
    return count >= 0 and start in r and (count == 0 or start + count - 1 in r)


def describe(start: int, count: int) -> str:
    """``"start..end"``, the seeds a use drew (for model cards and tables)."""
    return f"{start}..{start + count - 1}"


def overlaps(name: str, start: int, count: int) -> bool:
    """Whether any of seeds ``start .. start + count - 1`` lies in range ``name``."""
    r = RANGES[name]
    return count > 0 and start < r.stop and start + count > r.start
