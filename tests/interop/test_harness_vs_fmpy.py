"""The dualv-harness master against fmpy on the project's FMUs (issue 6): each FMU alone on
the same grid with the same start values and inputs as fmpy.simulate_fmu, and the closed
loop of the shipped system (harness/systems/dualv_closed_loop.ssd) against the same loop
driven from Python through fmpy's FMU2Slave, in both timings. Same FMU binaries, same
grid, same call order: the results must agree to rounding."""

import csv
import json
import math
import pathlib
import shutil
import subprocess

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parents[2]
SYSTEM = ROOT / "harness" / "systems" / "dualv_closed_loop.ssd"
H = 1e-4
# Same binary, same inputs, same order of calls: anything above this is a real difference.
ROUNDING = 1e-12


@pytest.fixture(scope="session")
def harness():
    """The release dualv-harness binary, built once (cargo reports where it put it)."""
    out = subprocess.run(
        ["cargo", "build", "--release", "--quiet", "-p", "dualv-harness", "--bin", "dualv-harness",
         "--message-format=json"],
        cwd=ROOT, check=True, capture_output=True, text=True,
    ).stdout
    for line in out.splitlines():
        message = json.loads(line)
        if message.get("reason") == "compiler-artifact" and message.get("executable") \
                and message["target"]["name"] == "dualv-harness":
            return message["executable"]
    raise AssertionError("cargo build reported no dualv-harness executable")


def run_harness(harness, path, csv_path, *args):
    done = subprocess.run([harness, "run", str(path), "--no-progress", "--csv", str(csv_path), *args],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    with open(csv_path, newline="") as f:
        names = next(csv.reader(f))
    data = np.loadtxt(csv_path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, i] for i, name in enumerate(names)}


def assert_same(harness_columns, reference, names, what):
    for name in names:
        a = np.asarray(harness_columns[name], dtype=float)
        b = np.asarray(reference[name], dtype=float)
        assert a.shape == b.shape, (what, name, a.shape, b.shape)
        scale = max(1.0, float(np.max(np.abs(b))))
        worst = float(np.max(np.abs(a - b)))
        assert worst <= ROUNDING * scale, f"{what}: {name} differs by {worst:.3e}"


def outputs(fmu):
    md = read_model_description(fmu)
    return [v.name for v in md.modelVariables if v.causality == "output"]


def test_plant_alone_matches_fmpy(harness, plant_fmu, tmp_path):
    # A constant torque from an off-home start: the plate accelerates along -x and turns.
    start = {"X0[2]": 0.01, "tau[1]": 1.0, "tau[2]": 1.0, "tau[3]": -1.0, "tau[4]": -0.5}
    names = outputs(plant_fmu)
    reference = simulate_fmu(plant_fmu, stop_time=0.05, step_size=H, output_interval=H,
                             start_values=start, output=names)
    ours = run_harness(harness, plant_fmu, tmp_path / "plant.csv", "--stop-time", "0.05",
                       "--step", str(H), *[a for k, v in start.items() for a in ("--set", f"{k}={v}")])
    assert len(reference) == 501
    assert_same(ours, reference, ["time"] + names, "plant alone")
    assert reference["X[1]"][-1] < -1e-4  # the run is not trivially at rest


def test_controller_alone_matches_fmpy(harness, controller_fmu, tmp_path):
    # q held at home: the reference leaves home at t = 1 s and the controller faults.
    names = outputs(controller_fmu)
    reference = simulate_fmu(controller_fmu, stop_time=2.0, step_size=H, output_interval=H,
                             start_values={"timing": 1}, output=names)  # 1 = classical
    ours = run_harness(harness, controller_fmu, tmp_path / "controller.csv", "--stop-time", "2",
                       "--step", str(H), "--set", "timing=classical")
    assert len(reference) == 20001
    assert_same(ours, reference, ["time"] + names, "controller alone")
    assert reference["fault"][-1] == 1 and np.max(np.abs(reference["tau[1]"])) > 0


RECORDED_C = ["X_d[1]", "X_d[2]", "tau[1]", "tau[2]", "tau[3]", "tau[4]", "tau_internal"]
RECORDED_P = ["q[1]", "X[1]", "X[2]", "X[3]"]


def fmpy_closed_loop(controller_fmu, plant_fmu, timing, stop, workdir):
    """The Dual-V loop from Python with fmpy: at t_n get q(t_n) from the plant, set it into
    the controller, get tau(t_n) (declared direct feedthrough of q), set it into the plant,
    step both; t_n = n h. Returns the recorded columns."""
    slaves = []
    for name, path in (("controller", controller_fmu), ("plant", plant_fmu)):
        md = read_model_description(path)
        unzipped = extract(path, unzipdir=str(workdir / name))
        vrs = {v.name: v.valueReference for v in md.modelVariables}
        items = {}
        for v in md.modelVariables:
            if v.type == "Enumeration":
                t = next(t for t in md.typeDefinitions if t.name == v.declaredType.name)
                items[v.name] = {i.name: int(i.value) for i in t.items}
        s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        slaves.append((s, vrs, items, unzipped))
    (c, cv, citems, _), (p, pv, _, _) = slaves
    q_p = [pv[f"q[{i}]"] for i in range(1, 5)]
    tau_p = [pv[f"tau[{i}]"] for i in range(1, 5)]
    q_c = [cv[f"q[{i}]"] for i in range(1, 5)]
    tau_c = [cv[f"tau[{i}]"] for i in range(1, 5)]
    rec_c = [cv[n] for n in RECORDED_C]
    rec_p = [pv[n] for n in RECORDED_P]
    for s in (c, p):
        s.instantiate()
        s.setupExperiment(startTime=0.0, stopTime=stop)
    c.setInteger([cv["timing"]], [citems["timing"][timing]])
    for s in (c, p):
        s.enterInitializationMode()
    p.exitInitializationMode()
    c.setReal(q_c, p.getReal(q_p))
    c.exitInitializationMode()
    steps = int(round(stop / H))
    rows = np.empty((steps + 1, 1 + len(rec_c) + len(rec_p)))
    for n in range(steps + 1):
        t = n * H
        plant_values = p.getReal(rec_p)
        c.setReal(q_c, p.getReal(q_p))
        rows[n] = [t] + c.getReal(rec_c) + plant_values
        if n == steps:
            break
        p.setReal(tau_p, c.getReal(tau_c))
        p.doStep(currentCommunicationPoint=t, communicationStepSize=(n + 1) * H - t)
        c.doStep(currentCommunicationPoint=t, communicationStepSize=(n + 1) * H - t)
    assert c.getBoolean([cv["fault"]]) == [False]
    for s, _, _, unzipped in slaves:
        s.terminate()
        s.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)
    names = ["time"] + [f"controller.{n}" for n in RECORDED_C] + [f"plant.{n}" for n in RECORDED_P]
    return {name: rows[:, i] for i, name in enumerate(names)}


@pytest.mark.parametrize("timing", ["classical", "trapezoid"])
def test_closed_loop_from_the_shipped_system_matches_fmpy(harness, fmu_dir, controller_fmu,
                                                          plant_fmu, tmp_path, timing):
    stop = 14.5  # the shipped system's whole reference experiment
    reference = fmpy_closed_loop(controller_fmu, plant_fmu, timing, stop, tmp_path)
    names = [f"controller.{n}" for n in RECORDED_C] + [f"plant.{n}" for n in RECORDED_P]
    ours = run_harness(harness, SYSTEM, tmp_path / "loop.csv", "--fmu-dir", str(fmu_dir),
                       "--set", f"controller.timing={timing}", "-o", ",".join(names))
    assert len(ours["time"]) == int(round(stop / H)) + 1
    assert_same(ours, reference, ["time"] + names, f"closed loop ({timing})")
    errors = np.hypot(reference["controller.X_d[1]"] - reference["plant.X[1]"],
                      reference["controller.X_d[2]"] - reference["plant.X[2]"])
    rms = math.sqrt(float(np.mean(errors[: int(round(10.5 / H)) + 1] ** 2)))
    # The loop tracks (the controller issue's bounds for the proposed timing; the classical
    # timing's velocity jumps cost two orders of magnitude more).
    assert rms < (3e-6 if timing == "trapezoid" else 3e-4), rms
