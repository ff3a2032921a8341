# SPDX-License-Identifier: Apache-2.0
"""Dr.Jit traversal of pnt's piecewise-constant majorant grid.

A vectorised 3D DDA (one lane per ray, each lane walking its own cells) over
the grid's box, written with Dr.Jit types only so it runs in every llvm_* and
cuda_* variant. The majorants live in a device array (``GridState.majorant``)
uploaded from the pnt grid once per pass.

``walk_start`` sets up a lane's walk over [t_start, t_end) clipped to the
box, ``walk_step`` moves masked lanes into their next cell. tracking.py
(delta and ratio tracking) and the discovery walk (integrator.py) use them.

Space outside the grid box has majorant 0 (vacuum): the box must enclose
every medium the integrator tracks (by default it is the scene's bounding
box, which encloses every shape and so every bounded medium).
"""
import drjit as dr
import mitsuba as mi


class GridState:
    """The grid's geometry as Python scalars plus its majorant array.

    ``majorant`` is an evaluated mi.Float of cell_count entries (x fastest);
    ``max_density`` the per-cell atomic-max buffer of the running pass. On a
    grid with a learned control also ``control``, ``floor`` and ``rate``
    (max(majorant - control, control - floor)), uploaded with the
    majorants, and the pass's control statistics ``seen_min``, ``seen_sum``
    and ``seen_count`` (None without a control)."""

    def __init__(self, box_min, box_max, resolution, initial_majorant):
        self.box_min = [float(v) for v in box_min]
        self.box_max = [float(v) for v in box_max]
        self.res = [int(v) for v in resolution]
        self.initial = float(initial_majorant)
        self.cell_size = [(self.box_max[i] - self.box_min[i]) / self.res[i]
                          for i in range(3)]
        self.cell_count = self.res[0] * self.res[1] * self.res[2]
        self.majorant = None
        self.max_density = None
        self.control = self.floor = self.rate = None
        self.seen_min = self.seen_sum = self.seen_count = None

    def cell_index(self, c):
        """Flat cell index of integer coordinates c (mi.Vector3i)."""
        return mi.UInt32(c.x + self.res[0] * (c.y + self.res[1] * c.z))


def walk_start(g, ray, t_start, t_end, active):
    """DDA state of a ray from max(t_start, box entry) to min(t_end, box
    exit): (t, t_end, cell coords, step, t_next, t_delta, active)."""
    bmin = mi.Vector3f(g.box_min)
    bmax = mi.Vector3f(g.box_max)
    size = mi.Vector3f(g.cell_size)
    inv_d = dr.rcp(ray.d)
    t0 = (bmin - ray.o) * inv_d
    t1 = (bmax - ray.o) * inv_d
    t_in = dr.max(dr.minimum(t0, t1))
    t_out = dr.min(dr.maximum(t0, t1))
    t = mi.Float(dr.maximum(t_in, t_start))
    t_stop = mi.Float(dr.minimum(t_out, t_end))
    go = mi.Bool(active) & (t < t_stop)
    # Cell of the entry point, nudged inside along the ray.
    t_mid = dr.minimum(t + 1e-5 * dr.maximum(1, dr.abs(t)), 0.5 * (t + t_stop))
    p = (ray.o + ray.d * t_mid - bmin) / size
    c = dr.clip(mi.Vector3i(dr.floor(p)), 0, mi.Vector3i(g.res) - 1)
    positive = ray.d >= 0
    step = dr.select(positive, mi.Vector3i(1), mi.Vector3i(-1))
    upper = mi.Vector3f(c + dr.select(positive, mi.Vector3i(1), mi.Vector3i(0)))
    t_next = dr.select(ray.d == 0, mi.Vector3f(dr.inf),
                       (bmin + upper * size - ray.o) * inv_d)
    t_delta = dr.select(ray.d == 0, mi.Vector3f(dr.inf), dr.abs(size * inv_d))
    return t, t_stop, c, step, t_next, t_delta, go


def walk_step(g, t_stop, c, step, t_next, t_delta, mask):
    """Moves masked lanes into the next cell: (t, c, t_next, inside) where t
    is the segment's end and inside says the lane is still in the walk."""
    t = dr.minimum(dr.min(t_next), t_stop)
    ax_x = (t_next.x <= t_next.y) & (t_next.x <= t_next.z)
    ax_y = ~ax_x & (t_next.y <= t_next.z)
    ax_z = ~ax_x & ~ax_y
    hit = (mask & ax_x, mask & ax_y, mask & ax_z)
    c = mi.Vector3i([dr.select(hit[i], c[i] + step[i], c[i])
                     for i in range(3)])
    t_next = mi.Vector3f([dr.select(hit[i], t_next[i] + t_delta[i], t_next[i])
                          for i in range(3)])
    inside = dr.all((c >= 0) & (c < mi.Vector3i(g.res))) & (t < t_stop)
    return t, c, t_next, inside
