"""The paper's strategy 1 through `bondkit.formation.run`, against the
command line's own files."""

import csv
import json

import numpy as np
import pytest

import bondkit

from conftest import SCENARIOS, run_cli


@pytest.fixture(scope="module")
def s1_cli(bondkit_cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("s1")
    done = run_cli(bondkit_cli, "formation", "run", str(SCENARIOS / "s1.ron"), "--out", str(out))
    assert done.returncode == 0, done.stderr
    with open(out / "trajectory.csv", newline="") as f:
        rows = list(csv.reader(f))
    summary = json.loads((out / "summary.json").read_text())
    return rows[0], np.array(rows[1:], dtype=float), summary


def test_s1_equals_the_command_lines_trajectory(s1_cli):
    header, table, _ = s1_cli
    run = bondkit.formation.run(SCENARIOS / "s1.ron")
    assert len(run.robots) == 6
    np.testing.assert_allclose(run.t, table[:, 0], rtol=0, atol=1e-12)
    for robot in run.robots:
        column = header.index(f"{robot}_x")
        np.testing.assert_allclose(run.position(robot), table[:, column : column + 2], rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            run.velocity(robot), table[:, column + 2 : column + 4], rtol=0, atol=1e-12
        )


def test_s1_metrics_are_the_summarys(s1_cli):
    _, _, summary = s1_cli
    run = bondkit.formation.run(SCENARIOS / "s1.ron")
    # summary.json holds the metrics at its top level, beside the scenario's name,
    # the solver's work and the timings.
    assert run.metrics.keys() <= summary.keys()
    assert {"final_goal_error", "max_tracking_error", "min_clearance"} <= run.metrics.keys()
    for name, value in run.metrics.items():
        if summary[name] is None:
            assert value is None, name
        else:
            assert value == pytest.approx(summary[name], rel=1e-12, abs=1e-12), name
    assert run.stats["steps"] == summary["solver"]["steps"]
    # The series behind the summary: its largest tracking error is the summary's.
    assert run.tracking_error.max() == pytest.approx(summary["max_tracking_error"], rel=1e-12)


def test_a_shorter_horizon_ends_there():
    run = bondkit.formation.run(SCENARIOS / "s1.ron", horizon=2.0)
    assert run.t[-1] == 2.0
    assert run.position(run.robots[0]).shape == (len(run.t), 2)
    with pytest.raises(KeyError, match="robots"):
        run.position("nobody")
