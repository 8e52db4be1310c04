"""identify on tables in memory, and the models it returns."""
import copy

import numpy as np
import pytest

import derrick

SAMPLE_TIME = 0.02


def oe_record():
    """A record of the OE(2,2,1) system y = (0.02 q^-1 + 0.01 q^-2)/(1 - 1.5 q^-1 + 0.7 q^-2) u,
    under a random binary input, with a little output noise (fixed seed)."""
    rng = np.random.default_rng(3)
    n = 1500
    t = np.arange(n) * SAMPLE_TIME
    u = 1e-3 * np.sign(np.sin(2 * np.pi * 0.3 * t) + 0.3 * rng.standard_normal(n))
    y = np.zeros(n)
    for k in range(2, n):
        y[k] = 0.02 * u[k - 1] + 0.01 * u[k - 2] + 1.5 * y[k - 1] - 0.7 * y[k - 2]
    return t, u, y + 2e-6 * rng.standard_normal(n)


def identify_job(file):
    experiment = {"index_column": "time", "input": "u", "output": "y", "file": file}
    return {
        "name": "oe_record",
        "identify": {"starts": 1, "max_iterations": 30, "continuous": "none"},
        "experiment": [dict(experiment, name="est", role="estimation", segment=[0.0, 20.0]),
                       dict(experiment, name="val", role="validation", segment=[20.0, 29.98])],
        "model": [{"name": "oe", "type": "oe", "nb": 2, "nf": 2, "nk": 1}],
    }


def fits(result):
    """What a fit is: the models as models.json holds them, and their fit % and RMS per experiment."""
    models = copy.deepcopy(result["documents"]["models.json"]["derrick_models"])
    summary = [{k: v for k, v in m.items() if k != "wall_time_s"} for m in result["summary"]["models"]]
    return models, summary


@pytest.fixture(scope="module")
def record():
    return oe_record()


@pytest.fixture(scope="module")
def from_file(record, tmp_path_factory):
    t, u, y = record
    csv = tmp_path_factory.mktemp("identify") / "record.csv"
    # %.17g: the file holds the arrays' doubles exactly, so both runs fit the same numbers.
    np.savetxt(csv, np.column_stack([t, u, y]), delimiter=",", fmt="%.17g", header="time [s],u [N.m],y [m/s]", comments="")
    return derrick.identify(identify_job(str(csv)), out=csv.parent / "out", plots="none")


def test_arrays_give_the_fit_of_the_csv_file(record, from_file):
    t, u, y = record
    from_dict = derrick.identify(identify_job({"time [s]": t, "u [N.m]": u, "y [m/s]": y}))
    from_units = derrick.identify(identify_job({"time": (t, "s"), "u": (u, "N.m"), "y": (y, "m/s")}))
    assert from_file["status"] == "ok"
    assert fits(from_dict) == fits(from_file)
    assert fits(from_units) == fits(from_file)
    b = from_dict["models"]["oe"].json["discrete"]["b"]
    np.testing.assert_allclose(b, [0.02, 0.01], rtol=0.02)  # the system the record came from


def test_a_2d_array_with_header_and_files_argument(record, from_file):
    t, u, y = record
    job = identify_job(np.column_stack([t, u, y]))
    for e in job["experiment"]:
        e["header"] = ["time [s]", "u [N.m]", "y [m/s]"]
    assert fits(derrick.identify(job)) == fits(from_file)
    # TOML text naming a file that is handed over in memory.
    text = identify_job("record.csv")
    result = derrick.identify(text, files={"record.csv": {"time [s]": t, "u [N.m]": u, "y [m/s]": y}})
    assert fits(result) == fits(from_file)
    with pytest.raises(ValueError, match="header"):
        derrick.identify(identify_job(np.column_stack([t, u, y])))


def test_a_bad_table_is_located(record):
    t, u, y = record
    with pytest.raises(ValueError, match=r"experiment\.0\.file: column 'u \[N\.m\]' has 1499 values"):
        derrick.identify(identify_job({"time [s]": t, "u [N.m]": u[:-1], "y [m/s]": y}))
    with pytest.raises(ValueError, match=r"python_job\.toml:\d+:\d+: \[experiment\[0\]\.input\] .*python-memory/experiment\.0\.file\.csv: no channel 'u'"):
        derrick.identify(identify_job({"time [s]": t, "torque [N.m]": u, "y [m/s]": y}))


def test_model_load_simulates_as_identify_did(from_file):
    """Model.load + simulate reproduces identify's own free run on the validation record."""
    out = from_file["out"]
    model = derrick.Model.load(f"{out}/models.json", "oe")
    assert model.type == "oe" and model.sample_time == SAMPLE_TIME
    assert model.input == {"name": "u", "unit": "N.m"} and model.output == {"name": "y", "unit": "m/s"}
    validation = from_file["series"]["data_val"]
    compare = from_file["series"]["compare_oe"]
    np.testing.assert_array_equal(validation["time [s]"], compare["time [s]"])
    y = model.simulate(validation["u [N.m]"])
    # The CSV holds 10 significant digits (csv_writer.h): agreement to that, on a signal of ~1e-4.
    np.testing.assert_allclose(y, compare["simulated_y [m/s]"], rtol=1e-8, atol=1e-15)
    np.testing.assert_array_equal(y, from_file["models"]["oe"].simulate(validation["u [N.m]"]))
    assert not np.allclose(model.simulate(validation["u [N.m]"], x0=[1e-4, 1e-4]), y)
    with pytest.raises(ValueError, match="no model 'nope'|nope"):
        derrick.Model.load(f"{out}/models.json", "nope")
    u = np.array(validation["u [N.m]"], dtype=float)
    u[7] = np.inf
    with pytest.raises(ValueError, match=r"u\[7\] is inf; expected finite values"):
        model.simulate(u)
    with pytest.raises(ValueError, match=r"x0\[1\] is nan"):
        model.simulate(validation["u [N.m]"], x0=[0.0, np.nan])


def test_identify_without_a_job_is_the_cli_default():
    """derrick.identify() runs `derrick identify`'s embedded job, the 10.4.2 prototype (8 s, so it is
    stopped here by a bad override of its first experiment's generated log); the other subcommands
    need a job."""
    with pytest.raises(ValueError, match=r"^\(--set experiment\.0\.duration=-1\): \[experiment\[0\]\.duration\] expected a number > 0") as error:
        derrick.identify(set=["experiment.0.duration=-1"])
    assert not hasattr(error.value, "__notes__")  # the CLI's own job: no TOML to show
    with pytest.raises(TypeError, match="a job is required"):
        derrick.simulate()


def test_a_sweep_over_tables_in_memory(record, from_file):
    """A [sweep]'s cases run on the sweep's threads and read the same in-memory tables."""
    t, u, y = record
    job = identify_job({"time [s]": t, "u [N.m]": u, "y [m/s]": y})
    job["sweep"] = {"grid": {"model.0.nb": [1, 2]}, "collect": ["models.0.experiments.1.fit_percent"]}
    result = derrick.identify(job, threads=2)
    sweep = result["series"]["sweep"]
    assert list(sweep["exit_code [1]"]) == [0, 0]
    fit = sweep["models.0.experiments.1.fit_percent"]  # summary.json gives no unit for it: a bare header
    # nb = 2 is the job of from_file: the same fit % (the CSV's 10 digits); nb = 1 fits worse.
    expected = from_file["summary"]["models"][0]["experiments"][1]["fit_percent"]
    assert fit[1] == pytest.approx(expected, rel=1e-9) and fit[0] < fit[1]


def test_a_mimo_narx_model_simulates_a_samples_by_inputs_array():
    """A 2 x 2 NARX fitted to a known coupled system (each output reads the other's past) runs on a
    samples x inputs array and gives samples x outputs, the channels in the model's order."""
    n = 1500
    t = 0.1 * np.arange(n)
    u1 = np.sin(0.07 * np.arange(n)) + 0.5 * np.sin(0.43 * np.arange(n) + 1.0)
    u2 = np.cos(0.031 * np.arange(n)) + 0.4 * np.sin(0.29 * np.arange(n))

    def truth(a, b):
        y = np.zeros((len(a), 2))
        for k in range(1, len(a)):
            y1, y2 = y[k - 1]
            y[k] = (0.6 * y1 + 0.2 * y2 + 0.5 * a[k - 1], 0.3 * y1 + 0.5 * y2 + 0.15 * y1 * b[k - 1] + 0.4 * b[k - 1])
        return y

    y = truth(u1, u2)
    job = {
        "name": "mimo_narx",
        "identify": {"starts": 1},
        "experiment": [{"name": "est", "file": "mimo.csv", "index_column": "time",
                        "inputs": ["f1", "f2"], "outputs": ["x1", "x2"]}],
        "model": [{"name": "narx", "type": "narx", "degree": 2, "max_terms": 8, "ny": 1, "nu": 1, "nk": 1}],
    }
    table = {"time": (t, "s"), "f1": (u1, "N"), "f2": (u2, "N"), "x1": (y[:, 0], "m"), "x2": (y[:, 1], "m")}
    result = derrick.identify(job, files={"mimo.csv": table})
    model = result["models"]["narx"]
    # Other inputs than the fit's, the outputs of the true system for them.
    a, b = 0.8 * np.cos(0.05 * np.arange(400)), np.sin(0.11 * np.arange(400))
    simulated = model.simulate(np.column_stack([a, b]))
    assert simulated.shape == (400, 2)
    np.testing.assert_allclose(simulated, truth(a, b), atol=1e-6)
    with pytest.raises(ValueError, match="3 columns.*2 inputs"):
        model.simulate(np.column_stack([a, b, b]))
