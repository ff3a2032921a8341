# SPDX-License-Identifier: Apache-2.0
"""Loads libpnt.so and declares the C functions the package calls (ctypes).

The shared library is the one this package's build installed into
``pnt/_core/lib`` (``pip install ./python``). ``PNT_LIBRARY`` may name
another libpnt.so (e.g. a developer's build tree); its ABI version is read
from the SONAME suffix (libpnt.so.N) and selects the struct layouts in
:mod:`pnt._structs`.
"""
import ctypes
import glob
import os
import re

from . import _structs as S

_HERE = os.path.dirname(os.path.abspath(__file__))


def _find_library():
    env = os.environ.get("PNT_LIBRARY")
    if env:
        return env
    hits = sorted(glob.glob(os.path.join(_HERE, "_core", "lib*", "libpnt.so.*")),
                  key=len)
    if not hits:
        raise ImportError("pnt: libpnt.so not found under %s/_core; install "
                          "the package with `pip install ./python`" % _HERE)
    return hits[0]


def _abi_version(path):
    match = re.search(r"libpnt\.so\.(\d+)", os.path.realpath(path)) or \
        re.search(r"libpnt\.so\.(\d+)", path)
    return int(match.group(1)) if match else 0


PATH = _find_library()
ABI_VERSION = _abi_version(PATH)
lib = ctypes.CDLL(PATH)
GridDesc, GridSummary, RecorderCounts, PassStats = S.layouts(ABI_VERSION)

_c = ctypes
_grid_p = _c.c_void_p
_signatures = {
    "pnt_version_string": (_c.c_char_p, []),
    "pnt_version_number": (_c.c_uint, []),
    "pnt_status_string": (_c.c_char_p, [_c.c_int]),
    "pnt_last_error_message": (_c.c_char_p, []),
    "pnt_clear_last_error": (None, []),
    "pnt_grid_desc_init": (None, [_c.POINTER(GridDesc)]),
    "pnt_grid_desc_validate": (_c.c_int, [_c.POINTER(GridDesc)]),
    "pnt_grid_create": (_c.c_int, [_c.POINTER(GridDesc), _c.POINTER(_grid_p)]),
    "pnt_grid_destroy": (None, [_grid_p]),
    "pnt_grid_get_desc": (None, [_grid_p, _c.POINTER(GridDesc)]),
    "pnt_grid_cell_count": (_c.c_uint32, [_grid_p]),
    "pnt_grid_pass_count": (_c.c_uint64, [_grid_p]),
    "pnt_grid_majorants": (_c.POINTER(_c.c_float), [_grid_p]),
    "pnt_grid_set_majorants": (_c.c_int, [_grid_p, _c.c_void_p, _c.c_uint64]),
    "pnt_grid_fill": (_c.c_int, [_grid_p, _c.c_float]),
    "pnt_grid_summarize": (None, [_grid_p, _c.POINTER(GridSummary)]),
    "pnt_grid_end_pass_dense": (_c.c_int, [_grid_p, _c.c_void_p, _c.c_uint64,
                                           _c.POINTER(RecorderCounts),
                                           _c.POINTER(PassStats)]),
    "pnt_grid_save": (_c.c_int, [_grid_p, _c.c_char_p]),
    "pnt_grid_load": (_c.c_int, [_c.c_char_p, _c.POINTER(_grid_p)]),
    "pnt_grid_load_majorants": (_c.c_int, [_grid_p, _c.c_char_p]),
}
for _name, (_res, _args) in _signatures.items():
    _fn = getattr(lib, _name)
    _fn.restype = _res
    _fn.argtypes = _args

# Optional (ABI 1): the grid's initial majorant.
HAS_INITIAL_MAJORANT = hasattr(lib, "pnt_grid_initial_majorant")
if HAS_INITIAL_MAJORANT:
    lib.pnt_grid_initial_majorant.restype = _c.c_float
    lib.pnt_grid_initial_majorant.argtypes = [_grid_p]
