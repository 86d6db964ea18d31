"""
Memory allocation settings for training on images.

A gradient step of the image policies allocates and frees tensors of tens of megabytes (at batch 256, the first
feature map of the observation and goal images is 52 MB). glibc's ``malloc`` serves blocks that large with ``mmap``
and gives them back to the system when they are freed, so every step faults all that memory in again (and the kernel
zeroes it). :func:`keep_freed_memory` makes ``malloc`` keep freed memory for the next allocation instead, which
speeds up image gradient steps at large batches and changes nothing where little memory is freed (small batches,
state-based policies); docs/images.md has the measurements (``python -m benchmarks image_malloc``). It changes the
whole process and is meant for processes that train on images with large batches.
"""

import ctypes
import ctypes.util
import platform

# mallopt(3) parameters (glibc's malloc.h)
_M_TRIM_THRESHOLD = -1
_M_MMAP_MAX = -4
# Freed memory at the top of the heap is given back to the system only beyond this (bytes)
_TRIM_THRESHOLD = 2**31 - 1


def keep_freed_memory() -> bool:
    """
    Make glibc's ``malloc`` serve every allocation from its heap (never ``mmap``) and keep freed memory for reuse
    (give back at most what exceeds 2 GiB at the top of the heap): the same as starting the process with
    ``MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=2147483647``. Call it once, before training; it stays for the process
    and the processes it forks. The process then keeps the memory of its largest step: its resident size stays
    near its peak.

    :return: whether the settings were applied: False (and nothing changed) where the C library is not glibc
        (macOS, Windows, musl)
    """
    if platform.system() != "Linux" or platform.libc_ver()[0] != "glibc":
        return False
    libc = ctypes.CDLL(ctypes.util.find_library("c"))
    return bool(libc.mallopt(_M_MMAP_MAX, 0)) and bool(libc.mallopt(_M_TRIM_THRESHOLD, _TRIM_THRESHOLD))
