# SPDX-License-Identifier: Apache-2.0
"""The schedule's decisions on fixed pass statistics (issue 19).

tests/core/data/schedule_decisions.txt holds 51 sequences of discovery-round
and pass statistics with the decisions the C schedule took on them,
recorded before it became opaque (tests/core/schedule_decisions_gen.c;
replayed in C by Schedule.DecisionsEqualTheRecordedOnes). Here:

- pnt.schedule.Schedule (the ctypes binding of the opaque schedule) takes
  the same decisions, also when saved and loaded before every step;
- the Mitsuba helper (pnt.mitsuba.progressive_render: discover and
  run_passes, the code behind mi.render with pnt_volpath), fed the same
  statistics by a stand-in integrator, runs the same discovery rounds and
  gives every pass the same weight (0: warm-up) as a C schedule fed the same
  sequence directly, and as the recording: it has no warm-up rule of its own.
"""
import dataclasses
import math
import os

import pytest

import pnt
from pnt import schedule as sched

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(ROOT, "tests", "core", "data", "schedule_decisions.txt")
DESC = ("discovery_rounds", "discovery_budget", "warmup", "warmup_max_share",
        "settle_clamp_rate", "settle_fraction_change")


@dataclasses.dataclass
class Step:
    kind: str
    stats: pnt.PassStats
    samples: float
    discovering: bool
    points: int
    weight: float
    done: bool
    after: tuple  # rounds, passes, warmup, entered, entered_samples, warming


def _stats(evaluations, clamps, fraction):
    return pnt.PassStats(pass_index=0, evaluations=evaluations, clamps=clamps,
                         invalid=0, dropped=0, cells_exceeded=0,
                         cells_raised=0, max_excess=0.0, max_excess_cell=0,
                         path_length=1000.0,
                         initial_path_length=fraction * 1000.0,
                         initial_path_fraction=fraction)


def recorded_cases():
    cases = []
    with open(DATA) as f:
        for line in f:
            w = line.split()
            if not w or w[0] == "end":
                continue
            if w[0] == "case":
                desc = dict(zip(DESC, (int(w[2]), float(w[3]), int(w[4]),
                                       float(w[5]), float(w[6]),
                                       float(w[7]))))
                cases.append((w[1], desc, int(w[8]), []))
            elif w[0] == "step":
                assert w[6] == "|" and w[11] == "|", line
                cases[-1][3].append(Step(
                    kind=w[1], stats=_stats(int(w[2]), int(w[3]), float(w[4])),
                    samples=float(w[5]), discovering=bool(int(w[7])),
                    points=int(w[8]), weight=float(w[9]), done=bool(int(w[10])),
                    after=(int(w[12]), int(w[13]), int(w[14]), int(w[15]),
                           float(w[16]), bool(int(w[17])))))
    assert len(cases) == 51
    return cases


CASES = recorded_cases()
needs_opaque = pytest.mark.skipif(not sched.AVAILABLE,
                                  reason="needs libpnt ABI 2 (opaque schedule)")


def _state(s):
    return (s.rounds, s.passes, s.warmup_passes, s.entered_passes,
            s.entered_samples, s.warming)


@needs_opaque
@pytest.mark.parametrize("restore", [False, True])
def test_binding_decides_as_recorded(restore):
    for name, desc, n, steps in CASES:
        s = sched.Schedule(n, **desc)
        for k, t in enumerate(steps):
            if restore:
                s = sched.Schedule.load(s.save())
            at = "%s step %d" % (name, k)
            assert s.discovering() == t.discovering, at
            assert s.done() == t.done, at
            assert s.discovery_points() == t.points, at
            assert s.pass_weight(t.samples) == t.weight, at
            if t.kind == "R":
                s.end_round(t.stats)
            else:
                s.end_pass(t.stats, t.samples)
            assert _state(s) == t.after, at


@needs_opaque
def test_binding_save_load_refuses_damage():
    s = sched.Schedule(16, discovery_budget=1e6)
    s.end_round(_stats(100, 50, 0.9))
    state = s.save()
    assert state[:8] == b"PNTSCHED"
    assert sched.Schedule.load(state).rounds == 1
    with pytest.raises(pnt.CorruptDataError):
        sched.Schedule.load(state[:-1])
    with pytest.raises(pnt.CorruptDataError):
        sched.Schedule.load(state[:20] + bytes([state[20] ^ 1]) + state[21:])
    with pytest.raises(pnt.MismatchError):
        w = sched.Schedule(64, discovery_rounds=0)
        for _ in range(3):
            w.end_pass(_stats(100, 50, 0.9), 1)
        w.set_image_passes(16)  # cap 2 < the 3 warm-up passes done
    assert w.image_passes == 64


class _Grid:
    cell_count = 4096
    pass_count = 0


class _Film:
    def crop_size(self):
        return (1, 1)


class _Sensor:
    def film(self):
        return _Film()


class _Integrator:
    """What progressive_render needs of PntVolpathIntegrator: render_pass
    and end_pass, here handing out the recorded statistics in order."""

    def __init__(self, desc, steps):
        self.schedule_settings = dict(desc)
        self.grid = _Grid()
        self.sweep_points = 0
        self.pass_spp = 1
        self.discover = False
        self._passes_rendered = 0
        self._steps = list(steps)
        self.kinds = []

    def render_pass(self, scene, sensor, seed, spp, *args):
        self.kinds.append("R" if self.discover else "P")
        return 1.0

    def end_pass(self):
        t = self._steps.pop(0)
        assert t.kind == self.kinds[-1], "the helper ran a %s where the " \
            "schedule ran a %s" % (self.kinds[-1], t.kind)
        return t.stats


@needs_opaque
def test_mitsuba_helper_warmup_decisions_equal_the_c_schedules():
    pytest.importorskip("mitsuba")
    from pnt.mitsuba import progressive_render as pr
    checked = 0
    for name, desc, n, steps in CASES:
        if n == 0:  # the helper renders a known number of passes
            continue
        samples = {t.samples for t in steps}
        assert len(samples) == 1
        spp = int(samples.pop())
        integ = _Integrator(desc, steps)
        schedule = pr.new_schedule(integ, n)
        record = pr.RenderRecord(schedule=schedule)
        pr.discover(integ, None, _Sensor(), 0, schedule, record)
        pr.run_passes(integ, None, _Sensor(), 0, [spp] * n, schedule, record)
        # the C schedule on the same sequence, driven directly
        c = sched.Schedule(n, **desc)
        c_weights = []
        for t in steps:
            if t.kind == "R":
                assert c.discovering(), name
                c.end_round(t.stats)
            else:
                assert not c.discovering(), name
                c_weights.append(c.pass_weight(t.samples))
                c.end_pass(t.stats, t.samples)
        recorded = [t.weight for t in steps if t.kind == "P"]
        assert integ.kinds == [t.kind for t in steps], name
        assert record.weights == c_weights == recorded, name
        assert len(record.discovery) == c.rounds, name
        assert not integ._steps, name
        checked += 1
    assert checked == 46
