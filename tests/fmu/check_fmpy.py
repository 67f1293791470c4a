"""The FMUs of `bondkit fmu`, checked by FMPy (run by the FMPy stage of .ci/run).

For the series RLC, the DC motor and the pendulum: FMPy's validation finds no
problem, and `simulate_fmu` gives every state within 1e-6 (relative to the
state's largest magnitude) of `bondkit simulate` at the same tolerances, as
Model Exchange (FMPy's CVode) and as Co-Simulation (the FMU's Dormand-Prince). An
input set through FMPy (the motor's voltage) and a parameter changed through
FMPy (its armature resistance) take effect: they match bondkit runs with the
same change, and differ from the unchanged run.

Usage: python tests/fmu/check_fmpy.py BONDKIT [WORKDIR]
"""

import csv
import io
import os
import subprocess
import sys
import tempfile

import fmpy
import numpy as np
from fmpy.validation import validate_fmu

RTOL, ATOL = 1e-10, 1e-12
AGREEMENT = 1e-6

# model file, stop time, output interval
MODELS = [
    ("examples/models/series-rlc.ron", 0.1, 1e-3),
    ("examples/models/dc-motor.ron", 3.0, 0.01),
    ("examples/models/pendulum.ron", 5.0, 0.01),
]


def bondkit_run(bondkit, model, t_end, every, extra=()):
    """bondkit simulate's CSV as a dict of columns."""
    out = subprocess.run(
        [bondkit, "simulate", model, "--t-end", str(t_end), "--every", str(every),
         "--method", "dopri5", "--rtol", str(RTOL), "--atol", str(ATOL),
         "--max-steps", "10000000", *extra],
        check=True, capture_output=True, text=True,
    ).stdout
    rows = list(csv.reader(io.StringIO(out)))
    columns = {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}
    return columns


def fmu_of(bondkit, model, workdir):
    path = os.path.join(workdir, os.path.basename(model).replace(".ron", ".fmu"))
    subprocess.run([bondkit, "fmu", model, "--out", path], check=True)
    return path


def fmpy_run(fmu, states, t_end, every, **kwargs):
    result = fmpy.simulate_fmu(
        fmu, stop_time=t_end, relative_tolerance=RTOL, output_interval=every,
        output=states, **kwargs,
    )
    return result


def largest_difference(bk, fm, states):
    """Largest difference of a state between the runs, relative to its magnitude."""
    worst = 0.0
    for s in states:
        theirs = np.interp(bk["t"], fm["time"], fm[s])
        scale = max(np.max(np.abs(bk[s])), 1e-300)
        worst = max(worst, np.max(np.abs(theirs - bk[s])) / scale)
    return worst


def check(name, bk, fm, states):
    diff = largest_difference(bk, fm, states)
    print(f"{name}: largest relative difference from bondkit {diff:.2e}")
    assert diff <= AGREEMENT, f"{name}: FMPy and bondkit differ by {diff:.2e}"


def state_names(fmu):
    md = fmpy.read_model_description(fmu)
    derivatives = {v.derivative.name for v in md.modelVariables if v.derivative is not None}
    return md, sorted(derivatives)


def main():
    bondkit = os.path.abspath(sys.argv[1])
    workdir = sys.argv[2] if len(sys.argv) > 2 else tempfile.mkdtemp(prefix="bondkit-fmpy-")
    for model, t_end, every in MODELS:
        fmu = fmu_of(bondkit, model, workdir)
        problems = validate_fmu(fmu)
        assert not problems, f"{model}: FMPy validation: {problems}"
        fmpy.dump(fmu)
        md, states = state_names(fmu)
        assert md.fmiVersion == "2.0" and md.modelExchange is not None
        assert md.coSimulation is not None
        bk = bondkit_run(bondkit, model, t_end, every)
        fm = fmpy_run(fmu, states, t_end, every, fmi_type="ModelExchange")
        check(model, bk, fm, states)
        # Co-Simulation: the FMU's own Dormand-Prince, at the same tolerance.
        fm = fmpy_run(fmu, states, t_end, every, fmi_type="CoSimulation")
        check(f"{model} (Co-Simulation)", bk, fm, states)

    # The motor with its voltage set through FMPy, and with another resistance.
    model, t_end, every = MODELS[1]
    fmu = fmu_of(bondkit, model, workdir)
    _, states = state_names(fmu)
    unchanged = bondkit_run(bondkit, model, t_end, every)

    signal = np.array([(0.0, 2.0), (t_end, 2.0)], dtype=[("time", np.float64), ("V", np.float64)])
    bk = bondkit_run(bondkit, model, t_end, every, ["--input", "V=2"])
    with open(model) as f:
        text = f.read()
    assert '"Ra": 1.0' in text
    changed = os.path.join(workdir, "dc-motor-ra2.ron")
    with open(changed, "w") as f:
        f.write(text.replace('"Ra": 1.0', '"Ra": 2.0'))
    bk_ra = bondkit_run(bondkit, changed, t_end, every)
    for kind in ["ModelExchange", "CoSimulation"]:
        fm = fmpy_run(fmu, states, t_end, every, input=signal, fmi_type=kind)
        check(f"dc-motor ({kind}), V = 2 set through FMPy", bk, fm, states)
        assert largest_difference(unchanged, fm, states) > 0.1, "the input had no effect"
        fm = fmpy_run(fmu, states, t_end, every, start_values={"Ra": 2.0}, fmi_type=kind)
        check(f"dc-motor ({kind}), Ra = 2 set through FMPy", bk_ra, fm, states)
        assert largest_difference(unchanged, fm, states) > 0.1, "the parameter had no effect"
    print("FMPy: all FMUs validate and match bondkit")


if __name__ == "__main__":
    main()
