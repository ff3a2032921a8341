# SPDX-License-Identifier: Apache-2.0
"""ctypes mirrors of pnt's public structs, one layout per ABI version.

The fields follow the C headers member by member; python/tests/test_abi.py
compiles the repository's layout printer against the headers and checks
every offset and size here against it.
"""
import ctypes as _c


class GridDesc(_c.Structure):
    _fields_ = [("box_min", _c.c_float * 3), ("box_max", _c.c_float * 3),
                ("resolution", _c.c_uint32 * 3),
                ("initial_majorant", _c.c_float),
                ("delta_absolute", _c.c_float), ("delta_relative", _c.c_float),
                ("max_majorant", _c.c_float)]


class GridSummary(_c.Structure):
    _fields_ = [("min_majorant", _c.c_float), ("max_majorant", _c.c_float),
                ("mean_majorant", _c.c_double),
                ("majorant_integral", _c.c_double)]


_COUNTS_0 = [("evaluations", _c.c_uint64), ("clamps", _c.c_uint64),
             ("invalid", _c.c_uint64), ("dropped", _c.c_uint64)]
_STATS_0 = [("pass_index", _c.c_uint64), ("evaluations", _c.c_uint64),
            ("clamps", _c.c_uint64), ("invalid", _c.c_uint64),
            ("dropped", _c.c_uint64), ("cells_exceeded", _c.c_uint32),
            ("cells_raised", _c.c_uint32), ("max_excess", _c.c_float),
            ("max_excess_cell", _c.c_uint32)]
# ABI 1 appends the bias indicator's path lengths.
_COUNTS_1 = _COUNTS_0 + [("path_length", _c.c_double),
                         ("initial_path_length", _c.c_double)]
_STATS_1 = _STATS_0 + [("path_length", _c.c_double),
                       ("initial_path_length", _c.c_double),
                       ("initial_path_fraction", _c.c_double)]


# The ABIs this module has layouts for; pnt._lib refuses any other. ABI 2
# made pnt_schedule opaque (pnt.schedule binds its functions, no layout):
# its structs here are ABI 1's.
KNOWN_ABIS = (0, 1, 2)


class ScheduleDesc(_c.Structure):
    _fields_ = [("discovery_rounds", _c.c_uint32),
                ("discovery_budget", _c.c_double), ("warmup", _c.c_int),
                ("warmup_max_share", _c.c_double),
                ("settle_clamp_rate", _c.c_double),
                ("settle_fraction_change", _c.c_double)]


def layouts(abi_version):
    """(GridDesc, GridSummary, RecorderCounts, PassStats) for an ABI."""
    counts, stats = (_COUNTS_0, _STATS_0) if abi_version == 0 else \
        (_COUNTS_1, _STATS_1)
    rc = type("RecorderCounts", (_c.Structure,), {"_fields_": counts})
    ps = type("PassStats", (_c.Structure,), {"_fields_": stats})
    return GridDesc, GridSummary, rc, ps
