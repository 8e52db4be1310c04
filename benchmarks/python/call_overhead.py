#!/usr/bin/env python3
"""Call overhead of a tiny simulate: in-process from Python against a `derrick_cli simulate` process.

    PYTHONPATH=build/release/python python3 benchmarks/python/call_overhead.py [--repeat N] [--cli PATH]

The job is the prototype hoist of 10.4.1 under its PI loop for 0.1 s (1000 RK4 steps, 101 log
rows): small enough that the time is the call, not the simulation. Both sides run the same job the
same way: no figures (`--plots none`), outputs into a folder that is then gone (the module's private
temporary folder; for the CLI a fresh --out, removed after each call, in the same place:
derrick.temporary_directory()), --quiet, one thread. The numbers are
medians of N calls after one warm-up each, and their ratio. Nothing is asserted (DESIGN.md §7).
"""
import argparse
import pathlib
import statistics
import subprocess
import tempfile
import time

import derrick

REPO = pathlib.Path(__file__).resolve().parents[2]

# The tiny job both overhead benchmarks time (benchmarks/tiny_hoist_step.toml).
JOB_TOML = (REPO / "benchmarks" / "tiny_hoist_step.toml").read_text()


def median_seconds(call, repeat):
    call()  # warm-up: page cache, the module's first imports
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=50)
    parser.add_argument("--cli", default=str(REPO / "build" / "release" / "apps" / "derrick_cli"))
    args = parser.parse_args()

    # The CLI writes into the same filesystem as the module's private folders (/dev/shm where there
    # is one): a disk's directory operations would otherwise be counted against the CLI alone.
    with tempfile.TemporaryDirectory(dir=derrick.temporary_directory()) as tmp:
        job = pathlib.Path(tmp) / "overhead.toml"
        job.write_text(JOB_TOML)
        python_s = median_seconds(lambda: derrick.simulate(JOB_TOML, threads=1), args.repeat)
        python_path_s = median_seconds(lambda: derrick.simulate(job, threads=1), args.repeat)
        runs = iter(range(10**9))

        def cli():
            out = pathlib.Path(tmp) / f"cli{next(runs)}"
            subprocess.run([args.cli, "simulate", str(job), "--out", str(out), "--quiet", "--plots", "none",
                            "--threads", "1"], check=True)
            subprocess.run(["rm", "-rf", str(out)], check=True)

        # The CLI's own time without the rm that keeps the folders from piling up.
        rm_s = median_seconds(lambda: subprocess.run(["rm", "-rf", str(pathlib.Path(tmp) / "none")], check=True),
                              args.repeat)
        cli_s = median_seconds(cli, args.repeat) - rm_s

    print(f"tiny simulate (0.1 s of the prototype hoist, 1000 RK4 steps), median of {args.repeat}:")
    print(f"  derrick.simulate(TOML text), in process   {python_s * 1e3:8.2f} ms")
    print(f"  derrick.simulate(pathlib.Path)             {python_path_s * 1e3:8.2f} ms")
    print(f"  derrick_cli simulate (a process per call)  {cli_s * 1e3:8.2f} ms")
    print(f"  ratio CLI / Python                         {cli_s / python_s:8.2f}")


if __name__ == "__main__":
    main()
