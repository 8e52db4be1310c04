"""Jobs as functions: the same job from a dict, from TOML text and from the command line."""
import json
import pathlib
import subprocess

import numpy as np
import pytest

import derrick
from conftest import REPO, TINY_TOML, without_timing


def cli_summary(cli, job_text, tmp_path):
    job = tmp_path / "tiny_hoist.toml"
    job.write_text(job_text)
    out = tmp_path / "cli_out"
    subprocess.run([str(cli), "simulate", str(job), "--out", str(out), "--quiet", "--plots", "none"], check=True)
    return json.loads((out / "summary.json").read_text()), out


def test_dict_and_toml_give_the_cli_summary(tiny_job, cli, tmp_path):
    from_dict = derrick.simulate(tiny_job)
    from_text = derrick.simulate(TINY_TOML)
    expected, _ = cli_summary(cli, TINY_TOML, tmp_path)
    assert from_dict["status"] == "ok" and from_dict["exit_code"] == 0
    # The metrics are the CLI's to the last bit: the same job code, the same doubles (the dict's
    # floats are written back exactly).
    for result in (from_dict, from_text):
        assert without_timing(result["summary"]["cases"]) == without_timing(expected["cases"])
        assert result["summary"]["simulation"] == expected["simulation"]
    assert from_dict["summary"]["cases"][0]["hoist_loop"]["ise"] > 0


def test_time_series_are_arrays_keyed_with_units(tiny_job, cli, tmp_path):
    series = derrick.simulate(tiny_job)["series"]
    _, out = cli_summary(cli, TINY_TOML, tmp_path)
    # One table per CSV the CLI writes, with its header cells as keys.
    assert sorted(series) == sorted(p.stem for p in out.glob("*.csv"))
    table = series["timeseries"]
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert list(table) == header
    assert "time [s]" in table and "hook_speed [m/s]" in table
    rows = 0.5 / 1e-3 + 1
    for column in table.values():
        assert isinstance(column, np.ndarray) and column.dtype == np.float64 and column.shape == (rows,)
    cli_table = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1)
    # Without out= the arrays are the job's doubles (written with 17 digits and read back); the
    # CLI's CSV holds them to 10 significant digits, %.10g: rounded so, they are its values exactly.
    exact = np.column_stack(list(table.values()))
    rounded = np.vectorize(lambda v: float("%.10g" % v))(exact)
    np.testing.assert_array_equal(rounded, cli_table)
    assert np.any(rounded != exact)  # more digits than the CLI's file
    # With out= the arrays are read from the CLI's own files.
    with_out = derrick.simulate(tiny_job, out=tmp_path / "with_out")["series"]["timeseries"]
    np.testing.assert_array_equal(np.column_stack(list(with_out.values())), cli_table)


def test_no_files_without_out(tiny_job, tmp_path, monkeypatch, leftovers):
    monkeypatch.chdir(tmp_path)
    derrick.simulate(tiny_job)
    assert list(tmp_path.iterdir()) == []
    assert leftovers() == []


def test_figures_need_a_folder(tiny_job, tmp_path, leftovers):
    with pytest.raises(ValueError, match="give out="):
        derrick.simulate(tiny_job, plots="png")
    with pytest.raises(ValueError, match="not one of png, svg, all, none"):
        derrick.simulate(tiny_job, out=tmp_path / "never_written", plots="jpeg")
    assert list(tmp_path.iterdir()) == [] and leftovers() == []


def test_out_writes_the_cli_folder(tiny_job, tmp_path):
    out = tmp_path / "run"
    result = derrick.simulate(tiny_job, out=out, plots="none")
    assert result["out"] == str(out)
    assert (out / "summary.json").exists() and (out / "timeseries.csv").exists() and (out / "report.md").exists()
    assert json.loads((out / "summary.json").read_text())["cases"] == result["summary"]["cases"]
    assert result["series"]["timeseries"]["time [s]"].shape == (501,)


def test_overrides_and_job_file(tiny_job, tmp_path):
    job = tmp_path / "tiny.toml"
    job.write_text(TINY_TOML)
    result = derrick.simulate(job, set=["simulation.duration=0.25"])
    assert result["summary"]["simulation"]["duration_s"] == 0.25
    assert result["series"]["timeseries"]["time [s]"].shape == (251,)
    assert result["summary"]["overrides"] == ["simulation.duration=0.25"]


def test_bad_job_raises_the_cli_message_and_leaves_nothing(cli, tmp_path, leftovers):
    bad = TINY_TOML.replace("duration = 0.5", "duration = -0.5")
    job = tmp_path / "bad.toml"
    job.write_text(bad)
    out = tmp_path / "out"
    cli_run = subprocess.run([str(cli), "simulate", str(job), "--out", str(out), "--quiet"], capture_output=True, text=True)
    assert cli_run.returncode == 2
    message = cli_run.stderr.strip().removeprefix("derrick: error: ")
    assert "[simulation.duration]" in message and str(job) in message
    with pytest.raises(ValueError) as error:
        derrick.simulate(job, out=out)
    assert str(error.value) == message
    assert not out.exists() and leftovers() == []


def test_bad_dict_key_is_located(tiny_job, leftovers):
    tiny_job["simulation"]["durashun"] = 1.0
    with pytest.raises(ValueError, match=r"python_job\.toml:\d+:\d+: .*simulation\.durashun") as error:
        derrick.simulate(tiny_job)
    # The TOML the dict became rides along, numbered, so that the line in the message can be read.
    (note,) = error.value.__notes__
    line = int(str(error.value).split(":")[1])
    assert note.splitlines()[line].startswith(f"{line}  durashun")
    with pytest.raises(ValueError, match="None has no TOML value"):
        derrick.simulate({"name": "x", "simulation": {"duration": None}})
    assert leftovers() == []


def test_a_job_that_contains_itself_is_refused(tiny_job, leftovers):
    # A list or dict inside itself crashed the interpreter (the conversion recursed without end).
    looped = []
    looped.append(looped)
    tiny_job["notes"] = looped
    with pytest.raises(ValueError, match=r"notes\.0\.0.*nested deeper than 64 levels"):
        derrick.simulate(tiny_job)
    tiny_job.pop("notes")
    tiny_job["rig"]["itself"] = tiny_job
    with pytest.raises(ValueError, match=r"rig\.itself\.rig.*nested deeper"):
        derrick.simulate(tiny_job)
    assert leftovers() == []


def test_progress_goes_to_logging(tiny_job, caplog):
    # Three compared controllers: three cases, a progress line before each.
    tiny_job["compare"] = {"drawworks": [{"type": "pi", "kp": -2.2 * k, "ki": -22.0} for k in (0.5, 1.0, 2.0)]}
    with caplog.at_level("INFO", logger="derrick"):
        derrick.simulate(tiny_job)
    lines = [r.getMessage() for r in caplog.records if r.name == "derrick"]
    assert any(line.startswith("simulate tiny_hoist:") for line in lines), lines


def test_a_sweep_runs_its_cases():
    result = derrick.simulate(REPO / "examples" / "sweep_prototype_pi.toml")
    sweep = result["series"]["sweep"]
    assert result["status"] == "ok" and sweep["case [1]"].shape == (9,)  # the 3 x 3 grid
    ise = sweep["cases.0.hoist_loop.ise [(m/s)^2.s]"]
    assert len(set(ise)) == 9 and min(ise) > 0  # nine different loops


def test_a_diverging_job_raises_and_keeps_the_previous_output(tiny_job, tmp_path, leftovers):
    """Exit 1 before anything is written (the loop's gains of the wrong sign run away past the job's
    state_bound; an actuator RK4 cannot integrate at dt is refused before the run, as bad input):
    RuntimeError with the job's message; a previous run's folder under out= is not reported as this
    run's, and stays as it was."""
    out = tmp_path / "run"
    derrick.simulate(tiny_job, out=out, plots="none")
    before = (out / "summary.json").read_text()
    tiny_job["controller"]["drawworks"].update(kp=2.2, ki=22.0)
    tiny_job["simulation"].update(state_bound=100.0)
    with pytest.raises(RuntimeError, match=r"simulation diverged at t = [\d.]+ s: state 'drawworks_torque_rate'"):
        derrick.simulate(tiny_job, out=out, plots="none")
    assert (out / "summary.json").read_text() == before
    with pytest.raises(RuntimeError, match="diverged"):
        derrick.simulate(tiny_job)
    assert leftovers() == []


def test_a_job_that_fails_with_outputs_returns_them():
    """A tune stopped by its iteration limit is the CLI's exit 1 with every output written."""
    result = derrick.tune(REPO / "examples" / "tune_vertical_cpid.toml", set=["tune.max_iterations=1"])
    assert (result["status"], result["exit_code"]) == ("failed", 1)
    assert result["summary"]["solver"]["status"] == "iteration limit"
    assert "[controller" in result["documents"]["tuned.toml"]
    assert "not converged" in result["messages"]


def test_a_job_from_a_progress_handler_is_refused_not_deadlocked(tiny_job):
    import logging

    seen = []

    class Nested(logging.Handler):
        def emit(self, record):
            try:
                derrick.simulate(tiny_job)
            except RuntimeError as e:
                seen.append(str(e))

    logger = logging.getLogger("derrick")
    handler, level = Nested(), logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    try:
        assert derrick.simulate(tiny_job)["status"] == "ok"
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)
    assert seen and "cannot be started from inside another" in seen[0]


def test_threads_are_bounded_as_the_cli_bounds_them(tiny_job, leftovers):
    # threads=10**6 was accepted (the CLI's --threads allows 1 ... 256).
    for bad in (-1, 257, 10**6):
        with pytest.raises(ValueError, match=r"threads=.*expected 1 \.\.\. 256"):
            derrick.simulate(tiny_job, threads=bad)
    assert leftovers() == []
