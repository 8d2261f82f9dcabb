"""Long calls release the GIL: while wvbi.signal.weighted_rms filters 4 10^6 samples in one
thread, another thread keeps running Python. With the GIL held the other thread would get at
most one switch interval (5 ms) around the call, a small fraction of its ~0.1-0.5 s (a
negative control with list.sort, which holds the GIL, counts about that)."""

from __future__ import annotations

import threading
import time

import numpy as np

import wvbi.signal as ws


def test_weighted_rms_lets_other_threads_run() -> None:
    x = np.random.default_rng(3).standard_normal(4_000_000)
    # This thread's loop rate alone, steps per second.
    steps = 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < 0.05:
        steps += 1
    rate = steps / (time.perf_counter() - t0)

    counter = [0]
    seen: dict[str, float] = {}
    done = threading.Event()

    def work() -> None:
        seen["before"], start = counter[0], time.perf_counter()
        ws.weighted_rms(x, 1000.0, "Wk")
        seen["after"], seen["call_s"] = counter[0], time.perf_counter() - start
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    while not done.is_set():
        counter[0] += 1
        time.perf_counter()  # the same work per step as the rate loop
    worker.join()
    during = seen["after"] - seen["before"]
    assert during > 0.25 * rate * seen["call_s"], (during, rate, seen)
