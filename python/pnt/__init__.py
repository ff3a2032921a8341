# SPDX-License-Identifier: Apache-2.0
"""pnt: progressive null-tracking majorant grids for Python.

A ctypes layer over the C core (libpnt.so, built and shipped by this
package): :class:`Grid` (create/describe, a zero-copy NumPy view of the
majorants, the dense pass-boundary merge, save/load) and the status codes
as exceptions. The Mitsuba 3 integrator lives in :mod:`pnt.mitsuba`.
"""
from ._lib import ABI_VERSION, PATH as LIBRARY_PATH, lib as _clib
from .errors import (PntError, InvalidArgumentError, OutOfMemoryError,
                     TooLargeError, PntIOError, CorruptDataError,
                     UnsupportedVersionError, MismatchError, OutOfRangeError,
                     CancelledError)
from .grid import Grid, GridDesc, PassStats

__version__ = _clib.pnt_version_string().decode()

__all__ = ["Grid", "GridDesc", "PassStats", "PntError",
           "InvalidArgumentError", "OutOfMemoryError", "TooLargeError",
           "PntIOError", "CorruptDataError", "UnsupportedVersionError",
           "MismatchError", "OutOfRangeError", "CancelledError",
           "ABI_VERSION", "LIBRARY_PATH"]
