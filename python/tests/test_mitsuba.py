# SPDX-License-Identifier: Apache-2.0
"""pnt_volpath in Mitsuba 3 (llvm_ad_rgb by default; PNT_MI_VARIANT=cuda_ad_rgb
runs the same tests on a GPU).

Statistical tests use fixed seeds and independent runs; a tile's standard
error comes from the spread of the runs, so the tolerance (3 SE) follows the
estimators' own variance, and the negative controls show the comparison
would catch a biased image."""
import numpy as np
import pytest

from conftest import tile_means, tile_z

RES = 32
# Independent runs per side: a tile's standard error is estimated from the
# spread of the runs, so each side needs enough of them (>= 12: about 11
# degrees of freedom) for 3 SE to mean what it says over 16 tiles.
RUNS_VOLPATH = 16
RUNS = 12
RUNS_PROCEDURAL = 16
# Raise policy of these tests: 25 % headroom over the seen density (pnt's
# default adds 0.2 only, slow for densities of 10-40).
DELTA_RELATIVE = 0.25


@pytest.fixture(scope="module")
def volpath_tiles(mi, cloud):
    """Mitsuba's own volpath (global majorant = the grid's maximum)."""
    return [tile_means(mi.render(cloud, spp=16, seed=1000 + k))
            for k in range(RUNS_VOLPATH)]


def pnt_runs(mi, scene, runs, seed0=1, **params):
    params.setdefault("delta_relative", DELTA_RELATIVE)
    from pnt.mitsuba import progressive
    out = []
    for k in range(runs):
        integrator = progressive.make_integrator(**params)
        out.append(progressive.render_progressive(
            scene, passes=4, spp=4, seed=seed0 + k, integrator=integrator))
    return out


def test_agrees_with_volpath_per_tile(mi, cloud, volpath_tiles):
    runs = pnt_runs(mi, cloud, RUNS)
    z = tile_z(volpath_tiles, [tile_means(r.image) for r in runs])
    assert np.all(np.abs(z) < 3.0), np.round(z, 2)
    for r in runs:                       # the grid learned the medium
        assert r.stats[-1].clamp_rate < 0.005
        assert r.stats[-1].invalid == 0


def test_negative_control_a_capped_grid_is_detected(mi, cloud, volpath_tiles):
    # max_majorant 2 < the medium's peak 12: the clamped medium stays thinner
    # than the real one, and the same comparison must see it.
    runs = pnt_runs(mi, cloud, 4, max_majorant=2.0)
    z = tile_z(volpath_tiles, [tile_means(r.image) for r in runs])
    assert np.max(np.abs(z)) > 6.0
    assert runs[0].stats[-1].clamp_rate > 0.05


def lattice_excess_fraction(grid, volume_fn, n=48):
    """Share of points of an n^3 lattice over the medium's cube [-1, 1]^3
    whose density exceeds their cell's majorant (numpy evaluation of the
    same field)."""
    d = grid.describe()
    lo, hi = np.array(d.box_min), np.array(d.box_max)
    ax = [-1 + (np.arange(n) + 0.5) / n * 2 for i in range(3)]
    x, y, z = np.meshgrid(*ax, indexing="ij")
    dens = volume_fn(x, y, z)
    res = np.array(d.resolution)
    cell = [np.minimum(((c - lo[i]) / (hi[i] - lo[i]) * res[i]).astype(int),
                       res[i] - 1) for i, c in enumerate((x, y, z))]
    maj = np.asarray(grid.majorants)[cell[2], cell[1], cell[0]]
    return float(np.mean(dens > maj))


def procedural_density(x, y, z, peak=40.0):
    r2 = x * x + y * y + z * z
    hot = ((x - 0.3) ** 2 + (y - 0.2) ** 2 + z * z) / 0.02
    return 1.5 * np.exp(-1.5 * r2) + peak * np.exp(-hot)


def test_procedural_volume_without_maximum_converges(mi, scenes):
    from pnt.mitsuba import progressive
    volume = scenes.ProceduralVolume(peak=40.0)
    assert volume.max() == float("inf")          # no usable global majorant
    scene = mi.load_dict(scenes.cloud_scene(res=RES, volume=volume))
    images = []
    for k in range(RUNS_PROCEDURAL):
        integrator = progressive.make_integrator(delta_relative=0.25)
        r = progressive.render_progressive(scene, passes=8, spp=4, seed=50 + k,
                                           integrator=integrator)
        rates = [s.clamp_rate for s in r.discovery + r.stats]
        # It started from nothing: the first discovery round (camera rays
        # and the sweep of the cube's cells) found excess in most cells.
        assert r.discovery[0].cells_raised > 0.5 * r.grid.cell_count
        late = np.mean(rates[-3:])                # ~5e-4..1.5e-3 here
        assert late < 2e-3 and late < r.stats[0].clamp_rate / 8
        assert all(s.invalid == 0 for s in r.stats)
        # The grid bounds the field almost everywhere in the cube, not only
        # where the clamps were counted (a few rarely visited cells learn
        # last: the share shrinks with more passes).
        assert lattice_excess_fraction(r.grid, procedural_density) < 0.05
        images.append(tile_means(r.image))
    # Stable across seeds: two disjoint sets of seeds agree per tile.
    z = tile_z(images[0::2], images[1::2])
    assert np.all(np.abs(z) < 3.0), np.round(z, 2)


def _grid_after(mi, scene, schedule):
    """Runs `schedule` (a list of passes, each a list of (seed, spp) render
    calls) on a fresh integrator; returns (majorants copy, stats)."""
    from pnt.mitsuba import progressive
    # progressive=False: each mi.render is one plain render, no boundary.
    integrator = progressive.make_integrator(progressive=False)
    stats = []
    for calls in schedule:
        for seed, spp in calls:
            mi.render(scene, integrator=integrator, spp=spp, seed=seed)
        stats.append(integrator.end_pass())
    return np.array(integrator.grid.majorants), stats


def test_learned_grid_is_the_same_for_any_split_of_a_pass(mi, scenes):
    scene = mi.load_dict(scenes.cloud_scene(res=16))
    a, b, c = (11, 2), (12, 1), (13, 3)
    ref, ref_stats = _grid_after(mi, scene, [[a, b, c], [(14, 2)]])
    for schedule in ([[c, a, b], [(14, 2)]], [[b, c, a], [(14, 2)]],
                     [[a, b, c], [(14, 2)]]):
        m, stats = _grid_after(mi, scene, schedule)
        np.testing.assert_array_equal(m, ref)
        for s, t in zip(stats, ref_stats):
            assert (s.evaluations, s.clamps, s.cells_raised) == \
                (t.evaluations, t.clamps, t.cells_raised)
            assert s.max_excess == t.max_excess
    # Negative control: the same render calls with a pass boundary inside
    # the first pass give another grid (so the equality above is not
    # trivially true).
    m, _ = _grid_after(mi, scene, [[a], [b, c], [(14, 2)]])
    assert not np.array_equal(m, ref)


def test_warm_start_save_and_cli(mi, tmp_path):
    import pnt
    from pnt.mitsuba import cli
    grid_file = tmp_path / "cloud.pntgrid"
    image = tmp_path / "cloud.exr"
    args = ["builtin:cloud", "--res", "16", "--passes", "2", "--spp", "2",
            "--grid-out", str(grid_file), "--variant", mi.variant()]
    assert cli.main(args + ["--out", str(image)]) == 0
    assert image.exists()
    first = pnt.Grid.load(grid_file)
    assert first.pass_count >= 3                 # discovery rounds + 2
    assert cli.main(args + ["--grid-in", str(grid_file),
                            "--discovery-rounds", "0"]) == 0
    second = pnt.Grid.load(grid_file)
    assert second.pass_count == first.pass_count + 2   # continued
    assert np.all(np.asarray(second.majorants) >= np.asarray(first.majorants))
    assert cli.main(["builtin:cloud", "--passes", "0"]) == 2
    assert cli.main(["/nonexistent/scene.xml", "--variant", mi.variant()]) == 1


@pytest.fixture(scope="module")
def tiny(mi, scenes):
    """An 8x8 cloud: for argument checks, not for image statistics."""
    return mi.load_dict(scenes.cloud_scene(res=8))


def test_warm_start_from_a_grid_of_another_box_is_a_mismatch(mi, tiny,
                                                              tmp_path):
    import pnt
    from pnt.mitsuba import progressive
    integrator = progressive.make_integrator(grid_resolution=8)
    own = integrator.make_grid(tiny)
    d = own.describe()
    other_box = tmp_path / "box.pntgrid"
    pnt.Grid(d, box_max=tuple(v + 0.5 for v in d.box_max)).save(other_box)
    other_res = tmp_path / "res.pntgrid"
    pnt.Grid(d, resolution=(16, 16, 16)).save(other_res)
    for path in (other_box, other_res):
        with pytest.raises(pnt.MismatchError):
            progressive.render_progressive(
                tiny, passes=1, spp=1, integrator=integrator,
                warm_start=str(path), discovery_rounds=0)
    assert integrator.grid is None           # refused before anything ran
    with pytest.raises(pnt.PntIOError):      # a missing file is no cold start
        progressive.render_progressive(
            tiny, passes=1, spp=1, integrator=integrator,
            warm_start=str(tmp_path / "missing.pntgrid"), discovery_rounds=0)
    # Positive control: this scene's own grid warm-starts, pass count on.
    own.end_pass_dense(np.full(own.cell_count, 3.0, np.float32))
    own.save(tmp_path / "same.pntgrid")
    r = progressive.render_progressive(
        tiny, passes=1, spp=1, integrator=integrator,
        warm_start=str(tmp_path / "same.pntgrid"), discovery_rounds=0)
    assert r.grid.pass_count == 2
    assert float(np.asarray(r.grid.majorants).min()) >= 3.0


@pytest.mark.parametrize("passes", [0, -1])
def test_render_progressive_refuses_passes_below_one(mi, tiny, passes):
    from pnt.mitsuba import progressive
    with pytest.raises(ValueError):
        progressive.render_progressive(tiny, passes=passes, spp=1,
                                       discovery_rounds=0)
