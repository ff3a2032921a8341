# SPDX-License-Identifier: Apache-2.0
"""``mi.render`` with pnt_volpath: the whole progressive render in one call.

``mi.render(scene, spp=N)`` (or an XML scene whose integrator is
pnt_volpath) runs, inside the integrator's ``render``, the progressive
driver's loop (``pnt.driver``: the steps of the C++ ``pnt::ProgressiveDriver``
that pnt-render and the pbrt-v4 adapter run, one for one, over the core's
schedule ``pnt.schedule.Schedule``):

1. discovery rounds while the schedule asks for them: each round walks the
   camera rays at 1 spp (one recorded-only density evaluation per grid
   segment) and sweeps the cells of every
   medium's box (``sweep_points`` jittered points per cell, at most one per
   pixel in all), then ends a pass. The sweep finds what the camera rays do
   not: media outside the view, behind the camera or around it;
2. passes of ``pass_spp`` samples per pixel, each ended with the dense merge
   that raises the exceeded cells; the schedule's warm-up rule keeps the
   first passes out of the image until the grid has settled (a prefix,
   bounded by ``warmup_max_share``; each decision uses only earlier passes);
3. the image is the sample-weighted average of the passes that entered:
   exactly N samples per pixel, as stock ``mi.render`` gives.

A later ``mi.render`` with the same integrator continues learning: the grid
and the schedule carry over (no second discovery, no second warm-up once
settled), because the grid only gets closer to the density and every pass
stays exact for its grid; its passes use new random streams. The grid is
tied to the scene it was made for (``prepare``: another scene's media box
raises pnt.MismatchError). ``progressive=false`` renders one plain pass on
the current grid (no boundary). ``develop=False`` (Mitsuba's film-only path)
renders one plain pass too.
"""
import dataclasses
import typing

import drjit as dr
import mitsuba as mi

from pnt import driver as _driver
from pnt import schedule as _schedule

# Discovery rounds use their own seed range, apart from the passes'.
_DISCOVERY_SEED = 60000
# The sweep of one discovery round evaluates at most this many densities
# per sample of one pass (pixels x pass_spp): a few passes' worth of
# tentative collisions, whatever the grid's cell count.
_SWEEP_SAMPLES = 8


@dataclasses.dataclass
class RenderRecord:
    """What one progressive mi.render did (integrator.last_render)."""
    discovery: list = dataclasses.field(default_factory=list)  # PassStats
    passes: list = dataclasses.field(default_factory=list)     # PassStats
    weights: list = dataclasses.field(default_factory=list)    # 0: warm-up
    sweep_evaluations: int = 0
    schedule: typing.Any = None
    history: list = dataclasses.field(default_factory=list)  # PassRecord


def seed_of(seed, index):
    """Disjoint seed ranges per base seed: renders with different seeds
    never share a pass's random sequence."""
    return (int(seed) * 65536 + int(index)) & 0xFFFFFFFF


def pass_sizes(spp, pass_spp):
    """spp split into passes of pass_spp (the last one smaller)."""
    sizes = [pass_spp] * (spp // pass_spp)
    if spp % pass_spp:
        sizes.append(spp % pass_spp)
    return sizes


def _sensor(scene, sensor):
    return scene.sensors()[sensor] if isinstance(sensor, int) else sensor


def plan_for(integrator, schedule):
    """The driver's plan over `schedule` (python/pnt/driver.py, the C++
    ProgressiveDriver's steps): one recorded-only probe point per segment
    in every discovery round (the walk's, as the pbrt-v4 adapter's
    default)."""
    return _driver.PassPlan(schedule=schedule, fixed_points=1)


@dataclasses.dataclass
class Job:
    """What a render renders: the integrator, scene, sensor and base seed."""
    integrator: typing.Any
    scene: typing.Any
    sensor: typing.Any = 0
    seed: int = 0


def drive(job, sizes, schedule, record, discovery_spp=1, on_pass=None,
          discovery_only=False):
    """The progressive driver's loop (pnt.driver.run) with pnt_volpath's
    passes: a discovery round walks the camera rays at discovery_spp and
    sweeps the media's cells (module docstring), a pass renders sizes[k]
    spp; each ends with the integrator's dense merge, then feeds the
    schedule. Their PassStats go to record (discovery, or passes and
    weights). on_pass(index, image, stats, weight) after each pass that is
    not a discovery round. Returns the sample-weighted mean of the passes
    that entered (None if none did)."""
    integrator, scene = job.integrator, job.scene
    sensor, seed = job.sensor, job.seed
    film = _sensor(scene, sensor).film()
    pixels = int(film.crop_size()[0]) * int(film.crop_size()[1])
    acc = {"image": None, "total": 0.0}

    def render_step(kind, samples, points, weight):
        if kind == _driver.DISCOVERY:
            r = schedule.rounds
            integrator.discover = True
            try:
                integrator.render_pass(scene, sensor,
                                       seed_of(seed, _DISCOVERY_SEED + r),
                                       samples)
            finally:
                integrator.discover = False
            if integrator.sweep_points > 0:
                record.sweep_evaluations += integrator.sweep(
                    scene, integrator.sweep_points,
                    seed_of(seed, _DISCOVERY_SEED + 1000 + r),
                    _SWEEP_SAMPLES * pixels * integrator.pass_spp)
            return None
        index = integrator._passes_rendered
        integrator._passes_rendered += 1
        return integrator.render_pass(scene, sensor, seed_of(seed, index),
                                      samples)

    def keep(rec, img):
        record.history.append(rec)
        if rec.kind == _driver.DISCOVERY:
            record.discovery.append(rec.stats)
            return
        record.passes.append(rec.stats)
        record.weights.append(rec.weight)
        if on_pass is not None:
            on_pass(len(record.passes) - 1, img, rec.stats, rec.weight)
        if rec.weight > 0:
            w = rec.weight
            acc["image"] = (img * w if acc["image"] is None
                            else acc["image"] + img * w)
            acc["total"] += w
            dr.eval(acc["image"])

    _driver.run(plan_for(integrator, schedule), sizes, render_step,
                integrator.end_pass, discovery_spp, keep, discovery_only)
    return None if acc["image"] is None else acc["image"] / acc["total"]


def discover(integrator, scene, sensor, seed, schedule, record, spp=1):
    """Discovery rounds only, while the schedule asks for them: the
    driver's loop up to its first pass that is not a round."""
    drive(Job(integrator, scene, sensor, seed), [], schedule, record, spp,
          discovery_only=True)


def new_schedule(integrator, passes, **overrides):
    """The core schedule for `passes` image passes with the integrator's
    settings (overrides win); the discovery budget is pnt-render's, 16
    evaluations per grid cell; a grid that has learned already (a warm
    start) gets no discovery."""
    settings = dict(integrator.schedule_settings)
    settings.update(overrides)
    settings.setdefault("discovery_budget", 16.0 * integrator.grid.cell_count)
    if integrator.grid.pass_count > 0:
        settings["discovery_rounds"] = 0
    return _schedule.Schedule(passes, **settings)


def run_passes(integrator, scene, sensor, seed, sizes, schedule, record,
               on_pass=None):
    """The driver's loop until every size has entered the image (discovery
    rounds first if the schedule still asks for them, warm-up passes on
    top); returns the sample-weighted mean of the entered passes.
    on_pass(index, image, stats, weight) after each pass."""
    return drive(Job(integrator, scene, sensor, seed), sizes, schedule,
                 record, on_pass=on_pass)


def render(integrator, scene, sensor=0, seed=0, spp=0, develop=True,
           evaluate=True):
    """The integrator's render() (module docstring). Returns the image."""
    sensor_obj = _sensor(scene, sensor)
    integrator.prepare(scene, sensor_obj)
    if spp == 0:
        spp = int(sensor_obj.sampler().sample_count())
    if not integrator.progressive or not develop:
        return integrator.render_pass(scene, sensor, seed, spp, develop,
                                      evaluate)
    sizes = pass_sizes(spp, integrator.pass_spp)
    if integrator._schedule is None:
        integrator._schedule = new_schedule(integrator, len(sizes))
    record = RenderRecord(schedule=integrator._schedule)
    integrator.last_render = record
    return drive(Job(integrator, scene, sensor, seed), sizes,
                 integrator._schedule, record)
