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
    counter = [0]
    seen: dict[str, float] = {}
    done = threading.Event()

    # This thread's rate alone, steps per second, with the very loop body used below.
    t0 = time.perf_counter()
    while not done.is_set() and time.perf_counter() - t0 < 0.1:
        counter[0] += 1
    rate = counter[0] / (time.perf_counter() - t0)
    counter[0] = 0

    def work() -> None:
        seen["before"], start = counter[0], time.perf_counter()
        ws.weighted_rms(x, 1000.0, "Wk")
        seen["after"], seen["call_s"] = counter[0], time.perf_counter() - start
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    while not done.is_set() and time.perf_counter() - t0 < 1e9:
        counter[0] += 1
    worker.join()
    # Released: about rate x call_s steps (less on a loaded machine); held: rate x 5 ms.
    during = seen["after"] - seen["before"]
    assert during > 0.1 * rate * seen["call_s"], (during, rate, seen)
