"""Every error a user can meet: its type, its place (path, line, column) or
time, and never a panic across the boundary."""

import math

import pytest

import bondkit
from bondkit import ElementKind, ModelError, SolverError

from conftest import MODELS, SCENARIOS

RLC = (MODELS / "series-rlc.ron").read_text()


def test_malformed_text_has_line_and_column():
    text = RLC.replace('(name: "loop", kind: One)', '(name: "loop", kind: Uno)')
    with pytest.raises(ModelError) as caught:
        bondkit.loads(text)
    e = caught.value
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "kind: Uno" in l)
    assert e.line == line and e.column >= 1 and e.path is None
    assert str(e) == f"{e.line}:{e.column}: {e.message}"
    assert isinstance(e, ValueError)


def test_a_model_error_in_a_file_names_the_file(tmp_path):
    bad = tmp_path / "bad.ron"
    bad.write_text(RLC.replace('(from: "loop", to: "capacitor")', '(from: "loop", to: "capacitr")'))
    with pytest.raises(ModelError) as caught:
        bondkit.load(bad)
    e = caught.value
    assert e.path == str(bad) and "capacitr" in e.message
    line = next(i for i, l in enumerate(bad.read_text().splitlines(), 1) if "capacitr" in l)
    assert e.line == line
    assert str(e).startswith(f"{bad}:{line}:{e.column}: ")
    with pytest.raises(FileNotFoundError):
        bondkit.load(tmp_path / "missing.ron")


def test_a_byte_order_mark_is_read_past_and_other_bytes_are_located(tmp_path):
    marked = tmp_path / "marked.ron"
    marked.write_bytes(b"\xef\xbb\xbf" + RLC.encode())
    assert bondkit.load(marked).derive().states == bondkit.loads(RLC).derive().states
    latin1 = tmp_path / "latin1.ron"
    latin1.write_bytes(b"// caf\xe9\n" + RLC.encode())
    with pytest.raises(ModelError) as caught:
        bondkit.load(latin1)
    e = caught.value
    assert (e.path, e.line, e.column) == (str(latin1), 1, 7)
    assert "0xe9" in e.message


def test_a_law_that_does_not_parse_is_placed_when_deriving():
    text = RLC.replace('Resistance("R")', 'Resistance("R *")')
    model = bondkit.loads(text)  # laws are read when the model is derived
    with pytest.raises(ModelError) as caught:
        model.derive()
    e = caught.value
    line_no = next(i for i, l in enumerate(text.splitlines(), 1) if '"R *"' in l)
    assert e.line == line_no
    # The column is inside the law's text, at or after its opening quote.
    assert e.column >= text.splitlines()[line_no - 1].index('"R *"') + 1


def test_a_causal_conflict_names_its_elements():
    m = bondkit.Model("two sources")
    m.add("a", ElementKind.se("1")).add("b", ElementKind.se("2")).add("node", ElementKind.ZERO)
    m.bond("a", "node").bond("b", "node")
    with pytest.raises(ModelError, match="causal conflict") as caught:
        m.derive()
    assert caught.value.line is None and "`a`" in caught.value.message


def test_builder_errors_name_the_culprit():
    m = bondkit.Model("m").parameter("k", 1.0)
    with pytest.raises(ModelError, match="parameter `k` is defined twice"):
        m.parameter("k", 2.0)
    with pytest.raises(ModelError, match="unknown element `nowhere`"):
        m.add("x", ElementKind.ONE).bond("x", "nowhere")
    with pytest.raises(ModelError, match="not a finite number"):
        m.parameter("m", math.nan)
    with pytest.raises(ModelError) as caught:
        m.add("y", "Resistanc(1)")
    assert caught.value.line == 1 and caught.value.column >= 1


def test_simulation_settings_and_names_are_model_errors():
    eq = bondkit.loads(RLC).derive()
    with pytest.raises(ModelError, match="no_such_state"):
        eq.simulate(1.0, initial={"no_such_state": 1.0})
    with pytest.raises(ModelError, match="no_such_input"):
        eq.simulate(1.0, inputs={"no_such_input": 1.0})
    with pytest.raises(ModelError) as caught:
        eq.simulate(1.0, inputs={"V": "sin(("})
    assert caught.value.line is None  # the expression is not in the file
    with pytest.raises(ModelError, match="tolerance"):
        eq.simulate(1.0, rtol=-1.0)
    with pytest.raises(ValueError, match="unknown method"):
        eq.simulate(1.0, method="euler")


def test_an_input_without_a_value_is_placed_in_the_file():
    text = RLC.replace('inputs: { "V": "sin(100*t)" },', 'inputs: { "V": None },')
    eq = bondkit.loads(text).derive()
    with pytest.raises(ModelError, match="input `V` has no value") as caught:
        eq.simulate(1.0)
    assert caught.value.line == next(
        i for i, l in enumerate(text.splitlines(), 1) if '"V": None' in l
    )
    # Given one for the run, it simulates.
    assert len(eq.simulate(0.01, inputs={"V": "0"})) > 0


def test_a_failed_integration_is_a_solver_error_with_its_time():
    # dq/dt = q^2 through a C element whose effort grows: q = 1/(1 - t) blows up at t = 1.
    m = bondkit.Model("blow-up").add("c", "C(Effort(\"-q*q\"))").add("node", "Zero")
    m.add("r", 'R(Resistance("1"))').bond("node", "c").bond("node", "r")
    m.initial("q_c", 1.0)
    eq = m.derive()
    with pytest.raises(SolverError) as caught:
        eq.simulate(2.0)
    e = caught.value
    assert isinstance(e.time, float) and abs(e.time - 1.0) < 1e-3
    assert "t = " in e.message and isinstance(e, RuntimeError)


def test_too_many_steps_is_a_solver_error_at_the_time_reached():
    eq = bondkit.loads(RLC).derive()
    with pytest.raises(SolverError) as caught:
        eq.simulate(1.0, max_steps=10)
    assert 0 < caught.value.time < 1.0


def test_scenario_errors_have_path_line_and_column(tmp_path):
    text = (SCENARIOS / "s1.ron").read_text()
    assert "horizon: 30.0" in text
    bad = tmp_path / "s1.ron"
    bad.write_text(text.replace("horizon: 30.0", "horizon: -30.0"))
    with pytest.raises(ModelError, match="horizon") as caught:
        bondkit.formation.run(bad)
    e = caught.value
    line = next(i for i, l in enumerate(bad.read_text().splitlines(), 1) if "horizon: -30.0" in l)
    assert (e.path, e.line) == (str(bad), line)
    assert e.column == bad.read_text().splitlines()[line - 1].index("-30.0") + 1
    bad.write_text(text.replace("horizon: 30.0", "horizon: 30.0,,"))
    with pytest.raises(ModelError) as caught:
        bondkit.formation.run(bad)
    assert caught.value.line == line
    with pytest.raises(ModelError, match="horizon"):
        bondkit.formation.run(SCENARIOS / "s1.ron", horizon=0.0)
