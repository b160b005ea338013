"""Comparisons of the tubeflow solvers with each other and with published reference limits:
the scene runner, scene files, sweeps, the command line and the main job.

Importing any part of :mod:`compare` registers the built-in scene methods
(:mod:`compare.methods`) in :mod:`harmonic.methods`.
"""

from . import methods as _methods  # noqa: F401 - the built-in methods register on import
