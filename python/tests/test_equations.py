"""Derived equations: the series RLC's state-space matrices against the ones
derived by hand, and the printouts and lists a notebook reads."""

import math
import random

import numpy as np
import pytest

import bondkit
from bondkit import ElementKind

from conftest import MODELS


def series_rlc(R, L, C):
    """The series RLC of the README, built call by call."""
    m = bondkit.Model("rlc")
    m.parameter("R", R).parameter("L", L).parameter("C", C)
    m.input("V")
    m.add("source", ElementKind.se("V")).add("loop", ElementKind.ONE)
    m.add("resistor", ElementKind.resistance("R"))
    m.add("inductor", "I(Inertance(\"L\"))")  # the model file's own syntax
    m.add("capacitor", ElementKind.compliance("C"))
    m.bond("source", "loop")
    for element in ("resistor", "inductor", "capacitor"):
        m.bond("loop", element)
    return m


def test_series_rlc_matrices_are_the_hand_derived_ones():
    # One current i = p/L through every element of the 1-junction:
    #   dp/dt = V - R p/L - q/C,   dq/dt = p/L,
    # so with x = (p_inductor, q_capacitor) and u = (V):
    #   A = [[-R/L, -1/C], [1/L, 0]],   B = [[1], [0]].
    rng = random.Random(14)
    for _ in range(5):
        R, L, C = (10 ** rng.uniform(-2, 2) for _ in range(3))
        eq = series_rlc(R, L, C).derive()
        assert eq.states == ["p_inductor", "q_capacitor"]
        assert eq.inputs == ["V"]
        assert eq.linear and eq.affine
        A = np.array([[-R / L, -1 / C], [1 / L, 0.0]])
        B = np.array([[1.0], [0.0]])
        # Exact up to the rounding of one division and one product.
        np.testing.assert_allclose(eq.A, A, rtol=4e-16, atol=0)
        np.testing.assert_array_equal(eq.B, B)
        assert eq.C.shape == (0, 2) and eq.D.shape == (0, 1)
        np.testing.assert_array_equal(eq.e, [0.0, 0.0])


def test_the_file_and_the_builder_give_the_same_equations():
    from_file = bondkit.load(MODELS / "series-rlc.ron").derive()
    built = series_rlc(10.0, 0.1, 1e-3).derive()
    assert from_file.rhs == built.rhs
    assert from_file.rhs == {
        "p_inductor": "V - q_capacitor / C - R * p_inductor / L",
        "q_capacitor": "p_inductor / L",
    }
    assert from_file.parameters == {"R": 10.0, "L": 0.1, "C": 0.001}
    assert from_file.initial == {"p_inductor": 0.0, "q_capacitor": 0.001}


def test_mass_spring_damper_has_its_output_matrices():
    # States (p_mass, q_spring, q_x), input F, output x = q_x.
    eq = bondkit.load(MODELS / "mass-spring-damper.ron").derive()
    m, k, b = 2.0, 50.0, 3.0
    np.testing.assert_allclose(
        eq.A,
        [[-b / m, -k, 0.0], [1 / m, 0.0, 0.0], [1 / m, 0.0, 0.0]],
        rtol=4e-16,
        atol=0,
    )
    np.testing.assert_array_equal(eq.B, [[1.0], [0.0], [0.0]])
    np.testing.assert_array_equal(eq.C, [[0.0, 0.0, 1.0]])
    np.testing.assert_array_equal(eq.D, [[0.0]])
    assert eq.outputs == ["x"]
    assert eq.output_equations == {"x": "q_x"}


def test_text_latex_and_the_notebook_view():
    eq = bondkit.load(MODELS / "mass-spring-damper.ron").derive()
    text = eq.to_text()
    assert "d/dt q_spring = p_mass / m" in text
    assert "derivative causality: none" in text
    latex = eq.to_latex()
    assert latex.startswith("\\begin{align*}") and latex.rstrip().endswith("\\end{align*}")
    assert eq._repr_latex_() == latex
    assert eq.derivative_causality == [] and eq.algebraic_loops == []
    assert eq.explicit


def test_derivative_causality_is_reported_and_leaves_no_matrices_when_nonlinear():
    eq = bondkit.load(MODELS / "two-rigid-masses.ron").derive()
    # Two masses on one velocity: one of them loses its state.
    assert len(eq.derivative_causality) == 1
    assert len(eq.states) + len(eq.derivative_causality) >= 2
    pendulum = bondkit.load(MODELS / "pendulum.ron").derive()
    assert not pendulum.linear and not pendulum.affine
    assert pendulum.A is None and pendulum.B is None
    assert pendulum.C is None and pendulum.D is None


def test_an_affine_model_has_its_constant_term():
    # The quarter car carries gravity: ẋ = A x + B u + e with e ≠ 0.
    # The weights act on the two momenta: e = (-m_s g, -m_u g, 0, 0).
    eq = bondkit.load(MODELS / "quarter-car-flat.ron").derive()
    assert eq.affine and not eq.linear
    assert eq.states == ["p_body", "p_wheel", "q_spring", "q_tyre"]
    np.testing.assert_allclose(eq.e, [-250.0 * 9.81, -35.0 * 9.81, 0.0, 0.0], rtol=4e-16, atol=0)


def test_element_kinds_read_and_show_as_files_write_them():
    assert ElementKind.parse("One") == ElementKind.ONE
    assert ElementKind.parse('R(Resistance("b"))') == ElementKind.resistance("b")
    assert ElementKind.se("V").type_name == "Se"
    assert ElementKind.ZERO.type_name == "0"
    shown = repr(ElementKind.inertance("m"))
    assert eval(shown, {"ElementKind": ElementKind}) == ElementKind.inertance("m")


def test_a_model_round_trips_through_its_file_text():
    m = series_rlc(10.0, 0.1, 1e-3)
    again = bondkit.loads(m.to_ron())
    assert again.elements == m.elements == ["source", "loop", "resistor", "inductor", "capacitor"]
    assert again.bonds == m.bonds
    assert again.derive().rhs == m.derive().rhs
    assert math.isclose(series_rlc(1, 1, 1).derive().A[0, 0], -1.0)
