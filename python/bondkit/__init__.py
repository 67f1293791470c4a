"""bondkit: bond graphs in Python.

Read a model file or build a bond graph, derive its state equations, simulate
them, and run the formation scenarios of the paper bondkit reproduces; every
number comes from bondkit's Rust crates.

>>> import bondkit
>>> eq = bondkit.load("examples/models/series-rlc.ron").derive()
>>> eq.states
['p_inductor', 'q_capacitor']
>>> run = eq.simulate(1.0)
>>> run.state("q_capacitor")[-1]  # doctest: +SKIP

Errors: `ModelError` (bad input, with `.line`, `.column`, `.message`) and
`SolverError` (a failed integration, with `.time`).
"""

from . import formation
from ._native import (
    ElementKind,
    Equations,
    InternalError,
    Model,
    ModelError,
    SolverError,
    Trajectory,
    load,
    loads,
)

__all__ = [
    "ElementKind",
    "Equations",
    "InternalError",
    "Model",
    "ModelError",
    "SolverError",
    "Trajectory",
    "formation",
    "load",
    "loads",
]
