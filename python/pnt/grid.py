# SPDX-License-Identifier: Apache-2.0
"""The majorant grid: create/describe, NumPy view, dense pass merge, I/O.

Threading: like the C grid, a Grid is read-only during a pass (any thread
may read ``majorants``); ``end_pass_dense``, ``set_majorants``, ``fill`` and
``load_majorants`` change it and must not overlap any other use.
"""
import collections.abc
import ctypes
import dataclasses
import numbers
import operator
import os

import numpy as np

from . import _lib
from ._lib import lib
from .errors import check, InvalidArgumentError, UnsupportedVersionError

_DESC_KEYS = ("box_min", "box_max", "resolution", "initial_majorant",
              "delta_absolute", "delta_relative", "max_majorant")
_FLOAT32_MAX = float(np.finfo(np.float32).max)


# ctypes truncates integers modulo 2^bits and turns out-of-range doubles into
# Inf without a word, so every value is checked here before it is stored.
def _uint(value, bits, what):
    try:
        value = operator.index(value)
    except TypeError:
        raise InvalidArgumentError("pnt: %s must be an integer, not %r"
                                   % (what, value)) from None
    if not 0 <= value < 1 << bits:
        raise InvalidArgumentError("pnt: %s = %d is outside [0, 2^%d)"
                                   % (what, value, bits))
    return value


def _real(value, what, float32=False):
    if not isinstance(value, numbers.Real):
        raise InvalidArgumentError("pnt: %s must be a number, not %r"
                                   % (what, value))
    try:
        value = float(value)
    except OverflowError:
        raise InvalidArgumentError("pnt: %s = %r overflows a double"
                                   % (what, value)) from None
    if float32 and abs(value) > _FLOAT32_MAX and value == value and \
            abs(value) != float("inf"):
        raise InvalidArgumentError("pnt: %s = %r is outside the float range"
                                   % (what, value))
    return value


def _triple(value, what):
    if isinstance(value, (str, bytes)) or \
            not isinstance(value, collections.abc.Sequence) and \
            not isinstance(value, np.ndarray):
        raise InvalidArgumentError("pnt: %s needs 3 values, not %r"
                                   % (what, value))
    if len(value) != 3:
        raise InvalidArgumentError("pnt: %s needs 3 values" % what)
    return list(value)


def _path(path):
    """A path for a C call: str, bytes or os.PathLike, without NUL (a C
    string would end there and name another file)."""
    try:
        raw = os.fsencode(path)
    except TypeError:
        raise InvalidArgumentError("pnt: a path must be str, bytes or "
                                   "os.PathLike, not %r" % (path,)) from None
    if b"\0" in raw:
        raise InvalidArgumentError("pnt: path %r contains a NUL byte"
                                   % (path,))
    return raw


def _floats(values, what):
    try:
        return np.ascontiguousarray(values, dtype=np.float32).ravel()
    except (TypeError, ValueError) as e:
        raise InvalidArgumentError("pnt: %s: %s" % (what, e)) from None


def _core_defaults():
    """pnt_grid_desc_init's values: the core keeps the defaults."""
    c = _lib.GridDesc()
    lib.pnt_grid_desc_init(ctypes.byref(c))
    return c


_D = _core_defaults()


@dataclasses.dataclass(frozen=True)
class GridDesc:
    """Everything that defines a grid (pnt_grid_desc); the defaults are the
    core's (pnt_grid_desc_init)."""
    box_min: tuple = tuple(_D.box_min)
    box_max: tuple = tuple(_D.box_max)
    resolution: tuple = tuple(_D.resolution)
    initial_majorant: float = float(_D.initial_majorant)
    delta_absolute: float = float(_D.delta_absolute)
    delta_relative: float = float(_D.delta_relative)
    max_majorant: float = float(_D.max_majorant)

    def _to_c(self):
        c = _lib.GridDesc()
        lib.pnt_grid_desc_init(ctypes.byref(c))
        for key in _DESC_KEYS:
            value = getattr(self, key)
            if key == "resolution":
                values = [_uint(v, 32, "resolution[%d]" % i)
                          for i, v in enumerate(_triple(value, key))]
            elif key in ("box_min", "box_max"):
                values = [_real(v, "%s[%d]" % (key, i), float32=True)
                          for i, v in enumerate(_triple(value, key))]
            else:
                setattr(c, key, _real(value, key, float32=True))
                continue
            for i in range(3):
                getattr(c, key)[i] = values[i]
        return c

    @staticmethod
    def _from_c(c):
        kw = {k: tuple(getattr(c, k)) if k in ("box_min", "box_max",
                                               "resolution")
              else float(getattr(c, k)) for k in _DESC_KEYS}
        return GridDesc(**kw)


@dataclasses.dataclass(frozen=True)
class PassStats:
    """What happened in the pass that just ended (pnt_pass_stats)."""
    pass_index: int
    evaluations: int
    clamps: int
    invalid: int
    dropped: int
    cells_exceeded: int
    cells_raised: int
    max_excess: float
    max_excess_cell: int
    path_length: float = 0.0
    initial_path_length: float = 0.0
    initial_path_fraction: float = 0.0

    @property
    def clamp_rate(self):
        return self.clamps / self.evaluations if self.evaluations else 0.0


def _make_counts(counts):
    if not isinstance(counts, collections.abc.Mapping):
        raise InvalidArgumentError("pnt: counts must be a dict, not %r"
                                   % (counts,))
    c = _lib.RecorderCounts()
    unknown = set(counts) - {n for n, _ in c._fields_}
    if unknown:
        raise InvalidArgumentError("pnt: unknown counts %s for ABI %d" %
                                   (sorted(unknown, key=repr),
                                    _lib.ABI_VERSION))
    for name, _ in c._fields_:
        if name in counts:
            value = counts[name]
            setattr(c, name, _real(value, name) if "length" in name
                    else _uint(value, 64, name))
    return c


class _Owner:
    """Owns one C grid and frees it when the last reference goes: the Grid
    holds one until close(), every majorant view holds one for its life."""

    __slots__ = ("handle", "__weakref__")

    def __init__(self, handle):
        self.handle = handle

    def __del__(self):
        handle, self.handle = self.handle, None
        if handle is not None and handle.value and lib is not None:
            lib.pnt_grid_destroy(handle)


class Grid:
    """A pnt majorant grid. Create from keyword fields of :class:`GridDesc`
    (or ``desc=``), or with :meth:`load`. Frees itself when collected;
    :meth:`close` (or the end of a ``with`` block) closes it now: every
    later call on it raises InvalidArgumentError, and the C grid is freed at
    once, or, while :attr:`majorants` views of it exist, with the last of
    them. ``copy.copy``, ``copy.deepcopy`` and pickling make an independent
    grid (descriptor, majorants and pass count), never a second owner of the
    same C grid."""

    def __init__(self, desc=None, **fields):
        if desc is None:
            desc = GridDesc(**fields)
        elif not isinstance(desc, GridDesc):
            raise InvalidArgumentError("pnt: desc must be a pnt.GridDesc, "
                                       "not %r" % (desc,))
        elif fields:
            desc = dataclasses.replace(desc, **fields)
        handle = ctypes.c_void_p()
        check(lib.pnt_grid_create(ctypes.byref(desc._to_c()),
                                  ctypes.byref(handle)))
        self._owner = _Owner(handle)

    @classmethod
    def _adopt(cls, handle):
        self = cls.__new__(cls)
        self._owner = _Owner(handle)
        return self

    @classmethod
    def load(cls, path):
        """A new grid from a file written by :meth:`save`."""
        handle = ctypes.c_void_p()
        check(lib.pnt_grid_load(_path(path), ctypes.byref(handle)))
        return cls._adopt(handle)

    @classmethod
    def _from_bytes(cls, data):
        data = bytes(data)
        handle = ctypes.c_void_p()
        check(lib.pnt_grid_deserialize(data, len(data), ctypes.byref(handle)))
        return cls._adopt(handle)

    def _to_bytes(self):
        h = self._h()
        size = int(lib.pnt_grid_serialized_size(h))
        buf = ctypes.create_string_buffer(size)
        written = ctypes.c_uint64()
        check(lib.pnt_grid_serialize(h, buf, size, ctypes.byref(written)))
        return buf.raw[:written.value]

    def __copy__(self):
        return type(self)._from_bytes(self._to_bytes())

    def __deepcopy__(self, memo):
        return self.__copy__()

    def __reduce__(self):
        return (type(self)._from_bytes, (self._to_bytes(),))

    def close(self):
        self._owner = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _h(self):
        owner = getattr(self, "_owner", None)
        if owner is None:
            raise InvalidArgumentError("pnt: the grid was closed")
        return owner.handle

    def describe(self):
        """The grid's :class:`GridDesc`."""
        c = _lib.GridDesc()
        lib.pnt_grid_get_desc(self._h(), ctypes.byref(c))
        return GridDesc._from_c(c)

    @property
    def cell_count(self):
        return int(lib.pnt_grid_cell_count(self._h()))

    @property
    def pass_count(self):
        return int(lib.pnt_grid_pass_count(self._h()))

    @property
    def shape(self):
        """(res_z, res_y, res_x): NumPy order of the majorant array."""
        r = self.describe().resolution
        return (r[2], r[1], r[0])

    @property
    def majorants(self):
        """Read-only float32 view (no copy) of the grid's majorants, shape
        (res_z, res_y, res_x). It shares the grid's memory: it shows the new
        values after each pass boundary. It keeps the C grid alive, also
        after :meth:`close` (the values then stay as they were). Its buffer
        is a read-only memoryview, so NumPy refuses to make it or any view
        of it writable (setflags(write=True) raises ValueError)."""
        n = self.cell_count
        ptr = lib.pnt_grid_majorants(self._h())
        buf = (ctypes.c_float * n).from_address(ctypes.addressof(ptr.contents))
        buf._pnt_owner = self._owner           # the C grid outlives the view
        view = np.frombuffer(memoryview(buf).toreadonly(), dtype=np.float32)
        return view.reshape(self.shape)

    def _cell_view(self, ptr):
        """A read-only float32 view (no copy) of a per-cell array of the C
        grid, shaped like :attr:`majorants`, keeping the C grid alive."""
        n = self.cell_count
        buf = (ctypes.c_float * n).from_address(ctypes.addressof(ptr.contents))
        buf._pnt_owner = self._owner
        view = np.frombuffer(memoryview(buf).toreadonly(), dtype=np.float32)
        return view.reshape(self.shape)

    # ---- the learned control (residual ratio tracking; pnt_grid.h) -------
    def _need_control_api(self):
        if not _lib.HAS_CONTROL:
            raise UnsupportedVersionError(
                "pnt: this libpnt has no learned control (pnt_grid_enable_control)")

    def enable_control(self):
        """Gives the grid a learned per-cell control and floor
        (pnt_grid_enable_control): call it before the first pass of this
        process (no recorder exists on the Python side). A grid whose passes
        already ended (a warm start) gets a control without evidence
        (control and floor 0: ratio tracking) until passes teach it. Copies
        and pickles of the grid (serialisation) hold the majorants only,
        not the control."""
        self._need_control_api()
        check(lib.pnt_grid_enable_control(self._h()))

    @property
    def has_control(self):
        return bool(_lib.HAS_CONTROL and lib.pnt_grid_has_control(self._h()))

    @property
    def controls(self):
        """Read-only float32 view of the per-cell control density (shape as
        :attr:`majorants`), None without a control. Changes at pass
        boundaries only."""
        if not self.has_control:
            return None
        return self._cell_view(lib.pnt_grid_controls(self._h()))

    @property
    def floors(self):
        """Read-only float32 view of the per-cell learned lower bound of the
        density (0 <= floor <= control <= majorant), None without a
        control."""
        if not self.has_control:
            return None
        return self._cell_view(lib.pnt_grid_floors(self._h()))

    def residual_majorant(self, cell):
        """max(majorant - control, control - floor) of one cell (x fastest
        index): the rate of residual ratio tracking there."""
        self._need_control_api()
        cell = _uint(cell, 32, "cell")
        if cell >= self.cell_count:
            raise InvalidArgumentError("pnt: cell %d is outside the grid's %d cells"
                                       % (cell, self.cell_count))
        return float(lib.pnt_grid_residual_majorant(self._h(), cell))

    def end_pass_dense_control(self, max_density, seen_min, seen_sum,
                               seen_count, counts=None):
        """The dense pass boundary of a grid with a control
        (pnt_grid_end_pass_dense_control): the per-cell maximum as in
        :meth:`end_pass_dense`, plus the pass's control statistics per cell:
        seen_min the smallest valid density evaluated (anything, e.g. +inf,
        where seen_count is 0), seen_sum the sum of the evaluated densities
        each clamped to the cell's majorant, seen_count their number (all
        cell_count long, x fastest). Returns :class:`PassStats`."""
        self._need_control_api()
        a = _floats(max_density, "max_density")
        lo = _floats(seen_min, "seen_min")
        try:
            total = np.ascontiguousarray(seen_sum, dtype=np.float64).ravel()
            count = np.ascontiguousarray(seen_count).ravel()
        except (TypeError, ValueError) as e:
            raise InvalidArgumentError("pnt: control statistics: %s" % e) from None
        if count.dtype.kind not in "ui" or (count.size and count.min() < 0):
            raise InvalidArgumentError("pnt: seen_count must hold integers >= 0")
        count = count.astype(np.uint64)
        for what, arr in (("seen_min", lo), ("seen_sum", total),
                          ("seen_count", count)):
            if arr.size != a.size:
                raise InvalidArgumentError(
                    "pnt: %s has %d entries, max_density %d" % (what, arr.size, a.size))
        c = _make_counts({} if counts is None else counts)
        s = _lib.PassStats()
        check(lib.pnt_grid_end_pass_dense_control(
            self._h(), a.ctypes.data, None, None, lo.ctypes.data, total.ctypes.data,
            count.ctypes.data, a.size, ctypes.byref(c), ctypes.byref(s)))
        return PassStats(**{n: getattr(s, n) for n, _ in s._fields_})

    @property
    def initial_majorant(self):
        if _lib.HAS_INITIAL_MAJORANT:
            return float(lib.pnt_grid_initial_majorant(self._h()))
        return self.describe().initial_majorant

    def summary(self):
        s = _lib.GridSummary()
        lib.pnt_grid_summarize(self._h(), ctypes.byref(s))
        return {n: getattr(s, n) for n, _ in s._fields_}

    def set_majorants(self, values):
        a = _floats(values, "majorants")
        check(lib.pnt_grid_set_majorants(self._h(), a.ctypes.data, a.size))

    def fill(self, value):
        check(lib.pnt_grid_fill(self._h(), _real(value, "fill value",
                                                 float32=True)))

    def end_pass_dense(self, max_density, counts=None):
        """Ends a pass from a dense per-cell maximum-density array (any shape
        with cell_count float32-convertible entries, x fastest) and optional
        counts (dict: evaluations, clamps, invalid, dropped, and with ABI 1
        path_length, initial_path_length). Returns :class:`PassStats`."""
        a = _floats(max_density, "max_density")
        c = _make_counts({} if counts is None else counts)
        s = _lib.PassStats()
        check(lib.pnt_grid_end_pass_dense(self._h(), a.ctypes.data, a.size,
                                          ctypes.byref(c), ctypes.byref(s)))
        return PassStats(**{n: getattr(s, n) for n, _ in s._fields_})

    def save(self, path):
        """Saves atomically (the old file survives any failure)."""
        check(lib.pnt_grid_save(self._h(), _path(path)))

    def load_majorants(self, path):
        """Warm start: majorants + pass count from a file of the same box
        and resolution (MismatchError otherwise); this grid's policy stays."""
        check(lib.pnt_grid_load_majorants(self._h(), _path(path)))
