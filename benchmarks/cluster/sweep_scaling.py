#!/usr/bin/env python3
"""Issue 19: a [sweep] on 1 and 2 MPI ranks of this machine, and a scaling model from the measured costs.

  python3 benchmarks/cluster/sweep_scaling.py build/release/apps/derrick_cli [CASES]

The job is examples/sweep_prototype_pi.toml with a CASES-case grid (default 32) of 600-s runs, so
that a case lasts long against the messages. Measured in the same run: the wall time without MPI
(one thread), under `mpirun -np 1` and `-np 2` (one thread per rank: rank 0 runs cases on its own
thread and hands out the rest), the per-case cost, the bytes and messages per case. The model:
  T(P) = ceil(N / P) * t_case + N * t_message,
P ranks each running cases, t_message the measured per-case cost of handing out and collecting a
case (rank 0 alone pays it, serially). It stops scaling where P reaches N (no case left to share)
or where rank 0's N * t_message becomes comparable with t_case * N / P.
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
    cases = int(sys.argv[2]) if len(sys.argv) > 2 else 32
    side = int(round(math.sqrt(cases)))
    kp = [-1.1 * (1 + i / side) for i in range(side)]
    ki = [-11.0 * (1 + i / side) for i in range(cases // side)]
    job = open("examples/sweep_prototype_pi.toml").read()
    job = re.sub(r'^grid = .*$', 'grid = { "controller.drawworks.kp" = %s, "controller.drawworks.ki" = %s }' % (kp, ki),
                 job, flags=re.M)
    job = job.replace("duration = 9.0", "duration = 600.0").replace("log_interval = 1e-2", "log_interval = 1.0")
    flags = ["--oversubscribe"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "sweep.toml")
        open(path, "w").write(job)

        def run(prefix, name):
            out = os.path.join(tmp, name)
            start = time.perf_counter()
            subprocess.run(prefix + [binary, "simulate", path, "--out", out, "--quiet", "--plots", "none", "--threads", "1"],
                           check=True, stderr=subprocess.DEVNULL)
            wall = time.perf_counter() - start
            summary = json.load(open(os.path.join(out, "summary.json")))
            return wall, summary

        plain, s_plain = run([], "plain")
        np1, _ = run(["mpirun"] + flags + ["-np", "1"], "np1")
        np2, s_np2 = run(["mpirun"] + flags + ["-np", "2"], "np2")
        n = len(s_plain["sweep"]["cases"])
        case_walls = [c["collected"]["cases.0.wall_time_s"] for c in s_plain["sweep"]["cases"]]
        t_case = sum(case_walls) / n
        # One outcome message per case back to rank 0, one index message out; their size:
        outcome = json.dumps({"case": n - 1, "exit_code": 0, "error": "",
                              "collected": s_np2["sweep"]["cases"][-1]["collected"], "units": s_np2["sweep"]["units"]})
        # The per-case cost of sharing: the 2-rank run against its ideal (half the work each), over
        # the cases, and the launcher's start-up (mpirun -np 1 against the plain run).
        startup = max(np1 - plain, 0.0)
        t_message = max(np2 - startup - math.ceil(n / 2) * t_case, 0.0) / n
        print(json.dumps({
            "cases": n,
            "case_seconds_mean": t_case,
            "wall_seconds": {"without_mpi_1_thread": plain, "mpirun_np1": np1, "mpirun_np2": np2},
            "speed_up_np2_over_without_mpi": plain / np2,
            "efficiency_np2": plain / np2 / 2.0,
            "mpirun_start_up_seconds": startup,
            "messages_per_case": 2,
            "bytes_per_case": len(outcome) + len(str(n - 1)),
            "sharing_seconds_per_case": t_message,
            "model_seconds": {str(p): math.ceil(n / p) * t_case + n * t_message + startup for p in (16, 64, 256)},
            "model_note": "T(P) = ceil(N/P) t_case + N t_message + start-up: flat from P = N = %d ranks on (one "
                          "case per rank); rank 0's sharing cost N t_message = %.3g s bounds it below." % (n, n * t_message),
        }, indent=2))


if __name__ == "__main__":
    main()
