"""The cores a computation may use, and the BLAS thread pool kept out of their way.

railvib parallelises explicitly: a prediction spreads its independent frequencies over
``threads`` (the engine's OpenMP loops, Python threads while the engine holds no GIL), and a
study runs one single-threaded worker process per core. The linear algebra between those
steps - the D_lm products of the sums over the axles, the wheel-rail force solves, the
coherent part's eigendecomposition - is small: matrices of the axle count (4 to ~120) against
thousands of wavenumber nodes. numpy hands them to its BLAS (OpenBLAS), which by default
starts a thread per core for each call. For such thin products that costs far more than it
saves, and on a machine whose cores are busy it is ruinous: OpenBLAS's threads wait for one
another spinning, so a 40 x 3000 x 40 complex product measured 0.4 s on two busy cores against
2 ms on one thread, and a 10-coach prediction 32 s against 4.6 s.

So the prediction runs its linear algebra with one BLAS thread (:func:`one_blas_thread`),
through threadpoolctl, which knows every BLAS numpy may be built with (scipy-openblas,
MKL, BLIS, Accelerate). The numbers change only by rounding, where a product is split
differently over threads: the levels of a Mk 3 bit for bit, of a 10-coach train by 6e-14 dB.
"""

from __future__ import annotations

import contextlib
import os


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def one_blas_thread():
    """Holds numpy's BLAS/LAPACK to one thread inside the block, and restores it after (0.2 ms).

    A fresh limit each time: OpenBLAS takes its thread count from the thread that sets it,
    so a limit set once, on one thread, did not hold on another (a prediction run from a
    worker thread)."""
    from threadpoolctl import threadpool_limits
    with threadpool_limits(limits=1, user_api="blas"):
        yield
