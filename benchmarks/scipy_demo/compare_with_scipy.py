#!/usr/bin/env python3
"""derrick's demo tune against SciPy, side by side (issue 12, item 5): one command, one table.

  python3 benchmarks/scipy_demo/compare_with_scipy.py [--build-dir build/release] [--repeats 3]
                                                      [--json OUT.json] [--python PY] [--work DIR]

1. Finds a Python with SciPy and Numba (this one, else /usr/bin/python3, where Debian's
   python3-scipy and python3-numba install); without one it prints "skipped: ..." and exits 0.
2. Runs BUILD/benchmarks/demo_residuals: derrick's residuals of examples/tune_vertical_cpid.toml
   at the initial gains.
3. Runs tune_vertical_cpid_scipy.py --check-only: its residuals must equal derrick's to 1e-12
   relative, else nothing is timed and this exits 3.
4. Times, `--repeats` times each and interleaved, every route as its own process (time.perf_counter
   around subprocess.run): the SciPy route (trf + Numba) at 1 and 2 threads, and derrick's job as
   a user runs it, BUILD/apps/derrick_cli tune JOB --out DIR --threads 1|2 (the built binary, so
   that ./derrick's package and build check is not timed). derrick's numbers come from
   DIR/summary.json.
5. Evaluates derrick's own residual model at both end points (demo_residuals --gains), prints one
   markdown table with the medians, the ratios SciPy/derrick and the issue's targets, and writes
   everything to --json.

It asserts nothing about timings (a benchmark reports). Exit codes: 0 done or skipped, 1 a route
failed to run, 2 bad arguments or a missing binary, 3 the residual check failed.
"""

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
SCIPY_SCRIPT = os.path.join(HERE, "tune_vertical_cpid_scipy.py")
TARGET_COST = 5.3056e-10          # issue 12: the constrained optimum, equal to or below SciPy's
TARGET_OPTIMALITY = 1e-8          # issue 12: derrick's optimality measure at the end
TARGET_SOLVER_SPEEDUP = 3.0       # issue 12: SciPy solver wall / derrick solver wall
TARGET_PROCESS_RATIO = 0.5        # issue 12: derrick whole process / SciPy whole process


def has_scipy_numba(python):
    try:
        r = subprocess.run([python, "-c", "import numpy, scipy, numba"], capture_output=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return r.returncode == 0


def find_python(requested):
    if requested:
        return requested if has_scipy_numba(requested) else None
    for candidate in (sys.executable, "/usr/bin/python3"):
        if candidate and os.path.exists(candidate) and has_scipy_numba(candidate):
            return candidate
    return None


def run_timed(cmd, env=None):
    t0 = time.perf_counter()
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT)
    except OSError as e:  # e.g. the binary is being relinked by a concurrent build
        fail(f"cannot run {cmd[0]}: {e}", 1)
    return r, time.perf_counter() - t0


def fail(message, code):
    print(f"compare_with_scipy: {message}", file=sys.stderr)
    sys.exit(code)


def child_env(threads):
    env = dict(os.environ)
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env[var] = str(threads)  # the route's thread count is the whole story, whatever the caller set
    return env


def derrick_cost_at(demo_residuals, job, gains, out_dir):
    """Σr² of derrick's own residual model at `gains` (None where it cannot be evaluated)."""
    r = subprocess.run([demo_residuals, job, "--out", out_dir, "--gains", ",".join(repr(float(g)) for g in gains)],
                       capture_output=True, text=True, cwd=ROOT)
    if r.returncode != 0:
        return None
    with open(os.path.join(out_dir, "problem.json")) as f:
        return json.load(f)["cost"]


def median(values):
    return statistics.median(values) if values else float("nan")


def machine():
    model = ""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return dict(cpus=os.cpu_count(), cpu_model=model, platform=platform.platform(),
                python_of_this_script=sys.version.split()[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build-dir", default="build/release", help="derrick's build folder (default build/release)")
    ap.add_argument("--repeats", type=int, default=3, help="timed runs per route and thread count (median reported)")
    ap.add_argument("--json", metavar="PATH", help="write every number here")
    ap.add_argument("--job", default="examples/tune_vertical_cpid.toml")
    ap.add_argument("--python", help="interpreter for the SciPy route (default: this one, else /usr/bin/python3)")
    ap.add_argument("--work", metavar="DIR", help="keep the runs' outputs here (default: a temporary folder)")
    args = ap.parse_args()
    if args.repeats < 1:
        fail("--repeats must be at least 1", 2)

    python = find_python(args.python)
    if python is None:
        print("skipped: SciPy and Numba cannot be imported by "
              f"{args.python or ' or '.join(dict.fromkeys([sys.executable, '/usr/bin/python3']))} "
              "(on Debian: apt-get install python3-scipy python3-numba)")
        return 0

    build = args.build_dir if os.path.isabs(args.build_dir) else os.path.join(ROOT, args.build_dir)
    job = args.job if os.path.isabs(args.job) else os.path.join(ROOT, args.job)
    demo_residuals = os.path.join(build, "benchmarks", "demo_residuals")
    cli = os.path.join(build, "apps", "derrick_cli")
    for path, what in ((demo_residuals, "demo_residuals"), (cli, "derrick_cli")):
        if not os.access(path, os.X_OK):
            fail(f"{path} not found: build derrick first (./derrick test, or cmake --build {args.build_dir})", 2)
    if not os.path.isfile(job):
        fail(f"{job}: no such job file", 2)

    work = args.work or tempfile.mkdtemp(prefix="compare_with_scipy_")
    os.makedirs(work, exist_ok=True)
    residual_dir = os.path.join(work, "derrick_residuals")
    report = dict(job=os.path.relpath(job, ROOT), repeats=args.repeats, machine=machine(), python=python,
                  load_average_before=os.getloadavg())

    # (b) derrick's residuals at the start.
    r = subprocess.run([demo_residuals, job, "--out", residual_dir], capture_output=True, text=True, cwd=ROOT)
    if r.returncode != 0:
        fail(f"demo_residuals failed (exit {r.returncode}):\n{r.stdout}{r.stderr}", 1)
    with open(os.path.join(residual_dir, "problem.json")) as f:
        problem = json.load(f)
    names = [p["name"] for p in problem["parameters"]]

    # The residual check, once, before anything is timed.
    check_json = os.path.join(work, "check.json")
    r = subprocess.run([python, SCIPY_SCRIPT, "--job", job, "--derrick-residuals", residual_dir, "--check-only",
                        "--json", check_json], capture_output=True, text=True, cwd=ROOT, env=child_env(1))
    sys.stdout.write(r.stdout)
    if r.returncode == 3:
        print("compare_with_scipy: the residual check FAILED: the two codes do not solve the same problem; "
              "nothing is timed.")
        report["check"] = dict(passed=False, output=r.stdout + r.stderr)
        if args.json:
            with open(args.json, "w") as f:
                json.dump(report, f, indent=2)
        return 3
    if r.returncode != 0:
        fail(f"the SciPy route failed its check run (exit {r.returncode}):\n{r.stdout}{r.stderr}", 1)
    with open(check_json) as f:
        check = json.load(f)["check"]
    check["passed"] = True
    report["check"] = check

    # (c), (d) the timed runs, interleaved so that a burst of load on the machine spreads over all.
    runs = {("scipy", 1): [], ("scipy", 2): [], ("derrick", 1): [], ("derrick", 2): []}
    for rep in range(args.repeats):
        for (route, threads) in runs:
            if route == "scipy":
                out_json = os.path.join(work, f"scipy_t{threads}_r{rep}.json")
                cmd = [python, SCIPY_SCRIPT, "--job", job, "--derrick-residuals", residual_dir,
                       "--threads", str(threads), "--json", out_json]
                proc, whole = run_timed(cmd, child_env(threads))
                if proc.returncode != 0:
                    fail(f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stdout}{proc.stderr}",
                         3 if proc.returncode == 3 else 1)
                with open(out_json) as f:
                    s = json.load(f)
                runs[(route, threads)].append(dict(
                    whole_process_s=whole, solver_wall_s=s["solver_wall_s"], iterations=s["nfev"] - 1,
                    residual_evaluations=s["nfev"], jacobian_evaluations=s["njev"], simulations=s["simulations"],
                    final_cost=s["final_cost"], initial_cost=s["initial_cost"], status=s["message"],
                    optimality_relative_per_scale=s["optimality_relative_per_scale_fd"],
                    numba_compile_s=s["numba_compile_s"], import_s=s["import_s"], x=s["x"]))
            else:
                out_dir = os.path.join(work, f"derrick_t{threads}_r{rep}")
                shutil.rmtree(out_dir, ignore_errors=True)
                cmd = [cli, "tune", job, "--out", out_dir, "--threads", str(threads)]
                proc, whole = run_timed(cmd)
                if proc.returncode not in (0, 1):  # 1: ran, not converged (reported in summary.json)
                    fail(f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stdout}{proc.stderr}", 1)
                with open(os.path.join(out_dir, "summary.json")) as f:
                    summary = json.load(f)
                sv = summary["solver"]
                x = [p["final"] for gs in summary["gain_sets"] for p in gs["parameters"]]
                runs[(route, threads)].append(dict(
                    whole_process_s=whole, solver_wall_s=sv["wall_time_s"], iterations=sv["iterations"],
                    residual_evaluations=sv.get("residual_evaluations"),
                    jacobian_evaluations=sv["jacobian_evaluations"], final_cost=sv["final_cost"],
                    initial_cost=sv["initial_cost"], status=sv["status"], termination=sv.get("termination"),
                    method=sv.get("method"), optimality_relative_per_scale=sv["optimality_relative_per_scale"],
                    exit_code=proc.returncode, x=x))
    report["load_average_after"] = os.getloadavg()

    rows = []
    for (route, threads), rs in runs.items():
        first = rs[0]
        row = dict(route=route, threads=threads, runs=rs,
                   solver_wall_s=median([x["solver_wall_s"] for x in rs]),
                   whole_process_s=median([x["whole_process_s"] for x in rs]),
                   same_result_every_run=all(x["final_cost"] == first["final_cost"] and
                                             x["iterations"] == first["iterations"] for x in rs))
        for key in ("iterations", "residual_evaluations", "jacobian_evaluations", "simulations", "final_cost",
                    "initial_cost", "status", "optimality_relative_per_scale", "x", "method", "termination"):
            if key in first:
                row[key] = first[key]
        rows.append(row)
    by = {(r["route"], r["threads"]): r for r in rows}

    # derrick's own residual model at both end points (the 1-thread runs'), a cross-check of the costs.
    for route in ("scipy", "derrick"):
        row = by[(route, 1)]
        row["derrick_model_cost_at_end"] = derrick_cost_at(demo_residuals, job, row["x"],
                                                           os.path.join(work, f"derrick_model_at_{route}_end"))

    ratios = dict(
        solver_wall_1v1=by[("scipy", 1)]["solver_wall_s"] / by[("derrick", 1)]["solver_wall_s"],
        solver_wall_2v2=by[("scipy", 2)]["solver_wall_s"] / by[("derrick", 2)]["solver_wall_s"],
        whole_process_1v1=by[("scipy", 1)]["whole_process_s"] / by[("derrick", 1)]["whole_process_s"],
        whole_process_2v2=by[("scipy", 2)]["whole_process_s"] / by[("derrick", 2)]["whole_process_s"],
    )
    d1, s1 = by[("derrick", 1)], by[("scipy", 1)]
    targets = dict(
        derrick_cost_le_scipy=d1["final_cost"] <= s1["final_cost"],
        derrick_cost_le_target=d1["final_cost"] <= TARGET_COST,
        derrick_converged=d1["status"] == "converged",
        derrick_optimality_le_target=0 <= d1["optimality_relative_per_scale"] <= TARGET_OPTIMALITY,
        solver_speedup_1v1_ge_3=ratios["solver_wall_1v1"] >= TARGET_SOLVER_SPEEDUP,
        solver_speedup_2v2_ge_3=ratios["solver_wall_2v2"] >= TARGET_SOLVER_SPEEDUP,
        whole_process_le_half_1v1=1.0 / ratios["whole_process_1v1"] <= TARGET_PROCESS_RATIO,
    )
    report.update(routes=rows, ratios=ratios, targets=targets)

    # (e) the table.
    print()
    print(f"{args.job}, median of {args.repeats} runs each; {report['machine']['cpus']} CPUs "
          f"({report['machine']['cpu_model'] or 'unknown CPU'}), load average before "
          f"{report['load_average_before'][0]:.2f}, after {report['load_average_after'][0]:.2f}")
    print(f"residual check at the start: {check['num_residuals']} residuals, max|dr|/max|r| = "
          f"{check['relative']:.3e}, {check['bit_identical']} bit-identical")
    print()
    print("| route | threads | iterations (simulations / Jacobians) | final Σr² [(m/s)²·s] | status "
          "| solver wall [s] | whole process [s] |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        if r["route"] == "scipy":
            name = "SciPy trf + Numba, 2-point FD"
            its = f"{r['iterations']} ({r['simulations']} simulations, {r['jacobian_evaluations']} Jacobians)"
            status = r["status"].replace("`", "")
        else:
            name = f"derrick {r.get('method', '')} + autodiff"
            its = f"{r['iterations']} ({r['jacobian_evaluations']} Jacobians, {r['residual_evaluations']} residual-only)"
            status = f"{r['status']} (optimality {r['optimality_relative_per_scale']:.2g})"
        flag = "" if r["same_result_every_run"] else " (varies between runs)"
        print(f"| {name} | {r['threads']} | {its}{flag} | {r['final_cost']:.10e} | {status} "
              f"| {r['solver_wall_s']:.3f} | {r['whole_process_s']:.2f} |")
    print()
    print(f"SciPy/derrick solver wall: {ratios['solver_wall_1v1']:.2f}x (1 vs 1 thread), "
          f"{ratios['solver_wall_2v2']:.2f}x (2 vs 2); target >= {TARGET_SOLVER_SPEEDUP:g}x")
    print(f"SciPy/derrick whole process: {ratios['whole_process_1v1']:.2f}x (1 vs 1), "
          f"{ratios['whole_process_2v2']:.2f}x (2 vs 2); target >= {1 / TARGET_PROCESS_RATIO:g}x")
    yes = {True: "yes", False: "NO"}
    print(f"derrick's final cost <= SciPy's: {yes[targets['derrick_cost_le_scipy']]} "
          f"({d1['final_cost']:.10e} vs {s1['final_cost']:.10e}); "
          f"<= {TARGET_COST:g}: {yes[targets['derrick_cost_le_target']]}; "
          f"converged with optimality <= {TARGET_OPTIMALITY:g}: "
          f"{yes[targets['derrick_converged'] and targets['derrick_optimality_le_target']]}")
    print(f"derrick's residual model at the end points: SciPy's {s1['derrick_model_cost_at_end']!r}, "
          f"derrick's {d1['derrick_model_cost_at_end']!r}")
    print(f"SciPy's whole process includes Numba compiling ({median([x['numba_compile_s'] for x in runs[('scipy', 1)]]):.2f} s) "
          f"and imports ({median([x['import_s'] for x in runs[('scipy', 1)]]):.2f} s); "
          "derrick's includes writing its plots and report.")
    print("Timings on a busy machine are noisy; nothing here is asserted.")

    # (f)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=2)
        print(f"written: {args.json}")
    if not args.work:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
