"""Compiled passes over code streams: count which symbol follows which, and look every neighbouring pair
up in a table (the paper's boundary rule is such a table).  One pass each, no Python object per symbol,
any integer dtype — int8 codes make a 10^8-symbol stream 100 MB instead of 800 MB.

Counting is a histogram.  For small alphabets (n^4 ≤ 2^18 — the tabletop's 18 actions) it counts runs of
four symbols: one increment covers three pairs, and the 4-D table (uint32, ≤ 1 MiB) stays in cache; the
pairs are summed out of it at the end (measured 1.4x faster than counting pairs).  Larger alphabets count
pairs, with four sub-histograms taking turns so that a repeated pair does not make each increment wait for
the one before it.  Codes are checked once up front with one SIMD ``max`` pass, not per symbol.

>>> import numpy as np
>>> count_pairs(np.array([0, 1, 0, 1, 1], dtype=np.int8), np.array([0, 3, 5]), 2).tolist()
[[0, 1], [1, 1]]
>>> pair_lookup(np.array([0, 1, 1]), np.array([[False, True], [False, False]])).tolist()
[True, False]
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def _count(codes, offsets, n):
    """Unsigned indices throughout: numba then emits no negative-index wrap-around per access."""
    n = np.uint64(n)
    lanes = np.zeros(4 * n * n, dtype=np.int64)
    nn = n * n
    for k in range(len(offsets) - 1):
        lo, hi = offsets[k], offsets[k + 1]
        if hi - lo < 2:
            continue
        prev = np.uint64(codes[lo])
        i = lo + 1
        while i + 4 <= hi:
            c0, c1 = np.uint64(codes[i]), np.uint64(codes[i + 1])
            c2, c3 = np.uint64(codes[i + 2]), np.uint64(codes[i + 3])
            lanes[prev * n + c0] += 1
            lanes[nn + c0 * n + c1] += 1
            lanes[2 * nn + c1 * n + c2] += 1
            lanes[3 * nn + c2 * n + c3] += 1
            prev = c3
            i += 4
        while i < hi:
            cur = np.uint64(codes[i])
            lanes[prev * n + cur] += 1
            prev = cur
            i += 1
    return lanes


@njit(cache=True, nogil=True)
def _count_quads(codes, offsets, n):
    """Counts of (a, b, c, d) at every third position of each segment (``quads``) and of the pairs left
    over at segment ends (``rest``).  A segment holds under 2^32 symbols here, so uint32 cannot overflow."""
    n = np.uint64(n)
    quads = np.zeros(n * n * n * n, dtype=np.uint32)
    rest = np.zeros(n * n, dtype=np.int64)
    for k in range(len(offsets) - 1):
        lo, hi = offsets[k], offsets[k + 1]
        if hi - lo < 2:
            continue
        a = np.uint64(codes[lo])
        i = lo + 1
        while i + 3 <= hi:
            b, c, d = np.uint64(codes[i]), np.uint64(codes[i + 1]), np.uint64(codes[i + 2])
            quads[((a * n + b) * n + c) * n + d] += 1
            a = d
            i += 3
        while i < hi:
            b = np.uint64(codes[i])
            rest[a * n + b] += 1
            a = b
            i += 1
    return quads, rest


@njit(cache=True)
def _fold_quads(quads, rest, n):
    """Pair counts from the quad counts: (a, b, c, d) holds the pairs ab, bc and cd."""
    out = rest.reshape(n, n).copy()
    q = quads.reshape(n, n, n, n)
    for a in range(n):
        for b in range(n):
            for c in range(n):
                for d in range(n):
                    v = np.int64(q[a, b, c, d])
                    if v:
                        out[a, b] += v
                        out[b, c] += v
                        out[c, d] += v
    return out


@njit(cache=True, nogil=True)
def _lookup(codes, table, out):
    n = np.uint64(table.shape[0])
    flat = table.ravel()
    if len(codes) == 0:
        return
    prev = np.uint64(codes[0])
    for i in range(1, len(codes)):
        cur = np.uint64(codes[i])
        out[i - 1] = flat[prev * n + cur]
        prev = cur


def _checked(codes, n_symbols: int) -> np.ndarray:
    codes = np.ascontiguousarray(codes)
    if codes.dtype.kind not in "iu":
        raise ValueError(f"symbol codes must be integers, not {codes.dtype}")
    # Seen as unsigned, a negative code is huge: one max() checks both bounds.
    if len(codes) and codes.view(f"u{codes.itemsize}").max() >= n_symbols:
        raise ValueError(f"symbol codes must lie in 0..{n_symbols - 1}")
    return codes


def count_pairs(codes, offsets, n_symbols: int) -> np.ndarray:
    """``counts[i, j]`` (int64) = how often ``j`` directly follows ``i`` inside one segment
    ``codes[offsets[k]:offsets[k+1]]``; a pair across two segments is not counted."""
    codes = _checked(codes, n_symbols)
    offsets = np.asarray(offsets, dtype=np.int64)
    if len(offsets) and (offsets[0] < 0 or offsets[-1] > len(codes) or np.any(np.diff(offsets) < 0)):
        raise ValueError("offsets must rise from 0 to at most len(codes)")
    if n_symbols ** 4 <= 1 << 18 and len(codes) < 1 << 32:
        return _fold_quads(*_count_quads(codes, offsets, int(n_symbols)), int(n_symbols))
    return _count(codes, offsets, int(n_symbols)).reshape(4, n_symbols, n_symbols).sum(axis=0)


def pair_lookup(codes, table: np.ndarray) -> np.ndarray:
    """``out[k] = table[codes[k], codes[k+1]]`` for every neighbouring pair, in one pass (fancy indexing
    would first build two int64 index arrays the size of the stream)."""
    table = np.ascontiguousarray(table)
    if table.ndim != 2 or table.shape[0] != table.shape[1]:
        raise ValueError("the pair table must be square")
    codes = _checked(codes, table.shape[0])
    out = np.empty(max(len(codes) - 1, 0), dtype=table.dtype)
    _lookup(codes, table, out)
    return out
