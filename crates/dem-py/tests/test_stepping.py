"""Long runs: interrupted by an exception from the progress callback or by SIGINT, they stop
after a whole step with the state consistent and the exception propagating; the GIL is
released while stepping, so other Python threads run."""

import json
import os
import signal
import threading
import time

import pytest

import ceramdem


def without_seconds(r):
    doc = json.loads(r.to_json())
    doc.pop("seconds")
    return doc


def test_interrupted_by_the_progress_callback_then_continued(porous):
    t = ceramdem.UcsTest(porous)
    seen = []

    def progress(sample):
        seen.append(sample)
        if len(seen) == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        t.run(progress=progress)
    assert not t.done and t.samples == 5 and seen[-1].step == t.steps
    world = t.world
    world.check()  # consistent: lengths, indices, radii, masses
    assert world.step_count == t.steps
    # Continued, it ends where an uninterrupted run ends, bit for bit.
    assert t.run() is True
    assert without_seconds(t.result()) == without_seconds(ceramdem.ucs(porous))


def test_progress_reports_every_sample(porous):
    samples = []
    r = ceramdem.ucs(porous, progress=samples.append)
    assert [s.step for s in samples] == list(r.step)
    assert [s.axial_stress for s in samples] == list(r.stress)


def test_sigint_interrupts_a_long_world_run(small):
    w = small.world.copy()
    # A process started in the background by a non-interactive shell inherits SIGINT as
    # ignored, and Python then installs no KeyboardInterrupt handler: install it here, so
    # that the test does not step for hours under `nohup ... &`.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    t0 = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            w.step(10**9)  # hours of stepping unless interrupted
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert time.perf_counter() - t0 < 10.0
    assert w.step_count > 0
    w.check()
    w.step(10)  # and it can go on


def test_other_threads_run_while_stepping(small):
    w = small.world.copy()
    stop = threading.Event()
    ticks = [0]

    def count():
        while not stop.is_set():
            ticks[0] += 1
            stop.wait(0.001)

    th = threading.Thread(target=count)
    th.start()
    t0 = time.perf_counter()
    try:
        while time.perf_counter() - t0 < 1.0:
            w.step(2000)
    finally:
        stop.set()
        th.join()
    elapsed = time.perf_counter() - t0
    # With the GIL held while stepping the counter would tick only between the 20 ms chunks.
    assert ticks[0] > elapsed / 0.005, (ticks[0], elapsed)
