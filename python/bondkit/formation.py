"""Formation scenarios: `run(path, horizon=None)` runs a scenario file as
`bondkit formation run` does and returns a `Run` (positions, velocities,
metrics)."""

from ._native import Run, run

__all__ = ["Run", "run"]
