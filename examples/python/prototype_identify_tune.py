#!/usr/bin/env python3
"""The thesis's chapter-10 chain from Python: identify the prototype, tune its CPID on the model, plot.

    PYTHONPATH=build/release/python python3 examples/python/prototype_identify_tune.py tuned.png

1. identify: examples/identify_prototype.toml (the default of `derrick identify`: logs generated from
   derrick's prototype model in the two experiments of 10.4.2, labelled as simulated), read as a dict
   and cut to what the tune needs: STF1, the second-order transfer function, on case 1's closed-loop
   logs. derrick.Model checks the fitted model on the validation log in free run.
2. tune: examples/tune_prototype_on_identified.toml, the Table 10.3 CPID tuned on that model (its
   models.json from step 1).
3. plot: the hoisting step on the identified model with the initial (Table 10.3) and the tuned
   gains against the reference, into the PNG named on the command line (matplotlib, Agg).
Nothing else is written: both jobs run in the module's private temporary folders, except the
identified models.json, which the tune job reads from a temporary folder of this script.
"""
import argparse
import logging
import pathlib
import tempfile
import tomllib

import matplotlib

matplotlib.use("Agg")  # a file, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import derrick  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[2]
FT_PER_MIN = 0.3048 / 60  # m/s


def identify(folder):
    job = tomllib.loads((REPO / "examples" / "identify_prototype.toml").read_text())
    job["experiment"] = [e for e in job["experiment"] if e["group"] == "case1"]
    job["model"] = [m for m in job["model"] if m["name"] == "STF1"]
    result = derrick.identify(job, out=folder, plots="none")  # models.json stays for the tune job
    model = result["models"]["STF1"]
    validation = result["series"]["data_case1_val"]
    u = validation["motor_torque_reference [N.m]"]
    y = validation["hook_speed [m/s]"]
    y_model = model.simulate(u)
    fit = 100 * (1 - np.linalg.norm(y - y_model) / np.linalg.norm(y - y.mean()))
    reported = {e["experiment"]: e["fit_percent"] for e in result["summary"]["models"][0]["experiments"]}
    print(f"identified {model}: fit {fit:.1f} % on the validation log by Model.simulate "
          f"(identify reported {reported['case1_val']:.1f} %)")
    return folder / "models.json"


def tune(models_json):
    job = tomllib.loads((REPO / "examples" / "tune_prototype_on_identified.toml").read_text())
    job["plant"]["model_file"] = str(models_json)
    job["plant"]["model"] = "STF1"  # one group identified: the model has no _case1 suffix
    result = derrick.tune(job)
    (scenario,) = result["summary"]["scenarios"]
    before, after = scenario["before"]["ise_(m/s)^2.s"], scenario["after"]["ise_(m/s)^2.s"]
    gains = {p["name"]: p["final"] for p in result["summary"]["gain_sets"][0]["parameters"]}
    print(f"tuned ({result['summary']['solver']['status']}): ISE {before:.3g} -> {after:.3g} (m/s)^2.s, gains {gains}")
    return result["series"]["responses_hoisting_step"], before, after


def plot(response, before, after, png):
    t = response["time [s]"]
    fig, ax = plt.subplots(figsize=(9, 5))
    ax.plot(t, response["reference [m/s]"] / FT_PER_MIN, "k--", label="reference")
    ax.plot(t, response["measurement_before [m/s]"] / FT_PER_MIN, color="tab:orange",
            label=f"Table 10.3 gains (ISE {before:.2e} (m/s)²·s)")
    ax.plot(t, response["measurement_after [m/s]"] / FT_PER_MIN, color="tab:blue",
            label=f"tuned gains (ISE {after:.2e} (m/s)²·s)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("hook speed [ft/min] (negative hoists)")
    ax.set_title("Prototype CPID on the identified model STF1: hoisting step before and after tuning")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("png", type=pathlib.Path, help="the figure to write")
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")  # derrick's progress lines
    with tempfile.TemporaryDirectory() as tmp:
        models_json = identify(pathlib.Path(tmp) / "identify")
        response, before, after = tune(models_json)
    plot(response, before, after, args.png)


if __name__ == "__main__":
    main()
