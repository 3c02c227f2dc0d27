"""The campaign workers' glibc malloc settings: no memory handed back to the OS and taken again between runs.

glibc serves an allocation above its mmap threshold (128 KiB at start, raised to the largest block freed so far, at
most 32 MiB) with a fresh mmap, and gives the free top of a heap back to the OS once it exceeds the trim threshold
(twice the mmap threshold). A run's arrays (its records' views, the metrics' (n, 3) temporaries) go through both on
every run: a fresh process running 1800 s spacecraft runs (18001 records) takes 2745 minor page faults per run,
i.e. 11 MB of fresh zeroed pages, in the main thread as in a worker's task thread (300 s runs: 413). With the
mmap threshold fixed at 32 MiB and the trim threshold at 512 MiB the same runs take 0 faults, and 37.5 → 32 ms of
CPU each (measured, this machine). The cost: a worker keeps its peak heap (tens of MB) for its lifetime.

Applied once per process by the campaign's task (engine._task) and by the bench's plain loop, so that both sides
of the Dask-overhead comparison have it; a no-op returning False where the C library is not glibc.
"""
from __future__ import annotations

import ctypes
import os

M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3  # glibc <malloc.h>
MMAP_THRESHOLD = 32 << 20   # bytes: glibc's largest (HEAP_MAX_SIZE / 2 on 64-bit)
TRIM_THRESHOLD = 512 << 20  # bytes

_tuned = None


def glibc_version() -> str | None:
    try:
        v = os.confstr("CS_GNU_LIBC_VERSION")  # "glibc 2.36"
    except (AttributeError, ValueError, OSError):
        return None
    return v if v and v.startswith("glibc") else None


def tune_malloc() -> bool:
    """Fix this process's mmap and trim thresholds (once); True if they are set."""
    global _tuned
    if _tuned is None:
        _tuned = False
        if glibc_version():
            try:
                mallopt = ctypes.CDLL(None).mallopt
            except (OSError, AttributeError):
                return False
            mallopt.argtypes, mallopt.restype = [ctypes.c_int, ctypes.c_int], ctypes.c_int
            _tuned = mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD) == 1 and mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD) == 1
    return _tuned
