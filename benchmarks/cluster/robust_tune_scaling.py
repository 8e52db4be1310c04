#!/usr/bin/env python3
"""Issue 19: a robust tune of 64 scenarios on 1 and 2 MPI ranks of this machine, and a scaling model.

  python3 benchmarks/cluster/robust_tune_scaling.py build/release/apps/derrick_cli [ITERATIONS]

The job is examples/tune_robust_cpid.toml over 8 pipe counts x 4 hook-mass factors x 2 disturbances
= 64 scenarios (residual blocks), each the example's 1-s trip, for ITERATIONS (default 6) solver
iterations. Measured in the same run: the wall time without MPI (one thread), under `mpirun -np 1`
and `-np 2` (one thread per rank: rank 0's thread evaluates blocks beside the other rank's while
its main thread hands them out), and from summary.json: the evaluations, the evaluation time (so
the cost of one block), and under 2 ranks the messages and bytes rank 0 sent and received.

The model, of the solve (rank 0's solver wall time, from summary.json), per distributed evaluation of
B blocks over P ranks:
  T_solve(P) = t_linear + E * (ceil(B / P) * t_block + B * t_comm)   (P > 1; T(1): the solve without MPI),
t_block the measured cost of one block, t_linear rank 0's linear algebra (serial), E the evaluations,
t_comm rank 0's cost per block of receiving its residuals and Jacobian and handing out the next
(measured: what the 2-rank solve took beyond its ideal, per block). Rank 0 receives every block
serially, so B * t_comm per evaluation does not shrink with P. The process times are reported too,
with mpirun's start-up (on a tiny job that exits 0) and its teardown after an exit 1.
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time


def main():
    binary = os.path.abspath(sys.argv[1])
    iterations = int(sys.argv[2]) if len(sys.argv) > 2 else 6
    job = open("examples/tune_robust_cpid.toml").read()
    job = re.sub(r"^pipes = \[.*\]$", "pipes = [0, 40, 80, 120, 160, 200, 250, 300]", job, flags=re.M)
    job = re.sub(r"^mass_factors = \[.*\]$", "mass_factors = [0.8, 0.9, 1.1, 1.2]", job, flags=re.M)
    job = re.sub(r"^max_iterations = .*$", "max_iterations = %d" % iterations, job, flags=re.M)
    flags = ["--oversubscribe"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "robust64.toml")
        open(path, "w").write(job)

        def run(prefix, name):
            out = os.path.join(tmp, name)
            start = time.perf_counter()
            # Exit 1 (the iteration limit) is expected: the iterations are fixed so that every run
            # does the same work.
            code = subprocess.run(prefix + [binary, "tune", path, "--out", out, "--quiet", "--plots", "none", "--threads", "1"],
                                  stderr=subprocess.DEVNULL).returncode
            wall = time.perf_counter() - start
            if code not in (0, 1):
                sys.exit("the %s run exited %d" % (name, code))
            return wall, json.load(open(os.path.join(out, "summary.json")))

        plain, s_plain = run([], "plain")
        np1, _ = run(["mpirun"] + flags + ["-np", "1"], "np1")
        np2, s_np2 = run(["mpirun"] + flags + ["-np", "2"], "np2")
        # mpirun's own cost, on a job that exits 0 (a tiny simulate): the tune above exits 1 (its
        # iteration limit), and mpirun then spends about 2 s on its abnormal-exit teardown.
        tiny = os.path.join(tmp, "tiny.toml")
        open(tiny, "w").write(TINY_JOB)
        launch = []
        for prefix in ([], ["mpirun"] + flags + ["-np", "1"]):
            start = time.perf_counter()
            subprocess.run(prefix + [binary, "simulate", tiny, "--out", os.path.join(tmp, "tiny%d" % len(prefix)), "--quiet",
                                     "--plots", "none"], check=True, stderr=subprocess.DEVNULL)
            launch.append(time.perf_counter() - start)
        startup = max(launch[1] - launch[0], 0.0)
        solver = s_plain["solver"]
        blocks = len(s_plain["scenarios"])
        evaluations = solver["jacobian_evaluations"] + solver["residual_evaluations"]
        t_block = solver["evaluation_time_s"] / (evaluations * blocks)
        t_linear = solver["linear_solver_time_s"]  # rank 0's, serial
        solve_plain, solve_np2 = solver["wall_time_s"], s_np2["solver"]["wall_time_s"]
        ideal_np2 = t_linear + evaluations * math.ceil(blocks / 2) * t_block
        t_comm = max(solve_np2 - ideal_np2, 0.0) / (evaluations * blocks)
        c = s_np2["cluster"]
        same = solver["final_cost"] == s_np2["solver"]["final_cost"] and s_plain["gain_sets"] == s_np2["gain_sets"]

        def model(p):
            if p == 1:
                return solve_plain
            return t_linear + evaluations * (math.ceil(blocks / p) * t_block + blocks * t_comm)

        floor = model(blocks)
        crossover = t_block / t_comm if t_comm > 0 else float("inf")
        print(json.dumps({
            "scenarios": blocks,
            "iterations": solver["iterations"],
            "evaluations": evaluations,
            "final_cost_and_gains_equal_on_2_ranks": same,
            "solve_seconds": {"without_mpi_1_thread": solve_plain, "mpirun_np2": solve_np2},
            "solve_speed_up_np2": solve_plain / solve_np2,
            "solve_efficiency_np2": solve_plain / solve_np2 / 2.0,
            "process_seconds": {"without_mpi_1_thread": plain, "mpirun_np1": np1, "mpirun_np2": np2},
            "process_speed_up_np2": plain / np2,
            "mpirun_start_up_seconds": startup,
            "mpirun_exit_1_teardown_seconds": max(np1 - plain - startup, 0.0),
            "block_seconds": t_block,
            "linear_solver_seconds": t_linear,
            "rank0_seconds_per_block_received": t_comm,
            "per_evaluation": {
                "messages": (c["rank0_messages_sent"] + c["rank0_messages_received"]) / c["distributed_evaluations"],
                "bytes": (c["rank0_bytes_sent"] + c["rank0_bytes_received"]) / c["distributed_evaluations"],
            },
            "per_iteration": {
                "messages": (c["rank0_messages_sent"] + c["rank0_messages_received"]) / max(1, solver["iterations"]),
                "bytes": (c["rank0_bytes_sent"] + c["rank0_bytes_received"]) / max(1, solver["iterations"]),
            },
            "model_solve_seconds": {str(p): model(p) for p in (1, 2, 16, 64, 256)},
            "communication_bound_from_ranks": crossover,
            "model_note": "T_solve(P) = t_linear + E (ceil(B/P) t_block + B t_comm), B = %d blocks, E = %d evaluations. "
                          "Rank 0 receives every block serially (B t_comm = %.3g s per evaluation), which the ranks' "
                          "share ceil(B/P) t_block falls below from P = t_block/t_comm = %.1f ranks on: beyond that it "
                          "is communication-bound; from P = B = %d it is flat at %.3g s (one block per rank). Sending "
                          "each block's QR factor instead of its Jacobian rows would cut rank 0's bytes by m_b/n_g."
                          % (blocks, evaluations, blocks * t_comm, crossover, blocks, floor),
        }, indent=2))


TINY_JOB = open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tiny_hoist_step.toml")).read()


if __name__ == "__main__":
    main()
