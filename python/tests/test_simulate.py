"""Simulations against analytic solutions, and what a trajectory offers."""

import math

import numpy as np
import pytest

import bondkit

from conftest import MODELS


@pytest.fixture
def rlc():
    return bondkit.load(MODELS / "series-rlc.ron").derive()


def free_rlc(t, q0, R, L, C):
    """Charge and inductor momentum of an underdamped series RLC with no
    source, from q(0) = q0 and i(0) = 0: q = e^(-a t) q0 (cos w t + a/w sin w t)
    with a = R/(2L), w = sqrt(1/(LC) - a^2); p = L dq/dt."""
    a = R / (2 * L)
    w = math.sqrt(1 / (L * C) - a * a)
    decay = np.exp(-a * t)
    q = q0 * decay * (np.cos(w * t) + a / w * np.sin(w * t))
    dq = -q0 * decay * (a * a / w + w) * np.sin(w * t)
    return q, L * dq


def test_the_free_series_rlc_follows_its_analytic_solution(rlc):
    run = rlc.simulate(0.1, rtol=1e-10, atol=1e-15, every=1e-3, inputs={"V": 0})
    q, p = free_rlc(run.t, 1e-3, 10.0, 0.1, 1e-3)
    assert run.t[0] == 0.0 and run.t[-1] == 0.1
    np.testing.assert_allclose(run.state("q_capacitor"), q, rtol=0, atol=1e-11)
    np.testing.assert_allclose(run.state("p_inductor"), p, rtol=0, atol=1e-11)
    # The input was the constant given, at every output time.
    np.testing.assert_array_equal(run.input("V"), np.zeros(len(run)))


def test_every_method_and_a_changed_initial_state(rlc):
    for method, options in [
        ("dopri5", {}),
        ("rodas4", {}),
        ("rk4", {"step": 1e-5}),
    ]:
        run = rlc.simulate(
            0.05,
            method=method,
            inputs={"V": 0.0},
            initial={"q_capacitor": 2e-3},
            every=5e-3,
            rtol=1e-9,
            atol=1e-13,
            **options,
        )
        q, _ = free_rlc(run.t, 2e-3, 10.0, 0.1, 1e-3)
        np.testing.assert_allclose(run.state("q_capacitor"), q, rtol=0, atol=1e-9, err_msg=method)
        assert run.stats["steps"] > 0


def test_a_driven_decay_against_its_closed_form():
    # C and R in parallel on a 0-junction, driven by a current source f = 1:
    # dq/dt = 1 - q/(R C), q(0) = 0  =>  q = R C (1 - e^(-t/(R C))).
    m = bondkit.Model("rc").parameter("R", 2.0).parameter("C", 0.5)
    m.input("I").add("source", bondkit.ElementKind.sf("I")).add("node", "Zero")
    m.add("c", bondkit.ElementKind.compliance("C")).add("r", 'R(Resistance("R"))')
    m.bond("source", "node").bond("node", "c").bond("node", "r")
    eq = m.derive()
    run = eq.simulate(3.0, inputs={"I": "1"}, at=[0.0, 0.5, 1.0, 2.0, 3.0], rtol=1e-11, atol=1e-14)
    np.testing.assert_array_equal(run.t, [0.0, 0.5, 1.0, 2.0, 3.0])
    np.testing.assert_allclose(run.state("q_c"), 1.0 - np.exp(-run.t), rtol=0, atol=1e-9)


def test_outputs_names_and_pandas():
    eq = bondkit.load(MODELS / "mass-spring-damper.ron").derive()
    run = eq.simulate(1.0)
    assert run.states == ["p_mass", "q_spring", "q_x"]
    assert run.outputs == ["x"] and run.inputs == ["F"]
    assert run.names == run.states + run.outputs + run.inputs
    # The displacement sensor's signal is its state.
    np.testing.assert_array_equal(run.output("x"), run.state("q_x"))
    np.testing.assert_array_equal(run["x"], run.output("x"))
    np.testing.assert_allclose(run.input("F"), np.sin(run.t), rtol=0, atol=1e-15)
    assert len(run) == 501  # t_end / 500 by default
    timings = run.timings
    assert 0 <= timings["integrate"] <= timings["total"]
    pandas = pytest.importorskip("pandas")
    frame = run.to_pandas()
    assert list(frame.columns) == run.names and frame.index.name == "t"
    np.testing.assert_array_equal(frame.index.to_numpy(), run.t)
    np.testing.assert_array_equal(frame["q_spring"].to_numpy(), run.state("q_spring"))
    assert isinstance(frame, pandas.DataFrame)


def test_unknown_names_in_a_trajectory_are_key_errors(rlc):
    run = rlc.simulate(0.01)
    with pytest.raises(KeyError, match="q_capacitor"):
        run.state("q_nothing")  # the message lists the states there are
    with pytest.raises(KeyError):
        run.output("p_inductor")  # a state, not an output
