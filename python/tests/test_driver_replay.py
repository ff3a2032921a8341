# SPDX-License-Identifier: Apache-2.0
"""The Mitsuba helper's pass loop takes the C++ driver's decisions (issue 19).

pnt.driver.run is the loop behind mi.render with pnt_volpath
(pnt.mitsuba.progressive_render.drive); pnt::PassPlan is the plan of the
C++ ProgressiveDriver that pnt-render and the pbrt-v4 adapter run. Both are
fed the recorded statistics of tests/core/data/schedule_decisions.txt (the
51 cases of test_schedule_decisions.py): every step's kind (discovery,
warm-up, image), weight and probe points must be the same. The C++ side
runs in tests/cpp/driver_replay.cpp (libpnt_driver_replay.so, an extern
"C" entry built with the tests), found through PNT_DRIVER_REPLAY_LIB or
under build/*/tests/cpp/.
"""
import ctypes
import glob
import os

import pytest

from pnt import _lib
from pnt import driver
from pnt import schedule as sched
from pnt._structs import ScheduleDesc

from test_schedule_decisions import CASES, DESC, ROOT, _Integrator, _Sensor

needs_opaque = pytest.mark.skipif(not sched.AVAILABLE,
                                  reason="needs libpnt ABI 2 (opaque schedule)")


def _replay_library():
    path = os.environ.get("PNT_DRIVER_REPLAY_LIB")
    if not path:
        hits = glob.glob(os.path.join(ROOT, "build", "*", "tests", "cpp",
                                      "libpnt_driver_replay.so"))
        if not hits:
            pytest.skip("libpnt_driver_replay.so not built (the C++ tests' "
                        "target pnt_driver_replay); set PNT_DRIVER_REPLAY_LIB")
        path = max(hits, key=os.path.getmtime)
    lib = ctypes.CDLL(path)
    f = lib.pnt_test_plan_replay
    f.restype = ctypes.c_int
    f.argtypes = [ctypes.POINTER(ScheduleDesc), ctypes.c_uint64,
                  ctypes.c_uint32, ctypes.c_int,
                  ctypes.POINTER(_lib.PassStats),
                  ctypes.POINTER(ctypes.c_double), ctypes.c_size_t,
                  ctypes.c_char_p, ctypes.POINTER(ctypes.c_double),
                  ctypes.POINTER(ctypes.c_uint32),
                  ctypes.POINTER(ctypes.c_uint64)]
    return f


def cpp_plan(desc, image_passes, fixed_points, on, stats, samples):
    """The C++ PassPlan's (kind, weight, points) per step, and its
    learning-pass count."""
    replay = _replay_library()
    n = len(stats)
    d = ScheduleDesc()
    sched.lib.pnt_schedule_desc_init(ctypes.byref(d))
    for name, value in desc.items():
        setattr(d, name, value)
    c_stats = (_lib.PassStats * n)()
    for i, s in enumerate(stats):
        c_stats[i] = sched._c_stats(s)
    c_samples = (ctypes.c_double * n)(*samples)
    kinds = ctypes.create_string_buffer(n + 1)
    weights = (ctypes.c_double * n)()
    points = (ctypes.c_uint32 * n)()
    learning = ctypes.c_uint64()
    status = replay(ctypes.byref(d), image_passes, fixed_points, int(on),
                    c_stats, c_samples, n, kinds, weights, points,
                    ctypes.byref(learning))
    assert status == 0
    steps = [(kinds.raw[i:i + 1].decode(), weights[i], points[i])
             for i in range(n)]
    return steps, learning.value


def python_loop(desc, n, fixed_points, on, steps):
    """pnt.driver.run fed the recorded statistics in order; returns its
    history and plan."""
    plan = driver.PassPlan(on=on, image_passes=n, fixed_points=fixed_points,
                           **desc)
    spp = int(steps[0].samples)
    feed = list(steps)
    history = driver.run(plan, [spp] * n, lambda *a: None,
                         lambda: feed.pop(0).stats, discovery_samples=spp)
    return history, plan


@needs_opaque
@pytest.mark.parametrize("fixed_points", [0, 1, 3])
def test_python_loop_decides_as_the_cpp_driver(fixed_points):
    checked = 0
    for name, desc, n, steps in CASES:
        if n == 0:  # the loop renders a known number of image passes
            continue
        history, plan = python_loop(desc, n, fixed_points, True, steps)
        stats = [h.stats for h in history]
        samples = [h.samples for h in history]
        cpp, learning = cpp_plan(desc, n, fixed_points, True, stats, samples)
        py = [(h.kind, h.weight, h.points) for h in history]
        assert py == cpp, name
        assert plan.learning_passes == learning, name
        # and the recording's decisions: discovery rounds where it ran them,
        # the weights it gave
        assert [h.kind == "D" for h in history] == \
            [t.kind == "R" for t in steps[:len(history)]], name
        assert [h.weight for h in history if h.kind != "D"] == \
            [t.weight for t in steps[:len(history)] if t.kind == "P"], name
        checked += 1
    assert checked == 46


@needs_opaque
def test_plan_off_makes_every_pass_an_image_pass_in_both():
    name, desc, n, steps = next(c for c in CASES if c[2] > 0)
    history, plan = python_loop(desc, n, 1, False, steps)
    assert [h.kind for h in history] == ["I"] * n
    cpp, learning = cpp_plan(desc, n, 1, False, [h.stats for h in history],
                             [h.samples for h in history])
    assert [(h.kind, h.weight, h.points) for h in history] == cpp
    assert learning == plan.learning_passes == 0
    assert plan.schedule.passes == 0  # never fed


@needs_opaque
def test_mitsuba_helper_runs_the_driver_loop():
    """progressive_render.drive (mi.render's loop) on a stand-in integrator
    takes the C++ driver's decisions on every recorded case."""
    pytest.importorskip("mitsuba")
    from pnt.mitsuba import progressive_render as pr
    checked = 0
    for name, desc, n, steps in CASES:
        if n == 0:
            continue
        spp = int(steps[0].samples)
        integ = _Integrator(desc, steps)
        schedule = pr.new_schedule(integ, n)
        record = pr.RenderRecord(schedule=schedule)
        pr.drive(pr.Job(integ, None, _Sensor(), 0), [spp] * n, schedule,
                 record, discovery_spp=spp)
        h = record.history
        cpp, learning = cpp_plan(
            dict(desc, discovery_budget=schedule.desc["discovery_budget"]),
            n, 1, True, [r.stats for r in h], [r.samples for r in h])
        assert [(r.kind, r.weight, r.points) for r in h] == cpp, name
        assert integ.kinds == ["R" if r.kind == "D" else "P" for r in h]
        checked += 1
    assert checked == 46


def test_desc_fields_are_the_schedules():
    assert tuple(n for n, _ in ScheduleDesc._fields_) == DESC
