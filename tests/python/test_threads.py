"""payload_grid on 4 threads gives the 1-thread answer bit for bit, and is not slower than on 1 thread."""
import os
import time

import numpy as np

import screwprop


def test_four_threads_equal_one(paper):
    d = np.linspace(0.02, 0.15, 40)
    h = np.linspace(0.004, 0.03, 40)
    for sub in paper.substrates:
        one = screwprop.payload_grid(paper, sub, {"drive.ballast_diameter": d, "drive.blade_height": h}, threads=1,
                                     fields=["evaluations"])
        four = screwprop.payload_grid(paper, sub, {"drive.ballast_diameter": d, "drive.blade_height": h}, threads=4,
                                      fields=["evaluations"])
        for k in one:
            np.testing.assert_array_equal(one[k], four[k], err_msg=f"{sub}: {k}")


def test_four_threads_not_slower_than_one(paper):
    # 360 000 points (about 0.2 s on one thread through the SIMD kernel), many chunks of the batch API for the
    # workers to share.
    # Tolerant, for a shared 2-core machine: 4 threads within 1.3x of 1 thread, best of 5 interleaved pairs
    # (interleaved so that a burst of load hits both). A lock or a serialised section that made the threads
    # queue behind each other (or oversubscription that thrashes) would fail it.
    axes = {"drive.ballast_diameter": np.linspace(0.02, 0.15, 600), "drive.blade_height": np.linspace(0.004, 0.03, 600)}
    best = {1: float("inf"), 4: float("inf")}
    for _ in range(5):
        for threads in (1, 4):
            t0 = time.perf_counter()
            screwprop.payload_grid(paper, "dry_sand", axes, threads=threads)
            best[threads] = min(best[threads], time.perf_counter() - t0)
    print(f"360 000 points: 1 thread {1e3 * best[1]:.1f} ms, 4 threads {1e3 * best[4]:.1f} ms "
          f"({os.cpu_count()} cores, load {os.getloadavg()[0]:.1f})")
    assert best[4] <= 1.3 * best[1], best
