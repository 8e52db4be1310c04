"""tune, observers, fit_rop and optimize from Python give the command line's results."""
import json
import pathlib
import subprocess

import numpy as np
import pytest

import derrick
from conftest import REPO, without_timing

OBSERVERS_SET = ["plant.sections=[2, 3]", "simulation.duration=3", 'observers.methods=["thesis", "kalman"]',
                 "scenario.rock_stiffness=120"]


def run_cli(cli, subcommand, job, tmp_path, *extra):
    out = tmp_path / f"cli_{subcommand}"
    subprocess.run([str(cli), subcommand, str(job), "--out", str(out), "--quiet", "--plots", "none", *extra], check=True,
                   capture_output=True)
    return json.loads((out / "summary.json").read_text()), out


def test_tune_gives_the_cli_gains_and_tuned_toml(cli, tmp_path):
    job = REPO / "examples" / "tune_vertical_cpid.toml"
    result = derrick.tune(job)
    expected, out = run_cli(cli, "tune", job, tmp_path)
    assert result["status"] == "ok" and result["summary"]["solver"]["status"] == "converged"
    assert result["summary"]["gain_sets"] == expected["gain_sets"]
    assert result["documents"]["tuned.toml"] == (out / "tuned.toml").read_text()
    assert "time [s]" in result["series"]["responses_tripping_up"]


def test_observers_give_the_cli_ise(cli, tmp_path):
    job = REPO / "examples" / "observer_orders.toml"
    result = derrick.observers(job, set=OBSERVERS_SET)
    expected, _ = run_cli(cli, "observers", job, tmp_path, *[a for s in OBSERVERS_SET for a in ("--set", s)])
    assert without_timing(result["summary"]["cases"]) == without_timing(expected["cases"])
    assert result["summary"]["cases"][0]["methods"][1]["ise_bit_speed_rad2_per_s"] > 0
    estimates = result["series"]["estimates_2_sections"]
    assert estimates["time [s]"].shape == estimates["bit_speed_simulated [rad/s]"].shape


def test_optimize_gives_the_cli_optimum(cli, tmp_path):
    job = REPO / "examples" / "optimize_bit_run.toml"
    result = derrick.optimize(job)
    expected, _ = run_cli(cli, "optimize", job, tmp_path)
    assert result["status"] == "ok"
    assert without_timing(result["summary"]["problems"]) == without_timing(expected["problems"])
    assert result["summary"]["problems"][0]["solution"]["status"] == "converged"


def drilling_log():
    """Bingham's law ROP = K·(W/d)^a·N (3.7) with a = 1.4 on a log in metres, klb, rpm and ft/h, 3 % noise."""
    rng = np.random.default_rng(7)
    depth = np.arange(1000.0, 1600.0, 0.25)
    wob = rng.uniform(8.0, 35.0, depth.size)
    rpm = rng.uniform(50.0, 160.0, depth.size)
    rop = 0.02 * (wob / 8.75) ** 1.4 * rpm * 10 * (1 + 0.03 * rng.standard_normal(depth.size))
    return {"depth": (depth, "m"), "wob": (wob, "klb"), "rpm": (rpm, "rpm"), "rop": (rop, "ft/h")}


def test_fit_rop_on_a_log_in_memory():
    job = {
        "name": "memory_rop",
        "data": {"file": drilling_log(), "depth": "depth", "wob": "wob", "rotary_speed": "rpm", "rop": "rop"},
        "filter": {"min_flow": 0.0},
        "fit": {"models": ["bingham"], "window": "600 m", "min_samples": 50},
    }
    result = derrick.fit_rop(job)
    assert result["status"] == "ok", result["messages"]
    fitted = result["documents"]["rop_models.json"]
    assert fitted  # what optimize's [intervals] from_fit reads
    (window,) = result["summary"]["windows"]
    (fit,) = window["fits"]
    assert fit["status"] == "converged"
    assert fit["coefficients"]["a5"]["value"] == pytest.approx(1.4, rel=0.02)  # the law's WOB exponent
    assert fit["holdout"]["r2"] > 0.95
