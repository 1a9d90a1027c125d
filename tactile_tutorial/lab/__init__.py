"""The lab: the experiment machinery beside the book, not inside it. Nothing in the library imports it.

- ``cli``: ``python -m tactile_tutorial train | evaluate | reproduce | results | sweep | convert``.
- ``results``: the comparative experiment's tables and model cards (``reproduce``, ``results``).
- ``sweeps``: grids of runs from a TOML file, trained locally or on Ray, scored and tabled; ``sweep_plots``: their
  figures; ``parallel``: seeded jobs in worker processes; ``convert``: runs of older versions into checkpoints.
"""
