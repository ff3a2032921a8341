# SPDX-License-Identifier: Apache-2.0
"""The majorant grid: create/describe, NumPy view, dense pass merge, I/O.

Threading: like the C grid, a Grid is read-only during a pass (any thread
may read ``majorants``); ``end_pass_dense``, ``set_majorants``, ``fill`` and
``load_majorants`` change it and must not overlap any other use.
"""
import ctypes
import dataclasses
import os

import numpy as np

from . import _lib
from ._lib import lib
from .errors import check, InvalidArgumentError

_DESC_KEYS = ("box_min", "box_max", "resolution", "initial_majorant",
              "delta_absolute", "delta_relative", "max_majorant")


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
            if key in ("box_min", "box_max", "resolution"):
                if len(value) != 3:
                    raise InvalidArgumentError("pnt: %s needs 3 values" % key)
                for i in range(3):
                    getattr(c, key)[i] = value[i]
            else:
                setattr(c, key, value)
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
    c = _lib.RecorderCounts()
    for name, _ in c._fields_:
        if name in counts:
            value = counts[name]
            setattr(c, name, float(value) if "length" in name else int(value))
    unknown = set(counts) - {n for n, _ in c._fields_}
    if unknown:
        raise InvalidArgumentError("pnt: unknown counts %s for ABI %d" %
                                   (sorted(unknown), _lib.ABI_VERSION))
    return c


class Grid:
    """A pnt majorant grid. Create from keyword fields of :class:`GridDesc`
    (or ``desc=``), or with :meth:`load`. Frees itself when collected;
    :meth:`close` frees it now."""

    def __init__(self, desc=None, **fields):
        if desc is None:
            desc = GridDesc(**fields)
        elif fields:
            desc = dataclasses.replace(desc, **fields)
        handle = ctypes.c_void_p()
        check(lib.pnt_grid_create(ctypes.byref(desc._to_c()),
                                  ctypes.byref(handle)))
        self._handle = handle

    @classmethod
    def _adopt(cls, handle):
        self = cls.__new__(cls)
        self._handle = handle
        return self

    @classmethod
    def load(cls, path):
        """A new grid from a file written by :meth:`save`."""
        handle = ctypes.c_void_p()
        check(lib.pnt_grid_load(os.fsencode(path), ctypes.byref(handle)))
        return cls._adopt(handle)

    def close(self):
        if getattr(self, "_handle", None) and self._handle.value:
            lib.pnt_grid_destroy(self._handle)
            self._handle = ctypes.c_void_p()

    __del__ = close

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _h(self):
        if not self._handle.value:
            raise InvalidArgumentError("pnt: the grid was closed")
        return self._handle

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
        values after each pass boundary and keeps the grid alive."""
        n = self.cell_count
        ptr = lib.pnt_grid_majorants(self._h())
        buf = (ctypes.c_float * n).from_address(ctypes.addressof(ptr.contents))
        view = np.frombuffer(buf, dtype=np.float32).reshape(self.shape)
        view.flags.writeable = False
        return _View(view, self)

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
        a = np.ascontiguousarray(values, dtype=np.float32).ravel()
        check(lib.pnt_grid_set_majorants(self._h(), a.ctypes.data, a.size))

    def fill(self, value):
        check(lib.pnt_grid_fill(self._h(), float(value)))

    def end_pass_dense(self, max_density, counts=None):
        """Ends a pass from a dense per-cell maximum-density array (any shape
        with cell_count float32-convertible entries, x fastest) and optional
        counts (dict: evaluations, clamps, invalid, dropped, and with ABI 1
        path_length, initial_path_length). Returns :class:`PassStats`."""
        a = np.ascontiguousarray(max_density, dtype=np.float32).ravel()
        c = _make_counts(counts or {})
        s = _lib.PassStats()
        check(lib.pnt_grid_end_pass_dense(self._h(), a.ctypes.data, a.size,
                                          ctypes.byref(c), ctypes.byref(s)))
        return PassStats(**{n: getattr(s, n) for n, _ in s._fields_})

    def save(self, path):
        """Saves atomically (the old file survives any failure)."""
        check(lib.pnt_grid_save(self._h(), os.fsencode(path)))

    def load_majorants(self, path):
        """Warm start: majorants + pass count from a file of the same box
        and resolution (MismatchError otherwise); this grid's policy stays."""
        check(lib.pnt_grid_load_majorants(self._h(), os.fsencode(path)))



class _View(np.ndarray):
    """An ndarray view that holds a reference to its grid."""

    def __new__(cls, array, grid):
        obj = array.view(cls)
        obj._grid = grid
        return obj

    def __array_finalize__(self, obj):
        self._grid = getattr(obj, "_grid", None)
