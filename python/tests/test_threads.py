"""Several Python threads shading on one Context at once."""

import threading

import numpy as np

import clshade
from support import random_samples, random_scene

THREADS = 4
CALLS = 3
N = 20000


def test_threads_shading_on_one_context_get_their_own_correct_results(ctx):
    # Each thread has its own inputs, scene and precision; the expected results come from the
    # same calls made one at a time first. Same program, same inputs: the same bits
    # (specialise="always" fixes which kernel runs).
    jobs = []
    for t in range(THREADS):
        scene = clshade.Scene.from_dict(random_scene(100 + t))
        p, n, m = random_samples(200 + t, N + 17 * t)
        precision = ("precise", "fast", "reference", "precise")[t]
        jobs.append((scene, p, n, m, precision))
    expected = [ctx.shade(s, p, n, m, precision=precision, specialise="always") for s, p, n, m, precision
                in jobs]

    results = [[None] * CALLS for _ in range(THREADS)]
    stats = [[None] * CALLS for _ in range(THREADS)]
    errors = []
    start = threading.Barrier(THREADS)

    def work(t):
        try:
            scene, p, n, m, precision = jobs[t]
            start.wait()
            for c in range(CALLS):
                results[t][c] = ctx.shade(scene, p, n, m, precision=precision,
                                          specialise="always")
                stats[t][c] = ctx.last_stats
        except BaseException as e:  # reported by the main thread
            errors.append(e)

    threads = [threading.Thread(target=work, args=(t,)) for t in range(THREADS)]
    for th in threads:
        th.start()
    for th in threads:
        th.join(timeout=600)
    assert not any(th.is_alive() for th in threads), "a shading thread did not finish"
    assert not errors, errors
    for t in range(THREADS):
        for c in range(CALLS):
            np.testing.assert_array_equal(results[t][c], expected[t],
                                          err_msg=f"thread {t}, call {c}")
            # last_stats is per thread: each saw its own call.
            assert stats[t][c]["samples"] == N + 17 * t
            assert stats[t][c]["precision"] == jobs[t][4]


def test_threads_with_their_own_contexts(ctx):
    scene = clshade.Scene.from_dict(random_scene(110))
    p, n, m = random_samples(210, N)
    expected = ctx.shade(scene, p, n, m, specialise="always")
    out = {}

    def work(t):
        out[t] = clshade.Context().shade(scene, p, n, m, specialise="always")

    threads = [threading.Thread(target=work, args=(t,)) for t in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join(timeout=600)
    for t in range(2):
        np.testing.assert_array_equal(out[t], expected)
