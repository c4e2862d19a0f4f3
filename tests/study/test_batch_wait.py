"""The verified batch waits for its CFD runs without spinning a core."""

from __future__ import annotations

import concurrent.futures as cf
import threading
import time

from aero_opt.study.batch import wait_for_one_more


def test_waiting_beside_a_finished_run_does_not_spin():
    """One airfoil's first run has ended, its second goes on for 0.6 s: the wait blocks on the second
    (next to no CPU), instead of returning at once on the first and being called again in a loop."""
    release = threading.Event()
    with cf.ThreadPoolExecutor(2) as pool:
        done = pool.submit(lambda: "initial")
        running = pool.submit(release.wait)
        done.result()
        threading.Timer(0.6, release.set).start()
        pending = {0: ({}, [done, running])}
        t_wall, t_cpu = time.perf_counter(), time.thread_time()
        wait_for_one_more(pending)
        t_wall, t_cpu = time.perf_counter() - t_wall, time.thread_time() - t_cpu
    assert running.done() and t_wall >= 0.5
    assert t_cpu < 0.1, f"the wait used {t_cpu:.2f} s of CPU in {t_wall:.2f} s"


def test_waiting_when_every_run_is_done_returns_at_once():
    with cf.ThreadPoolExecutor(1) as pool:
        fs = [pool.submit(lambda: 1), pool.submit(lambda: 2)]
        cf.wait(fs)
        t = time.perf_counter()
        wait_for_one_more({0: ({}, fs)})
        assert time.perf_counter() - t < 0.1
