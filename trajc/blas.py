"""BLAS threads on the collision path: the check's matrix products are many and small ((N, 7)
joint steps times (7, m) lever arms, (3N, 3) rotations times (3, 3) joint offsets), and
OpenBLAS (numpy's BLAS) splits each over all cores. On a 2-core machine that made the
10,001-set-point benchmark (benchmarks/bench_collision.py) cost 15.9 µs of CPU per
configuration against 10.1 µs on one thread: the second thread's share of a 0.1 ms product
is less than what waking, syncing and spin-waiting it costs. numpy's own single-threaded
loops (einsum, a stacked matmul) are no way round: at these shapes they are ~10× slower than
one BLAS thread, and the check with its two main products on einsum cost 13.7 µs.

`one_blas_thread` limits every BLAS library of the process to one thread for the duration of
a call (threadpoolctl, imported on first use; the controller that finds the libraries is
built once, ~1.4 ms, and a limit then costs ~30 µs). Results are the same floats: OpenBLAS
splits a product's rows and columns among its threads, never a sum.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from functools import cache
from typing import Any


@cache
def _controller() -> Any:
    """threadpoolctl's view of the process's thread pools, found once: the BLAS that numpy
    loaded is there from numpy's import on, before any check runs."""
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


@contextmanager
def one_blas_thread() -> Iterator[None]:
    """Within: every BLAS library runs on one thread (then restored). Also a decorator."""
    with _controller().limit(limits=1, user_api="blas"):
        yield
