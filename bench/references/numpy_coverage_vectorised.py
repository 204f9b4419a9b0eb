"""``coverage_map_numpy_vectorised``: the NumPy reference of
``uavrelay.coverage_map`` written for speed (the baseline of the speed-ups and
targets of docs/performance.md); the model and the sample points are those of
bench/references/numpy_coverage.py.

How the vectorised one is written (float64 throughout, no Python loop over
cells; ``_maxima_by_m``):

* Per cell once (flat arrays of G^2): d, m, dz = rx_abs - tx_abs, the grid
  steps du = dx / cell, dv = dy / cell, bulge = d^2 / (2 k a). With
  t = k / m, d1 = t d, d2 = d - d1: 1/d1 + 1/d2 = 1 / (d t (1 - t)) and
  d1 d2 / (2 k a) = t (1 - t) bulge, so v = sqrt(2 / (lambda d)) e / sqrt(w),
  w = t (1 - t), and the per-cell factor sqrt(2 / (lambda d)) > 0 is
  applied to each cell's maximum only.
* The bilinear ground from four flat tables indexed by i G + j
  (z00 - tx_abs, z01 - z00, z10 - tx_abs, z11 - z10, edge-padded so that
  i or j = G - 1 needs no min()), gathered with np.take(mode="wrap") (the
  indices are in range; "wrap" skips the bounds check of the default mode,
  2x faster), floor() for the integer parts, in-place ufuncs with out=. The
  grid coordinates are clamped only when the UAV is outside the hull of the
  cell centres (a segment between two points of that hull stays inside).
* The profile points: cells sorted by m (np.argsort) and laid out as dense
  (rows k, cells) blocks: row k holds point k of every cell of the block,
  so u = u0 + k (du / m), v likewise, and the line and bulge terms
  k (bulge - dz) / m - k^2 bulge / m^2 are (rows, 2) @ (2, cells) products
  (np.matmul, one pass each), and the maximum over a cell's points is a
  reduction across contiguous rows (np.maximum.reduce(axis=0); over the
  last axis of a (cells, points) array it is 4x slower). A block holds one
  m when that m has >= 2048 points (weight m / sqrt(k (m - k)) per row);
  smaller groups of neighbouring m share a block and compare
  e |e| / (k (m - k)) (the same order as v) with the rows k >= m masked
  (reduce(where=)). Blocks hold <= 2^15 points (cache), which also keeps
  every product below OpenBLAS's threading threshold (m n k <= 2^16 <
  262144): the baseline runs on one thread (measured: its process CPU time
  never exceeds its wall time).
* Buffers are kept from call to call (_Scratch): a fresh temporary of
  >= 128 KiB is fresh mmap'd memory whose page faults cost more than the
  arithmetic in it (on this VM: 1.6-1.9x the whole map at 256 cells, 6x
  at 32).

Formulations tried (FORMULATIONS; ``python bench/references/numpy_coverage_vectorised.py
32 64 128 256`` times them in interleaved rounds and checks each against
uavrelay.coverage_map). One map, diffraction "single", the scenario of
bench/parts/coverage_vs_numpy.py, best (median) of 9 rounds, ms; 2026-12-21 16:16
UTC, Python 3.11.2, NumPy 1.24.2, 2 cores AMD EPYC, 1-minute load 2.5-3.1 (a
shared machine: indicative only):

    formulation                         32           64          128          256
    by_m (the baseline)        0.90 (1.16)  2.26 (3.16)  8.26 (8.69)    106 (125)
    by_m_pure: a block per m   0.81 (1.20)  2.28 (3.29)  8.32 (8.90)     96 (107)
    by_m_mixed: m mixed        0.65 (0.85)  2.59 (3.08) 10.30 (11.11)   136 (167)
    ragged: flat, reduceat     0.45 (0.61)  2.52 (2.91) 11.57 (12.52)   150 (176)
    ragged_unblocked           0.36 (0.54)  3.87 (5.00) 15.24 (16.79)   225 (272)
    dense: (cells, max m - 1)  0.56 (0.75)  3.28 (4.12) 19.85 (21.32)   273 (303)
    by_m, fresh buffers        5.51 (6.89)  5.43 (6.91)  8.61 (9.32)    172 (190)
    loop (coverage_map_numpy)  94.7 (125)    352 (404)   1141 (1256)       -

by_m_mixed: every block mixes neighbouring m (masked rows); ragged: the flat
array in blocks of 2^15 points; ragged_unblocked: all points at once; dense:
the points past each cell's m masked to -inf; fresh buffers: a new _Scratch
per call. In three earlier runs that day (load 2.5-2.9) by_m was the
fastest at 128 cells each time (7.2-7.8 ms; by_m_pure 7.5-9.5, by_m_mixed
9.4-10.8; ragged 10.9-11.9 and dense 19-23 in the two runs that had them);
at 64 cells by_m, by_m_mixed and ragged were within 16 % of each other, in
varying order (1.6-2.2 ms), so by_m is the fastest at 128 and within the
noise of the fastest at 64; at 256 by_m and by_m_pure swapped places from
run to run. The first versions of these, with
astype(intp), mixed int/float subtraction, take(mode="raise"), fresh
temporaries and (cells, points) blocks reduced over the last axis, took at
64 / 128 cells: one block per m 3.3 / 13.4 ms, flat ragged 25 / 85 ms,
ragged in blocks 12.7 / 22.9 ms, dense 8.1 / 24.1 ms.
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # bench/
from references.numpy_coverage import EARTH_RADIUS_M, SPEED_OF_LIGHT  # noqa: E402
from references.numpy_coverage import coverage_map_numpy, ground_at  # noqa: E402
from references.numpy_coverage import knife_edge_loss_db_array  # noqa: E402
# Profile points per block (cache-sized; see the module docstring).
BLOCK_POINTS = 1 << 15
# Groups of one m with fewer points share blocks with their neighbours.
PURE_POINTS = 2048


class _Scratch:
    """Named buffers kept from one call to the next (the environment computes a
    map per step). A fresh NumPy temporary of >= 128 KiB is fresh mmap'd memory
    and its page faults cost more than the arithmetic done in it, so the
    vectorised map allocates nothing of the grid's size in the steady state
    but its float32 result. Not thread-safe (bench/ only)."""

    def __init__(self):
        self._bufs = {}

    def get(self, name, size, dtype=np.float64):
        buf = self._bufs.get(name)
        if buf is None or buf.size < size or buf.dtype != dtype:
            buf = self._bufs[name] = np.empty(size, dtype=dtype)
        return buf[:size]


_SCRATCH = _Scratch()


class _Geometry:
    """What the vectorised map needs per cell (flat, c = i * G + j) and per map,
    in buffers of `scratch`."""

    def __init__(self, elevation, cell_size_m, uav_xyz, rx_height_m, carrier_hz, earth_k,
                 scratch):
        g = self.g = elevation.shape[0]
        n = g * g
        self.scratch = s = scratch
        cell = float(cell_size_m)
        tx_x, tx_y, tx_z = (float(c) for c in uav_xyz)
        tx_abs = float(ground_at(elevation, cell, tx_x, tx_y)) + tx_z
        self.wavelength = SPEED_OF_LIGHT / carrier_hz
        self.log10_fc = math.log10(carrier_hz)
        centres = (np.arange(g) + 0.5) * cell
        dx = centres - tx_x                      # per column
        dy = centres - tx_y                      # per row
        self.d2 = d2 = s.get("d2", n)
        np.add.outer(dy * dy, dx * dx, out=d2.reshape(g, g))
        self.d = d = np.sqrt(d2, out=s.get("d", n))
        mf = np.divide(d, cell, out=s.get("mf", n))
        mf -= 1e-9
        np.ceil(mf, out=mf)
        np.maximum(mf, 1.0, out=mf)
        self.m = m = s.get("m", n, np.intp)
        np.copyto(m, mf, casting="unsafe")       # ceil(d / cell - 1e-9), >= 1
        # ground_at at a cell centre is that cell's elevation (u = j exactly).
        z = s.get("z", n).reshape(g, g)
        np.copyto(z, elevation)
        self.dz = dz = np.add(z.ravel(), rx_height_m, out=s.get("dz", n))
        dz -= tx_abs                             # rx_abs - tx_abs
        # Grid coordinates u = u0 + t du (columns), v = v0 + t dv (rows).
        self.u0 = tx_x / cell - 0.5
        self.v0 = tx_y / cell - 0.5
        self.du = s.get("du", n)
        np.copyto(self.du.reshape(g, g), dx / cell)
        self.dv = s.get("dv", n)
        np.copyto(self.dv.reshape(g, g), (dy / cell)[:, None])
        self.bulge = np.multiply(d2, 1.0 / (2.0 * earth_k * EARTH_RADIUS_M),
                                 out=s.get("bulge", n))
        self.clip = not (0.0 <= self.u0 <= g - 1 and 0.0 <= self.v0 <= g - 1)
        # Bilinear tables, index i * G + j, edge-padded (i + 1, j + 1 clamped to
        # G - 1): ground - tx_abs = top + fv (bottom - top), top = z00 + fu c01,
        # bottom = z10 + fu c11, the same operations as ground_at.
        z00 = s.get("z00", n).reshape(g, g)
        c01 = s.get("c01", n).reshape(g, g)
        z10 = s.get("z10", n).reshape(g, g)
        c11 = s.get("c11", n).reshape(g, g)
        np.subtract(z, tx_abs, out=z00)
        np.subtract(z[:, 1:], z[:, :-1], out=c01[:, :-1])
        c01[:, -1] = 0.0
        z10[:-1] = z00[1:]
        z10[-1] = z00[-1]
        c11[:-1] = c01[1:]
        c11[-1] = c01[-1]
        self.z00, self.c01, self.z10, self.c11 = (x.ravel() for x in (z00, c01, z10, c11))


def _t_tables(mmax):
    """For m = 2 .. mmax, the rows k = 1 .. m - 1 (m's at offset[m] ..
    offset[m] + m - 2): t = k / m, 1 / sqrt(w), sqrt(w) and t / sqrt(w),
    w = t (1 - t)."""
    ms = np.arange(2, mmax + 1)
    offset = np.zeros(mmax + 2, dtype=np.intp)
    np.cumsum(ms - 1, out=offset[3:])
    total = int(offset[-1])
    k = np.arange(1, total + 1) - np.repeat(offset[2:mmax + 1], ms - 1)
    t = k / np.repeat(ms, ms - 1)
    sw = np.sqrt(t * (1.0 - t))
    rw = 1.0 / sw
    return offset, t, rw, sw, t * rw


_T_TABLES = {}


def _t_tables_cached(mmax):
    """_t_tables for at least mmax (they depend on m only), computed once."""
    have = max(_T_TABLES, default=0)
    if have < mmax:
        _T_TABLES.clear()
        have = max(mmax, 2 * have)
        _T_TABLES[have] = _t_tables(have)
    return _T_TABLES[have]


def _ground_rel(geo, u, v, a, b, c, idx):
    """ground - tx_abs at grid coordinates u, v (overwritten with the fractions);
    a, b, c: float scratch of their shape, idx: intp scratch. Returns a."""
    g = geo.g
    if geo.clip:
        np.clip(u, 0.0, g - 1, out=u)
        np.clip(v, 0.0, g - 1, out=v)
    np.floor(u, out=a)
    u -= a                                   # fu
    np.floor(v, out=b)
    v -= b                                   # fv
    b *= g
    b += a
    np.copyto(idx, b, casting="unsafe")      # i * G + j
    np.take(geo.z00, idx, out=a, mode="wrap")
    np.take(geo.c01, idx, out=b, mode="wrap")
    b *= u
    a += b                                   # top
    np.take(geo.z10, idx, out=c, mode="wrap")
    np.take(geo.c11, idx, out=b, mode="wrap")
    b *= u
    c += b                                   # bottom
    c -= a
    c *= v
    a += c
    return a


def _blocks_by_m(ms, block_points, pure_points):
    """Blocks (first, last, rows, pure) of the cells sorted by m (ms): a group of
    one m with >= pure_points points gets blocks of its own ("pure"), cut to
    block_points; consecutive smaller groups share blocks of <= block_points
    points (rows: the largest m - 1 of the block)."""
    nc = ms.size
    cut = np.flatnonzero(ms[1:] != ms[:-1]) + 1
    firsts = [0] + cut.tolist()
    lasts = cut.tolist() + [nc]
    blocks = []
    mixed = None                                   # [first, last, rows] being filled
    for first, last, mm in zip(firsts, lasts, ms[firsts].tolist()):
        if mm < 2:
            continue
        rows = mm - 1
        if (last - first) * rows >= pure_points:
            if mixed:
                blocks.append((*mixed, False))
                mixed = None
            step = max(1, block_points // rows)
            blocks += [(c0, min(last, c0 + step), rows, True)
                       for c0 in range(first, last, step)]
            continue
        c0 = first
        while c0 < last:
            if mixed and (c0 - mixed[0] + 1) * rows > block_points:
                blocks.append((*mixed, False))
                mixed = None
            if mixed is None:
                mixed = [c0, c0, rows]
            c1 = min(last, mixed[0] + max(1, block_points // rows))
            mixed[1], mixed[2] = c1, rows
            c0 = c1
    if mixed:
        blocks.append((*mixed, False))
    return blocks


def _sorted_operands(geo, order, ms):
    """The (2, cells) right operands of the affine products of _maxima_by_m, in
    the order of the cells sorted by m: [du / m, u0], [dv / m, v0],
    [(bulge - dz) / m, -bulge / m^2] and [m, 1]."""
    s = geo.scratch
    nc = ms.size
    inv_m = np.divide(1.0, ms, out=s.get("inv_m", nc))
    uu = s.get("uu", 2 * nc).reshape(2, nc)
    np.take(geo.du, order, out=uu[0])
    uu[0] *= inv_m
    uu[1] = geo.u0
    vv = s.get("vv", 2 * nc).reshape(2, nc)
    np.take(geo.dv, order, out=vv[0])
    vv[0] *= inv_m
    vv[1] = geo.v0
    xx = s.get("xx", 2 * nc).reshape(2, nc)
    np.take(geo.bulge, order, out=xx[1])
    np.take(geo.dz, order, out=xx[0])
    np.subtract(xx[1], xx[0], out=xx[0])
    xx[0] *= inv_m                                     # (bulge - dz) / m
    xx[1] *= inv_m
    xx[1] *= inv_m
    np.negative(xx[1], out=xx[1])                      # -bulge / m^2
    mm1 = s.get("mm1", 2 * nc).reshape(2, nc)
    np.copyto(mm1[0], ms)
    mm1[1] = 1.0
    return uu, vv, xx, mm1


def _row_factors(mmax):
    """The (rows k, 2) left operands for k = 1 .. mmax - 1: [k, 1], [k, k^2],
    [k, -k^2] (@ [m, 1] = k (m - k)), and k as a column."""
    k = np.arange(1.0, mmax)
    k1 = np.stack([k, np.ones_like(k)], axis=1)
    k2 = np.stack([k, k * k], axis=1)
    kd = np.stack([k, -k * k], axis=1)
    return k1, k2, kd, k[:, None]


def _mixed_block_maxima(e, b, mask, kd, kcol, mm1, ms, key):
    """key = the maxima of a block of several m (columns of e, rows k): the
    order key e |e| / (k (m - k)) over the rows k < m, turned back into
    e / sqrt(t (1 - t)) = sign(key) m sqrt(|key|). b and mask are workspace."""
    np.abs(e, out=b)
    e *= b
    np.matmul(kd, mm1, out=b)                         # k (m - k), <= 0 past m
    with np.errstate(divide="ignore", invalid="ignore"):
        e /= b
    np.less(kcol, ms, out=mask)
    np.maximum.reduce(e, axis=0, out=key, where=mask, initial=-np.inf)
    mag = np.sqrt(np.abs(key))
    mag *= ms
    np.copysign(mag, key, out=key)


def _maxima_by_m(geo, block_points=BLOCK_POINTS, pure_points=PURE_POINTS):
    """max over each cell's profile of e / sqrt(t (1 - t)) (-inf without points),
    from the cells sorted by m in dense (rows k, cells) blocks (see the module
    docstring): t = k / m, u = u0 + k (du / m), v likewise, and
    e = ground - tx_abs + k (bulge - dz) / m - k^2 bulge / m^2, each affine
    part one (rows, 2) @ (2, cells) product. A block of one m (pure) weighs
    row k by m / sqrt(k (m - k)); a block of several m compares
    e |e| / (k (m - k)) (the same order) with the rows k >= m masked."""
    s = geo.scratch
    m = geo.m
    nc = m.size
    out = s.get("vmax", nc)
    order = np.argsort(m, kind="stable")
    ms = np.take(m, order, out=s.get("ms", nc, np.intp))
    mmax = int(ms[-1])
    if mmax < 2:
        out.fill(-np.inf)
        return out
    offset, _, rw_tab, _, _ = _t_tables_cached(mmax)
    uu, vv, xx, mm1 = _sorted_operands(geo, order, ms)
    k1, k2, kd, kcol = _row_factors(mmax)
    best = s.get("best", nc)
    best.fill(-np.inf)
    blocks = _blocks_by_m(ms, block_points, pure_points)
    cap = max((c1 - c0) * rows for c0, c1, rows, _ in blocks)
    bufs = [s.get(f"block{i}", cap) for i in range(5)]
    ibuf = s.get("block_idx", cap, np.intp)
    mbuf = s.get("block_mask", cap, bool)
    g = geo.g
    for c0, c1, rows, pure in blocks:
        shape = (rows, c1 - c0)
        size = rows * (c1 - c0)
        u, v, a, b, c = (x[:size].reshape(shape) for x in bufs)
        idx = ibuf[:size].reshape(shape)
        np.matmul(k1[:rows], uu[:, c0:c1], out=u)     # u0 + t du
        np.matmul(k1[:rows], vv[:, c0:c1], out=v)     # v0 + t dv
        if not pure and not geo.clip:                  # rows past a receiver
            np.clip(u, 0.0, g - 1, out=u)
            np.clip(v, 0.0, g - 1, out=v)
        e = _ground_rel(geo, u, v, a, b, c, idx)
        np.matmul(k2[:rows], xx[:, c0:c1], out=b)     # bulge - line
        e += b
        if pure:
            mm = int(ms[c0])
            e *= rw_tab[offset[mm]:offset[mm] + rows, None]
            np.maximum.reduce(e, axis=0, out=best[c0:c1])
        else:
            _mixed_block_maxima(e, b, mbuf[:size].reshape(shape), kd[:rows], kcol[:rows],
                                mm1[:, c0:c1], ms[c0:c1], best[c0:c1])
    out[order] = best
    return out


def _maxima_ragged(geo, block_points=BLOCK_POINTS):
    """The same maxima from a flat ragged array of all profile points of all
    cells (row-major cells; per point its cell and its (m, k) row of the
    t table by a cumsum over cell starts), np.maximum.reduceat per cell; in
    blocks of about block_points points (None: all points at once)."""
    s = geo.scratch
    n = np.subtract(geo.m, 1, out=s.get("n", geo.m.size, np.intp))
    nc = n.size
    ends = np.cumsum(n, out=s.get("ends", nc, np.intp))
    starts = np.subtract(ends, n, out=s.get("starts", nc, np.intp))
    total = int(ends[-1])
    best = s.get("vmax", nc)
    best.fill(-np.inf)
    if total == 0:
        return best
    offset, t_tab, rw_tab, sw_tab, tr_tab = _t_tables_cached(int(geo.m.max()))
    # t-table row of a point = point + row_of[its cell]
    row_of = np.subtract(offset[geo.m], starts, out=s.get("row_of", nc, np.intp))
    if block_points is None:
        bounds = [0, nc]
    else:
        cuts = np.searchsorted(ends, np.arange(block_points, total, block_points))
        bounds = np.unique(np.concatenate(([0], cuts, [nc]))).tolist()
    cap = max(int(ends[c1 - 1] - starts[c0]) for c0, c1 in zip(bounds[:-1], bounds[1:]))
    bufs = [s.get(f"block{k}", cap) for k in range(6)]
    ibufs = [s.get(f"block_idx{k}", cap, np.intp) for k in range(3)]
    points = np.arange(cap, dtype=np.intp)
    for c0, c1 in zip(bounds[:-1], bounds[1:]):
        keep = np.flatnonzero(n[c0:c1])
        if keep.size == 0:
            continue
        keep += c0                                     # cells with points
        p0 = int(starts[c0])
        npts = int(ends[c1 - 1]) - p0
        first = starts[keep] - p0
        t, u, v, a, b, c = (x[:npts] for x in bufs)
        cell, row, idx = (x[:npts] for x in ibufs)
        cell.fill(0)
        cell[first[1:]] = 1
        np.cumsum(cell, out=cell)                      # index into keep
        np.take(row_of[keep], cell, out=row, mode="wrap")
        row += points[:npts]
        row += p0
        np.take(t_tab, row, out=t, mode="wrap")
        np.take(geo.du[keep], cell, out=u, mode="wrap")
        u *= t
        u += geo.u0
        np.take(geo.dv[keep], cell, out=v, mode="wrap")
        v *= t
        v += geo.v0
        e = _ground_rel(geo, u, v, a, b, c, idx)
        np.take(rw_tab, row, out=b, mode="wrap")
        e *= b
        np.take(sw_tab, row, out=b, mode="wrap")
        np.take(geo.bulge[keep], cell, out=c, mode="wrap")
        b *= c
        e += b
        np.take(tr_tab, row, out=b, mode="wrap")
        np.take(geo.dz[keep], cell, out=c, mode="wrap")
        b *= c
        e -= b
        best[keep] = np.maximum.reduceat(e, first)
    return best


def _maxima_dense(geo, block_points=BLOCK_POINTS):
    """The same maxima from a dense (cells, max m - 1) array, points past each
    cell's m masked to -inf, in row-major blocks of cells."""
    s = geo.scratch
    width = int(geo.m.max()) - 1
    nc = geo.m.size
    best = s.get("vmax", nc)
    best.fill(-np.inf)
    if width <= 0:
        return best
    per = max(1, block_points // width)
    k = np.arange(1, width + 1, dtype=np.float64)
    bufs = [s.get(f"block{i}", per * width) for i in range(6)]
    ibuf = s.get("block_idx", per * width, np.intp)
    past_buf = s.get("block_past", per * width, bool)
    mf = s.get("mf", nc)                               # _Geometry's ceil(d / cell - 1e-9)
    for c0 in range(0, nc, per):
        c1 = min(nc, c0 + per)
        shape = (c1 - c0, width)
        size = shape[0] * width
        t, u, v, a, b, c = (x[:size].reshape(shape) for x in bufs)
        idx = ibuf[:size].reshape(shape)
        past = past_buf[:size].reshape(shape)
        np.divide(k, mf[c0:c1, None], out=t)
        np.greater_equal(t, 1.0, out=past)             # at or past the receiver
        np.copyto(t, 0.5, where=past)                  # any point inside the grid
        np.multiply(geo.du[c0:c1, None], t, out=u)
        u += geo.u0
        np.multiply(geo.dv[c0:c1, None], t, out=v)
        v += geo.v0
        e = _ground_rel(geo, u, v, a, b, c, idx)
        w = np.subtract(1.0, t, out=u)
        w *= t
        np.multiply(geo.bulge[c0:c1, None], w, out=b)
        e += b
        np.multiply(geo.dz[c0:c1, None], t, out=b)
        e -= b
        np.sqrt(w, out=w)
        e /= w
        np.copyto(e, -np.inf, where=past)
        np.maximum.reduce(e, axis=1, out=best[c0:c1])
    return best


# name: (function, keyword arguments); BASELINE is the one used by default.
FORMULATIONS = {
    "by_m": (_maxima_by_m, {}),
    "by_m_pure": (_maxima_by_m, {"pure_points": 0}),
    "by_m_mixed": (_maxima_by_m, {"pure_points": 1 << 60}),
    "ragged": (_maxima_ragged, {}),
    "ragged_unblocked": (_maxima_ragged, {"block_points": None}),
    "dense": (_maxima_dense, {}),
}
BASELINE = "by_m"


def coverage_map_numpy_vectorised(elevation, forest, cell_size_m, uav_xyz,
                                  tx_power_dbm=36.98, rx_height_m=1.5, carrier_hz=2.0e9,
                                  diffraction="single", earth_k=4.0 / 3.0,
                                  forest_loss_db=5.0, canopy_height_m=20.0, *,
                                  formulation=BASELINE, scratch=None):
    """``coverage_map_numpy`` without a Python loop over the cells: the same model
    and sample points (see the module docstring). ``formulation``: one of
    FORMULATIONS for the profile maxima (the default is the fastest measured);
    ``scratch``: a _Scratch (default: the module's, kept between calls)."""
    if diffraction not in ("none", "single"):
        raise ValueError(f"diffraction: 'none' or 'single', got {diffraction!r}")
    elevation = np.asarray(elevation)
    g = elevation.shape[0]
    n = g * g
    s = _SCRATCH if scratch is None else scratch
    geo = _Geometry(elevation, cell_size_m, uav_xyz, rx_height_m, carrier_hz, earth_k, s)
    # eq. 4 path loss (dB) on the 3-D distance, clamped to >= 1 m; out = P - loss
    out = np.multiply(geo.dz, geo.dz, out=s.get("out", n))
    out += geo.d2
    np.sqrt(out, out=out)
    np.maximum(out, 1.0, out=out)
    np.log10(out, out=out)
    out *= -21.3
    out += tx_power_dbm - (21.3 * geo.log10_fc - 157.2)
    if diffraction == "single":
        fn, kwargs = FORMULATIONS[formulation]
        vmax = fn(geo, **kwargs)                        # max of e / sqrt(t (1 - t))
        # v = sqrt(2 / (lambda d)) e / sqrt(t (1 - t)); cells without points: -inf
        f = np.multiply(geo.d, geo.wavelength, out=s.get("f", n))
        with np.errstate(divide="ignore"):
            np.divide(2.0, f, out=f)
        np.sqrt(f, out=f)
        vmax *= f
        on = np.flatnonzero(vmax > -0.78)
        out[on] -= knife_edge_loss_db_array(vmax[on])
    forest_db = forest_loss_db if rx_height_m < canopy_height_m else 0.0
    if forest is not None and forest_db:
        np.subtract(out, forest_db, out=out,
                    where=np.asarray(forest, dtype=bool).reshape(n))
    return out.astype(np.float32).reshape(g, g)


def _time_formulations(cells_list=(64, 128), rounds=9):
    """Times every formulation (and the loop up to 128 cells), interleaved round
    by round, on the scenario of bench/parts/coverage_vs_numpy.py; prints a table."""
    import uavrelay

    uav = (9000.0, 15000.0, 120.0)
    radio = uavrelay.RadioModel(diffraction="single")
    print(f"NumPy {np.__version__}; one map, diffraction 'single', best (median) of "
          f"{rounds} interleaved rounds, ms; max |diff| against uavrelay.coverage_map")
    for cells in cells_list:
        terrain = uavrelay.Terrain.synthetic(28000.0, cells, 1, 300.0, 0.3)
        args = (terrain.elevation, terrain.forest, terrain.cell_size_m, uav)
        ours = uavrelay.coverage_map(terrain, radio, uav).astype(np.float64)
        scratches = {name: _Scratch() for name in FORMULATIONS}
        fns = {name: (lambda name=name: coverage_map_numpy_vectorised(
            *args, formulation=name, scratch=scratches[name])) for name in FORMULATIONS}
        fns["by_m, no scratch"] = lambda: coverage_map_numpy_vectorised(
            *args, scratch=_Scratch())
        if cells <= 128:
            fns["loop"] = lambda: coverage_map_numpy(*args)
        samples = {name: [] for name in fns}
        diffs = {name: float(np.abs(fn() - ours).max()) for name, fn in fns.items()}
        for k in range(rounds):
            for name, fn in fns.items():
                if name == "loop" and k >= 2:
                    continue
                t0 = time.perf_counter()
                fn()
                samples[name].append(time.perf_counter() - t0)
        print(f"{cells} x {cells}:")
        for name, s in samples.items():
            print(f"  {name:22s} {min(s) * 1e3:9.2f} ({np.median(s) * 1e3:9.2f})  "
                  f"|diff| {diffs[name]:.3g} dB")


if __name__ == "__main__":
    _time_formulations(tuple(int(c) for c in sys.argv[1:]) or (64, 128))
