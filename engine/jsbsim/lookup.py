"""JSBSim's tables for a batch: linear interpolation clamped at the end breakpoints
(JSBSim-Team/jsbsim, src/math/FGTable.cpp, GetValue), 1 to 4 dimensions.

Finding each key's cell is most of a lookup's cost, and many tables of a model share their
breakpoints and their key (the f16's 35 tables read alpha through 25 copies of the same 12
breakpoints).  So the breakpoints of a dimension are one shared ``Breaks`` object, and within
one evaluation (an ``Env``) the cell of a key array in a ``Breaks`` is found once and reused by
every table that reads it.  The search itself is a lookup in a uniform grid finer than the
smallest breakpoint interval, corrected by one comparison each way: the same cell as
``searchsorted(bp, key, side="right") - 1`` without a binary search per point.
"""
from __future__ import annotations

import itertools
import math

import numpy as np

_SHARED: dict = {}
_FINE_MAX = 1 << 16   # cells of the search grid; breakpoints finer than this fall back to searchsorted
# a batch of at most this many points reads banked tables together (lookup.Bank); a larger one
# table by table: the per-call saving is then small, and the (T, N) blocks leave the cache
# (jsbsim:f16, one process: 0.5 ms less a call at 9 rows, 10 % more at 9000)
BANK_ROWS = 600
MEMO_SIZE = 256   # single-key values a table remembers (Table.memo), then it starts afresh
_SCALARS = (float, int, np.float64)


class Breaks:
    """The breakpoints of one table dimension and the cell search over them."""

    def __init__(self, bp: np.ndarray):
        self.bp = bp
        self.n = n = bp.size
        self.lo, self.hi = float(bp[0]), float(bp[-1])
        self.grid = None
        d = np.diff(bp)
        if n >= 2 and np.all(d > 0):
            w = float(d.min()) / 2.0   # a grid cell holds at most one breakpoint
            cells = int(math.ceil((self.hi - self.lo) / w)) + 2
            if cells <= _FINE_MAX:
                self.inv_w, self.cells = 1.0 / w, cells
                self.grid = g = np.clip(np.searchsorted(bp, self.lo + np.arange(cells) * w, side="right") - 1, 0, n - 2)
                # per grid cell: the breakpoint that starts its cell and the next one (none after the
                # last cell: a key on the last breakpoint stays in the last cell, at fraction 1)
                self.cur, self.nxt = bp[g], np.where(g == n - 2, np.inf, bp[np.minimum(g + 1, n - 1)])
        self.span = d

    @staticmethod
    def of(bp: np.ndarray) -> "Breaks":
        """The shared Breaks of these breakpoint values."""
        key = bp.tobytes()
        b = _SHARED.get(key)
        if b is None:
            b = _SHARED[key] = Breaks(bp)
        return b

    def locate(self, key, env=None):
        """(cell index, fraction t in the cell, whether any key was clamped); (0, None, clamped) for
        a single breakpoint.  Cached in ``env`` per key array."""
        cache = getattr(env, "located", None)
        if cache is not None and isinstance(key, np.ndarray):
            hit = cache.get((id(self), id(key)))
            if hit is not None and hit[0] is key:   # the array itself is held: its id is not reused
                return hit[1]
            out = self._locate(key)
            cache[(id(self), id(key))] = (key, out)
            return out
        return self._locate(key)

    def _locate(self, key):
        raw = np.asarray(key, dtype=float)
        # np.clip without its wrapper (a -0.0 key at a 0 limit becomes +0.0: the same cell)
        key = np.minimum(np.maximum(raw, self.lo), self.hi)
        clamped = bool((key != raw).any())
        bp, n = self.bp, self.n
        if n == 1:
            return 0, None, clamped
        if self.grid is not None:
            c = np.minimum(((key - self.lo) * self.inv_w).astype(np.intp), self.cells - 1)
            # the grid cell's breakpoint cell, one up if the key is past the next breakpoint, one down
            # if rounding put it a cell too far (searchsorted's cell, the last one for the last breakpoint)
            i = self.grid[c] + (key >= self.nxt[c]) - (key < self.cur[c])
            return i, (key - bp[i]) / self.span[i], clamped
        i = np.clip(np.searchsorted(bp, key, side="right") - 1, 0, n - 2)
        span = bp[i + 1] - bp[i]
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.where(span > 0, (key - bp[i]) / np.where(span > 0, span, 1.0), 1.0)
        return i, t, clamped


class Table:
    """An N-D table (1..4 arguments) interpolated linearly and clamped as FGTable does.

    With another ``interpolation`` (aeset's option; JSBSim itself is linear) the clamped keys are
    read by ``tables.make_table`` instead; a table with a repeated or single breakpoint (a step)
    stays linear.  ``ext`` (set by the loader): per dimension, a span beyond the breakpoints over
    which the end intervals' slope continues (None: held, as JSBSim).
    """

    def __init__(self, breakpoints: list[np.ndarray], data: np.ndarray, interpolation: str = "linear"):
        self.bp = [np.ascontiguousarray(b, dtype=float) for b in breakpoints]
        self.breaks = [Breaks.of(b) for b in self.bp]
        self.data = np.ascontiguousarray(data, dtype=float)
        self.flat = self.data.ravel()
        self.strides = [int(np.prod(self.data.shape[k + 1:])) for k in range(self.data.ndim)]
        # the dimensions with more than one breakpoint, and the flat offsets of a cell's 2^d corners
        # (the last dimension toggling fastest: adjacent corners pair along it)
        self.live = [k for k, b in enumerate(self.bp) if b.size > 1]
        live = [self.strides[k] for k in self.live]
        self.offsets = [sum(c * s for c, s in zip(cs, live)) for cs in itertools.product((0, 1), repeat=len(live))]
        self.smooth = None
        if interpolation != "linear" and all(b.size >= 2 and np.all(np.diff(b) > 0) for b in self.bp):
            from ..tables import make_table

            self.smooth = make_table(self.bp, self.data, interpolation)

    ext: tuple = ()
    bank = None   # the Bank this table is read with (set by Bank), and its row there
    row = 0
    memo = None   # values at single keys (a flight condition's Mach, altitude, a lever): {keys: value}

    def __call__(self, *keys, env=None):
        k0 = keys[0]
        if type(k0) is np.ndarray and k0.size > 1:   # the common case: a key per point
            return self._value(keys, env)
        if all(type(k) in _SCALARS or (type(k) is np.ndarray and k.size == 1) for k in keys):
            # one value for the whole batch (the reduced system's Mach, the ground-effect height):
            # the same keys give the same value, looked up once
            sig = tuple((k.item(), k.ndim) if type(k) is np.ndarray else (float(k), type(k)) for k in keys)
            memo = self.memo
            if memo is None or len(memo) > MEMO_SIZE:
                memo = self.memo = {}
            v = memo.get(sig)
            if v is None:
                v = memo[sig] = self._value(keys, env)
                if type(v) is np.ndarray:
                    v.flags.writeable = False   # handed to every later caller: never changed in place
            return v
        return self._value(keys, env)

    def _value(self, keys, env):
        if self.bank is not None and env is not None and env.n <= BANK_ROWS:
            vals, cells = self.bank.read(keys, env)
            v = vals[self.row]
        elif self.smooth is not None:
            v = self.clamped(*keys, env=env)
            cells = [br.locate(key, env) for br, key in zip(self.breaks, keys)] if self.ext else ()
        else:
            cells = [br.locate(key, env) for br, key in zip(self.breaks, keys)]
            v = self._interpolate(cells)
        for d, span in enumerate(self.ext):
            if span is not None and cells[d][2]:   # only a clamped key goes beyond
                v = v + self._beyond(d, span, keys, env)
        return v

    def _beyond(self, d, span, keys, env=None):
        """The end intervals' slope times the excess beyond ``span`` along dimension d (0 inside)."""
        lo, hi = span
        x = np.asarray(keys[d], dtype=float)
        excess = x - np.clip(x, lo, hi)
        if not np.any(excess):
            return 0.0
        bp = self.bp[d]
        out = 0.0
        for side, (a, b) in ((excess > 0, (bp[-2], bp[-1])), (excess < 0, (bp[0], bp[1]))):
            if np.any(side):
                ka, kb = list(keys), list(keys)
                ka[d], kb[d] = a, b
                slope = (self.clamped(*kb, env=env) - self.clamped(*ka, env=env)) / (b - a)
                out = out + np.where(side, slope * excess, 0.0)
        return out

    def clamped(self, *keys, env=None):
        """JSBSim's value: linear inside (or aeset's interpolation option), the end values held
        beyond the ends."""
        if self.smooth is not None:
            keys = np.broadcast_arrays(*(np.clip(np.asarray(k, dtype=float), b[0], b[-1])
                                         for b, k in zip(self.bp, keys)))
            return self.smooth(*(np.atleast_1d(k) for k in keys)).reshape(keys[0].shape)
        return self._interpolate([br.locate(key, env) for br, key in zip(self.breaks, keys)])

    def _interpolate(self, cells):
        """Multilinear interpolation from each dimension's (cell, fraction, clamped); fraction None:
        a single breakpoint.  (One take of all corners at once was tried: slower on large
        batches, the 2-D gather and strided slices cost more.)"""
        return _multilinear(self.flat.take, self.live, self.strides, self.offsets, cells)


def _multilinear(take, live, strides, offsets, cells):
    """The 2^d corners gathered by ``take`` (the last dimension toggling fastest), then the
    interpolation dimension by dimension from the last, a + (b - a) t."""
    index = 0
    for k in live:
        index = index + cells[k][0] * strides[k]
    vals = [take(index + off) if off else take(index) for off in offsets]
    if type(index) is not np.ndarray or index.ndim == 0:   # scalar keys: scalar corners
        for k in reversed(live):
            t = cells[k][1]
            vals = [a + (b - a) * t for a, b in zip(vals[0::2], vals[1::2])]
        return vals[0]
    for k in reversed(live):   # a + (b - a) t in b's own memory (b is a fresh gather or sum)
        t = cells[k][1]
        for a, b in zip(vals[0::2], vals[1::2]):
            b -= a
            b *= t
            b += a
        vals = vals[1::2]
    return vals[0]


class Bank:
    """Linear tables with the same breakpoints read by the same keys, interpolated together.

    29 of the f16's tables form 6 such banks (16 of them read alpha alone:
    ``tests/test_jsbsim_banks.py``).  A bank finds the key's cell once and gathers each corner of all its T tables
    in one take over their stacked data, (T, N); each table's value is then its row, the same
    numbers as the table alone gives (the same operations, element by element)."""

    def __init__(self, tables: list[Table]):
        t0 = tables[0]
        self.tables = tables
        self.breaks, self.live, self.strides, self.offsets = t0.breaks, t0.live, t0.strides, t0.offsets
        self.data = np.stack([t.flat for t in tables])   # (T, cells of one table)
        for row, t in enumerate(tables):
            t.bank, t.row = self, row

    def read(self, keys, env):
        """The values (T, N) of the tables ((T,) for scalar keys) and the keys' cells, computed on
        the first read in ``env`` and reused while the keys are the same.  Every table of a bank
        reads the same properties (``functions.bank_tables`` groups them so), but a property can
        change within one evaluation (a flight-control channel writing what a table reads), so
        the reuse is checked on the key values themselves, not assumed."""
        got = env.banks.get(id(self))
        if got is not None and all(np.array_equal(k, c) for k, c in zip(keys, got[0])):
            return got[1], got[2]
        cells = [br.locate(key, env) for br, key in zip(self.breaks, keys)]
        data = self.data
        vals = _multilinear(lambda i: data.take(i, axis=1), self.live, self.strides, self.offsets, cells)
        env.banks[id(self)] = (tuple(np.array(k) for k in keys), vals, cells)   # copies: what was read
        return vals, cells
