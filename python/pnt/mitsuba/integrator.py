# SPDX-License-Identifier: Apache-2.0
"""``pnt_volpath``: a progressive null-tracking volumetric path tracer.

A null-scattering volumetric path tracer for Mitsuba 3 written in Dr.Jit
(same code for llvm_* and cuda_* variants, unpolarised RGB/mono/spectral):

  * surfaces, BSDFs, emitters and medium interfaces as Mitsuba defines them
    (null BSDFs are passed through, ``si.target_medium`` switches media);
  * free flights by delta tracking, scattering decided per tentative
    collision with probability mean(sigma_t) / majorant and the null /
    real weights of null-scattering path integrals, so chromatic media work;
  * next-event estimation with multiple importance sampling (power
    heuristic) at surfaces and medium vertices; shadow rays by ratio
    tracking, or (``shadow_estimator="residual-ratio"``) by residual ratio
    tracking over the grid's learned per-cell control and floor
    (pnt_grid_enable_control): every density evaluation also goes into
    per-cell minimum / sum / count buffers (``dr.scatter_reduce``), and
    :meth:`end_pass` hands them to ``pnt.Grid.end_pass_dense_control``, which
    learns the next pass's control;
  * every majorant comes from pnt's piecewise-constant grid (dda.py), never
    from the medium: the density is the medium's own
    ``get_scattering_coefficients`` (max over channels of sigma_t), so any
    Mitsuba medium works, including a ``heterogeneous`` medium over a
    Python-defined volume with no known maximum;
  * a density above its cell's majorant is clamped (sigma_s and sigma_t
    scaled by majorant / density, the albedo kept) and its cell's maximum
    recorded with an atomic ``dr.scatter_reduce(Max)`` into a dense
    per-cell buffer; :meth:`end_pass` hands it to pnt's dense merge
    (``pnt.Grid.end_pass_dense``), which raises the cells for the next pass.

A pass is everything rendered between two :meth:`end_pass` calls (any number
of ``mi.render`` calls: the learned grid depends only on the set of
densities seen, max being order independent). Within a pass the grid is
fixed and every estimate is unbiased for the clamped medium. The grid box
defaults to the union of the boxes of the shapes that hold a medium (the
scene's box when a medium is not enclosed by a shape); space outside the
grid box is vacuum to this integrator, so media must lie inside it.

``mi.render(scene, spp=N)`` with this integrator is a whole progressive
render (discovery, warm-up, passes; progressive_render.py).

.. pluginparameters::

 * - max_depth
   - |int|
   - Longest path depth (-1: unbounded; 0: black, as volpath). Default -1.
 * - rr_depth
   - |int|
   - Depth at which Russian roulette starts (> 0). Default 5.
 * - hide_emitters
   - |bool|
   - Hide directly visible emitters. Default false.
 * - grid_resolution
   - |int|
   - Majorant grid cells per axis, in [1, 4096]. Default 16.
 * - initial_majorant, delta_absolute, delta_relative, max_majorant
   - |float|
   - pnt's raise policy (pnt_grid.h); defaults are the core's.
 * - progressive
   - |bool|
   - mi.render learns and averages passes (true, default) or renders one
     plain pass on the current grid (false).
 * - pass_spp
   - |int|
   - Samples per pixel of one pass (a pass boundary after each). Default 4.
 * - discovery_rounds, warmup, warmup_max_share
   - |int|, |bool|, |float|
   - The core's schedule (pnt_schedule.h); defaults are the core's.
 * - sweep_points
   - |int|
   - Density evaluations per grid cell of each medium's box in every
     discovery round (0: camera rays only). Default 1.
 * - shadow_estimator
   - |string|
   - "ratio" (default) or "residual-ratio" (over the learned control; the
     grid gets one when the integrator makes it, or on a warm start).

Every parameter is checked when the plugin is constructed (ValueError with
the plugin's message).
"""
import drjit as dr
import mitsuba as mi
import numpy as np

import pnt
from . import dda, params as _params, progressive_render, tracking

def _one(mask):
    """1 where mask is set, else 0 (a counter increment)."""
    return dr.select(mask, mi.UInt32(1), mi.UInt32(0))


def _no_counts():
    """Per-lane counters: (evaluations, clamps, invalid, path, init_path)."""
    return (mi.UInt32(0), mi.UInt32(0), mi.UInt32(0), mi.Float(0.0),
            mi.Float(0.0))


def _add(counts, more):
    return tuple(a + b for a, b in zip(counts, more))


def _mis(a, b):
    """Power heuristic weight of strategy a against b."""
    a2 = dr.square(a)
    return dr.detach(dr.select(a > 0, a2 / (a2 + dr.square(b)), 0))


class PntVolpathMixin:
    """The integrator's body; :func:`integrator_class` copies it into a
    subclass of the current variant's mi.SamplingIntegrator (nanobind
    types take one base only)."""

    def __init__(self, props):
        mi.SamplingIntegrator.__init__(self, props)
        params = _params.read(props)              # validated, or ValueError
        self.max_depth = 0xFFFFFFFF if params.max_depth < 0 else \
            params.max_depth
        self.rr_depth = params.rr_depth
        self.hide_emitters = params.hide_emitters
        self.grid_resolution = (params.grid_resolution,) * 3
        self.policy = params.policy
        self.progressive = params.progressive
        self.pass_spp = params.pass_spp
        self.schedule_settings = params.schedule
        self.sweep_points = params.sweep_points
        self.residual = params.shadow_estimator == "residual-ratio"
        self.discover = False
        self.grid = None
        self.last_render = None
        self._g = None
        self._uploaded = None
        self._scene_box = None
        self._schedule = None
        self._passes_rendered = 0
        self._in_base_render = False

    def to_string(self):
        return "PntVolpathIntegrator[max_depth=%d, rr_depth=%d, grid=%s]" % (
            self.max_depth, self.rr_depth,
            self.grid.describe() if self.grid is not None else
            "%s (not made yet)" % (self.grid_resolution,))

    # ---- grid and pass management (Python side, between kernels) --------
    def attach_grid(self, grid):
        """Uses an existing pnt.Grid (e.g. a warm start) from now on. The
        next render checks it against the scene's media box and resolution
        (pnt.MismatchError when they differ) and starts a new schedule. With
        residual-ratio shadow rays the grid gets a learned control if it
        has none (without evidence: ratio tracking until passes teach it)."""
        if self.residual and not grid.has_control:
            grid.enable_control()
        self.grid = grid
        self._g = None
        self._schedule = None

    def media_box(self, scene, sensor=None):
        """The grid box for a scene: the union of the bounding boxes of the
        shapes with an interior medium, padded by 1e-4 of its extent. An
        unbounded medium (a shape's exterior medium, or a sensor in a medium
        that no shape encloses) has no such box: ValueError naming it."""
        box = mi.ScalarBoundingBox3f()
        interiors = []
        for shape in scene.shapes():
            if shape.exterior_medium() is not None:
                raise ValueError(
                    "pnt_volpath: shape %r has an exterior medium, which is "
                    "unbounded; pnt's majorant grid covers a bounded box: put "
                    "the medium inside a closed shape (interior medium)"
                    % (shape.id() or shape.class_name()))
            if shape.interior_medium() is not None:
                interiors.append(shape.interior_medium())
                box.expand(shape.bbox())
        sensor_medium = None if sensor is None else sensor.get_medium()
        if sensor_medium is not None and not any(
                sensor_medium == m for m in interiors):
            raise ValueError(
                "pnt_volpath: the sensor sits in a medium that no shape "
                "encloses (unbounded); put it inside a closed shape")
        if not box.valid():
            box = scene.bbox()
        lo = np.array(box.min, dtype=np.float64)
        hi = np.array(box.max, dtype=np.float64)
        pad = 1e-4 * max(float(np.max(hi - lo)), 1e-3)
        return (tuple(np.float32(lo - pad).tolist()),
                tuple(np.float32(hi + pad).tolist()))

    def make_grid(self, scene, sensor=None):
        """A new grid with this plugin's resolution and policy over the
        media's box (:meth:`media_box`)."""
        lo, hi = self.media_box(scene, sensor)
        grid = pnt.Grid(box_min=lo, box_max=hi,
                        resolution=self.grid_resolution, **self.policy)
        if self.residual:
            grid.enable_control()
        return grid

    def prepare(self, scene, sensor=None):
        """Ties the grid to the scene: makes it on first use; afterwards the
        scene's media box and this plugin's resolution must be the grid's
        (an integrator reused for another scene, or a warm start from
        another scene's grid: pnt.MismatchError)."""
        lo, hi = self.media_box(scene, sensor)
        if self.grid is None:
            self.attach_grid(pnt.Grid(box_min=lo, box_max=hi,
                                      resolution=self.grid_resolution,
                                      **self.policy))
        d = self.grid.describe()
        if tuple(d.resolution) != self.grid_resolution or not (
                np.allclose(d.box_min, lo, rtol=1e-6, atol=1e-6) and
                np.allclose(d.box_max, hi, rtol=1e-6, atol=1e-6)):
            raise pnt.MismatchError(
                "pnt_volpath: the grid (box %s..%s, resolution %s) was not "
                "made for this scene (media box %s..%s, resolution %s); use a "
                "new integrator, or a grid learned on this scene" % (
                    tuple(d.box_min), tuple(d.box_max), tuple(d.resolution),
                    lo, hi, self.grid_resolution))
        return self._state()

    def _state(self):
        if self._g is None:
            d = self.grid.describe()
            self._g = dda.GridState(d.box_min, d.box_max, d.resolution,
                                    self.grid.initial_majorant)
            self._reset_buffers()
        if self._uploaded != self.grid.pass_count:
            g = self._g
            g.majorant = mi.Float(np.array(self.grid.majorants).ravel())
            dr.make_opaque(g.majorant)
            if self.residual:
                g.control = mi.Float(np.array(self.grid.controls).ravel())
                g.floor = mi.Float(np.array(self.grid.floors).ravel())
                g.rate = dr.maximum(g.majorant - g.control, g.control - g.floor)
                dr.make_opaque(g.control, g.floor, g.rate)
            self._uploaded = self.grid.pass_count
        return self._g

    def _reset_buffers(self):
        g = self._g
        g.max_density = dr.zeros(mi.Float, g.cell_count)
        self._counts = dr.zeros(mi.UInt64, 3)    # evaluations, clamps, invalid
        self._paths = dr.zeros(mi.Float64, 2)    # path, initial path
        dr.make_opaque(g.max_density, self._counts, self._paths)
        if self.residual:                        # the control's evidence
            g.seen_min = dr.full(mi.Float, dr.inf, g.cell_count)
            g.seen_sum = dr.zeros(mi.Float64, g.cell_count)
            g.seen_count = dr.zeros(mi.UInt32, g.cell_count)
            dr.make_opaque(g.seen_min, g.seen_sum, g.seen_count)

    def pass_counts(self):
        """The running pass's counters (evaluates pending kernels)."""
        c = self._counts.numpy()
        p = self._paths.numpy()
        return dict(evaluations=int(c[0]), clamps=int(c[1]), invalid=int(c[2]),
                    path_length=float(p[0]), initial_path_length=float(p[1]))

    def end_pass(self):
        """Pass boundary: merges the recorded maxima into the grid (pnt's
        dense merge) and returns its pnt.PassStats. Call it after the last
        mi.render of a pass."""
        if self._g is None:
            raise RuntimeError("pnt_volpath: end_pass before any render")
        counts = self.pass_counts()
        g = self._g
        if g.seen_min is not None:
            stats = self.grid.end_pass_dense_control(
                g.max_density.numpy(), g.seen_min.numpy(), g.seen_sum.numpy(),
                g.seen_count.numpy().astype(np.uint64), counts)
        else:
            stats = self.grid.end_pass_dense(g.max_density.numpy(), counts)
        self._reset_buffers()
        return stats

    def _record_counts(self, n_eval, n_clamp, n_bad, path, init_path):
        """Adds one ray's counters (once per ray, as pnt's trackers do)."""
        idx = mi.UInt32(0)
        for k, v in enumerate((n_eval, n_clamp, n_bad)):
            dr.scatter_reduce(dr.ReduceOp.Add, self._counts, mi.UInt64(v),
                              idx + k, mode=dr.ReduceMode.Local)
        for k, v in enumerate((path, init_path)):
            dr.scatter_reduce(dr.ReduceOp.Add, self._paths, mi.Float64(v),
                              idx + k, mode=dr.ReduceMode.Local)

    # ---- density: the medium's own coefficients, clamped and recorded ----
    @staticmethod
    def _interaction(medium, ray, t, active):
        """The medium interaction at ray(t) (geometry only)."""
        mei = dr.zeros(mi.MediumInteraction3f)
        mei.t = dr.select(active, t, 0)
        mei.p = ray(mei.t)
        mei.wi = -ray.d
        mei.sh_frame = mi.Frame3f(mei.wi)
        mei.time = ray.time
        mei.wavelengths = ray.wavelengths
        mei.medium = medium
        return mei

    def _coefficients(self, g, medium, ray, t, cell, maj, active,
                      support=True):
        """(mei, clamped, invalid) at ray(t) in cell: the medium's own
        coefficients, clamped to the cell's majorant, the excess recorded.
        Outside `support` (the medium's own box, as Mitsuba's media define
        it) the medium is empty: its volume is not evaluated there."""
        mei = self._interaction(medium, ray, t, active)
        sigma_s, _, sigma_t = medium.get_scattering_coefficients(
            mei, active & support)
        sigma_s = dr.select(support, sigma_s, 0.0)
        sigma_t = dr.select(support, sigma_t, 0.0)
        d = dr.max(sigma_t)
        # pnt's rule (pnt_recorder.h): NaN or negative densities are empty
        # space, +inf is clamped to the majorant; both count as invalid and
        # are never recorded. select(), not a product: NaN * 0 is NaN.
        finite = dr.all((sigma_t >= 0) & (sigma_t < dr.inf)) & \
            dr.all((sigma_s >= 0) & (sigma_s < dr.inf))
        infinite = active & (d == dr.inf)
        invalid = active & ~finite
        good = active & finite
        clamped = good & (d > maj)
        dr.scatter_reduce(dr.ReduceOp.Max, g.max_density, d, cell, clamped)
        if g.seen_min is not None:
            # The control's evidence (pnt_recorder_record_control): the
            # lowest density, from the lowest channel so that the learned
            # floor bounds every channel of a chromatic medium, and the sum
            # and count of the densities clamped to the majorant.
            dr.scatter_reduce(dr.ReduceOp.Min, g.seen_min, dr.min(sigma_t),
                              cell, good)
            dr.scatter_reduce(dr.ReduceOp.Add, g.seen_sum,
                              mi.Float64(dr.minimum(d, maj)), cell, good)
            dr.scatter_reduce(dr.ReduceOp.Add, g.seen_count, mi.UInt32(1),
                              cell, good)
        scale = dr.select(clamped, maj / d, 1.0)
        mei.sigma_s = dr.select(good, sigma_s * scale, 0.0)
        mei.sigma_t = dr.select(good, sigma_t * scale,
                                dr.select(infinite, maj, 0.0))
        mei.combined_extinction = mi.Spectrum(maj)
        mei.sigma_n = mei.combined_extinction - mei.sigma_t
        return mei, clamped, invalid

    def _density_fn(self, g, medium, ray):
        """The tracking loops' callback (tracking.py) for one ray. Mitsuba's
        media are empty outside their own box (``intersect_aabb``, e.g. a
        grid volume's extent), whatever their volume returns there."""
        hit, t_in, t_out = medium.intersect_aabb(ray)
        return lambda mask, t, cell, mu: self._coefficients(
            g, medium, ray, t, cell, mu, mask,
            hit & (t >= t_in) & (t <= t_out))

    # ---- the path tracer -------------------------------------------------
    def sample(self, scene, sampler, ray, medium=None, active=True):
        if self.grid is None:                 # a render() that bypassed ours
            self.prepare(scene)
        g = self._state()
        if self.max_depth == 0 and not self.discover:
            return mi.Spectrum(0.0), mi.Bool(False), []   # as volpath
        if self.discover:
            return self._discover(g, scene, sampler, ray, medium, active)
        return self._trace(g, scene, sampler, ray, medium, active)

    @dr.syntax
    def _trace(self, g, scene, sampler, ray, medium, active):
        ray = mi.Ray3f(ray)
        L = mi.Spectrum(0.0)
        beta = mi.Spectrum(1.0)
        eta = mi.Float(1.0)
        depth = mi.UInt32(0)
        active = mi.Bool(active)
        valid = mi.Bool(False)
        med = dr.zeros(mi.MediumPtr) if medium is None else mi.MediumPtr(medium)
        last = dr.zeros(mi.Interaction3f)
        last_pdf = mi.Float(1.0)
        specular = mi.Bool(True)
        cnt = _no_counts()
        while active:
            q = dr.minimum(dr.max(beta) * dr.square(eta), 0.99)
            rr = active & (depth > self.rr_depth)
            active &= ~rr | (sampler.next_1d(active) < q)
            beta[rr & active] = beta * dr.rcp(q)

            si = scene.ray_intersect(ray, active)
            in_med = active & (med != None)
            real, t_c, w, ev = tracking.delta_track(
                g, self._density_fn(g, med, ray), ray, si.t, sampler, in_med)
            cnt = _add(cnt, ev)
            beta[in_med] = beta * w
            depth[real] += 1
            active &= ~real | (depth < self.max_depth)
            real &= active
            collided = mi.Bool(real)

            # Medium vertex: next-event estimation, then the phase function.
            mei = self._interaction(med, ray, t_c, real)
            L_nee, ev, wo, phase_w, phase_pdf = self._medium_vertex(
                g, scene, sampler, mei, med, real)
            L += beta * L_nee
            cnt = _add(cnt, ev)
            real &= phase_pdf > 0
            beta[real] = beta * phase_w
            ray[real] = mei.spawn_ray(wo)
            last[real] = mei
            last_pdf[real] = phase_pdf
            specular[real] = False
            valid |= real

            # Surface (or escape) for the lanes without a real collision.
            surf = active & ~collided
            seen = surf & ~(self.hide_emitters & (depth == 0))
            L += beta * self._emission(scene, si, last, last_pdf, specular,
                                       seen)
            surf &= si.is_valid()
            L_nee, ev, bs, bsdf_w = self._surface_vertex(
                g, scene, sampler, si, ray, med, depth, surf)
            L += beta * L_nee
            cnt = _add(cnt, ev)
            surf &= (bs.pdf > 0) & dr.any(bsdf_w != 0)
            beta[surf] = beta * bsdf_w
            eta[surf] = eta * bs.eta
            ray[surf] = si.spawn_ray(si.to_world(bs.wo))
            solid = surf & ~mi.has_flag(bs.sampled_type, mi.BSDFFlags.Null)
            depth[solid] += 1
            last[solid] = si
            last_pdf[solid] = bs.pdf
            specular[solid] = mi.has_flag(bs.sampled_type, mi.BSDFFlags.Delta)
            valid |= solid
            cross = surf & si.is_medium_transition()
            med[cross] = si.target_medium(ray.d)
            active &= (surf & ~(solid & (depth >= self.max_depth))) | real
            active &= dr.any(beta != 0)

        self._record_counts(*cnt)
        return L, valid, []

    @staticmethod
    def _emission(scene, si, last, last_pdf, specular, active):
        """Emission where the path hits an emitter (or escapes to the
        environment), MIS-weighted against the last vertex's NEE."""
        emitter = si.emitter(scene)
        active = active & (emitter != None)     # not &=: no in-place change
        ds = mi.DirectionSample3f(scene, si, last)
        e_pdf = scene.pdf_emitter_direction(last, ds, active & ~specular)
        w = dr.select(specular, 1.0, _mis(last_pdf, e_pdf))
        return dr.select(active, w * emitter.eval(si, active), 0.0)

    def _medium_vertex(self, g, scene, sampler, mei, med, active):
        """NEE and phase-function sampling at real collisions: returns
        (L_nee, counters, wo, phase weight, phase pdf)."""
        phase_ctx = mi.PhaseFunctionContext(sampler)
        phase = mei.medium.phase_function()
        phase[~active] = dr.zeros(mi.PhaseFunctionPtr)
        L_nee, ev = self._nee_medium(g, scene, sampler, mei, phase, phase_ctx,
                                     med, active)
        wo, phase_w, phase_pdf = phase.sample(
            phase_ctx, mei, sampler.next_1d(active), sampler.next_2d(active),
            active)
        return L_nee, ev, wo, phase_w, dr.select(active, phase_pdf, 0.0)

    def _surface_vertex(self, g, scene, sampler, si, ray, med, depth, active):
        """NEE (smooth BSDFs) and BSDF sampling at surfaces: returns
        (L_nee, counters, BSDF sample, BSDF weight)."""
        ctx = mi.BSDFContext()
        bsdf = si.bsdf(ray)
        nee = active & mi.has_flag(bsdf.flags(), mi.BSDFFlags.Smooth) & \
            (depth + 1 < self.max_depth)
        L_nee, ev = self._nee_surface(g, scene, sampler, si, bsdf, ctx, med,
                                      nee)
        bs, bsdf_w = bsdf.sample(ctx, si, sampler.next_1d(active),
                                 sampler.next_2d(active), active)
        return L_nee, ev, bs, bsdf_w

    def _nee_medium(self, g, scene, sampler, mei, phase, phase_ctx, med,
                    active):
        ref = dr.zeros(mi.Interaction3f)
        ref[active] = mei
        ds, em = scene.sample_emitter_direction(ref, sampler.next_2d(active),
                                                False, active)
        active = active & (ds.pdf != 0)     # the caller's mask stays
        tr, ev = self._transmittance(g, scene, sampler, ref.spawn_ray_to(ds.p),
                                     med, active)
        val, pdf = phase.eval_pdf(phase_ctx, mei, ds.d, active)
        w = _mis(ds.pdf, dr.select(ds.delta, 0.0, pdf))
        return dr.select(active, em * tr * val * w, 0.0), ev

    def _nee_surface(self, g, scene, sampler, si, bsdf, ctx, med, active):
        ds, em = scene.sample_emitter_direction(si, sampler.next_2d(active),
                                                False, active)
        active = active & (ds.pdf != 0)     # the caller's mask stays
        m = mi.MediumPtr(med)
        cross = active & si.is_medium_transition()
        m[cross] = si.target_medium(ds.d)
        tr, ev = self._transmittance(g, scene, sampler, si.spawn_ray_to(ds.p),
                                     m, active)
        val, pdf = bsdf.eval_pdf(ctx, si, si.to_local(ds.d), active)
        w = _mis(ds.pdf, dr.select(ds.delta, 0.0, pdf))
        return dr.select(active, em * tr * val * w, 0.0), ev

    @dr.syntax
    def _transmittance(self, g, scene, sampler, ray, medium, active):
        """Ratio (or residual ratio) tracking along a shadow ray to
        ray.maxt, through null surfaces and medium transitions; blocked by
        any other surface."""
        ray = mi.Ray3f(ray)
        med = mi.MediumPtr(medium)
        active = mi.Bool(active)
        remaining = mi.Float(ray.maxt)
        tr = mi.Spectrum(1.0)
        cnt = _no_counts()
        while active:
            probe = mi.Ray3f(ray)
            probe.maxt = remaining
            si = scene.ray_intersect(probe, active)
            t_end = dr.minimum(si.t, remaining)
            in_med = active & (med != None)
            track = tracking.residual_track if self.residual else \
                tracking.ratio_track
            tr_seg, ev = track(
                g, self._density_fn(g, med, ray), ray, t_end, sampler, in_med)
            cnt = _add(cnt, ev)
            tr[in_med] = tr * tr_seg

            at_surface = active & si.is_valid() & (si.t < remaining)
            active &= at_surface
            bsdf = si.bsdf(ray)
            blocked = at_surface & ~mi.has_flag(bsdf.flags(), mi.BSDFFlags.Null)
            tr[blocked] = 0.0
            through = at_surface & ~blocked
            cross = through & si.is_medium_transition()
            med[cross] = si.target_medium(ray.d)
            remaining[through] = remaining - si.t
            ray[through] = si.spawn_ray(ray.d)
            active &= ~blocked & dr.any(tr != 0)
        return tr, cnt

    # ---- mi.render: progressive by itself (progressive_render.py) --------
    def render(self, scene, sensor=0, seed=0, spp=0, develop=True,
               evaluate=True):
        if self._in_base_render:
            # Re-entered through the C++ base's virtual dispatch (see
            # render_pass): this call is the plain one-pass render.
            return mi.SamplingIntegrator.render(self, scene, sensor, seed, spp,
                                                develop, evaluate)
        return progressive_render.render(self, scene, sensor, seed, spp,
                                         develop, evaluate)

    def render_pass(self, scene, sensor, seed, spp, develop=True,
                    evaluate=True):
        """One plain pass of Mitsuba's SamplingIntegrator.render (no
        learning, no pass boundary): the building block of render()."""
        self._in_base_render = True
        try:
            return mi.SamplingIntegrator.render(self, scene, sensor, seed, spp,
                                                develop, evaluate)
        finally:
            self._in_base_render = False

    # ---- discovery: a sweep of the media's cells -------------------------
    def sweep(self, scene, points_per_cell, seed, budget):
        """Evaluates every medium's density at jittered points of the grid
        cells its shape's box overlaps (points_per_cell each, at most
        `budget` points in all, spread uniformly when the cells need more),
        recording only (no estimate). Finds media the camera rays do not
        reach: outside the view, behind the camera, around a camera inside
        a medium. Returns the number of evaluations."""
        g = self._state()
        rng = np.random.default_rng(seed)
        lo_g, size = np.array(g.box_min), np.array(g.cell_size)
        res = np.array(g.res)
        total = 0
        media = [(s.interior_medium(), s.bbox()) for s in scene.shapes()
                 if s.interior_medium() is not None]
        share = max(1, budget // max(1, len(media)))
        for medium, box in media:
            c0 = np.clip(np.floor((np.array(box.min) - lo_g) / size), 0,
                         res - 1).astype(np.int64)
            c1 = np.clip(np.floor((np.array(box.max) - lo_g) / size), 0,
                         res - 1).astype(np.int64)
            counts = c1 - c0 + 1
            cells = int(np.prod(counts))
            n = cells * points_per_cell
            if n <= share:
                idx = np.repeat(np.arange(cells), points_per_cell)
                cz, rem = np.divmod(idx, counts[0] * counts[1])
                cy, cx = np.divmod(rem, counts[0])
                coords = np.stack([cx, cy, cz], axis=1) + c0
                p = lo_g + (coords + rng.random((n, 3))) * size
            else:
                n = share
                p = np.array(box.min) + rng.random((n, 3)) * \
                    (np.array(box.max) - np.array(box.min))
            cell = np.clip(np.floor((p - lo_g) / size), 0, res - 1)
            flat = (cell[:, 0] + res[0] * (cell[:, 1] + res[1] * cell[:, 2]))
            self._sweep_points(g, medium, p.astype(np.float32),
                               flat.astype(np.uint32))
            total += n
        return total

    def _sweep_points(self, g, medium, p, cells):
        n = len(cells)
        ray = mi.Ray3f(mi.Point3f(p[:, 0], p[:, 1], p[:, 2]),
                       mi.Vector3f(0, 0, 1))
        active = dr.full(mi.Bool, True, n)
        cell = mi.UInt32(cells)
        maj = dr.gather(mi.Float, g.majorant, cell)
        med = dr.full(mi.MediumPtr, medium, n)
        hit, t_in, t_out = med.intersect_aabb(ray)
        _, clamped, invalid = self._coefficients(
            g, med, ray, mi.Float(0.0), cell, maj, active,
            hit & (t_in <= 0) & (t_out >= 0))
        self._record_counts(_one(active), _one(clamped), _one(invalid),
                            mi.Float(0.0), mi.Float(0.0))

    # ---- discovery: probe-only walk of the camera rays -------------------
    @dr.syntax
    def _discover(self, g, scene, sampler, ray, medium, active):
        """Walks the camera ray through null surfaces and medium interfaces
        and evaluates the density once per visited grid segment (at a
        uniform point in it), recording only: no estimate, L = 0."""
        ray = mi.Ray3f(ray)
        med = dr.zeros(mi.MediumPtr) if medium is None else mi.MediumPtr(medium)
        active = mi.Bool(active)
        n_eval = mi.UInt32(0)
        n_clamp = mi.UInt32(0)
        path = mi.Float(0.0)
        init_path = mi.Float(0.0)
        while active:
            si = scene.ray_intersect(ray, active)
            in_med = active & (med != None)
            hit, t_in, t_out = med.intersect_aabb(ray)
            t, t_stop, c, step, t_next, t_delta, go = dda.walk_start(
                g, ray, 0.0, si.t, in_med)
            while go:
                idx = g.cell_index(c)
                maj = dr.gather(mi.Float, g.majorant, idx, go)
                t_seg = dr.minimum(dr.min(t_next), t_stop)
                t_p = t + sampler.next_1d(go) * (t_seg - t)
                _, clamped, _ = self._coefficients(
                    g, med, ray, t_p, idx, maj, go,
                    hit & (t_p >= t_in) & (t_p <= t_out))
                n_eval += _one(go)
                n_clamp += _one(clamped)
                length = (t_seg - t) * dr.norm(ray.d)
                path[go] += length
                init_path[go & (maj == g.initial)] += length
                t_n, c_n, t_next_n, inside = dda.walk_step(
                    g, t_stop, c, step, t_next, t_delta, go)
                t[go] = t_n
                c[go] = c_n
                t_next[go] = t_next_n
                go &= inside
            active &= si.is_valid()
            bsdf = si.bsdf(ray)
            active &= mi.has_flag(bsdf.flags(), mi.BSDFFlags.Null)
            cross = active & si.is_medium_transition()
            med[cross] = si.target_medium(ray.d)
            ray[active] = si.spawn_ray(ray.d)
        self._record_counts(n_eval, n_clamp, mi.UInt32(0), path, init_path)
        return mi.Spectrum(0.0), mi.Bool(False), []


_classes = {}


def integrator_class():
    """The PntVolpathIntegrator class for the current Mitsuba variant."""
    variant = mi.variant()
    if variant not in _classes:
        body = {k: v for k, v in vars(PntVolpathMixin).items()
                if k not in ("__dict__", "__weakref__")}
        body["__doc__"] = __doc__
        _classes[variant] = type("PntVolpathIntegrator",
                                 (mi.SamplingIntegrator,), body)
    return _classes[variant]


def register():
    """Registers ``pnt_volpath`` with Mitsuba for the current variant."""
    cls = integrator_class()
    mi.register_integrator("pnt_volpath", lambda props: cls(props))
