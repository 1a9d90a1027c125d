"""Pictures: ``rendering`` (headless frames and videos, taxels coloured by force) and ``plots`` (tactile heatmaps,
reward terms, learning curves, success bars: the notebooks' figures). It imports only the basics and ``touch``."""
from tactile_tutorial.show import plots, rendering  # noqa: F401
