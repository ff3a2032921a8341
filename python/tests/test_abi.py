# SPDX-License-Identifier: Apache-2.0
"""The ctypes struct mirrors match the C headers the library was built from:
the repository's layout printer (tests/packaging/abi/abi_layout.c) is
compiled against include/ and every mirrored field's offset and size, and
every struct size, compared."""
import ctypes
import os
import shutil
import subprocess

import pytest

import pnt
from pnt import _lib, _structs

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
LAYOUT = os.path.join(ROOT, "tests", "packaging", "abi", "abi_layout.c")

MIRRORS = {"pnt_grid_desc": _lib.GridDesc,
           "pnt_grid_summary": _lib.GridSummary,
           "pnt_recorder_counts": _lib.RecorderCounts,
           "pnt_pass_stats": _lib.PassStats,
           "pnt_schedule_desc": _structs.ScheduleDesc}


@pytest.fixture(scope="module")
def layout(tmp_path_factory):
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if cc is None or not os.path.exists(LAYOUT):
        pytest.skip("needs a C compiler and the repository's layout printer")
    exe = tmp_path_factory.mktemp("abi") / "abi_layout"
    subprocess.run([cc, "-std=c11", "-I", os.path.join(ROOT, "include"),
                    LAYOUT, "-o", str(exe)], check=True)
    lines = subprocess.run([str(exe)], check=True, capture_output=True,
                           text=True).stdout.splitlines()
    return [ln.split() for ln in lines]


def test_abi_version_matches_the_headers(layout):
    version = [int(w[1]) for w in layout if w[0] == "abi_version"]
    assert version == [pnt.ABI_VERSION]


def test_struct_sizes_match(layout):
    for w in layout:
        if w[0] == "struct" and w[1] in MIRRORS:
            assert ctypes.sizeof(MIRRORS[w[1]]) == int(w[3]), w[1]


def test_every_c_field_is_mirrored_at_its_offset(layout):
    fields = [w for w in layout if w[0] == "field"
              and w[1].split(".")[0] in MIRRORS]
    assert fields
    for w in fields:
        struct, member = w[1].split(".")
        descriptor = getattr(MIRRORS[struct], member)
        assert (descriptor.offset, descriptor.size) == (int(w[3]), int(w[5])), \
            w[1]
