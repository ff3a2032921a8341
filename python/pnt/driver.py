# SPDX-License-Identifier: Apache-2.0
"""The progressive driver's pass loop, for renderers written in Python.

The C++ adapters run their passes with ``pnt::ProgressiveDriver``
(adapters/cpp/include/pnt/cpp/progressive_driver.hpp, its plan in
pass_plan.hpp): the pbrt-v4 adapter today, pnt-render next. Python cannot
call C++, so this module is that plan and loop over the same C components
the bindings already have: the core's schedule
(:class:`pnt.schedule.Schedule`) decides, the renderer's grid merges
(``pnt.Grid.end_pass`` / ``end_pass_dense``). Every step maps
one-to-one onto the C++ one, in the same order:

=====================================  =====================================
C++ (PassPlan / ProgressiveDriver)     here
=====================================  =====================================
``plan.Start(settings)``               ``PassPlan(...)``
``kind = BeginPass()``                 ``kind = plan.begin()``
``Weight(samples)``                    ``plan.weight(samples)``
``DiscoveryPoints()``                  ``plan.discovery_points()``
render the pass                        ``render(kind, samples, points, w)``
``EndPass(samples)``: merge, history,  ``stats = end_pass()``;
feed the schedule                      ``plan.end(stats, samples)``; history
``ResetPass()`` (cancelled)            ``plan.cancel()``
=====================================  =====================================

python/tests/test_driver_replay.py runs the C++ plan (through a small
extern "C" test library) and :func:`run` on the same recorded statistics
and checks that they take the same decisions.

One difference, Python's idiom: a schedule the core refuses raises
InvalidArgumentError here, where the C++ plan starts off.
"""
import dataclasses
import typing

from . import schedule as _schedule

DISCOVERY, WARMUP, IMAGE, NONE = "D", "W", "I", "-"


class PassPlan:
    """What the next pass is for (pass_plan.hpp's PassPlan).

    ``on`` False: every pass is an image pass and the schedule is never fed
    (the paper's method). ``fixed_points`` > 0: that many probe points per
    segment in every discovery round (0: the schedule's 2^r). ``schedule``:
    an existing :class:`pnt.schedule.Schedule` to go on with (a later render
    of the same integrator); else one is made for ``image_passes`` with the
    keyword arguments as its settings."""

    def __init__(self, on=True, image_passes=0, fixed_points=0,
                 schedule=None, **desc):
        self.schedule = (schedule if schedule is not None
                         else _schedule.Schedule(image_passes, **desc))
        self.on = bool(on)
        self.fixed_points = int(fixed_points)
        self.kind = NONE
        self.learning_passes = 0

    def begin(self):
        """Decides the next pass: DISCOVERY while the schedule discovers,
        WARMUP while its weight is 0, else IMAGE."""
        self.kind = IMAGE
        if self.on and self.schedule.discovering():
            self.kind = DISCOVERY
        elif self.on and self.schedule.pass_weight(1.0) == 0.0:
            self.kind = WARMUP
        if self.kind != IMAGE:
            self.learning_passes += 1
        return self.kind

    def weight(self, samples):
        """The current pass's weight: 0 for a discovery round or warm-up
        pass, else samples (fixed before the pass)."""
        return 0.0 if self.kind in (DISCOVERY, WARMUP) else float(samples)

    def discovery_points(self):
        """Probe points per initial-majorant segment now (0: none)."""
        if self.kind != DISCOVERY:
            return 0
        return (self.fixed_points if self.fixed_points > 0
                else self.schedule.discovery_points())

    def cancel(self):
        """A pass that was begun and never ended (PassPlan::Cancel): the
        next begin() decides the same kind again."""
        if self.kind in (DISCOVERY, WARMUP):
            self.learning_passes -= 1
        self.kind = NONE

    def end(self, stats, samples):
        """Feeds the pass's statistics: end_round after a discovery round,
        end_pass otherwise."""
        if self.on:
            if self.kind == DISCOVERY:
                self.schedule.end_round(stats)
            else:
                self.schedule.end_pass(stats, samples)
        self.kind = NONE


@dataclasses.dataclass
class PassRecord:
    """One pass as it ended (the C++ history's kind, stats and weight)."""
    kind: str
    stats: typing.Any
    samples: float
    weight: float
    points: int


def run(plan, image_sizes, render, end_pass, discovery_samples=1,
        on_pass=None, discovery_only=False):
    """The driver's loop until every size in ``image_sizes`` has entered the
    image (image pass k renders image_sizes[k] samples; warm-up passes
    render the size of the next image pass; discovery rounds
    ``discovery_samples``). ``render(kind, samples, points, weight)``
    renders one pass and returns what the caller wants back (an image);
    ``end_pass()`` merges it and returns its pnt.PassStats;
    ``on_pass(record, result)`` after each. ``discovery_only``: stop before
    the first pass that is not a discovery round. Returns the PassRecords."""
    history = []
    k = 0
    while k < len(image_sizes) or discovery_only:
        if discovery_only and not (plan.on and plan.schedule.discovering()):
            break
        kind = plan.begin()
        samples = discovery_samples if kind == DISCOVERY else image_sizes[k]
        weight = plan.weight(samples)
        points = plan.discovery_points()
        result = render(kind, samples, points, weight)
        stats = end_pass()
        plan.end(stats, samples)
        record = PassRecord(kind, stats, float(samples), weight, points)
        history.append(record)
        if on_pass is not None:
            on_pass(record, result)
        if kind == IMAGE:
            k += 1
    return history
