"""Shared fixtures of the Python module's tests (run by ctest as `python_bindings`, label `python`).

ctest sets PYTHONPATH to the build's python/ folder and DERRICK_CLI to the command-line program
built beside it, so that the module and the CLI under test are the same build.
"""
import copy
import os
import pathlib

import pytest

import derrick

REPO = pathlib.Path(__file__).resolve().parents[2]

# The prototype hoist of 10.4.1 under its PI speed loop, 0.5 s: small enough that a call costs
# milliseconds, long enough for a step of the reference (the tracking metrics are then non-zero).
TINY_JOB = {
    "name": "tiny_hoist",
    "description": "prototype hoist, PI loop, a 0.5 s step of the hook-speed reference",
    "rig": {"preset": "prototype", "pipes": 0},
    "plant": {"type": "hoist", "initial_hook_position": "-3 ft"},
    "simulation": {"dt": 1e-4, "duration": 0.5, "sample_time": 1e-3, "log_interval": 1e-3},
    "scenario": {"hook_speed_reference": {"type": "step", "time": 0.1, "before": 0.0, "after": -4.0, "unit": "ft/min"}},
    "controller": {"drawworks": {"type": "pi", "kp": -2.2, "ki": -22.0, "feedforward": True}},
}

TINY_TOML = """
name = "tiny_hoist"
description = "prototype hoist, PI loop, a 0.5 s step of the hook-speed reference"

[rig]
preset = "prototype"
pipes = 0

[plant]
type = "hoist"
initial_hook_position = "-3 ft"

[simulation]
dt = 1e-4
duration = 0.5
sample_time = 1e-3
log_interval = 1e-3

[scenario]
hook_speed_reference = { type = "step", time = 0.1, before = 0.0, after = -4.0, unit = "ft/min" }

[controller.drawworks]
type = "pi"
kp = -2.2
ki = -22.0
feedforward = true
"""


TIMING_KEYS = {"wall_time_s", "steps_per_second", "solve_s", "synthesis_s", "sample_ns", "step_ns", "real_time",
               "fit_time_s", "elapsed_s", "evaluation_time_s", "linear_solver_time_s", "created_utc"}


def without_timing(value):
    """A summary (or part of one) without its wall-clock measurements, which differ from run to run."""
    if isinstance(value, dict):
        return {k: without_timing(v) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list):
        return [without_timing(v) for v in value]
    return value


@pytest.fixture
def tiny_job():
    return copy.deepcopy(TINY_JOB)


@pytest.fixture(scope="session")
def cli():
    path = pathlib.Path(os.environ.get("DERRICK_CLI", REPO / "build" / "release" / "apps" / "derrick_cli"))
    if not path.exists():
        pytest.skip(f"the command-line program is not built ({path})")
    return path


@pytest.fixture
def leftovers():
    """The module's private folders in the temporary directory: none may stay after a call."""
    def scan():
        return sorted(p.name for p in pathlib.Path(derrick.temporary_directory()).glob("derrick-python-*"))
    before = scan()
    return lambda: [p for p in scan() if p not in before]
