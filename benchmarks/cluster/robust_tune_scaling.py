#!/usr/bin/env python3
"""Issue 19: a robust tune of 64 scenarios on 1 and 2 MPI ranks of this machine, and a scaling model.

  python3 benchmarks/cluster/robust_tune_scaling.py build/release/apps/derrick_cli [ITERATIONS]

The job is examples/tune_robust_cpid.toml over 8 pipe counts x 4 hook-mass factors x 2 disturbances
= 64 scenarios (residual blocks), each the example's 1-s trip, for ITERATIONS (default 6) solver
iterations. Measured in the same run: the wall time without MPI (one thread), under `mpirun -np 1`
and `-np 2` (one thread per rank: rank 0's thread evaluates blocks beside the other rank's while
its main thread hands them out), and from summary.json: the evaluations, the evaluation time (so
the cost of one block), and under 2 ranks the messages and bytes rank 0 sent and received.

The model, per distributed evaluation of B blocks over P ranks:
  T(P) = start-up + t_serial + E * (ceil(B / P) * t_block + B * t_comm)   (P > 1; T(1) = t_serial + E B t_block),
t_block the measured cost of one block, t_serial everything that is not block evaluation (the
solver's linear algebra, reading the job, the outputs: measured without MPI), E the evaluations,
t_comm rank 0's cost of receiving one block's residuals and Jacobian and handing out the next
(measured: what the 2-rank run took beyond its ideal, per block). Rank 0 receives every block
serially, so B * t_comm per evaluation does not shrink with P.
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
        solver = s_plain["solver"]
        blocks = len(s_plain["scenarios"])
        evaluations = solver["jacobian_evaluations"] + solver["residual_evaluations"]
        t_eval = solver["evaluation_time_s"]
        t_block = t_eval / (evaluations * blocks)
        t_serial = plain - t_eval
        startup = max(np1 - plain, 0.0)
        ideal_np2 = startup + t_serial + evaluations * math.ceil(blocks / 2) * t_block
        t_comm = max(np2 - ideal_np2, 0.0) / (evaluations * blocks)
        c = s_np2["cluster"]
        same = s_plain["solver"]["final_cost"] == s_np2["solver"]["final_cost"] and \
            s_plain["gain_sets"] == s_np2["gain_sets"]

        def model(p):
            if p == 1:
                return t_serial + evaluations * blocks * t_block  # the run without MPI
            return startup + t_serial + evaluations * (math.ceil(blocks / p) * t_block + blocks * t_comm)

        # Beyond P = B every rank holds at most one block: the evaluation cannot get shorter than
        # one block, and rank 0's serial receive (B t_comm) and t_serial remain.
        floor = startup + t_serial + evaluations * (t_block + blocks * t_comm)
        print(json.dumps({
            "scenarios": blocks,
            "iterations": solver["iterations"],
            "evaluations": evaluations,
            "final_cost_equal_on_2_ranks": same,
            "wall_seconds": {"without_mpi_1_thread": plain, "mpirun_np1": np1, "mpirun_np2": np2},
            "speed_up_np2_over_without_mpi": plain / np2,
            # mpirun's own start-up (1.4-2.5 s in this container, nearly all of it waiting) is paid
            # once per launch; without it:
            "speed_up_np2_excluding_start_up": plain / max(np2 - startup, 1e-9),
            "efficiency_np2": plain / np2 / 2.0,
            "mpirun_start_up_seconds": startup,
            "block_seconds": t_block,
            "serial_seconds": t_serial,
            "rank0_seconds_per_block_received": t_comm,
            "per_evaluation": {
                "messages": (c["rank0_messages_sent"] + c["rank0_messages_received"]) / c["distributed_evaluations"],
                "bytes": (c["rank0_bytes_sent"] + c["rank0_bytes_received"]) / c["distributed_evaluations"],
            },
            "per_iteration": {
                "messages": (c["rank0_messages_sent"] + c["rank0_messages_received"]) / max(1, solver["iterations"]),
                "bytes": (c["rank0_bytes_sent"] + c["rank0_bytes_received"]) / max(1, solver["iterations"]),
            },
            "model_seconds": {str(p): model(p) for p in (1, 2, 16, 64, 256)},
            "communication_bound_from_ranks": t_block / t_comm if t_comm > 0 else float("inf"),
            "model_note": "T(P) = start-up + t_serial + E (ceil(B/P) t_block + B t_comm), B = %d blocks. Rank 0 receives "
                          "every block serially (B t_comm = %.3g s per evaluation), which the ranks' share "
                          "ceil(B/P) t_block falls below from P = t_block/t_comm = %.1f ranks on: beyond that it is "
                          "communication-bound; from P = B = %d it is flat at %.3g s (one block per rank). Sending "
                          "each block's QR factor instead of its Jacobian rows would cut rank 0's bytes by m_b/n_g."
                          % (blocks, blocks * t_comm, t_block / t_comm if t_comm > 0 else float("inf"), blocks, floor),
        }, indent=2))


if __name__ == "__main__":
    main()
