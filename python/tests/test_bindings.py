# SPDX-License-Identifier: Apache-2.0
"""The ctypes bindings: errors as exceptions, zero-copy majorants, the dense
merge and its statistics, save/load."""
import ctypes
import os

import numpy as np
import pytest

import pnt
from pnt._lib import lib


def small_grid(**kw):
    fields = dict(box_min=(0, 0, 0), box_max=(2, 1, 1), resolution=(4, 3, 2),
                  initial_majorant=0.5, delta_absolute=0.25)
    fields.update(kw)
    return pnt.Grid(**fields)


def test_describe_round_trips_the_descriptor():
    g = small_grid(delta_relative=0.125, max_majorant=100.0)
    d = g.describe()
    assert d.box_max == (2.0, 1.0, 1.0)
    assert d.resolution == (4, 3, 2)
    assert d.initial_majorant == 0.5 and d.delta_relative == 0.125
    assert d.max_majorant == 100.0
    assert g.cell_count == 24 and g.shape == (2, 3, 4)
    assert g.initial_majorant == 0.5 and g.pass_count == 0


@pytest.mark.parametrize("bad, exc", [
    (dict(resolution=(0, 1, 1)), pnt.InvalidArgumentError),
    (dict(initial_majorant=-1.0), pnt.InvalidArgumentError),
    (dict(box_min=(0, 0, 0), box_max=(0, 1, 1)), pnt.InvalidArgumentError),
    (dict(initial_majorant=float("nan")), pnt.InvalidArgumentError),
    (dict(resolution=(4096, 4096, 4096)), pnt.TooLargeError),
])
def test_bad_descriptors_raise_with_the_library_message(bad, exc):
    with pytest.raises(exc) as info:
        small_grid(**bad)
    assert isinstance(info.value, pnt.PntError)
    # The message is the library's own (not only the status string).
    assert str(info.value).startswith("pnt: ")
    assert lib.pnt_last_error_message().decode() in str(info.value)
    assert info.value.status == exc.status


def test_majorants_are_a_read_only_view_without_copy():
    g = small_grid()
    view = g.majorants
    ptr = ctypes.cast(lib.pnt_grid_majorants(g._h()), ctypes.c_void_p).value
    assert view.__array_interface__["data"][0] == ptr
    assert view.dtype == np.float32 and view.shape == (2, 3, 4)
    with pytest.raises(ValueError):
        view[0, 0, 0] = 1.0
    seen = np.zeros(g.cell_count, np.float32)
    seen[7] = 3.0                      # cell 7 = x 3, y 1, z 0
    g.end_pass_dense(seen)
    assert view[0, 1, 3] == pytest.approx(3.25)   # the view sees the raise
    del g                              # the view keeps the grid alive
    assert view[0, 1, 3] == pytest.approx(3.25)


def test_end_pass_dense_statistics_and_bias_indicator():
    g = small_grid()
    seen = np.zeros(g.shape, np.float32)
    seen[1, 2, 3] = 2.0
    seen[0, 0, 0] = 0.25               # below the majorant: not exceeded
    seen[0, 0, 1] = np.nan             # invalid entry: skipped, counted
    counts = dict(evaluations=100, clamps=3, path_length=10.0,
                  initial_path_length=4.0)
    s = g.end_pass_dense(seen, counts)
    assert (s.pass_index, s.evaluations, s.clamps) == (0, 100, 3)
    assert s.cells_exceeded == 1 and s.cells_raised == 1
    assert s.max_excess == pytest.approx(1.5)
    assert s.max_excess_cell == 23 and s.invalid == 1
    assert s.clamp_rate == pytest.approx(0.03)
    if pnt.ABI_VERSION >= 1:
        assert s.initial_path_fraction == pytest.approx(0.4)
    assert g.pass_count == 1


def test_end_pass_dense_rejects_a_wrong_length_and_unknown_counts():
    g = small_grid()
    with pytest.raises(pnt.MismatchError, match="pnt: mismatch"):
        g.end_pass_dense(np.zeros(5, np.float32))
    with pytest.raises(pnt.InvalidArgumentError):
        g.end_pass_dense(np.zeros(24, np.float32), dict(bogus=1))
    assert g.pass_count == 0           # nothing changed on failure


def test_save_load_round_trip_and_warm_start(tmp_path):
    g = small_grid()
    seen = np.linspace(0, 3, g.cell_count, dtype=np.float32)
    g.end_pass_dense(seen)
    path = tmp_path / "grid.pntgrid"
    g.save(path)
    h = pnt.Grid.load(path)
    assert h.describe() == g.describe()
    assert h.pass_count == 1
    np.testing.assert_array_equal(h.majorants, g.majorants)
    w = small_grid(delta_absolute=1.0)     # same box/resolution, other policy
    w.load_majorants(path)
    np.testing.assert_array_equal(w.majorants, g.majorants)
    assert w.describe().delta_absolute == 1.0
    with pytest.raises(pnt.MismatchError):
        small_grid(resolution=(4, 3, 3)).load_majorants(path)


def test_io_errors_become_exceptions(tmp_path):
    with pytest.raises(pnt.PntIOError) as info:
        pnt.Grid.load(tmp_path / "missing.pntgrid")
    assert isinstance(info.value, OSError)
    bad = tmp_path / "corrupt.pntgrid"
    g = small_grid()
    g.save(bad)
    data = bytearray(bad.read_bytes())
    data[-10] ^= 0xFF                  # a majorant byte: the CRC catches it
    bad.write_bytes(bytes(data))
    with pytest.raises(pnt.CorruptDataError):
        pnt.Grid.load(bad)
    with pytest.raises(pnt.PntIOError):
        g.save(tmp_path / "no" / "such" / "dir" / "g.pntgrid")
    assert not os.path.exists(tmp_path / "no")


def test_set_majorants_and_fill_validate():
    g = small_grid()
    g.set_majorants(np.full(g.cell_count, 2.0))
    assert float(g.majorants.max()) == 2.0
    with pytest.raises(pnt.InvalidArgumentError):
        g.set_majorants(np.zeros(g.cell_count))
    with pytest.raises(pnt.InvalidArgumentError):
        g.fill(-1.0)
    g.fill(4.0)
    assert g.summary()["min_majorant"] == 4.0


def test_closed_grid_raises_instead_of_crashing():
    g = small_grid()
    g.close()
    g.close()
    with pytest.raises(pnt.InvalidArgumentError):
        g.describe()


def test_package_version_is_the_core_version():
    from importlib import metadata
    try:
        installed = metadata.version("pnt")
    except metadata.PackageNotFoundError:
        pytest.skip("the package is not installed (source tree run)")
    assert installed == pnt.__version__
    assert pnt.LIBRARY_PATH.endswith(".so.%d" % pnt.ABI_VERSION)


def test_descriptor_defaults_are_the_cores():
    d = pnt.GridDesc()
    g = pnt.Grid()
    assert g.describe() == d
    assert d.resolution == (64, 64, 64) and d.initial_majorant == \
        pytest.approx(0.01)


def test_every_status_of_the_library_has_its_exception():
    # A status the bindings do not know would raise the bare PntError: every
    # code up to the first the library calls "unknown status" has a class,
    # PNT_ERROR_CANCELLED (9) included.
    from pnt.errors import _BY_STATUS, check
    code = 1
    while lib.pnt_status_string(code).decode() != "unknown status":
        assert code in _BY_STATUS, "status %d (%s) has no exception class" % (
            code, lib.pnt_status_string(code).decode())
        with pytest.raises(_BY_STATUS[code]):
            check(code)
        code += 1
    assert code - 1 == max(_BY_STATUS)
    assert pnt.CancelledError.status == 9
