"""Ctrl-C during a long call: KeyboardInterrupt, and nothing left on disk."""
import copy
import os
import signal
import threading
import time

import pytest

import derrick
from conftest import TINY_JOB


def long_job(tiny_job, cases):
    """`cases` compared PI loops of 5 s each: a job of a few seconds with a stop point per case."""
    tiny_job = copy.deepcopy(tiny_job)
    tiny_job["name"] = "long_hoist"
    tiny_job["simulation"]["duration"] = 5.0
    tiny_job["compare"] = {"drawworks": [{"type": "pi", "kp": -2.2, "ki": -22.0 * (1 + k / cases)} for k in range(cases)]}
    return tiny_job


def test_sigint_raises_keyboard_interrupt_and_leaves_nothing(tiny_job, tmp_path, leftovers):
    job = long_job(tiny_job, 60)
    start = time.monotonic()
    derrick.simulate(long_job(tiny_job, 2))
    per_case = (time.monotonic() - start) / 2
    out = tmp_path / "out"
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            derrick.simulate(job, out=out)
    finally:
        timer.cancel()
    elapsed = time.monotonic() - start
    # Stopped at the next case, long before the 60 cases would have ended.
    assert elapsed < 0.3 + 10 * per_case + 1.0, (elapsed, per_case)
    assert elapsed < 60 * per_case
    assert list(tmp_path.iterdir()) == []  # no out/, no out.partial-*
    assert leftovers() == []
    # The module is usable afterwards.
    assert derrick.simulate(long_job(tiny_job, 1))["status"] == "ok"


def test_the_module_leaves_sigint_to_python():
    """The CLI's cleanup (interrupt_cleanup.h) blocks SIGINT in every thread and ends the process from
    a sigwait thread; importing and running derrick must keep Python's handler, unblocked."""
    derrick.simulate(long_job(TINY_JOB, 1))
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    assert signal.SIGINT not in signal.pthread_sigmask(signal.SIG_BLOCK, [])
