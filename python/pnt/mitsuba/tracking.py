# SPDX-License-Identifier: Apache-2.0
"""Delta tracking and ratio tracking over pnt's majorant grid, in Dr.Jit.

Both walk one ray's grid cells with the DDA of dda.py: a cheap inner loop
(_march) spends an exponential optical depth tau cell by cell (majorant, or
residual rate, x length) up to the next tentative collision, where the
density is evaluated once; null collisions stay inside the tracking loop with the DDA state
kept, so the caller's path loop only sees real events and surfaces. The density at a
tentative collision comes from ``coefficients(mask, t, cell, majorant)``
(the integrator's clamp-and-record of the medium's own coefficients), which
returns a MediumInteraction3f with the clamped sigma_s, sigma_t and
sigma_n = majorant - sigma_t, plus the clamped and invalid masks.

Counters, per lane: [evaluations, clamps, invalid] (UInt32) and
[path, initial_path] (Float): the walked majorant path, and its part in
cells still at the grid's initial majorant (the bias indicator).
"""
import drjit as dr
import mitsuba as mi

from . import dda


def _one(mask):
    return dr.select(mask, mi.UInt32(1), mi.UInt32(0))


def _exp_sample(sampler, mask):
    return -dr.log(1.0 - sampler.next_1d(mask))


@dr.syntax
def _march(g, rates, walk, t, c, t_next, tau, go, control=None):
    """Spends optical depth tau cell by cell from parameter t at each cell's
    rate (no density evaluation: a cheap loop): rates is g.majorant for
    delta and ratio tracking, g.rate (max(majorant - control, control -
    floor)) for residual tracking; a cell of rate 0 is crossed without a
    point. Returns (hit, t_c, cell, rate, t, c, t_next, path, init_path,
    control_depth): hit lanes stopped at a tentative collision t_c in cell
    (of that rate) and keep that cell's DDA state; the others left the
    walk. path / init_path: walked majorant path up to the stop;
    control_depth: sum(control x length) over the walked pieces when
    control (g.control) is given, else 0. walk = (speed, t_stop, step,
    t_delta), fixed per ray."""
    speed, t_stop, step, t_delta = walk
    hit = mi.Bool(False)
    t_c = mi.Float(dr.inf)
    cell = mi.UInt32(0)
    rate_hit = mi.Float(1.0)
    path, init_path = mi.Float(0.0), mi.Float(0.0)
    depth = mi.Float(0.0)
    tau = mi.Float(tau)
    go = mi.Bool(go)
    while go:
        idx = g.cell_index(c)
        rate = dr.gather(mi.Float, rates, idx, go)
        mu = rate
        if dr.hint(rates is not g.majorant, mode='scalar'):
            mu = dr.gather(mi.Float, g.majorant, idx, go)
        t_seg = dr.minimum(dr.min(t_next), t_stop)
        t_here = dr.select(rate > 0, t + tau / (rate * speed), dr.inf)
        here = go & (t_here < t_seg)
        used = dr.select(here, t_here - t, t_seg - t) * speed
        path[go] += used
        init_path[go & (mu == g.initial)] += used
        if dr.hint(control is not None, mode='scalar'):
            depth[go] += dr.gather(mi.Float, control, idx, go) * used
        hit |= here
        t_c[here] = t_here
        cell[here] = idx
        rate_hit[here] = rate
        cross = go & ~here
        tau[cross] = tau - rate * speed * (t_seg - t)
        t_n, c_n, t_next_n, inside = dda.walk_step(g, t_stop, c, step, t_next,
                                                   t_delta, cross)
        t[cross] = t_n
        c[cross] = c_n
        t_next[cross] = t_next_n
        go &= ~here & inside
    return hit, t_c, cell, rate_hit, t, c, t_next, path, init_path, depth


def _no_counters():
    """(evaluations, clamps, invalid, path, initial-cell path), all 0."""
    return (mi.UInt32(0), mi.UInt32(0), mi.UInt32(0), mi.Float(0.0),
            mi.Float(0.0))


def _add_step(counters, coll, clamped, bad, p_len, p_init):
    """counters with one tentative collision step added: its evaluation,
    clamp and invalid masks and its walked (initial-cell) path."""
    n_eval, n_clamp, n_bad, path, init_path = counters
    return (n_eval + _one(coll), n_clamp + _one(clamped), n_bad + _one(bad),
            path + p_len, init_path + p_init)


def _tentative_collision(g, coefficients, sampler, walk, t, c, t_next, go,
                         counters):
    """One step of the walk both trackers share: an exponential optical
    depth, marched through the grid to the next tentative collision, its
    (clamped, recorded) coefficients, and the counters with this step
    added. walk = (speed, t_stop, step, t_delta), fixed per ray."""
    tau = _exp_sample(sampler, go)
    coll, t_c, idx, mu, t, c, t_next, p_len, p_init, _ = _march(
        g, g.majorant, walk, t, c, t_next, tau, go)
    mei, clamped, bad = coefficients(coll, t_c, idx, mu)
    return coll, t_c, mu, t, c, t_next, mei, _add_step(
        counters, coll, clamped, bad, p_len, p_init)


@dr.syntax
def delta_track(g, coefficients, ray, t_max, sampler, active):
    """Weighted delta tracking over [0, t_max) of ray.

    Returns (real, t, weight, counters): real says a real collision was
    sampled at parameter t; weight is the throughput factor of the null
    and real collisions taken (sigma_n / (mu p_null) per null, sigma_s /
    (mu p_real) at the real one, with p_real = mean(sigma_t) / mu). Lanes
    without a real collision pass to t_max with their weight."""
    t, t_stop, c, step, t_next, t_delta, go = dda.walk_start(g, ray, 0.0,
                                                             t_max, active)
    speed = dr.norm(ray.d)
    weight = mi.Spectrum(1.0)
    real = mi.Bool(False)
    t_real = mi.Float(dr.inf)
    counters = _no_counters()
    while go:
        coll, t_c, mu, t, c, t_next, mei, counters = _tentative_collision(
            g, coefficients, sampler, (speed, t_stop, step, t_delta), t, c,
            t_next, go, counters)
        p_real = dr.clip(dr.mean(mei.sigma_t) / mu, 0.0, 1.0)
        is_real = coll & (sampler.next_1d(coll) < p_real)
        is_null = coll & ~is_real
        weight[is_null] = weight * mei.sigma_n / (mu * (1.0 - p_real))
        weight[is_real] = weight * mei.sigma_s / (mu * p_real)
        real |= is_real
        t_real[is_real] = t_c
        t[is_null] = t_c
        go &= is_null & dr.any(weight != 0)
    return real, t_real, weight, counters


@dr.syntax
def ratio_track(g, coefficients, ray, t_end, sampler, active):
    """Ratio tracking over [0, t_end) of ray: returns (transmittance,
    counters); the product of (1 - sigma_t / mu) over tentative collisions,
    in [0, 1] per channel because the densities are clamped."""
    t, t_stop, c, step, t_next, t_delta, go = dda.walk_start(g, ray, 0.0,
                                                             t_end, active)
    speed = dr.norm(ray.d)
    tr = mi.Spectrum(1.0)
    counters = _no_counters()
    while go:
        coll, t_c, mu, t, c, t_next, mei, counters = _tentative_collision(
            g, coefficients, sampler, (speed, t_stop, step, t_delta), t, c,
            t_next, go, counters)
        tr[coll] = tr * (1.0 - mei.sigma_t / mu)
        t[coll] = t_c
        go &= coll & dr.any(tr != 0)
    return tr, counters


@dr.syntax
def residual_track(g, coefficients, ray, t_end, sampler, active):
    """Residual ratio tracking over the grid's learned control (pnt_grid.h)
    along [0, t_end) of ray: returns (transmittance, counters). Per cell c
    the control mu_c, floor f and rate r = max(majorant - mu_c, mu_c - f)
    (g.control, g.floor, g.rate, uploaded per pass); exp(-int mu_c) is
    exact, tentative points come at rate r and each multiplies by
    1 - (sigma_t - mu_c) / r with sigma_t clamped into [f, majorant] (the
    majorant clamp of `coefficients`, then the floor; invalid densities stay
    0, as pnt_clamp_residual), so every factor lies in [0, 2]. Unbiased for
    the clamped medium, like pnt's scalar and SIMD trackers."""
    t, t_stop, c, step, t_next, t_delta, go = dda.walk_start(g, ray, 0.0,
                                                             t_end, active)
    speed = dr.norm(ray.d)
    tr = mi.Spectrum(1.0)
    counters = _no_counters()
    depth = mi.Float(0.0)
    while go:
        tau = _exp_sample(sampler, go)
        coll, t_c, idx, rate, t, c, t_next, p_len, p_init, d_ctrl = _march(
            g, g.rate, (speed, t_stop, step, t_delta), t, c, t_next, tau, go,
            control=g.control)
        depth += d_ctrl
        maj = dr.gather(mi.Float, g.majorant, idx, coll)
        mei, clamped, bad = coefficients(coll, t_c, idx, maj)
        ctrl = dr.gather(mi.Float, g.control, idx, coll)
        floor = dr.gather(mi.Float, g.floor, idx, coll)
        sigma_t = dr.select(bad, mei.sigma_t, dr.maximum(mei.sigma_t, floor))
        tr[coll] = tr * (1.0 - (sigma_t - ctrl) / rate)
        counters = _add_step(counters, coll, clamped, bad, p_len, p_init)
        t[coll] = t_c
        go &= coll & dr.any(tr != 0)
    return tr * dr.exp(-depth), counters
