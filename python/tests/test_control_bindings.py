# SPDX-License-Identifier: Apache-2.0
"""The ctypes bindings of the learned control (pnt_grid_enable_control and
friends): zero-copy read-only views, the dense control pass boundary, and
bad input as exceptions that change nothing."""
import ctypes

import numpy as np
import pytest

import pnt
from pnt._lib import lib


def control_grid():
    g = pnt.Grid(box_min=(0, 0, 0), box_max=(2, 1, 1), resolution=(4, 3, 2),
                 initial_majorant=0.5, delta_absolute=0.25)
    assert not g.has_control and g.controls is None and g.floors is None
    g.enable_control()
    g.enable_control()                    # again: a no-op
    assert g.has_control
    return g


def empty_pass(n):
    return (np.zeros(n, np.float32), np.full(n, np.inf, np.float32),
            np.zeros(n), np.zeros(n, np.uint64))


def test_controls_and_floors_are_read_only_views_that_learn():
    g = control_grid()
    n = g.cell_count
    controls, floors = g.controls, g.floors
    ptr = ctypes.cast(lib.pnt_grid_controls(g._h()), ctypes.c_void_p).value
    assert controls.__array_interface__["data"][0] == ptr
    assert controls.shape == floors.shape == g.majorants.shape == (2, 3, 4)
    with pytest.raises(ValueError):
        controls[0, 0, 0] = 1.0
    assert not controls.any() and not floors.any()   # no evidence: ratio tracking
    assert g.residual_majorant(0) == pytest.approx(0.5)
    mx, lo, total, count = empty_pass(n)
    lo[5], total[5], count[5] = 0.3, 4 * 0.4, 4        # cell 5: densities 0.3..0.5
    s = g.end_pass_dense_control(mx, lo, total, count, dict(evaluations=4))
    assert s.evaluations == 4 and g.pass_count == 1
    c, f, m = controls.ravel()[5], floors.ravel()[5], g.majorants.ravel()[5]
    assert 0 < f <= c <= m
    assert c == pytest.approx(0.4)                   # the mean of what it saw
    assert f == pytest.approx(0.3 - 0.25)            # lowest - delta_absolute
    assert g.residual_majorant(5) == pytest.approx(max(m - c, c - f))
    assert controls.ravel()[4] == 0.0                # never evaluated


def test_dense_boundaries_refuse_the_wrong_grid_or_arrays():
    g = control_grid()
    n = g.cell_count
    mx, lo, total, count = empty_pass(n)
    with pytest.raises(pnt.InvalidArgumentError, match="control"):
        g.end_pass_dense(mx)                  # would drop the undershoots
    with pytest.raises(pnt.InvalidArgumentError):
        g.end_pass_dense_control(mx, lo[:-1], total, count)
    with pytest.raises(pnt.InvalidArgumentError):
        g.end_pass_dense_control(mx, lo, total, -np.ones(n, np.int64))
    bad = lo.copy()
    count[2], bad[2] = 1, -1.0                # a counted cell's minimum < 0
    with pytest.raises(pnt.InvalidArgumentError):
        g.end_pass_dense_control(mx, bad, total, count)
    with pytest.raises(pnt.InvalidArgumentError):
        g.residual_majorant(n)
    assert g.pass_count == 0                  # nothing changed
    plain = pnt.Grid(resolution=(2, 2, 2))
    with pytest.raises(pnt.InvalidArgumentError, match="control"):
        plain.end_pass_dense_control(*empty_pass(plain.cell_count))
    assert plain.residual_majorant(0) == pytest.approx(plain.initial_majorant)
