"""Compiled passes over code streams: count which symbol follows which, and look each neighbouring pair up
in a table (the paper's boundary rule is such a table).  One pass each, no Python object per symbol, any
integer dtype — int8 codes make a 10^8-symbol stream 100 MB instead of 800 MB.

Counting is a histogram of pairs; consecutive equal pairs would make every increment wait for the one
before it (a store-to-load dependency), so four sub-histograms take turns and are summed at the end.

>>> import numpy as np
>>> count_pairs(np.array([0, 1, 0, 1, 1], dtype=np.int8), np.array([0, 3, 5]), 2).tolist()
[[0, 1], [1, 1]]
"""
from __future__ import annotations

import numpy as np
from numba import njit

LANES = 4


@njit(cache=True, nogil=True)
def _count(codes, offsets, n):
    """Pair histogram over ``codes`` inside each ``offsets`` segment; the first out-of-range position is
    returned instead of the counts being trusted (``-1``: all codes valid)."""
    lanes = np.zeros((LANES, n * n), dtype=np.int64)
    for k in range(len(offsets) - 1):
        lo, hi = offsets[k], offsets[k + 1]
        if hi <= lo:
            continue
        prev = np.int64(codes[lo])
        if prev < 0 or prev >= n:
            return lanes, lo
        i = lo + 1
        while i + LANES <= hi:
            for lane in range(LANES):
                cur = np.int64(codes[i + lane])
                if cur < 0 or cur >= n:
                    return lanes, i + lane
                lanes[lane, prev * n + cur] += 1
                prev = cur
            i += LANES
        while i < hi:
            cur = np.int64(codes[i])
            if cur < 0 or cur >= n:
                return lanes, i
            lanes[0, prev * n + cur] += 1
            prev = cur
            i += 1
    return lanes, -1


def count_pairs(codes: np.ndarray, offsets: np.ndarray, n_symbols: int) -> np.ndarray:
    """``counts[i, j]`` (int64) = how often ``j`` directly follows ``i`` inside one segment
    ``codes[offsets[k]:offsets[k+1]]``; a pair across two segments is not counted."""
    codes = np.ascontiguousarray(codes)
    if codes.dtype.kind not in "iu":
        raise ValueError(f"symbol codes must be integers, not {codes.dtype}")
    lanes, bad = _count(codes, np.asarray(offsets, dtype=np.int64), int(n_symbols))
    if bad >= 0:
        raise ValueError(f"symbol codes must lie in 0..{n_symbols - 1} (position {bad} holds {codes[bad]})")
    return lanes.sum(axis=0).reshape(n_symbols, n_symbols)


@njit(cache=True, nogil=True)
def _lookup(codes, table, out):
    n = table.shape[0]
    if len(codes) == 0:
        return -1
    prev = np.int64(codes[0])
    if prev < 0 or prev >= n:
        return 0
    for i in range(1, len(codes)):
        cur = np.int64(codes[i])
        if cur < 0 or cur >= n:
            return i
        out[i - 1] = table[prev, cur]
        prev = cur
    return -1


def pair_lookup(codes: np.ndarray, table: np.ndarray) -> np.ndarray:
    """``out[k] = table[codes[k], codes[k+1]]`` for every neighbouring pair, in one pass (fancy indexing
    would first build two int64 index arrays the size of the stream)."""
    codes = np.ascontiguousarray(codes)
    table = np.ascontiguousarray(table)
    if table.ndim != 2 or table.shape[0] != table.shape[1]:
        raise ValueError("the pair table must be square")
    out = np.empty(max(len(codes) - 1, 0), dtype=table.dtype)
    bad = _lookup(codes, table, out)
    if bad >= 0:
        raise ValueError(f"symbol codes must lie in 0..{table.shape[0] - 1} (position {bad} holds {codes[bad]})")
    return out
